// The estimator's output: the current calibration, its status and its health counters.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vcalib/estimator/mounting.h"

namespace vcalib {

enum class CalibrationStatus { kUncalibrated, kCalibrating, kCalibrated, kRecalibrating, kInvalid };

/// "uncalibrated", "calibrating", "calibrated", "recalibrating", "invalid" (the result JSON
/// contract).
const char* toString(CalibrationStatus status);
/// Inverse of toString; false on an unknown name.
bool parseCalibrationStatus(const std::string& name, CalibrationStatus* status);

/// The camera's rotation between the two frames of the newest measured pair, as vision saw it.
struct PairRotation {
  bool valid = false;  ///< the newest fed pair gave a rotation
  int64_t t0_ns = 0;   ///< the pair's previous frame
  int64_t t1_ns = 0;   ///< the pair's current frame
  /// Body rotation rates about VCS x, y, z (roll, pitch, yaw rate), rad/s, right-handed (yaw
  /// positive counter-clockwise seen from above, pitch positive nose down, as ISO 8855).
  Eigen::Vector3d rate_v_rad_s = Eigen::Vector3d::Zero();
};

/// Whether an estimated quantity has been observed well enough to be used.
enum class ObservedStatus { kUnknown, kObserving, kKnown };
/// "unknown", "observing", "known".
const char* toString(ObservedStatus status);

/// The camera's distance ahead of the rear axle (docs/architecture.md "Lever arm"), in curves.
struct LeverArmEstimate {
  ObservedStatus status = ObservedStatus::kUnknown;
  double x_m = 0.0;     ///< lever_arm_x_m (valid unless status is kUnknown)
  double std_m = 0.0;   ///< 1-sigma uncertainty of x_m
  int64_t samples = 0;  ///< curve pairs that contributed
};

/// One snapshot of the calibration, produced after every frame pair fed to the calibrator.
struct Calibration {
  int64_t t_ns = 0;  ///< timestamp of the newest frame fed
  CalibrationStatus status = CalibrationStatus::kUncalibrated;
  double progress_pct = 0.0;                             ///< 0..100 while calibrating
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();  ///< R_e: vehicle -> camera
  Eigen::Quaterniond q_VtoC = Eigen::Quaterniond::Identity();
  MountingAngles mount;                            ///< R_e as mounting angles
  std::optional<double> height_m;                  ///< camera height; empty while speed is unknown
  Eigen::Vector3d t_c = Eigen::Vector3d(0, 0, 0);  ///< unit motion direction in camera frame
  Eigen::Vector3d spread_deg =
      Eigen::Vector3d::Zero();  ///< accepted-measurement spread: yaw, pitch, roll
  double height_spread_m = 0.0;
  /// 1-sigma uncertainty of the estimate (yaw, pitch, roll of `mount`, deg) and of the height
  /// (m); NaN when the filter has none (the Miksch et al. 2010 filter) or before it starts.
  Eigen::Vector3d std_deg = Eigen::Vector3d::Constant(std::nan(""));
  double height_std_m = std::nan("");
  /// Covariance of (yaw_deg, pitch_deg, roll_deg, height_m) of `mount` and `height_m`; NaN as
  /// std_deg.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Constant(std::nan(""));
  int64_t frame_pairs_fed = 0;                ///< frame pairs given to feed()
  int64_t measurements = 0;                   ///< measurements accepted by the filter
  std::map<std::string, int64_t> rejections;  ///< estimator rejection counters by reason
  PairRotation pair_rotation;                 ///< the newest fed pair's rotation (vision)
  LeverArmEstimate lever_arm;                 ///< camera ahead of the rear axle
};

}  // namespace vcalib
