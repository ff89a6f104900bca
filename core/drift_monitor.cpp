// DriftMonitor: angle between the current estimate and the reference, with hysteresis levels.
#include "vcalib/core/drift_monitor.h"

#include <cmath>

#include "vcalib/estimator/mounting.h"

namespace vcalib {

const char* toString(DriftLevel level) {
  switch (level) {
    case DriftLevel::kOk:
      return "ok";
    case DriftLevel::kWarning:
      return "warning";
    case DriftLevel::kAlarm:
      return "alarm";
  }
  return "ok";
}

bool DriftOptions::isValid(std::string* why) const {
  auto fail = [why](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(warning_deg > 0.0 && std::isfinite(warning_deg)))
    return fail("drift.warning_deg: must be > 0");
  if (!(alarm_deg >= warning_deg && std::isfinite(alarm_deg)))
    return fail("drift.alarm_deg: must be >= drift.warning_deg");
  if (!(hysteresis_deg >= 0.0 && hysteresis_deg < warning_deg))
    return fail("drift.hysteresis_deg: must be >= 0 and < drift.warning_deg");
  return true;
}

DriftLevel nextDriftLevel(DriftLevel current, double drift_deg, const DriftOptions& o) {
  if (!std::isfinite(drift_deg)) return DriftLevel::kAlarm;
  if (drift_deg >= o.alarm_deg) return DriftLevel::kAlarm;
  if (current == DriftLevel::kAlarm && drift_deg >= o.alarm_deg - o.hysteresis_deg)
    return DriftLevel::kAlarm;
  if (drift_deg >= o.warning_deg) return DriftLevel::kWarning;
  if (current != DriftLevel::kOk && drift_deg >= o.warning_deg - o.hysteresis_deg)
    return DriftLevel::kWarning;
  return DriftLevel::kOk;
}

DriftMonitor::DriftMonitor(const DriftOptions& options, std::optional<Eigen::Matrix3d> reference)
    : options_(options), reference_(std::move(reference)) {}

bool DriftMonitor::update(const Calibration& c) {
  if (c.status != CalibrationStatus::kCalibrated && c.status != CalibrationStatus::kRecalibrating)
    return false;
  if (!reference_) reference_ = c.R_VtoC;
  drift_deg_ = rotationAngleDeg(*reference_, c.R_VtoC);
  const DriftLevel next = nextDriftLevel(level_, *drift_deg_, options_);
  const bool changed = next != level_;
  level_ = next;
  return changed;
}

}  // namespace vcalib
