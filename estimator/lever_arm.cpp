// LeverArmEstimator: the camera's distance ahead of the rear axle (docs/architecture.md).
#include "vcalib/estimator/lever_arm.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace vcalib {
namespace {

constexpr double kMadToSigma = 1.4826;

bool fail(std::string* why, const std::string& text) {
  if (why) *why = "lever_arm: " + text;
  return false;
}

/// The upper median (v is reordered).
double upperMedian(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

bool LeverArmOptions::isValid(std::string* why) const {
  if (!(forgetting > 0.9 && forgetting <= 1.0)) return fail(why, "forgetting must be in (0.9, 1]");
  if (bootstrap_count < 3 || bootstrap_count > 1000)
    return fail(why, "bootstrap_count must be in [3, 1000]");
  if (!(tukey_c >= 1.0 && tukey_c <= 20.0)) return fail(why, "tukey_c must be in [1, 20]");
  if (!(scale_gain > 0.0 && scale_gain <= 0.5)) return fail(why, "scale_gain must be in (0, 0.5]");
  if (!(min_noise_rad > 0.0 && std::isfinite(min_noise_rad)))
    return fail(why, "min_noise_rad must be positive");
  if (!(prior_yaw_std_rad > 0.0 && std::isfinite(prior_yaw_std_rad)))
    return fail(why, "prior_yaw_std_rad must be positive");
  if (!std::isfinite(prior_x_m)) return fail(why, "prior_x_m must be finite");
  if (!(prior_x_std_m > 0.0 && std::isfinite(prior_x_std_m)))
    return fail(why, "prior_x_std_m must be positive");
  if (!(min_curve_curvature_1_m >= 0.0 && std::isfinite(min_curve_curvature_1_m)))
    return fail(why, "min_curve_curvature_1_m must be >= 0");
  if (min_curve_samples < 1) return fail(why, "min_curve_samples must be >= 1");
  if (!(min_curvature_spread_1_m > 0.0 && std::isfinite(min_curvature_spread_1_m)))
    return fail(why, "min_curvature_spread_1_m must be positive (straight driving never tells)");
  if (!(known_max_std_m > 0.0 && observing_max_std_m >= known_max_std_m &&
        std::isfinite(observing_max_std_m)))
    return fail(why, "need 0 < known_max_std_m <= observing_max_std_m");
  return true;
}

LeverArmEstimator::LeverArmEstimator(const LeverArmOptions& options) : options_(options) {
  reset();
}

void LeverArmEstimator::reset() {
  initialized_ = false;
  bootstrap_.clear();
  info_data_.setZero();
  rhs_data_.setZero();
  info_prior_ = Eigen::Vector2d(1.0 / (options_.prior_yaw_std_rad * options_.prior_yaw_std_rad),
                                1.0 / (options_.prior_x_std_m * options_.prior_x_std_m))
                    .asDiagonal();
  theta_ = Eigen::Vector2d(0.0, options_.prior_x_m);
  rhs_prior_ = info_prior_ * theta_;
  mad_rad_ = options_.min_noise_rad / kMadToSigma;
  curve_samples_ = 0;
}

bool LeverArmEstimator::update(const LeverArmSample& s) {
  if (!std::isfinite(s.curvature_1_m) || !std::isfinite(s.motion_yaw_rad)) return false;
  if (!initialized_) {
    bootstrap_.push_back(s);
    if (static_cast<int>(bootstrap_.size()) < options_.bootstrap_count) return true;
    std::vector<double> v;
    for (const LeverArmSample& b : bootstrap_) v.push_back(b.motion_yaw_rad);
    const double b0 = upperMedian(v);
    for (double& x : v) x = std::abs(x - b0);
    mad_rad_ = std::max(upperMedian(v), options_.min_noise_rad / kMadToSigma);
    theta_[0] = b0;
    rhs_prior_ = info_prior_ * theta_;
    initialized_ = true;
    const std::vector<LeverArmSample> buffered = std::move(bootstrap_);
    bootstrap_.clear();
    for (const LeverArmSample& b : buffered) update(b);
    return true;
  }
  // Linearised at the current lever arm: y - atan(x k) + J x = b + J x.
  const double k = s.curvature_1_m;
  const double xk = theta_[1] * k;
  const double jac = k / (1.0 + xk * xk);
  const Eigen::Vector2d h(1.0, jac);
  const double residual = s.motion_yaw_rad - theta_[0] - std::atan(xk);
  const double sigma = kMadToSigma * mad_rad_;
  const double predicted_var = sigma * sigma + h.dot(covariance() * h);
  const double u = residual / (options_.tukey_c * std::sqrt(predicted_var));
  const double weight = std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
  // Running median of |residual| (a stochastic quantile tracker).
  mad_rad_ *= std::exp(std::abs(residual) > mad_rad_ ? options_.scale_gain : -options_.scale_gain);
  mad_rad_ = std::max(mad_rad_, options_.min_noise_rad / kMadToSigma);

  info_data_ *= options_.forgetting;
  rhs_data_ *= options_.forgetting;
  if (weight > 0.0) {
    const double y_lin = s.motion_yaw_rad - std::atan(xk) + jac * theta_[1];
    info_data_ += weight / (sigma * sigma) * h * h.transpose();
    rhs_data_ += weight / (sigma * sigma) * y_lin * h;
    if (std::abs(k) >= options_.min_curve_curvature_1_m) ++curve_samples_;
  }
  solve();
  return true;
}

void LeverArmEstimator::solve() {
  theta_ = (info_data_ + info_prior_).inverse() * (rhs_data_ + rhs_prior_);
}

Eigen::Matrix2d LeverArmEstimator::covariance() const {
  return (info_data_ + info_prior_).inverse();
}

double LeverArmEstimator::yawOffsetStdRad() const {
  return std::sqrt(covariance()(0, 0));
}

double LeverArmEstimator::curvatureSpread() const {
  if (!(info_data_(0, 0) > 0.0)) return 0.0;
  const double mean = info_data_(0, 1) / info_data_(0, 0);
  return std::sqrt(std::max(0.0, info_data_(1, 1) / info_data_(0, 0) - mean * mean));
}

LeverArmEstimate LeverArmEstimator::estimate() const {
  LeverArmEstimate e;
  e.x_m = theta_[1];
  e.std_m = std::sqrt(covariance()(1, 1));
  e.samples = curve_samples_;
  const bool observable = initialized_ && curve_samples_ >= options_.min_curve_samples &&
                          curvatureSpread() >= options_.min_curvature_spread_1_m;
  if (observable && e.std_m <= options_.known_max_std_m)
    e.status = ObservedStatus::kKnown;
  else if (observable && e.std_m <= options_.observing_max_std_m)
    e.status = ObservedStatus::kObserving;
  return e;
}

}  // namespace vcalib
