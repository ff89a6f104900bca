// Pure conversions of a Calibration and the daemon's health into the public LCM messages.
#include "vcalib/drivers/output/lcm_messages.h"

#include <cmath>
#include <limits>

#include "vcalib/estimator/mounting.h"

namespace vcalib {

int8_t toMessageStatus(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kUncalibrated:
      return extrinsics_t::STATUS_UNCALIBRATED;
    case CalibrationStatus::kCalibrating:
      return extrinsics_t::STATUS_CALIBRATING;
    case CalibrationStatus::kCalibrated:
      return extrinsics_t::STATUS_CALIBRATED;
    case CalibrationStatus::kRecalibrating:
      return extrinsics_t::STATUS_RECALIBRATING;
    case CalibrationStatus::kInvalid:
      return extrinsics_t::STATUS_INVALID;
  }
  return extrinsics_t::STATUS_INVALID;
}

int8_t toMessageObserved(ObservedStatus status) {
  switch (status) {
    case ObservedStatus::kUnknown:
      return extrinsics_v2_t::OBSERVED_UNKNOWN;
    case ObservedStatus::kObserving:
      return extrinsics_v2_t::OBSERVED_OBSERVING;
    case ObservedStatus::kKnown:
      return extrinsics_v2_t::OBSERVED_KNOWN;
  }
  return extrinsics_v2_t::OBSERVED_UNKNOWN;
}

namespace {

int8_t toMessageDrift(DriftLevel level) {
  switch (level) {
    case DriftLevel::kOk:
      return extrinsics_t::DRIFT_OK;
    case DriftLevel::kWarning:
      return extrinsics_t::DRIFT_WARNING;
    case DriftLevel::kAlarm:
      return extrinsics_t::DRIFT_ALARM;
  }
  return extrinsics_t::DRIFT_ALARM;
}

int32_t clampToInt32(int64_t v) {
  if (v > std::numeric_limits<int32_t>::max()) return std::numeric_limits<int32_t>::max();
  if (v < std::numeric_limits<int32_t>::min()) return std::numeric_limits<int32_t>::min();
  return static_cast<int32_t>(v);
}

/// The fields extrinsics_t, extrinsics_v2_t and extrinsics_v3_t share (same names, same meaning).
template <typename Message>
void fillExtrinsics(const Calibration& c, const ExtrinsicsExtras& extras, Message* out) {
  Message& m = *out;
  m.utime = c.t_ns / 1000;
  m.camera = extras.camera;
  m.status = toMessageStatus(c.status);
  m.progress_pct = static_cast<float>(c.progress_pct);

  Eigen::Quaterniond q(c.R_VtoC);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  m.q_VtoC[0] = q.w();
  m.q_VtoC[1] = q.x();
  m.q_VtoC[2] = q.y();
  m.q_VtoC[3] = q.z();
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) m.R_VtoC[3 * r + col] = c.R_VtoC(r, col);
  const MountingAngles a = mountingFromRotation(c.R_VtoC);
  m.yaw_deg = a.yaw_deg;
  m.pitch_deg = a.pitch_deg;
  m.roll_deg = a.roll_deg;

  m.height_valid = c.height_m.has_value();
  m.height_m = c.height_m ? *c.height_m : std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 3; ++i) {
    m.t_c[i] = c.t_c[i];
    m.spread_deg[i] = c.spread_deg[i];
  }
  m.height_spread_m = c.height_spread_m;
  m.measurements = clampToInt32(c.measurements);
  m.frame_pairs_used = clampToInt32(extras.frame_pairs_used);
  m.frames = extras.frames;

  m.drift_deg = extras.drift_deg;
  m.drift_level = toMessageDrift(extras.drift_level);

  std::map<std::string, int64_t> merged = c.rejections;
  for (const auto& [reason, count] : extras.rejections) merged[reason] += count;
  m.num_rejections = clampToInt32(static_cast<int64_t>(merged.size()));
  m.rejection_reason.reserve(merged.size());
  m.rejection_count.reserve(merged.size());
  for (const auto& [reason, count] : merged) {
    m.rejection_reason.push_back(reason);
    m.rejection_count.push_back(count);
  }
}

/// The fields extrinsics_v2_t adds to extrinsics_t (extrinsics_v3_t has them too).
template <typename Message>
void fillExtrinsicsV2(const Calibration& c, const ExtrinsicsExtras& extras, Message* out) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kRadToDeg = 180.0 / M_PI;
  Message& m = *out;
  const bool lever_known = c.lever_arm.status != ObservedStatus::kUnknown;
  m.lever_arm_x_m = lever_known ? c.lever_arm.x_m : kNaN;
  m.lever_arm_std_m = lever_known ? c.lever_arm.std_m : kNaN;
  m.lever_arm_status = toMessageObserved(c.lever_arm.status);
  const TimeOffsetEstimate& t = extras.time_offset;
  const bool offset_known = t.status != ObservedStatus::kUnknown;
  m.time_offset_ms = offset_known ? t.offset_ms : kNaN;
  m.time_offset_std_ms = offset_known ? t.std_ms : kNaN;
  m.time_offset_status = toMessageObserved(t.status);
  m.time_offset_configured_ms = extras.time_offset_configured_ms;
  m.pair_rate_valid = c.pair_rotation.valid;
  for (int i = 0; i < 3; ++i)
    m.pair_rate_deg_s[i] =
        c.pair_rotation.valid ? c.pair_rotation.rate_v_rad_s[i] * kRadToDeg : kNaN;
}

}  // namespace

extrinsics_t toExtrinsicsMessage(const Calibration& c, const ExtrinsicsExtras& extras) {
  extrinsics_t m;
  fillExtrinsics(c, extras, &m);
  return m;
}

extrinsics_v2_t toExtrinsicsV2Message(const Calibration& c, const ExtrinsicsExtras& extras) {
  extrinsics_v2_t m;
  fillExtrinsics(c, extras, &m);
  fillExtrinsicsV2(c, extras, &m);
  return m;
}

extrinsics_v3_t toExtrinsicsV3Message(const Calibration& c, const ExtrinsicsExtras& extras) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  extrinsics_v3_t m;
  fillExtrinsics(c, extras, &m);
  fillExtrinsicsV2(c, extras, &m);
  m.filter = extras.filter;
  m.std_valid = c.std_deg.allFinite() && (c.std_deg.array() >= 0.0).all();
  const bool height_std = m.std_valid && c.height_m && std::isfinite(c.height_std_m);
  for (int i = 0; i < 3; ++i) m.std_deg[i] = m.std_valid ? c.std_deg[i] : kNaN;
  m.height_std_m = height_std ? c.height_std_m : kNaN;
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) {
      const bool known = m.std_valid && ((r < 3 && col < 3) || height_std);
      m.covariance[4 * r + col] = known ? c.covariance(r, col) : kNaN;
    }
  return m;
}

status_t toStatusMessage(const HealthReport& h) {
  status_t m;
  m.utime = h.t_ns / 1000;
  m.camera = h.camera;
  m.camera_state = toString(h.camera_state);
  m.vehicle_state = h.vehicle_state;
  m.frame_rate_hz = static_cast<float>(h.frame_rate_hz);
  m.frames_received = h.frames_received;
  m.frames_dropped = h.frames_dropped;
  m.frames_queue_dropped = h.frames_queue_dropped;
  m.can_age_ms =
      h.can_age_ns ? static_cast<float>(static_cast<double>(*h.can_age_ns) * 1e-6) : -1.0f;
  m.can_frames = h.can_frames;
  m.can_errors = h.can_errors;
  m.gated_fraction = static_cast<float>(h.gated_fraction);
  m.cpu_time_pct = static_cast<float>(h.cpu_time_pct);
  m.cpu_time_s = h.cpu_time_s;
  m.processing_ms = static_cast<float>(h.processing_ms);
  m.summary = h.summary;
  return m;
}

}  // namespace vcalib
