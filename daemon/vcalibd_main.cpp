// vcalibd: the calibration daemon (one process per camera).
int main() {
  return 0;
}
