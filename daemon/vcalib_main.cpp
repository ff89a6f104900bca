// vcalib: the command-line tool (replay, monitor, dbc-info, can-decode).
#include <CLI/CLI.hpp>

#include "daemon/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"vcalib: tools for the vcalib camera calibration daemon"};
  app.require_subcommand(1);
  vcalib::cli::addReplayCommand(app);
  vcalib::cli::addMonitorCommand(app);
  vcalib::cli::addDbcInfoCommand(app);
  vcalib::cli::addCanDecodeCommand(app);
  vcalib::cli::addSimExportCommand(app);
  vcalib::cli::addSimulateCommand(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
