// Calibrator: frame pairs + vehicle motion in, filtered extrinsic calibration out (paper 003).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/calibration.h"
#include "estimator/camera_model.h"
#include "estimator/mounting.h"
#include "estimator/pair_measurer.h"
#include "estimator/types.h"

namespace vcalib {

/// All estimator tunables, with documented defaults (see docs/estimator.md).
struct CalibratorOptions {
  // Plausibility limits around the nominal mounting (status "invalid" beyond them).
  double max_rotation_from_nominal_deg = 10.0;
  double max_height_error_frac = 0.5;
  double invalid_hysteresis_deg = 1.0;
  // Convergence.
  int min_measurements = 60;    ///< accepted measurements before "calibrated"
  double max_spread_deg = 0.5;  ///< spread per axis allowed for "calibrated"
  // Drift detection.
  double drift_threshold_deg = 0.5;   ///< recent measurements vs estimate
  double drift_min_duration_s = 3.0;  ///< for at least this long
  MeasurerOptions measurer;           ///< per-pair stages
  // (The estimator adds its own tunables here, each with a default and a check.)

  bool isValid(std::string* why) const;
};

/// Everything needed to resume after a restart (persisted by the daemon).
struct CalibratorState {
  int version = 1;
  CalibrationStatus status = CalibrationStatus::kUncalibrated;
  Eigen::Vector3d rotvec_est = Eigen::Vector3d::Zero();     ///< estimate as correction to nominal
  Eigen::Vector3d rotvec_window = Eigen::Vector3d::Zero();  ///< filter window half widths (rad)
  double height_est_m = 0.0;
  double height_window_m = 0.0;
  bool height_known = false;
  int64_t measurements = 0;
  Eigen::Vector3d spread_deg = Eigen::Vector3d::Zero();
  double height_spread_m = 0.0;
};

/// Common interface of the vcalib estimator and the OpenCV baseline.
class PairCalibrator {
 public:
  virtual ~PairCalibrator() = default;
  /// Feeds one gated frame pair (consecutive frames) and the vehicle motion over it.
  virtual const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion& motion,
                                  PairDiagnostics* diag = nullptr) = 0;
  virtual const Calibration& calibration() const = 0;
  virtual CalibratorState state() const = 0;
  /// Restores a persisted state; false (and *why) if it is incompatible or implausible.
  virtual bool restore(const CalibratorState& state, std::string* why) = 0;
};

/// The vcalib method (paper 003, generalised to every mounting).
std::unique_ptr<PairCalibrator> makeCalibrator(const CameraModel& camera, const Mounting& nominal,
                                               const CalibratorOptions& options);
/// Stock-OpenCV comparison estimator (benchmark baseline, not a product path).
std::unique_ptr<PairCalibrator> makeOpenCvBaseline(const CameraModel& camera,
                                                   const Mounting& nominal,
                                                   const CalibratorOptions& options);

}  // namespace vcalib
