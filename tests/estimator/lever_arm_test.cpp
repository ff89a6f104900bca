// Tests of the lever-arm fit on synthetic streams of curve and straight frame pairs.
#include "vcalib/estimator/lever_arm.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Measured pairs at 10 per second: segments of straight driving and of 1-3 deg/s curves (either
// way) at 8-15 m/s; the motion direction's yaw is b + atan(x k) plus 0.3 deg noise, and a
// fraction of the pairs are gross outliers (uniform in [-3, +7] deg around b: biased).
class DriveStream {
 public:
  DriveStream(uint64_t seed, double curve_fraction, double outlier_fraction)
      : rng_(seed), curve_fraction_(curve_fraction), outlier_(outlier_fraction) {}

  LeverArmSample next(double x_m, double b_rad) {
    if (left_ == 0) newSegment();
    --left_;
    const double k = yaw_rate_rad_s_ / speed_m_s_;
    std::normal_distribution<double> noise(0.0, 0.3 * kDeg);
    std::uniform_real_distribution<double> wild(-3.0 * kDeg, 7.0 * kDeg);
    const double yaw =
        outlier_(rng_) ? b_rad + wild(rng_) : b_rad + std::atan(x_m * k) + noise(rng_);
    return {k, yaw};
  }

 private:
  void newSegment() {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    left_ = 50 + static_cast<int>(u(rng_) * 150);  // 5-20 s
    speed_m_s_ = 8.0 + 7.0 * u(rng_);
    const double sign = u(rng_) < 0.5 ? -1.0 : 1.0;
    yaw_rate_rad_s_ = u(rng_) < curve_fraction_ ? sign * (1.0 + 2.0 * u(rng_)) * kDeg : 0.0;
  }

  std::mt19937_64 rng_;
  double curve_fraction_;
  std::bernoulli_distribution outlier_;
  int left_ = 0;
  double speed_m_s_ = 10.0, yaw_rate_rad_s_ = 0.0;
};

TEST(LeverArmOptions, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(LeverArmOptions{}.isValid(&why)) << why;
  LeverArmOptions o;
  o.forgetting = 1.5;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("forgetting"), std::string::npos);
  o = {};
  o.known_max_std_m = 2.0;  // above observing_max_std_m
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("known_max_std_m"), std::string::npos);
  o = {};
  o.min_curvature_spread_1_m = 0.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("min_curvature_spread_1_m"), std::string::npos);
}

// GIVEN 10 min of mixed straight and curve pairs with 0.3 deg noise and 20% outliers, camera
// 1.8 m ahead of the rear axle, mounting yaw 1.5 deg off nominal
// WHEN fitted THEN the lever arm is known within 0.15 m and the yaw offset within 0.05 deg, and
// the reported std is consistent with the error.
TEST(LeverArmEstimator, RecoversTheLeverArmFromCurvesDespiteOutliers) {
  const double x_true = 1.8, b_true = 1.5 * kDeg;
  LeverArmEstimator est(LeverArmOptions{});
  DriveStream stream(7, 0.5, 0.2);
  for (int i = 0; i < 6000; ++i) ASSERT_TRUE(est.update(stream.next(x_true, b_true)));
  const LeverArmEstimate e = est.estimate();
  EXPECT_EQ(e.status, ObservedStatus::kKnown);
  EXPECT_NEAR(e.x_m, x_true, 0.15);
  EXPECT_LE(e.std_m, 0.15);
  EXPECT_LT(std::abs(e.x_m - x_true), 4.0 * e.std_m);
  EXPECT_GT(e.samples, 1000);
  EXPECT_NEAR(est.yawOffsetRad(), b_true, 0.05 * kDeg);
  // The robust scale sees the 0.3 deg inliers, not the outliers.
  EXPECT_GT(est.noiseRad(), 0.2 * kDeg);
  EXPECT_LT(est.noiseRad(), 0.6 * kDeg);
}

// GIVEN only straight driving (k = 0), however long WHEN fitted THEN the lever arm stays unknown
// (while the yaw offset is found).
TEST(LeverArmEstimator, StraightDrivingNeverMakesItKnown) {
  LeverArmEstimator est(LeverArmOptions{});
  DriveStream stream(11, 0.0, 0.2);
  for (int i = 0; i < 6000; ++i) est.update(stream.next(1.8, -0.7 * kDeg));
  EXPECT_EQ(est.estimate().status, ObservedStatus::kUnknown);
  EXPECT_EQ(est.estimate().samples, 0);
  EXPECT_NEAR(est.yawOffsetRad(), -0.7 * kDeg, 0.05 * kDeg);
}

// GIVEN fewer curve samples than min_curve_samples (9 s of curves, no outliers, 0.3 deg noise)
// WHEN queried THEN the status is kUnknown; 11 s more of curves and it is no longer unknown.
TEST(LeverArmEstimator, TooFewCurveSamplesStayUnknown) {
  LeverArmOptions o;
  o.min_curve_samples = 100;
  LeverArmEstimator est(o);
  DriveStream stream(3, 1.0, 0.0);
  for (int i = 0; i < 90; ++i) est.update(stream.next(1.8, 0.0));
  EXPECT_LT(est.estimate().samples, 100);
  EXPECT_EQ(est.estimate().status, ObservedStatus::kUnknown);
  for (int i = 0; i < 110; ++i) est.update(stream.next(1.8, 0.0));
  EXPECT_GE(est.estimate().samples, 100);
  EXPECT_NE(est.estimate().status, ObservedStatus::kUnknown);
}

// GIVEN a converged fit WHEN the camera is remounted (0.6 m ahead, yaw -1 deg), reset() is called
// and 10 more minutes are driven THEN the new lever arm and yaw offset are found.
TEST(LeverArmEstimator, FollowsARemountAfterReset) {
  LeverArmEstimator est(LeverArmOptions{});
  DriveStream stream(5, 0.5, 0.2);
  for (int i = 0; i < 6000; ++i) est.update(stream.next(1.8, 1.5 * kDeg));
  ASSERT_NEAR(est.estimate().x_m, 1.8, 0.15);
  est.reset();
  EXPECT_EQ(est.estimate().status, ObservedStatus::kUnknown);
  EXPECT_EQ(est.estimate().samples, 0);
  for (int i = 0; i < 6000; ++i) est.update(stream.next(0.6, -1.0 * kDeg));
  EXPECT_EQ(est.estimate().status, ObservedStatus::kKnown);
  EXPECT_NEAR(est.estimate().x_m, 0.6, 0.15);
  EXPECT_NEAR(est.yawOffsetRad(), -1.0 * kDeg, 0.05 * kDeg);
}

// GIVEN non-finite samples WHEN fed THEN they are refused and change nothing.
TEST(LeverArmEstimator, RefusesNonFiniteSamples) {
  LeverArmEstimator est(LeverArmOptions{});
  EXPECT_FALSE(est.update({std::nan(""), 0.0}));
  EXPECT_FALSE(est.update({0.001, INFINITY}));
  EXPECT_FALSE(est.initialized());
  DriveStream stream(9, 0.5, 0.0);
  for (int i = 0; i < 3000; ++i) est.update(stream.next(1.0, 0.0));
  const LeverArmEstimate before = est.estimate();
  EXPECT_FALSE(est.update({std::nan(""), std::nan("")}));
  EXPECT_EQ(est.estimate().x_m, before.x_m);
  EXPECT_EQ(est.estimate().samples, before.samples);
}

}  // namespace
}  // namespace vcalib
