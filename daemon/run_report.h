// Run report: vcalibd's human-readable lines: the calibration summary, the progress line, the
// final extrinsics (against the simulator's truth) and the run's resource and latency figures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/config.h"
#include "daemon/runtime_queues.h"
#include "daemon/simulated_camera.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/drivers/camera/frame_source.h"

namespace vcalib {

/// One line: status, progress, angles, height, pairs used, drift (STATUS= and the progress).
std::string calibrationSummary(const Calibration& c, int64_t pairs_used, DriftLevel drift);

/// The progress line on stdout (RuntimeOptions::print_progress): the summary, after the share of
/// the drive done when the camera is a recording of known length.
void printProgress(const PipelineSnapshot& snapshot, const FrameSource& camera);

/// The final extrinsics against the nominal mounting and, on a simulated drive (`sim`), against
/// the simulator's truth at the newest frame; the gate rejections. The caller holds the
/// pipeline's mutex (or no other thread runs).
void printFinalExtrinsics(const DaemonConfig& config, const Pipeline& pipeline,
                          const SimulatedCamera* sim);

/// What the run's closing log line reports.
struct RunFigures {
  double wall_s = 0.0;                    ///< from the end of set-up
  double cpu_s = 0.0;                     ///< process CPU from the end of set-up
  double render_cpu_s = 0.0;              ///< of it, rendering the simulated drive
  std::vector<double> latency_ms;         ///< frame timestamp -> publish, every fed frame, ms
  std::vector<double> latency_newest_ms;  ///< the same, the newest fed frame of each publish
  std::vector<double> judge_latency_ms;   ///< frame into the pipeline -> its pair judged, ms
  int64_t queue_dropped = 0;
  double stop_ms = 0.0;          ///< from the stop request to now
  double camera_close_ms = 0.0;  ///< of it, closing the camera
};

/// Logs the figures (with the peak RSS): one NOTICE line.
void logRunFigures(const RunFigures& figures);

}  // namespace vcalib
