// Miksch et al. 2010 Sec. IV windowed recursive filter (see robust_filter.h and docs/estimator.md).
#include "vcalib/estimator/robust_filter.h"

#include <algorithm>
#include <cmath>

namespace vcalib {
namespace {

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

double median(std::vector<double> v) {
  const size_t n = v.size();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (n % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

bool RobustFilterOptions::isValid(std::string* why) const {
  if (!(accept_fraction > 0.05 && accept_fraction < 0.95))
    return fail(why, "accept_fraction must be in (0.05, 0.95)");
  if (!(window_gain > 0.0 && window_gain <= 0.5))
    return fail(why, "window_gain must be in (0, 0.5]");
  if (!(min_gain > 0.0 && min_gain <= 1.0)) return fail(why, "min_gain must be in (0, 1]");
  if (!(average_window_scale >= 1.0 && average_window_scale <= 10.0))
    return fail(why, "average_window_scale must be in [1, 10]");
  if (bootstrap_count < 1 || bootstrap_count > 1000)
    return fail(why, "bootstrap_count must be in [1, 1000]");
  if (!(min_window > 0.0 && std::isfinite(min_window)))
    return fail(why, "min_window must be positive");
  if (!(max_window >= min_window && std::isfinite(max_window)))
    return fail(why, "max_window must be finite and >= min_window");
  return true;
}

RobustFilter::RobustFilter(int dims, const RobustFilterOptions& options) : options_(options) {
  estimate_ = Eigen::VectorXd::Zero(dims);
  window_ = Eigen::VectorXd::Constant(dims, options_.max_window);
  variance_ = Eigen::VectorXd::Zero(dims);
  accepted_ = Eigen::Matrix<int64_t, Eigen::Dynamic, 1>::Zero(dims);
}

void RobustFilter::reset() {
  initialized_ = false;
  bootstrap_.clear();
  estimate_.setZero();
  window_.setConstant(options_.max_window);
  variance_.setZero();
  accepted_.setZero();
}

void RobustFilter::bootstrapFrom(const std::vector<Eigen::VectorXd>& samples) {
  reset();
  if (samples.empty()) return;
  const int n = static_cast<int>(samples.size());
  std::vector<double> values(static_cast<size_t>(n));
  for (int d = 0; d < dims(); ++d) {
    for (int i = 0; i < n; ++i) values[static_cast<size_t>(i)] = samples[static_cast<size_t>(i)](d);
    const double med = median(values);
    for (double& v : values) v = std::abs(v - med);
    const double mad = median(values);
    const double w = std::clamp(mad, options_.min_window, options_.max_window);
    // Statistics of the bootstrap samples inside the window, as if accepted one by one.
    double sum = 0.0, sum2 = 0.0;
    int64_t inside = 0;
    for (int i = 0; i < n; ++i) {
      const double z = samples[static_cast<size_t>(i)](d);
      if (std::abs(z - med) <= options_.average_window_scale * w) {
        sum += z - med;
        sum2 += (z - med) * (z - med);
        ++inside;
      }
    }
    estimate_(d) = med;
    window_(d) = w;
    accepted_(d) = std::max<int64_t>(inside, 1);
    const double mean = inside > 0 ? sum / static_cast<double>(inside) : 0.0;
    variance_(d) =
        inside > 0 ? std::max(0.0, sum2 / static_cast<double>(inside) - mean * mean) : 0.0;
  }
  initialized_ = true;
}

bool RobustFilter::update(const Eigen::VectorXd& z, std::vector<Verdict>* verdicts) {
  if (z.size() != dims() || !z.allFinite()) return false;
  if (verdicts) verdicts->assign(static_cast<size_t>(dims()), Verdict::kBootstrapping);
  if (!initialized_) {
    bootstrap_.push_back(z);
    if (static_cast<int>(bootstrap_.size()) >= options_.bootstrap_count) {
      const std::vector<Eigen::VectorXd> samples = std::move(bootstrap_);
      bootstrapFrom(samples);
    }
    return true;
  }
  const double p = options_.accept_fraction;
  for (int d = 0; d < dims(); ++d) {
    const double diff = z(d) - estimate_(d);
    const bool inside = std::abs(diff) <= window_(d);
    const bool accepted = std::abs(diff) <= options_.average_window_scale * window_(d);
    if (accepted) {
      ++accepted_(d);
      const double gain = std::max(1.0 / static_cast<double>(accepted_(d)), options_.min_gain);
      estimate_(d) += gain * diff;
      variance_(d) = (1.0 - gain) * (variance_(d) + gain * diff * diff);
    }
    window_(d) *=
        inside ? std::exp(-options_.window_gain * (1.0 - p)) : std::exp(options_.window_gain * p);
    window_(d) = std::clamp(window_(d), options_.min_window, options_.max_window);
    if (verdicts)
      (*verdicts)[static_cast<size_t>(d)] = accepted ? Verdict::kAccepted : Verdict::kRejected;
  }
  return true;
}

bool RobustFilter::restore(const Eigen::VectorXd& estimate, const Eigen::VectorXd& window,
                           const Eigen::VectorXd& spread, int64_t accepted, std::string* why) {
  if (estimate.size() != dims() || window.size() != dims() || spread.size() != dims())
    return fail(why, "filter state has the wrong number of components");
  if (!estimate.allFinite() || !window.allFinite() || !spread.allFinite())
    return fail(why, "filter state is not finite");
  for (int d = 0; d < dims(); ++d) {
    if (window(d) < options_.min_window * (1 - 1e-9) ||
        window(d) > options_.max_window * (1 + 1e-9))
      return fail(why, "filter window " + std::to_string(window(d)) + " of component " +
                           std::to_string(d) + " is outside [min_window, max_window]");
    if (spread(d) < 0.0) return fail(why, "filter spread is negative");
  }
  if (accepted < 1) return fail(why, "restored filter state has no accepted measurements");
  bootstrap_.clear();
  estimate_ = estimate;
  window_ = window.cwiseMax(options_.min_window).cwiseMin(options_.max_window);
  variance_ = spread.cwiseProduct(spread);
  accepted_.setConstant(accepted);
  initialized_ = true;
  return true;
}

int64_t RobustFilter::accepted() const {
  return dims() > 0 ? accepted_.minCoeff() : 0;
}

}  // namespace vcalib
