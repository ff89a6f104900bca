// Pure conversions of a Calibration and the daemon's health into the public LCM messages.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "vcalib/core/extrinsics_extras.h"
#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/estimator/calibration.h"
#include "vcalib/estimator/time_offset.h"
#include "vcalib/extrinsics_t.hpp"
#include "vcalib/extrinsics_v2_t.hpp"
#include "vcalib/extrinsics_v3_t.hpp"
#include "vcalib/status_t.hpp"

namespace vcalib {

/// Builds vcalib.extrinsics_t. R_VtoC is the single source of truth: the quaternion (w >= 0) and
/// the mounting angles are derived from it so that the message is self-consistent. Without a
/// height, height_valid is false and height_m is NaN.
extrinsics_t toExtrinsicsMessage(const Calibration& calibration, const ExtrinsicsExtras& extras);

/// Builds vcalib.extrinsics_v2_t: every field of toExtrinsicsMessage with the same values, plus
/// the lever arm, the time offset and the newest pair's visual body rates (deg/s). Values whose
/// status is unknown (and the rates of a pair without a rotation) are NaN.
extrinsics_v2_t toExtrinsicsV2Message(const Calibration& calibration,
                                      const ExtrinsicsExtras& extras);

/// Builds vcalib.extrinsics_v3_t: every field of toExtrinsicsV2Message with the same values, plus
/// the filter's name and the estimate's uncertainty. std_valid is false, and the std and
/// covariance NaN, when the calibration has no finite uncertainty (the paper003 filter, or before
/// the filter starts); height_std_m is NaN (and the covariance's height row and column) without a
/// height.
extrinsics_v3_t toExtrinsicsV3Message(const Calibration& calibration,
                                      const ExtrinsicsExtras& extras);

/// vcalib.extrinsics_v2_t.OBSERVED_* for an observed status.
int8_t toMessageObserved(ObservedStatus status);

/// The daemon's health over one publish period, as published in vcalib.status_t.
struct HealthReport {
  int64_t t_ns = 0;  ///< publish time, ns (same clock as the frames)
  std::string camera;
  SourceState camera_state = SourceState::kClosed;
  std::string vehicle_state = "down";  ///< vehicle signal state, e.g. "ok", "stale", "bus_off"
  double frame_rate_hz = 0.0;          ///< measured over the last publish period
  int64_t frames_received = 0;
  int64_t frames_dropped = 0;         ///< gaps in the driver's sequence numbers
  int64_t frames_queue_dropped = 0;   ///< dropped because processing fell behind
  std::optional<int64_t> can_age_ns;  ///< age of the newest vehicle sample; empty when none yet
  int64_t can_frames = 0;             ///< CAN frames received
  int64_t can_errors = 0;             ///< error frames and decode errors
  double gated_fraction = 0.0;        ///< fraction of frame pairs rejected by gating, 0..1
  double cpu_time_pct = 0.0;          ///< process CPU over the last period, percent of one core
  double cpu_time_s = 0.0;            ///< total process CPU time, s
  double processing_ms = 0.0;         ///< median estimator time per frame pair, ms
  std::string summary;                ///< one-line human-readable summary
};

/// Builds vcalib.status_t (can_age_ms is -1 when no vehicle sample arrived yet).
status_t toStatusMessage(const HealthReport& health);

/// vcalib.extrinsics_t.STATUS_* for a calibration status.
int8_t toMessageStatus(CalibrationStatus status);

}  // namespace vcalib
