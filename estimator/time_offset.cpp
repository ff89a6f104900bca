// TimeOffsetEstimator: the camera-to-CAN time offset (see time_offset.h, docs/architecture.md).
#include "vcalib/estimator/time_offset.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vcalib {
namespace {

constexpr int64_t kLagStepNs = 1'000'000;  // the lag grid: 1 ms
constexpr size_t kFitHalfWidthMs = 10;     // the parabola's half width, grid points

bool fail(std::string* why, const std::string& text) {
  if (why) *why = "time_offset: " + text;
  return false;
}

double seconds(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

}  // namespace

bool TimeOffsetOptions::isValid(std::string* why) const {
  if (max_lag_ns < kLagStepNs || max_lag_ns > 2'000'000'000)
    return fail(why, "max_lag_ns must be in [1 ms, 2 s]");
  if (memory_ns < 1'000'000'000) return fail(why, "memory_ns must be >= 1 s");
  if (max_can_gap_ns <= 0) return fail(why, "max_can_gap_ns must be positive");
  if (max_can_samples < 16) return fail(why, "max_can_samples must be >= 16");
  if (max_pending_pairs < 1) return fail(why, "max_pending_pairs must be >= 1");
  if (max_pair_latency_ns < 0) return fail(why, "max_pair_latency_ns must be >= 0");
  if (!(min_effective_pairs >= 10.0 && std::isfinite(min_effective_pairs)))
    return fail(why, "min_effective_pairs must be >= 10");
  if (!(min_excitation_rad_s > 0.0 && std::isfinite(min_excitation_rad_s)))
    return fail(why, "min_excitation_rad_s must be positive (straight driving never tells)");
  if (!(min_correlation > 0.0 && min_correlation < 1.0))
    return fail(why, "min_correlation must be in (0, 1)");
  if (!(known_max_std_ms > 0.0 && std::isfinite(known_max_std_ms)))
    return fail(why, "known_max_std_ms must be positive");
  if (!(max_abs_rate_rad_s > 0.0 && std::isfinite(max_abs_rate_rad_s)))
    return fail(why, "max_abs_rate_rad_s must be positive");
  return true;
}

TimeOffsetEstimator::TimeOffsetEstimator(const TimeOffsetOptions& options) : options_(options) {
  reset();
}

void TimeOffsetEstimator::reset() {
  can_.clear();
  pending_.clear();
  have_visual_ = false;
  lags_.assign(static_cast<size_t>(2 * (options_.max_lag_ns / kLagStepNs) + 1), LagSums{});
  w_ = w2_ = v_ = vv_ = 0.0;
  pairs_ = 0;
  dropped_pairs_ = 0;
  estimate_ = TimeOffsetEstimate{};
}

bool TimeOffsetEstimator::addCanSample(const YawRateSample& s) {
  if (!std::isfinite(s.yaw_rate_rad_s) || std::abs(s.yaw_rate_rad_s) > options_.max_abs_rate_rad_s)
    return false;
  if (!can_.empty() && s.t_ns <= can_.back().t_ns) return false;
  CanPoint p{s.t_ns, s.yaw_rate_rad_s, 0.0, 0};
  if (!can_.empty()) {
    const CanPoint& q = can_.back();
    p.integral = q.integral + 0.5 * (q.rate + p.rate) * seconds(p.t_ns - q.t_ns);
    p.gaps = q.gaps + (p.t_ns - q.t_ns > options_.max_can_gap_ns ? 1 : 0);
  }
  can_.push_back(p);
  processPending();
  return true;
}

bool TimeOffsetEstimator::addVisualSample(const VisualYawRate& s) {
  if (s.t1_ns <= s.t0_ns || !std::isfinite(s.yaw_rate_rad_s) ||
      std::abs(s.yaw_rate_rad_s) > options_.max_abs_rate_rad_s)
    return false;
  if (have_visual_ && s.t1_ns <= newest_visual_t1_ns_) return false;
  have_visual_ = true;
  newest_visual_t1_ns_ = s.t1_ns;
  pending_.push_back(s);
  while (pending_.size() > static_cast<size_t>(options_.max_pending_pairs)) {
    pending_.pop_front();
    ++dropped_pairs_;
  }
  processPending();
  return true;
}

void TimeOffsetEstimator::processPending() {
  if (can_.empty()) return;
  bool changed = false;
  while (!pending_.empty() && !can_.empty() &&
         pending_.front().t1_ns + options_.max_lag_ns <= can_.back().t_ns) {
    const VisualYawRate v = pending_.front();
    pending_.pop_front();
    if (covered(v.t0_ns - options_.max_lag_ns, v.t1_ns + options_.max_lag_ns)) {
      accumulate(v);
      changed = true;
    } else {
      ++dropped_pairs_;
    }
  }
  // Keep the CAN samples the pending pairs and the pairs still to come need, within the bound.
  const int64_t keep_from = std::min(can_.back().t_ns - options_.max_pair_latency_ns,
                                     pending_.empty() ? can_.back().t_ns : pending_.front().t0_ns) -
                            options_.max_lag_ns - options_.max_can_gap_ns;
  while (can_.size() > 2 &&
         (can_[1].t_ns <= keep_from || can_.size() > static_cast<size_t>(options_.max_can_samples)))
    can_.pop_front();
  if (changed) solve();
}

double TimeOffsetEstimator::integralAt(int64_t t_ns, size_t* hint) const {
  // Find i with can_[i-1].t < t <= can_[i].t (i = 0 when t is the first sample's time).
  size_t i = std::min(*hint, can_.size() - 1);
  while (i + 1 < can_.size() && can_[i].t_ns < t_ns) ++i;
  while (i > 0 && can_[i - 1].t_ns >= t_ns) --i;
  *hint = i;
  if (i == 0) return can_[0].integral;
  const CanPoint& q = can_[i - 1];
  const CanPoint& p = can_[i];
  const double tau = seconds(t_ns - q.t_ns);
  const double span = seconds(p.t_ns - q.t_ns);
  return q.integral + q.rate * tau + (p.rate - q.rate) * tau * tau / (2.0 * span);
}

bool TimeOffsetEstimator::covered(int64_t a_ns, int64_t b_ns) const {
  if (can_.size() < 2 || can_.front().t_ns > a_ns || can_.back().t_ns < b_ns) return false;
  auto segment = [this](int64_t t) {  // index of the sample ending the segment holding t
    const auto it = std::lower_bound(can_.begin(), can_.end(), t,
                                     [](const CanPoint& p, int64_t v) { return p.t_ns < v; });
    return static_cast<size_t>(std::max<std::ptrdiff_t>(1, it - can_.begin()));
  };
  return can_[segment(b_ns)].gaps == can_[segment(a_ns) - 1].gaps;
}

void TimeOffsetEstimator::accumulate(const VisualYawRate& v) {
  const double forget =
      pairs_ == 0
          ? 1.0
          : std::exp(-seconds(v.t1_ns - last_accumulated_t1_ns_) / seconds(options_.memory_ns));
  last_accumulated_t1_ns_ = v.t1_ns;
  ++pairs_;
  w_ = forget * w_ + 1.0;
  w2_ = forget * forget * w2_ + 1.0;
  v_ = forget * v_ + v.yaw_rate_rad_s;
  vv_ = forget * vv_ + v.yaw_rate_rad_s * v.yaw_rate_rad_s;
  const double span_s = seconds(v.t1_ns - v.t0_ns);
  size_t hint0 = 0, hint1 = 0;
  int64_t lag = -options_.max_lag_ns;
  for (LagSums& s : lags_) {
    const double c =
        (integralAt(v.t1_ns + lag, &hint1) - integralAt(v.t0_ns + lag, &hint0)) / span_s;
    s.c = forget * s.c + c;
    s.cc = forget * s.cc + c * c;
    s.vc = forget * s.vc + v.yaw_rate_rad_s * c;
    lag += kLagStepNs;
  }
}

double TimeOffsetEstimator::cost(size_t i, double* correlation) const {
  const LagSums& s = lags_[i];
  const double var_v = vv_ - v_ * v_ / w_, var_c = s.cc - s.c * s.c / w_;
  const double cov = s.vc - v_ * s.c / w_;
  const double r = var_v > 0 && var_c > 0 ? cov / std::sqrt(var_v * var_c) : 0.0;
  if (correlation) *correlation = r;
  return 1.0 - std::max(r, 0.0) * std::max(r, 0.0);
}

void TimeOffsetEstimator::solve() {
  TimeOffsetEstimate e;
  e.pairs = pairs_;
  e.effective_pairs = w2_ > 0 ? w_ * w_ / w2_ : 0.0;
  e.excitation_rad_s = w_ > 0 ? std::sqrt(std::max(0.0, vv_ / w_ - (v_ / w_) * (v_ / w_))) : 0.0;
  if (e.effective_pairs < options_.min_effective_pairs ||
      e.excitation_rad_s < options_.min_excitation_rad_s) {
    estimate_ = e;
    return;
  }
  std::vector<double> costs(lags_.size());
  for (size_t i = 0; i < lags_.size(); ++i) costs[i] = cost(i, nullptr);
  const size_t j =
      static_cast<size_t>(std::min_element(costs.begin(), costs.end()) - costs.begin());
  cost(j, &e.correlation);
  // A minimum at the edge of the range: the offset may lie outside it.
  if (j == 0 || j + 1 == costs.size() || e.correlation < options_.min_correlation) {
    estimate_ = e;
    return;
  }
  // Least-squares parabola c = a + b x + q x^2 over the lags within kFitHalfWidthMs of the best
  // (x in ms; symmetric, so sum x = sum x^3 = 0); wider than 3 points so that the ripple of the
  // CAN sampling does not decide the curvature.
  const size_t k = std::min({kFitHalfWidthMs, j, costs.size() - 1 - j});
  double n = 0, sx2 = 0, sx4 = 0, sc = 0, sxc = 0, sx2c = 0;
  for (size_t i = j - k; i <= j + k; ++i) {
    const double x = static_cast<double>(i) - static_cast<double>(j);
    n += 1;
    sx2 += x * x;
    sx4 += x * x * x * x;
    sc += costs[i];
    sxc += x * costs[i];
    sx2c += x * x * costs[i];
  }
  const double b = sxc / sx2;
  const double q = (n * sx2c - sx2 * sc) / (n * sx4 - sx2 * sx2);
  const double a = (sc - q * sx2) / n;
  if (!(q > 0)) {
    estimate_ = e;
    return;
  }
  const double delta = std::clamp(-b / (2.0 * q), -static_cast<double>(k), static_cast<double>(k));
  e.offset_ms = static_cast<double>(static_cast<int64_t>(j) * kLagStepNs - options_.max_lag_ns) /
                    static_cast<double>(kLagStepNs) +
                delta;
  // Gauss-Newton: var = 2 S_min / (n_eff S''), S = N var(v) cost, so the scale cancels.
  const double cost_min = std::max(a - b * b / (4.0 * q), 1e-12);
  e.std_ms = std::sqrt(2.0 * cost_min / (e.effective_pairs * 2.0 * q));
  e.status =
      e.std_ms <= options_.known_max_std_ms ? ObservedStatus::kKnown : ObservedStatus::kObserving;
  estimate_ = e;
}

}  // namespace vcalib
