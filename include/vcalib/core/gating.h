// Frame-pair gates: straight or gently curving, steady, fast-enough driving with fresh vehicle data
// and no drop.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "vcalib/core/vehicle_buffer.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

/// Thresholds of the gates (configuration `gating:`).
struct GateOptions {
  double min_speed_m_s = 5.0;  ///< slower pairs carry too little translation
  /// |yaw rate| above this is not a gentle curve (3 deg/s: docs/BENCHMARKS.md "Curves")
  double max_yaw_rate_rad_s = 3.0 * M_PI / 180.0;
  double max_accel_m_s2 = 1.0;  ///< |acceleration| above this pitches the body
  /// |speed x yaw rate| above this rolls the body too far (0.4 m/s^2: docs/BENCHMARKS.md "Body
  /// roll in curves")
  double max_lateral_accel_m_s2 = 0.4;
  int64_t max_vehicle_gap_ns = 200'000'000;   ///< vehicle data older or sparser than this is stale
  int64_t max_vehicle_wait_ns = 150'000'000;  ///< a frame waits this long for the covering sample
  bool require_vehicle = true;  ///< false: no vehicle source, only the frame gates apply

  bool isValid(std::string* why) const;
};

/// Why a frame pair was rejected (kPass: it was not).
enum class GateReason {
  kPass,
  kFramesNotConsecutive,  ///< a frame was dropped between them (driver or queue)
  kFrameTimeInvalid,      ///< timestamps not increasing
  kVehicleStale,          ///< vehicle data missing, too old or with a gap
  kSpeedTooLow,
  kYawRateTooHigh,
  kAccelTooHigh,
  kLateralAccelTooHigh,  ///< speed x yaw rate: the body rolls on its suspension
};
inline constexpr int kGateReasonCount = 8;

/// Stable snake_case name, as counted and published ("speed_too_low", ...).
const char* toString(GateReason reason);

/// The frames follow each other with no drop between them.
bool gateConsecutive(const Frame& prev, const Frame& cur);
/// The frame timestamps increase.
bool gateFrameTime(const Frame& prev, const Frame& cur);
/// Speed and yaw rate cover the interval with no gap above max_vehicle_gap_ns.
bool gateVehicleFresh(const IntervalMotion& motion, const GateOptions& options);
/// Mean speed >= min_speed_m_s.
bool gateSpeed(const IntervalMotion& motion, const GateOptions& options);
/// |mean yaw rate| <= max_yaw_rate_rad_s.
bool gateYawRate(const IntervalMotion& motion, const GateOptions& options);
/// |acceleration| <= max_accel_m_s2 (an unknown acceleration fails).
bool gateAccel(const IntervalMotion& motion, const GateOptions& options);
/// |mean speed x mean yaw rate| <= max_lateral_accel_m_s2 (unknown speed or yaw rate fails).
bool gateLateralAccel(const IntervalMotion& motion, const GateOptions& options);

/// Applies every gate in the order of GateReason; the first that fails is the reason.
GateReason gatePair(const Frame& prev, const Frame& cur, const IntervalMotion& motion,
                    const GateOptions& options);

/// Estimator input from the measured motion (speed_known only when speed was measured).
PairMotion toPairMotion(const IntervalMotion& motion);

}  // namespace vcalib
