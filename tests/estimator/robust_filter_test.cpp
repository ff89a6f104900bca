// Tests of the windowed recursive filter (Miksch et al. 2010 Sec. IV) on synthetic streams.
#include "vcalib/estimator/robust_filter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

// A stream of 1-D measurements: Gaussian around truth, with a fraction of gross outliers.
class Stream {
 public:
  Stream(uint64_t seed, double sigma, double outlier_fraction, double outlier_lo, double outlier_hi)
      : rng_(seed), noise_(0.0, sigma), pick_(outlier_fraction), outlier_(outlier_lo, outlier_hi) {}
  double next(double truth) { return pick_(rng_) ? truth + outlier_(rng_) : truth + noise_(rng_); }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  std::bernoulli_distribution pick_;
  std::uniform_real_distribution<double> outlier_;
};

Eigen::VectorXd scalar(double v) {
  return Eigen::VectorXd::Constant(1, v);
}

RobustFilterOptions defaultOptions() {
  RobustFilterOptions o;
  o.min_window = 1e-4;
  o.max_window = 50.0;
  return o;
}

TEST(RobustFilterOptions, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(RobustFilterOptions{}.isValid(&why)) << why;
  RobustFilterOptions o;
  o.accept_fraction = 1.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("accept_fraction"), std::string::npos);
  o = {};
  o.max_window = o.min_window / 2;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("max_window"), std::string::npos);
  o = {};
  o.min_gain = 0.0;
  EXPECT_FALSE(o.isValid(&why));
  o = {};
  o.bootstrap_count = 0;
  EXPECT_FALSE(o.isValid(&why));
}

// GIVEN no measurements WHEN queried THEN it is not initialised and reports nothing accepted.
TEST(RobustFilter, NoMeasurementsMeansNotInitialised) {
  RobustFilter f(3, defaultOptions());
  EXPECT_FALSE(f.initialized());
  EXPECT_EQ(f.accepted(), 0);
  EXPECT_EQ(f.bootstrapSize(), 0);
  for (int i = 0; i < defaultOptions().bootstrap_count - 1; ++i)
    ASSERT_TRUE(f.update(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(f.initialized());
  EXPECT_EQ(f.accepted(), 0);
  EXPECT_TRUE(f.estimate().allFinite());
}

TEST(RobustFilter, NonFiniteAndWrongSizeInputIsIgnored) {
  RobustFilter f(1, defaultOptions());
  EXPECT_FALSE(f.update(scalar(std::nan(""))));
  EXPECT_FALSE(f.update(scalar(INFINITY)));
  EXPECT_FALSE(f.update(Eigen::Vector2d(1, 2)));
  EXPECT_EQ(f.bootstrapSize(), 0);
}

// GIVEN the bootstrap samples WHEN complete THEN estimate = median and window = MAD.
TEST(RobustFilter, BootstrapUsesMedianAndMedianAbsoluteDeviation) {
  RobustFilterOptions o = defaultOptions();
  o.bootstrap_count = 5;
  RobustFilter f(1, o);
  for (double v : {10.0, 1.0, 2.0, 3.0, 4.0}) f.update(scalar(v));
  ASSERT_TRUE(f.initialized());
  EXPECT_DOUBLE_EQ(f.estimate()(0), 3.0);  // median of 1,2,3,4,10
  EXPECT_DOUBLE_EQ(f.window()(0), 1.0);    // median of |.-3| = 7,2,1,0,1
  EXPECT_EQ(f.accepted(), 4);              // 1, 2, 3, 4 are within 2x the window
}

struct OutlierCase {
  double fraction;
  double lo, hi;  // outlier offsets, in units of sigma
};

class RobustFilterOutliers : public ::testing::TestWithParam<OutlierCase> {};

// GIVEN a constant truth, sigma-1 noise and up to 40% gross outliers (symmetric or one-sided)
// WHEN 3000 measurements are filtered THEN the estimate stays on the inliers and the window holds
// the configured fraction of the measurements. Bounds: the averaging window (2x the 50% window)
// holds 82% (no outliers) to 99% (40% outliers) of the inliers; for Gaussian inliers a gain-0.01
// windowed average has a standard deviation of about sqrt(0.01 / 2) = 0.07 sigma: 3.5 of those at
// the end, 5 at any time; the accepted spread is 0.69 sigma (+-1.35 sigma) to ~1.3 sigma (near
// one-sided outliers partly inside).
TEST_P(RobustFilterOutliers, EstimateStaysOnTheInliers) {
  const OutlierCase c = GetParam();
  const double truth = 7.0;
  Stream s(42, 1.0, c.fraction, c.lo, c.hi);
  RobustFilter f(1, defaultOptions());
  int inside = 0, counted = 0;
  double max_err_late = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double z = s.next(truth);
    const bool in_window = f.initialized() && std::abs(z - f.estimate()(0)) <= f.window()(0);
    ASSERT_TRUE(f.update(scalar(z)));
    if (i >= 500) {
      ++counted;
      inside += in_window;
      max_err_late = std::max(max_err_late, std::abs(f.estimate()(0) - truth));
    }
  }
  EXPECT_NEAR(f.estimate()(0), truth, 0.25);
  EXPECT_LT(max_err_late, 0.35);
  EXPECT_NEAR(static_cast<double>(inside) / counted, 0.5, 0.05);
  EXPECT_GT(f.spread()(0), 0.5);
  EXPECT_LT(f.spread()(0), 1.5);
}

INSTANTIATE_TEST_SUITE_P(Fractions, RobustFilterOutliers,
                         ::testing::Values(OutlierCase{0.0, 0, 0}, OutlierCase{0.2, -30, 30},
                                           OutlierCase{0.4, -30, 30}, OutlierCase{0.4, 3, 30},
                                           OutlierCase{0.3, -8, -2}));

// GIVEN a converged filter WHEN the truth steps by 5 sigma THEN the filter follows: within 1500
// measurements (about five time constants 1 / (min_gain * restoring share 0.48 * accepted share
// 0.82 * inlier share 0.8) = 320) it is within 0.2 sigma of the new value, and it does not jump at
// the first measurements after the step.
TEST(RobustFilter, FollowsAStepChange) {
  Stream s(7, 1.0, 0.2, -30, 30);
  RobustFilter f(1, defaultOptions());
  for (int i = 0; i < 1000; ++i) f.update(scalar(s.next(0.0)));
  ASSERT_NEAR(f.estimate()(0), 0.0, 0.15);
  for (int i = 0; i < 5; ++i) f.update(scalar(s.next(5.0)));
  EXPECT_LT(f.estimate()(0), 1.0);  // stable: five measurements do not drag it
  for (int i = 0; i < 1500; ++i) f.update(scalar(s.next(5.0)));
  EXPECT_NEAR(f.estimate()(0), 5.0, 0.2);
}

// GIVEN a slowly drifting truth (0.002 sigma per measurement) WHEN filtered THEN the lag stays
// bounded: about drift rate / min_gain.
TEST(RobustFilter, TracksSlowDriftWithBoundedLag) {
  Stream s(9, 1.0, 0.3, -30, 30);
  RobustFilter f(1, defaultOptions());
  const double rate = 0.002;
  double worst = 0.0;
  for (int i = 0; i < 4000; ++i) {
    f.update(scalar(s.next(rate * i)));
    if (i > 1000) worst = std::max(worst, std::abs(f.estimate()(0) - rate * i));
  }
  // Lag = rate x time constant, 1 / (min_gain * 0.48 * 0.82 * inlier share 0.7) = 360.
  const double expected_lag = rate / (defaultOptions().min_gain * 0.48 * 0.82 * 0.7);
  EXPECT_LT(worst, expected_lag + 0.5);
  EXPECT_GT(f.estimate()(0), rate * 4000 - expected_lag - 0.5);
}

// GIVEN measurements of three components WHEN one component is corrupted THEN only that
// component rejects them (the components are independent).
TEST(RobustFilter, ComponentsAreIndependent) {
  Stream s(3, 0.01, 0.0, 0, 0);
  RobustFilter f(3, defaultOptions());
  for (int i = 0; i < 200; ++i) f.update(Eigen::Vector3d(s.next(1.0), s.next(2.0), s.next(3.0)));
  std::vector<RobustFilter::Verdict> v;
  f.update(Eigen::Vector3d(1.0, 2.0, 40.0), &v);
  EXPECT_EQ(v[2], RobustFilter::Verdict::kRejected);
  EXPECT_NEAR(f.estimate()(0), 1.0, 0.01);
  EXPECT_NEAR(f.estimate()(2), 3.0, 0.01);
}

// GIVEN a restored state WHEN fed THEN it continues from it; invalid states are refused.
TEST(RobustFilter, RestoreContinuesAndRejectsBadStates) {
  RobustFilter f(1, defaultOptions());
  std::string why;
  ASSERT_TRUE(f.restore(scalar(2.0), scalar(0.5), scalar(0.2), 20, &why)) << why;
  EXPECT_TRUE(f.initialized());
  EXPECT_DOUBLE_EQ(f.estimate()(0), 2.0);
  std::vector<RobustFilter::Verdict> v;
  f.update(scalar(2.4), &v);
  EXPECT_EQ(v[0], RobustFilter::Verdict::kAccepted);
  EXPECT_NEAR(f.estimate()(0), 2.0 + 0.4 / 21, 1e-12);  // gain 1/21 > min_gain
  EXPECT_DOUBLE_EQ(f.window()(0), 0.5 * std::exp(-0.5 * defaultOptions().window_gain));
  f.update(scalar(40.0), &v);
  EXPECT_EQ(v[0], RobustFilter::Verdict::kRejected);

  RobustFilter g(1, defaultOptions());
  EXPECT_FALSE(g.restore(scalar(std::nan("")), scalar(0.5), scalar(0.2), 10, &why));
  EXPECT_FALSE(g.restore(scalar(1.0), scalar(-1.0), scalar(0.2), 10, &why));
  EXPECT_NE(why.find("window"), std::string::npos);
  EXPECT_FALSE(g.restore(scalar(1.0), scalar(0.5), scalar(0.2), 0, &why));
  EXPECT_FALSE(
      g.restore(Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1), 5, &why));
  EXPECT_FALSE(g.initialized());
}

}  // namespace
}  // namespace vcalib
