// DriftMonitor: angle between the current estimate and the reference, with hysteresis levels.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "vcalib/core/extrinsics_extras.h"  // DriftLevel
#include "vcalib/estimator/calibration.h"

namespace vcalib {

/// Warning and alarm thresholds (configuration `drift:`).
struct DriftOptions {
  double warning_deg = 1.0;     ///< drift at or above this raises "warning"
  double alarm_deg = 2.0;       ///< drift at or above this raises "alarm"
  double hysteresis_deg = 0.2;  ///< a level is left only below its threshold minus this

  bool isValid(std::string* why) const;
};

/// Compares every calibrated estimate with the reference calibration.
class DriftMonitor {
 public:
  /// `reference`: from configuration; empty: the first calibrated estimate becomes the reference.
  DriftMonitor(const DriftOptions& options, std::optional<Eigen::Matrix3d> reference);

  /// Evaluates one calibration update. Only "calibrated" and "recalibrating" estimates are
  /// compared; other states keep the last level (there is no estimate to compare).
  /// Returns true when the level changed.
  bool update(const Calibration& calibration);

  DriftLevel level() const { return level_; }
  /// Angle of the last compared estimate to the reference, degrees (empty before the first).
  std::optional<double> driftDeg() const { return drift_deg_; }
  const std::optional<Eigen::Matrix3d>& reference() const { return reference_; }
  /// Restores a persisted reference (e.g. the first converged estimate of an earlier run).
  void setReference(const Eigen::Matrix3d& R_VtoC) { reference_ = R_VtoC; }

 private:
  DriftOptions options_;
  std::optional<Eigen::Matrix3d> reference_;
  DriftLevel level_ = DriftLevel::kOk;
  std::optional<double> drift_deg_;
};

/// The level for `drift_deg` coming from `current`, with hysteresis.
DriftLevel nextDriftLevel(DriftLevel current, double drift_deg, const DriftOptions& options);

}  // namespace vcalib
