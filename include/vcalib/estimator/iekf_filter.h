// IekfFilter: robust iterated EKF over the mounting (rotation, height) with feature-level implicit
// measurements (Dang, Hoffmann, Stiller 2009, Appendix; docs/estimator.md "The IEKF filter").
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/estimator/pair_features.h"

namespace vcalib {

/// Tunables of IekfFilter (estimator.iekf.* in the configuration).
struct IekfOptions {
  /// Pixel noise of a track position and of a road disparity, px; 0: each pair's own measured
  /// RMS residual (floored at min_pixel_sigma_px).
  double track_sigma_px = 0.0;
  double road_sigma_px = 0.0;
  double min_pixel_sigma_px = 0.1;
  /// Mounting random walk: how fast a real mounting changes (bracket settling, temperature).
  double rotation_random_walk_deg_per_sqrt_s = 0.002;
  double height_random_walk_frac_per_sqrt_s = 1e-4;
  /// The body's momentary attitude on its suspension and the road's local slope, relative to the
  /// mean mounting: a first-order Gauss-Markov nuisance shared by all features of a pair.
  /// Its size and correlation time per axis are learnt from the pairs (the last body_window);
  /// the size is floored here, the correlation time starts here.
  double body_min_sigma_deg = 0.02;
  double body_min_height_sigma_frac = 0.002;
  double body_time_constant_s = 0.3;
  int body_window = 400;
  /// Initial 1-sigma uncertainty around the bootstrap (the median of the first pairs).
  double initial_sigma_deg = 2.0;
  double initial_height_sigma_frac = 0.1;
  int bootstrap_count = 9;  ///< pairs whose median starts the filter (then fed through it)
  int iterations = 2;  ///< linearisations per pair (Dang et al. 2009: 3; starting at the pair's own
                       ///< estimate, 2 suffice)
  /// A feature whose normalised residual exceeds this (sigmas) is left out of the pair's update.
  double feature_gate_sigma = 4.0;
  /// A pair whose joint innovation exceeds this chi-square probability is rejected whole.
  double pair_gate_probability = 0.999;
  /// When this many pairs are rejected by that gate, in a row or with few accepted between them
  /// (each accepted pair counts two down), the estimate gets its initial uncertainty back (it is
  /// the estimate that is wrong, e.g. converged on a bad start).
  int max_gated_in_row = 30;
  /// Pair-level measurements without features (synthetic streams): 1-sigma per axis and height.
  double pair_sigma_deg = 0.3;
  double pair_height_sigma_frac = 0.01;
  /// 1-sigma of the vehicle speed's scale (wheel odometry: tyre wear and pressure, speedometer
  /// bias). The images give the height only as distance / speed, so the published height's
  /// uncertainty is at least this fraction of it; the filter cannot learn it.
  double speed_scale_std_frac = 0.01;

  bool isValid(std::string* why) const;
};

/// One pair for the filter: the pair stage's own result and, when measured from images, its
/// features.
struct IekfPair {
  int64_t t_ns = 0;
  /// The pair stage's rotation correction (the same psi as CalibratorCore's) and height; start
  /// the iteration (the pair's robust least-median/RANSAC estimate) and feed the body scatter.
  Eigen::Vector3d psi = Eigen::Vector3d::Zero();
  std::optional<double> height_m;
  /// Known rotations of the measured frame against the vehicle's: R_meas = R_e(psi) R_corr (lever
  /// arm in curves, body roll).
  Eigen::Matrix3d R_corr = Eigen::Matrix3d::Identity();
  /// Covariance of R_corr's rotation vector (nominal heading frame, as psi; rad^2): the curve
  /// corrections are only as good as the lever arm and the roll gradient they use. The pair's
  /// body nuisance takes it, so that a curve pair weighs less in the axes it leaves uncertain.
  Eigen::Matrix3d corr_cov = Eigen::Matrix3d::Zero();
  const PairFeatures* features = nullptr;  ///< null or empty: pair-level measurement
};

/// Robust IEKF for implicit constraints (Gauss-Helmert model), state x = [psi (3), h, nu (3),
/// nu_h]: psi the mounting's rotation correction (nominal heading frame, as rotationCorrection), h
/// the height, nu / nu_h the pair's body attitude and heave nuisance (Gauss-Markov). Each pair adds
/// a free log-scale s of the travelled distance (tight when the speed is known). Per pair: predict
/// (random walk of psi, h; AR(1) of nu), iterate the Gauss-Newton update over every feature's
/// constraint linearised in the state and in its pixel measurement, gate features and the pair's
/// joint innovation, then check the covariance.
class IekfFilter {
 public:
  static constexpr int kDim = 8;
  using Vector = Eigen::Matrix<double, kDim, 1>;
  using Matrix = Eigen::Matrix<double, kDim, kDim>;

  enum class Verdict { kBootstrapping, kAccepted, kRejected, kReset };
  struct Result {
    Verdict verdict = Verdict::kRejected;
    std::string reason;  ///< why rejected or reset (snake_case)
    int features_used = 0, features_gated = 0;
    /// The pair's own deviation (its features alone) from the mounting estimate before it (psi,
    /// rad; height as a fraction), and its 1-sigma under the filter's model (body + estimate), for
    /// drift.
    Eigen::Vector4d deviation = Eigen::Vector4d::Zero();
    Eigen::Vector4d deviation_sigma = Eigen::Vector4d::Ones();
    bool height_observed = false;
  };

  IekfFilter(const IekfOptions& options, const Eigen::Matrix3d& R_nominal_VtoC,
             double nominal_yaw_deg, double nominal_height_m);

  Result update(const IekfPair& pair);
  /// Forgets everything; the next bootstrap_count pairs start it again.
  void reset();
  /// Re-starts at the given mounting with the initial uncertainty (after a detected drift).
  void restartAt(const Eigen::Vector3d& psi, double height_m);
  /// Sets a persisted state (psi, h and their 4x4 covariance). False (and *why) when not finite,
  /// not symmetric positive definite, or implausible.
  bool restore(const Eigen::Vector3d& psi, double height_m, const Eigen::Matrix4d& covariance,
               bool height_known, std::string* why);

  bool initialized() const { return initialized_; }
  Eigen::Vector3d psi() const { return x_.head<3>(); }
  double heightM() const { return x_(3); }
  /// Covariance of (psi (3), h).
  Eigen::Matrix4d covariance() const { return P_.topLeftCorner<4, 4>(); }
  /// Pairs with a known speed have been fed (the height is observed).
  bool heightKnown() const { return height_known_; }
  int bootstrapSize() const { return static_cast<int>(bootstrap_.size()); }
  /// The body nuisance's current stationary 1-sigma (roll, pitch, yaw axes rad; heave fraction).
  Eigen::Vector4d bodySigma() const { return body_sigma_; }
  /// ... and its correlation time per axis, s (0: independent from pair to pair).
  Eigen::Vector4d bodyTimeConstantS() const { return body_tau_s_; }

 private:
  using Local = Eigen::Matrix<double, kDim + 1, 1>;
  using LocalMatrix = Eigen::Matrix<double, kDim + 1, kDim + 1>;
  struct Geometry {
    Eigen::Vector3d f, n;  ///< forward motion direction and road normal (towards the road), mid
    double theta = 0;      ///< distance / height
  };
  Geometry geometry(const Local& z, const IekfPair& pair, double distance_m) const;
  void predict(int64_t t_ns);
  Result updateWithFeatures(const IekfPair& pair);
  /// The pair's own lumped attitude (psi + nu per axis, rad; h (1 + nu_h) / nominal height) from
  /// its features alone, and its variances.
  struct PairOwn {
    Eigen::Vector4d lumped = Eigen::Vector4d::Zero(), var = Eigen::Vector4d::Zero();
  };
  Result finish(const IekfPair& pair, const Local& z, const LocalMatrix& P_local,
                const LocalMatrix& P_prior, const Local& z_prior, const PairOwn& own, Result r);
  void bootstrap();
  void adaptBody(const PairOwn& own, int64_t t_ns, bool height_observed);
  bool covarianceOk() const;

  IekfOptions options_;
  Eigen::Matrix3d R_nominal_;
  double nominal_yaw_deg_;
  double nominal_height_m_;
  double pair_gate_z_;  // normal quantile of pair_gate_probability
  bool initialized_ = false;
  bool height_known_ = false;
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Identity();
  std::optional<int64_t> last_t_ns_;
  int gated_in_row_ = 0;  // gated pairs, less two per accepted one (max_gated_in_row)
  Eigen::Vector4d body_sigma_;
  std::vector<IekfPair> bootstrap_;               // pair-level values (features dropped)
  std::vector<PairFeatures> bootstrap_features_;  // their features, fed after the bootstrap
  /// Per axis, the latest pairs' own lumped attitude, its variance and time (rings).
  struct BodySample {
    double value, var;
    int64_t t_ns;
  };
  std::array<std::vector<BodySample>, 4> body_ring_;
  std::vector<double> scratch_;
  Eigen::Vector4d body_tau_s_;  ///< the body nuisance's correlation time per axis, s
  std::array<size_t, 4> body_next_{};
  std::vector<Eigen::Vector3d> track_a_, track_b_, road_p_;  // per-pair rays (buffers)
};

}  // namespace vcalib
