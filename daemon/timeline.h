// TimelineEntry: one published calibration update, as replay records it and plots draw it.
#pragma once

#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "vcalib/estimator/calibration.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {

/// One entry of the calibration timeline (one per published update).
struct TimelineEntry {
  double t_s = 0.0;  ///< time of the update, s (run clock: recording clock in replay)
  CalibrationStatus status = CalibrationStatus::kUncalibrated;
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();  ///< R_e: vehicle -> camera
  MountingAngles mount;                                  ///< R_e as mounting angles
  std::optional<double> height_m;                        ///< camera height; empty when unknown
  Eigen::Vector3d spread_deg = Eigen::Vector3d::Zero();  ///< spread: yaw, pitch, roll, degrees
  /// The estimate's 1-sigma (yaw, pitch, roll, deg), the height's (m) and the covariance of
  /// (yaw, pitch, roll, height); NaN when the filter has none (Calibration::std_deg).
  Eigen::Vector3d std_deg = Eigen::Vector3d::Constant(std::nan(""));
  double height_std_m = std::nan("");
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Constant(std::nan(""));
  LeverArmEstimate lever_arm;  ///< camera ahead of the rear axle
  /// The newest fed pair's visual body rates about VCS x, y, z (roll, pitch, yaw rate), deg/s;
  /// empty when that pair gave no rotation.
  std::optional<Eigen::Vector3d> pair_rate_deg_s;
};

}  // namespace vcalib
