// ExtrinsicsExtras and DriftLevel: what the pipeline knows of a calibration besides the
// estimator's.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "vcalib/estimator/time_offset.h"

namespace vcalib {

/// Drift of the current estimate from the reference calibration (vcalib.extrinsics_t.DRIFT_*).
enum class DriftLevel { kOk, kWarning, kAlarm };
/// "ok", "warning", "alarm".
const char* toString(DriftLevel level);

/// What the daemon knows about a calibration besides the estimator's snapshot.
struct ExtrinsicsExtras {
  std::string camera;            ///< camera name from the configuration
  int64_t frames = 0;            ///< frames received from the camera
  int64_t frame_pairs_used = 0;  ///< frame pairs that passed gating and were fed to the estimator
  double drift_deg = 0.0;        ///< angle between the estimate and the reference calibration, deg
  DriftLevel drift_level = DriftLevel::kOk;
  /// Gating rejection counters by reason; merged with Calibration::rejections (a reason present
  /// in both is summed).
  std::map<std::string, int64_t> rejections;
  /// Camera-to-CAN time offset estimated by the daemon (t_can = t_frame + offset).
  TimeOffsetEstimate time_offset;
  double time_offset_configured_ms = 0.0;  ///< the configuration's fixed offset, ms
  /// The offset the vehicle data is read with, ms: the configured one, or the estimate when
  /// vehicle.apply_estimated_time_offset lets it in.
  double time_offset_applied_ms = 0.0;
  std::string filter = "paper003";  ///< the recursive filter (estimator.filter)
};

}  // namespace vcalib
