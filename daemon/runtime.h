// Runtime: vcalibd's threads (capture, CAN, processing) around the Pipeline, publishing,
// persistence, GPIO, signals and sd_notify.
#pragma once

#include <string>

#include "daemon/config.h"

namespace vcalib {

/// Options of a daemon run that do not belong in the configuration file.
struct RuntimeOptions {
  bool print_progress = false;  ///< a summary line per second on stdout (the demo)
};

/// Runs vcalibd until SIGTERM/SIGINT (or the end of a simulated drive). Returns the process exit
/// code: 0, 78 (configuration), 69 (LCM/GPIO unavailable), 74 (camera I/O).
int runDaemon(const DaemonConfig& config, const RuntimeOptions& options);

}  // namespace vcalib
