// Calibrator: frame pairs + vehicle motion in, filtered calibration out (Miksch et al. 2010).
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/estimator/calibration.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/iekf_filter.h"
#include "vcalib/estimator/lever_arm.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/pair_measurer.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

/// All estimator tunables, with documented defaults (see docs/estimator.md).
struct CalibratorOptions {
  // Plausibility limits around the nominal mounting (status "invalid" beyond them).
  double max_rotation_from_nominal_deg = 10.0;
  double max_height_error_frac = 0.5;
  double invalid_hysteresis_deg = 1.0;
  // Convergence.
  int min_measurements = 60;    ///< accepted measurements before "calibrated"
  double max_spread_deg = 1.0;  ///< spread per axis allowed for "calibrated"
  // Drift detection.
  double drift_threshold_deg = 0.5;   ///< recent measurements vs estimate
  double drift_min_duration_s = 3.0;  ///< for at least this long
  MeasurerOptions measurer;           ///< per-pair stages
  // Recursive filter (Miksch et al. 2010 Sec. IV, estimator/robust_filter.h).
  double filter_accept_fraction = 0.5;  ///< share of measurements inside the window (paper: 50%)
  double filter_window_gain = 0.05;     ///< log-step of the window half width per measurement
  double filter_min_gain = 0.01;        ///< floor of the recursive-average gain (1/n before)
  double filter_average_window_scale = 2.0;  ///< averaging window / 50% window (1: paper-literal)
  int filter_bootstrap_count = 9;            ///< measurements whose median initialises the filter
  double rotation_window_min_deg = 0.005;    ///< smallest rotation window half width
  double rotation_window_max_deg = 5.0;      ///< largest rotation window half width
  double height_window_min_frac = 0.001;     ///< smallest height window, fraction of nominal
  double height_window_max_frac = 0.3;       ///< largest height window, fraction of nominal
  double invalid_height_hysteresis_frac = 0.05;  ///< height hysteresis of "invalid"
  int recalibration_min_measurements = 30;       ///< accepted measurements to leave "recalibrating"
  double drift_window_s = 2.0;  ///< drift window: the measurements of this last time span ...
  int drift_min_samples = 20;   ///< ... but at least this many (the newest), however old
  double drift_height_threshold_frac = 0.05;  ///< height drift threshold, fraction of estimate
  /// Curves: the camera's motion direction is the forward axis turned by atan(x k) (x: lever
  /// arm, k: path curvature). Corrected with the estimated lever arm once it is known, before
  /// that with this configured one (mounting.lever_arm_x_m; NaN: none, curves uncorrected).
  double nominal_lever_arm_x_m = std::numeric_limits<double>::quiet_NaN();
  LeverArmOptions lever_arm;  ///< the lever-arm fit over curves
  /// Curves: the body rolls outward on its suspension by g a_lat (a_lat = speed x yaw rate), and
  /// the camera with it; each measurement's roll is corrected by -g a_lat with this configured
  /// roll gradient g (mounting.roll_gradient_deg_per_m_s2; 0: uncorrected).
  double roll_gradient_deg_per_m_s2 = 0.0;
  /// How well that roll gradient is known (1-sigma, deg per m/s^2; the IEKF filter): a curve pair's
  /// roll is uncertain by this times its lateral acceleration (docs/estimator.md "Curves").
  double roll_gradient_std_deg_per_m_s2 = 0.5;
  /// The recursive filter (estimator.filter): the feature-level robust IEKF with a covariance
  /// (estimator/iekf_filter.h), or Miksch et al. 2010's per-axis window filter (no uncertainty).
  enum class Filter { kIekf, kPaper003 };
  Filter filter = Filter::kPaper003;
  IekfOptions iekf;  ///< estimator.iekf.*
  /// IEKF: "calibrated" when the 95% bound of every rotation axis is at most this, deg ...
  double calibrated_bound_deg = 0.2;
  /// ... and the height's at most this fraction of the height (when the speed is known).
  double calibrated_height_bound_frac = 0.02;
  /// IEKF drift: a two-sided CUSUM per axis of the pairs' deviations from the estimate (in
  /// sigmas of the filter's model, less half the drift threshold) decides at this value.
  double drift_cusum_threshold = 16.0;

  bool isValid(std::string* why) const;
};

/// "iekf" / "paper003".
const char* toString(CalibratorOptions::Filter filter);
/// Inverse of toString; false on an unknown name.
bool parseFilter(const std::string& name, CalibratorOptions::Filter* filter);

/// Everything needed to resume after a restart (persisted by the daemon).
/// Version 1: the Miksch et al. 2010 filter (windows and spreads). Version 2: the IEKF (filter
/// "iekf", with the covariance); a state of the other filter is set aside, never read as this
/// one's.
struct CalibratorState {
  int version = 1;
  std::string filter = "paper003";  ///< the filter that wrote it
  CalibrationStatus status = CalibrationStatus::kUncalibrated;
  Eigen::Vector3d rotvec_est = Eigen::Vector3d::Zero();     ///< estimate as correction to nominal
  Eigen::Vector3d rotvec_window = Eigen::Vector3d::Zero();  ///< filter window half widths (rad)
  double height_est_m = 0.0;
  double height_window_m = 0.0;
  bool height_known = false;
  int64_t measurements = 0;
  Eigen::Vector3d spread_deg = Eigen::Vector3d::Zero();
  double height_spread_m = 0.0;
  /// IEKF (version 2): covariance of (rotvec_est (rad), height_est_m (m)).
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
};

/// Common interface of the vcalib estimator and the OpenCV baseline.
class PairCalibrator {
 public:
  virtual ~PairCalibrator() = default;
  /// Feeds one gated frame pair (consecutive frames) and the vehicle motion over it.
  virtual const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion& motion,
                                  PairDiagnostics* diag = nullptr) = 0;
  /// Measures a pair that the calibration must not use (a curve beyond the lateral-acceleration
  /// gate) for what it tells of the curve alone: the pair rotation and the lever arm (see
  /// CalibratorCore::observeCurve). By default nothing is measured (observesCurves() false).
  virtual bool observesCurves() const { return false; }
  virtual const Calibration& observeCurve(const Frame& /*prev*/, const Frame& /*cur*/,
                                          const PairMotion& /*motion*/,
                                          PairDiagnostics* /*diag*/ = nullptr) {
    return calibration();
  }
  virtual const Calibration& calibration() const = 0;
  virtual CalibratorState state() const = 0;
  /// Restores a persisted state; false (and *why) if it is incompatible or implausible.
  virtual bool restore(const CalibratorState& state, std::string* why) = 0;
};

/// The vcalib method (Miksch et al. 2010, generalised to every mounting); nullptr when the camera,
/// the nominal height or the options are invalid (check CalibratorOptions::isValid first).
std::unique_ptr<PairCalibrator> makeCalibrator(const CameraModel& camera, const Mounting& nominal,
                                               const CalibratorOptions& options);
/// Stock-OpenCV comparison estimator (benchmark baseline, not a product path); nullptr on invalid
/// input, as makeCalibrator.
std::unique_ptr<PairCalibrator> makeOpenCvBaseline(const CameraModel& camera,
                                                   const Mounting& nominal,
                                                   const CalibratorOptions& options);

}  // namespace vcalib
