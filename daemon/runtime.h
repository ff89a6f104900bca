// Runtime: vcalibd's threads (capture, CAN, processing) around the Pipeline, publishing,
// persistence, GPIO, signals and sd_notify.
#pragma once

#include <string>

#include "daemon/config.h"
#include "daemon/simulated_camera.h"

namespace vcalib {

/// Options of a daemon run that do not belong in the configuration file.
struct RuntimeOptions {
  bool print_progress = false;  ///< a summary line per second on stdout (the demo)
  /// How long a stop (SIGTERM/SIGINT) waits for the threads (the processing thread finishes the
  /// frame in progress). Past it, the state of the newest processed frame is saved and the
  /// process exits at once (std::_Exit), so that a slow estimator step cannot delay the exit
  /// beyond one second.
  int stop_wait_ms = 300;
  /// After the final save and publish (GPIO lines and LCM closed, output flushed), end the
  /// process with std::_Exit instead of returning: the kernel closes the camera and CAN
  /// descriptors, and the destructors' piecewise freeing is skipped. vcalibd sets it (see
  /// runtime.cpp); in-process callers (tests) keep the return.
  bool exit_at_once = false;
  /// Makes the camera of a `camera.source: sim:` configuration. vcalibd leaves it empty (it does
  /// not link the simulator; such a configuration is an error, exit 78); `vcalib simulate` and
  /// the tests set it to openSimDriveSource.
  SimulatedCameraFactory simulated_camera;
};

/// Runs vcalibd until SIGTERM/SIGINT (or the end of a simulated drive). Returns the process exit
/// code: 0, 78 (configuration), 69 (LCM/GPIO unavailable), 74 (camera I/O). A stop that cannot
/// wait for the frame in progress (see stop_wait_ms), or exit_at_once, ends the process instead
/// of returning.
int runDaemon(const DaemonConfig& config, const RuntimeOptions& options);

}  // namespace vcalib
