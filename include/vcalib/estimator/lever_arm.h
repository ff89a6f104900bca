// LeverArmEstimator: the camera's distance ahead of the rear axle, seen in curves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/estimator/calibration.h"

namespace vcalib {

/// One measured frame pair for the lever-arm fit.
struct LeverArmSample {
  /// Path curvature k = yaw rate / speed from CAN, 1/m (positive turning left).
  double curvature_1_m = 0.0;
  /// Yaw of the measured motion direction relative to the NOMINAL forward axis, rad (positive
  /// left, about VCS z).
  double motion_yaw_rad = 0.0;
};

/// Tunables of LeverArmEstimator.
struct LeverArmOptions {
  /// Forgetting factor per sample (1 = never forget). 0.9997 keeps ~3300 samples (5.5 min at
  /// 10 pairs/s), so a remount is followed without reset().
  double forgetting = 0.9997;
  int bootstrap_count = 15;                ///< samples whose median and MAD initialise the fit
  double tukey_c = 4.685;                  ///< Tukey biweight cut-off, in robust sigmas
  double scale_gain = 0.02;                ///< log-step of the running median |residual| per sample
  double min_noise_rad = 2e-4;             ///< floor of the robust noise scale, rad
  double prior_yaw_std_rad = 0.2;          ///< prior std of the yaw offset b around the bootstrap
  double prior_x_m = 0.0;                  ///< prior lever arm (never forgotten, weak)
  double prior_x_std_m = 5.0;              ///< prior std of the lever arm, m
  double min_curve_curvature_1_m = 5e-4;   ///< |k| from which a sample counts as a curve sample
  int64_t min_curve_samples = 100;         ///< curve samples before the status leaves kUnknown
  double min_curvature_spread_1_m = 1e-3;  ///< weighted std of k before it leaves kUnknown
  double observing_max_std_m = 1.0;        ///< std_m at most this: kObserving
  double known_max_std_m = 0.15;           ///< std_m at most this: kKnown

  bool isValid(std::string* why) const;
};

/// Robust recursive fit of motion_yaw = b + atan(x k) over the stream of measured pairs, where
/// b is the mounting's constant yaw offset from nominal and x the lever arm (docs/architecture.md:
/// lever_arm_x_m, camera ahead of the rear axle). In a curve the camera x ahead of the axle
/// moves sideways: its motion direction is atan(omega x / v) off the vehicle's forward axis.
///
/// The first bootstrap_count samples give b (median) and the noise scale (MAD). After that,
/// each sample is linearised at the current estimate (regressor (1, k / (1 + (x k)^2))), weighted
/// by Tukey's biweight of its prediction residual over the robust scale (a running median
/// |residual|, times 1.4826), and added to an exponentially forgotten information matrix; a weak
/// prior (never forgotten) keeps the solution defined during straight driving, where the lever
/// arm's information decays back to the prior and the status returns to kUnknown.
class LeverArmEstimator {
 public:
  explicit LeverArmEstimator(const LeverArmOptions& options);

  /// Feeds one sample. Non-finite values are ignored (returns false). Returns true when it was
  /// used (buffered for the bootstrap, or weighted into the fit; an outlier gets weight 0).
  bool update(const LeverArmSample& sample);
  /// Forgets everything (e.g. after a detected remount).
  void reset();

  /// Status, x_m, std_m and the curve samples that contributed since the last reset.
  LeverArmEstimate estimate() const;
  /// The intercept b: the motion direction's yaw offset from the nominal forward axis, rad.
  double yawOffsetRad() const { return theta_[0]; }
  /// 1-sigma uncertainty of yawOffsetRad(), rad.
  double yawOffsetStdRad() const;
  /// Robust noise scale of one sample, rad.
  double noiseRad() const { return 1.4826 * mad_rad_; }
  /// Weighted std of the curvature over the (forgotten) data, 1/m.
  double curvatureSpread() const;
  bool initialized() const { return initialized_; }
  const LeverArmOptions& options() const { return options_; }

 private:
  void solve();
  Eigen::Matrix2d covariance() const;

  LeverArmOptions options_;
  bool initialized_ = false;
  std::vector<LeverArmSample> bootstrap_;
  Eigen::Matrix2d info_data_ = Eigen::Matrix2d::Zero();  ///< forgotten sum of w H^T H / sigma^2
  Eigen::Vector2d rhs_data_ = Eigen::Vector2d::Zero();   ///< forgotten sum of w H^T y / sigma^2
  Eigen::Matrix2d info_prior_ = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs_prior_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d theta_ = Eigen::Vector2d::Zero();  ///< (b rad, x m)
  double mad_rad_ = 0.0;                             ///< running median |residual|
  int64_t curve_samples_ = 0;
};

}  // namespace vcalib
