// The estimator's output: the current calibration, its status and its health counters.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/mounting.h"

namespace vcalib {

enum class CalibrationStatus { kUncalibrated, kCalibrating, kCalibrated, kRecalibrating, kInvalid };

/// "uncalibrated", "calibrating", "calibrated", "recalibrating", "invalid" (the result JSON
/// contract).
const char* toString(CalibrationStatus status);
/// Inverse of toString; false on an unknown name.
bool parseCalibrationStatus(const std::string& name, CalibrationStatus* status);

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
  int64_t frame_pairs_fed = 0;                ///< frame pairs given to feed()
  int64_t measurements = 0;                   ///< measurements accepted by the filter
  std::map<std::string, int64_t> rejections;  ///< estimator rejection counters by reason
};

}  // namespace vcalib
