// Subcommands of the vcalib tool; each adds itself to the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace vcalib::cli {

// Each function adds one subcommand whose callback runs it. A callback that fails throws
// CLI::RuntimeError(exit_code) after printing its error; vcalib_main turns that into the exit code.
void addReplayCommand(CLI::App& app);
void addMonitorCommand(CLI::App& app);
void addDbcInfoCommand(CLI::App& app);
void addCanDecodeCommand(CLI::App& app);
void addSimExportCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);

}  // namespace vcalib::cli
