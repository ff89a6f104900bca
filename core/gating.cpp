// Frame-pair gates: straight or gently curving, steady, fast-enough driving with fresh vehicle data
// and no drop.
#include "vcalib/core/gating.h"

#include <cmath>

namespace vcalib {

bool GateOptions::isValid(std::string* why) const {
  auto fail = [why](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(min_speed_m_s >= 0.0 && std::isfinite(min_speed_m_s)))
    return fail("gating.min_speed_m_s: must be >= 0");
  if (!(max_yaw_rate_rad_s > 0.0 && std::isfinite(max_yaw_rate_rad_s)))
    return fail("gating.max_yaw_rate_deg_s: must be > 0");
  if (!(max_accel_m_s2 > 0.0 && std::isfinite(max_accel_m_s2)))
    return fail("gating.max_accel_m_s2: must be > 0");
  if (!(max_lateral_accel_m_s2 > 0.0 && std::isfinite(max_lateral_accel_m_s2)))
    return fail("gating.max_lateral_accel_m_s2: must be > 0");
  if (max_vehicle_gap_ns <= 0) return fail("gating.max_vehicle_gap_ms: must be > 0");
  if (max_vehicle_wait_ns < 0 || max_vehicle_wait_ns > 1'000'000'000)
    return fail("gating.max_vehicle_wait_ms: must be in [0, 1000]");
  return true;
}

const char* toString(GateReason reason) {
  switch (reason) {
    case GateReason::kPass:
      return "pass";
    case GateReason::kFramesNotConsecutive:
      return "frames_not_consecutive";
    case GateReason::kFrameTimeInvalid:
      return "frame_time_invalid";
    case GateReason::kVehicleStale:
      return "vehicle_data_stale";
    case GateReason::kSpeedTooLow:
      return "speed_too_low";
    case GateReason::kYawRateTooHigh:
      return "yaw_rate_too_high";
    case GateReason::kAccelTooHigh:
      return "accel_too_high";
    case GateReason::kLateralAccelTooHigh:
      return "lateral_accel_too_high";
  }
  return "unknown";
}

bool gateConsecutive(const Frame& prev, const Frame& cur) {
  return cur.sequence == prev.sequence + 1;
}

bool gateFrameTime(const Frame& prev, const Frame& cur) {
  return cur.t_ns > prev.t_ns;
}

bool gateVehicleFresh(const IntervalMotion& m, const GateOptions& o) {
  return m.speed_known && m.yaw_rate_known && m.speed_gap_ns >= 0 &&
         m.speed_gap_ns <= o.max_vehicle_gap_ns && m.yaw_rate_gap_ns >= 0 &&
         m.yaw_rate_gap_ns <= o.max_vehicle_gap_ns;
}

bool gateSpeed(const IntervalMotion& m, const GateOptions& o) {
  return m.speed_known && m.speed_m_s >= o.min_speed_m_s;
}

bool gateYawRate(const IntervalMotion& m, const GateOptions& o) {
  return m.yaw_rate_known && std::abs(m.yaw_rate_rad_s) <= o.max_yaw_rate_rad_s;
}

bool gateAccel(const IntervalMotion& m, const GateOptions& o) {
  return m.accel_known && std::abs(m.accel_m_s2) <= o.max_accel_m_s2;
}

bool gateLateralAccel(const IntervalMotion& m, const GateOptions& o) {
  return m.speed_known && m.yaw_rate_known &&
         std::abs(m.speed_m_s * m.yaw_rate_rad_s) <= o.max_lateral_accel_m_s2;
}

GateReason gatePair(const Frame& prev, const Frame& cur, const IntervalMotion& motion,
                    const GateOptions& options) {
  if (!gateConsecutive(prev, cur)) return GateReason::kFramesNotConsecutive;
  if (!gateFrameTime(prev, cur)) return GateReason::kFrameTimeInvalid;
  if (!options.require_vehicle) return GateReason::kPass;
  if (!gateVehicleFresh(motion, options)) return GateReason::kVehicleStale;
  if (!gateSpeed(motion, options)) return GateReason::kSpeedTooLow;
  if (!gateYawRate(motion, options)) return GateReason::kYawRateTooHigh;
  if (!gateAccel(motion, options)) return GateReason::kAccelTooHigh;
  // Last: Pipeline measures a pair that fails only this gate for the curve observers.
  if (!gateLateralAccel(motion, options)) return GateReason::kLateralAccelTooHigh;
  return GateReason::kPass;
}

PairMotion toPairMotion(const IntervalMotion& m) {
  PairMotion p;
  p.speed_known = m.speed_known;
  if (m.speed_known) {
    p.distance_m = m.distance_m;
    p.speed_m_s = m.speed_m_s;
  }
  p.yaw_rate_known = m.yaw_rate_known;
  if (m.yaw_rate_known) p.yaw_rate_rad_s = m.yaw_rate_rad_s;
  if (m.accel_known) p.accel_m_s2 = m.accel_m_s2;
  return p;
}

}  // namespace vcalib
