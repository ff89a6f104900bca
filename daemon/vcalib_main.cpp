// vcalib: the command-line tool (replay, monitor, dbc-info, can-decode).
int main() { return 0; }
