// CalibratorCore: the calibrator's state machine and filters, fed with per-pair measurements.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "vcalib/estimator/calibration.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/iekf_filter.h"
#include "vcalib/estimator/lever_arm.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/pair_measurer.h"
#include "vcalib/estimator/robust_filter.h"

namespace vcalib {

/// Checks the calibrator's own tunables (everything in CalibratorOptions except `measurer`).
bool validateCalibratorTunables(const CalibratorOptions& options, std::string* why);

/// Rotation filter options (radians) from the calibrator options.
RobustFilterOptions rotationFilterOptions(const CalibratorOptions& options);
/// Height filter options (metres) from the calibrator options and the nominal height.
RobustFilterOptions heightFilterOptions(const CalibratorOptions& options, double nominal_height_m);

/// The rotation correction psi of R_e relative to the nominal: camera axes in VCS =
/// Exp(Rz(nominal yaw) psi) * nominal camera axes, i.e. a rotation vector in the nominal heading
/// frame (x longitudinal, y lateral, z up), so psi_z is a yaw change and psi_y a pitch change.
Eigen::Vector3d rotationCorrection(const Eigen::Matrix3d& R_nominal_VtoC,
                                   const Eigen::Matrix3d& R_VtoC, double nominal_yaw_deg);
/// Inverse of rotationCorrection.
Eigen::Matrix3d applyRotationCorrection(const Eigen::Matrix3d& R_nominal_VtoC,
                                        const Eigen::Vector3d& psi, double nominal_yaw_deg);

/// The calibrator without images: PairMeasurement values + timestamps in, Calibration out.
/// Status: uncalibrated (no measurement yet) -> calibrating (progress) -> calibrated (enough
/// accepted measurements with a small spread); calibrated -> recalibrating when the median of the
/// recent measurements (the drift window: the last drift_window_s, and at least the last
/// drift_min_samples measurements) disagrees by more than the drift threshold with the estimate
/// from before that window (so that the filter following a step cannot hide it), for
/// drift_min_duration_s and drift_min_samples measurements (the filter is then re-initialised
/// from the recent measurements) -> calibrated again;
/// invalid overrides all of them while the estimate is beyond the plausibility limits around the
/// nominal (left with hysteresis).
class CalibratorCore {
 public:
  /// options must be valid (validateCalibratorTunables).
  CalibratorCore(const Mounting& nominal, const CalibratorOptions& options);

  /// Feeds the measurement of one frame pair whose newest frame has time t_ns.
  const Calibration& update(int64_t t_ns, const PairMeasurement& measurement);
  /// Feeds the measurement of a pair in a curve too sharp for the calibration (gated on its
  /// lateral acceleration) to the curve observers only: the pair rotation (for the time offset)
  /// and the lever-arm fit. The calibration filter, its counters and its status are untouched.
  const Calibration& observeCurve(const PairMeasurement& measurement);
  /// Counts a frame pair rejected before measuring (e.g. by a gate), under `reason`.
  const Calibration& reject(int64_t t_ns, const std::string& reason);

  const Calibration& calibration() const { return calibration_; }
  /// Current rotation estimate (the nominal until the filter is initialised).
  const Eigen::Matrix3d& rotation() const { return calibration_.R_VtoC; }
  /// Current height estimate, or the nominal height while none is known.
  double heightPrior() const;

  CalibratorState state() const;
  /// Restores a persisted state; false (and *why) when it is inconsistent or implausible.
  bool restore(const CalibratorState& state, std::string* why);

 private:
  enum class Phase { kUncalibrated, kCalibrating, kCalibrated, kRecalibrating };
  /// One accepted measurement of the drift window, with the estimate it was compared against.
  struct Recent {
    int64_t t_ns;
    Eigen::Vector3d psi;
    std::optional<double> height_m;
    Eigen::Vector3d estimate_psi;             ///< the filter's estimate before this measurement
    std::optional<double> estimate_height_m;  ///< likewise (none while no height is known)
  };

  /// Sets calibration_.pair_rotation from the measurement (also when a later stage failed).
  void setPairRotation(const PairMeasurement& m);
  /// Feeds the lever-arm fit with a measured pair in a curve (no-op without a curvature).
  void feedLeverArm(const PairMeasurement& m);
  /// The measurement corrected to the vehicle's forward axis by the lever arm.
  Eigen::Matrix3d correctLeverArm(const PairMeasurement& m) const;
  /// 1-sigma of the lever arm the curve correction uses, m.
  double leverArmStdM() const;
  /// The IEKF's part of update(): filter, CUSUM drift, phase (options.filter == kIekf).
  void updateIekf(int64_t t_ns, const PairMeasurement& m, const Eigen::Vector3d& psi,
                  const Eigen::Matrix3d& R_e);
  void detectDriftIekf(const IekfFilter::Result& r);
  bool restoreIekf(const CalibratorState& s, std::string* why);
  /// The checks of a state that both filters share (status, evidence, a plausible rotation and
  /// height) and the phase its status resumes; false with *why.
  bool checkState(const CalibratorState& s, Phase* phase, std::string* why) const;
  void addRecent(const Recent& r);
  void detectDrift(int64_t t_ns);
  void updatePhase();
  void updateInvalid();
  void publish(int64_t t_ns);

  Mounting nominal_;
  Eigen::Matrix3d R_nominal_;
  CalibratorOptions options_;
  RobustFilter rotation_filter_;
  RobustFilter height_filter_;
  LeverArmEstimator lever_arm_;
  bool use_iekf_;
  IekfFilter iekf_;
  int64_t iekf_accepted_ = 0;  ///< pairs the IEKF accepted since it (re)started
  /// The estimate's psi error from the lever arm's and the roll gradient's 1-sigma errors (rad):
  /// consider terms of the published covariance.
  Eigen::Vector3d consider_lever_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d consider_roll_ = Eigen::Vector3d::Zero();
  /// IEKF drift: per axis (psi x, y, z, height) the upper / lower CUSUM, the pairs since each
  /// last left zero, and the latest deviations (ring) to restart from.
  Eigen::Vector4d cusum_hi_ = Eigen::Vector4d::Zero(), cusum_lo_ = Eigen::Vector4d::Zero();
  Eigen::Vector4i cusum_hi_n_ = Eigen::Vector4i::Zero(), cusum_lo_n_ = Eigen::Vector4i::Zero();
  std::vector<Eigen::Vector4d> deviations_;
  size_t deviations_next_ = 0;
  std::optional<int64_t> last_deviation_t_ns_;
  std::vector<double> scratch_;
  Phase phase_ = Phase::kUncalibrated;
  bool invalid_ = false;
  std::deque<Recent> recent_;
  std::optional<int64_t> drift_since_ns_;
  int drift_since_count_ = 0;  ///< measurements since the disagreement started
  Eigen::Vector3d drift_reference_psi_ = Eigen::Vector3d::Zero();
  std::optional<double> drift_reference_height_m_;
  int64_t accepted_at_reinit_ = 0;  ///< accepted count right after the drift re-initialisation
  Calibration calibration_;
};

}  // namespace vcalib
