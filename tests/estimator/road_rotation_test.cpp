// Exact-math tests of the road-rotation stage (eq. 26-40) and height (eq. 32).
#include "vcalib/estimator/road_rotation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "estimator/synthetic_scene.h"

namespace vcalib {
namespace {

constexpr double kFocal = 500.0;
constexpr double kDs = 0.5;

struct Base {
  double yaw, pitch;
};
const Base kBases[] = {{0, 5}, {90, 30}, {-90, 30}, {180, 20}};

struct RoadScene {
  test::SyntheticMount mnt;
  std::vector<Eigen::Vector3d> ray0, ray1;
  Eigen::Vector3d z_hint;
};

RoadScene roadScene(std::mt19937_64& rng, const Base& b, int n = 80) {
  RoadScene s{test::randomMount(rng, b.yaw, b.pitch), {}, {}, Eigen::Vector3d::Zero()};
  const test::SyntheticPairs p =
      test::moveAndProject(test::randomRoadPoints(rng, s.mnt, n), s.mnt.R_VtoC, kDs);
  for (size_t i = 0; i < p.m_prev.size(); ++i) {
    s.ray0.emplace_back(p.m_prev[i].x(), p.m_prev[i].y(), 1.0);
    s.ray1.emplace_back(p.m_cur[i].x(), p.m_cur[i].y(), 1.0);
    s.z_hint += s.ray0.back().normalized();
  }
  return s;
}

// GIVEN noise-free road correspondences and the true t_c for random front, side and rear
// mountings WHEN solved THEN R_e, theta and the height are exact to 1e-9.
TEST(RoadRotation, NoiseFreeRecoversRotationThetaAndHeight) {
  std::mt19937_64 rng(11);
  for (const Base& b : kBases) {
    for (int trial = 0; trial < 10; ++trial) {
      const RoadScene s = roadScene(rng, b);
      const Eigen::Vector3d t_c = -s.mnt.R_VtoC.col(0);
      const RoadRotationResult r =
          estimateRoadRotation(t_c, s.z_hint, s.ray0, s.ray1, kFocal, RoadRotationOptions{});
      ASSERT_TRUE(r.ok) << r.rejection << " base yaw " << b.yaw;
      EXPECT_LT((r.R_VtoC - s.mnt.R_VtoC).norm(), 1e-9) << "base yaw " << b.yaw;
      EXPECT_NEAR(r.theta, kDs / s.mnt.height_m, 1e-9);
      const auto h = heightFromTheta(kDs, r.theta);
      ASSERT_TRUE(h.has_value());
      EXPECT_NEAR(*h, s.mnt.height_m, 1e-9);
      EXPECT_EQ(r.inliers, r.features);  // features with |d| < min_disparity_px are dropped
      EXPECT_GT(r.features, static_cast<int>(0.7 * s.ray0.size()));
      EXPECT_LT(r.residual_px, 1e-6);
    }
  }
}

// GIVEN two road features only (the analytic two-point case) WHEN solved THEN exact.
TEST(RoadRotation, TwoPointSolutionIsExact) {
  std::mt19937_64 rng(12);
  RoadScene s = roadScene(rng, kBases[1]);
  RoadRotationOptions o;
  o.min_features = o.min_inliers = 2;
  o.min_row_spread_px = 1.0;
  s.ray0.resize(2), s.ray1.resize(2);
  const RoadRotationResult r =
      estimateRoadRotation(-s.mnt.R_VtoC.col(0), s.z_hint, s.ray0, s.ray1, kFocal, o);
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT((r.R_VtoC - s.mnt.R_VtoC).norm(), 1e-9);
}

// GIVEN pixel noise WHEN solved THEN the rotation error grows with sigma and stays bounded.
TEST(RoadRotation, ErrorGrowsWithPixelNoise) {
  const double sigmas[] = {0.05, 0.2, 0.5};
  double mean_err[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    std::mt19937_64 rng(13);
    std::normal_distribution<double> noise(0.0, sigmas[k] / kFocal);
    RoadRotationOptions o;
    o.inlier_threshold_px = 10 * sigmas[k] + 0.2;  // off-axis rays magnify the noise
    o.max_row_error_px = 15 * sigmas[k] + 0.5;
    for (int trial = 0; trial < 20; ++trial) {
      RoadScene s = roadScene(rng, kBases[trial % 4], 150);
      for (auto& r : s.ray1) {
        const double ny = noise(rng), nx = noise(rng);  // x86-64's draw order (synthetic_scene.h)
        r += Eigen::Vector3d(nx, ny, 0);
      }
      const RoadRotationResult r =
          estimateRoadRotation(-s.mnt.R_VtoC.col(0), s.z_hint, s.ray0, s.ray1, kFocal, o);
      ASSERT_TRUE(r.ok) << r.rejection;
      mean_err[k] += rotationAngleDeg(r.R_VtoC, s.mnt.R_VtoC) / 20;
    }
  }
  EXPECT_GT(mean_err[0], 1e-6);
  EXPECT_LT(mean_err[0], mean_err[1]);
  EXPECT_LT(mean_err[1], mean_err[2]);
  EXPECT_LT(mean_err[2], 1.0);
}

// GIVEN 30% mismatched disparities WHEN solved THEN they are outliers and R_e stays exact.
TEST(RoadRotation, MismatchesAreOutliers) {
  std::mt19937_64 rng(14);
  RoadScene s = roadScene(rng, kBases[0], 100);
  std::vector<bool> bad(s.ray1.size(), false);
  for (size_t i = 0; i < s.ray1.size(); i += 3) {
    s.ray1[i] = s.ray0[i] + 0.4 * (s.ray1[i] - s.ray0[i]);  // a shorter, wrong disparity
    bad[i] = true;
  }
  const RoadRotationResult r =
      estimateRoadRotation(-s.mnt.R_VtoC.col(0), s.z_hint, s.ray0, s.ray1, kFocal, {});
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT((r.R_VtoC - s.mnt.R_VtoC).norm(), 1e-9);
  for (size_t i = 0; i < bad.size(); ++i) {
    if (bad[i]) {
      EXPECT_FALSE(r.inlier[i]);
    }
  }
}

// GIVEN all road features on one epipolar line (one row) WHEN solved THEN degenerate.
TEST(RoadRotation, FeaturesOnOneRowAreDegenerate) {
  std::mt19937_64 rng(15);
  const test::SyntheticMount mnt = test::randomMount(rng, 90, 30);
  // Road points on one line parallel to the motion: one epipolar plane, one row.
  std::vector<Eigen::Vector3d> P;
  for (int i = 0; i < 30; ++i)
    P.push_back(mnt.R_VtoC *
                (Eigen::Vector3d(-1.5 + 0.1 * i, 2.5, 0) - Eigen::Vector3d(0, 0, mnt.height_m)));
  const test::SyntheticPairs p = test::moveAndProject(P, mnt.R_VtoC, kDs);
  std::vector<Eigen::Vector3d> r0, r1;
  for (size_t i = 0; i < p.m_prev.size(); ++i) {
    r0.emplace_back(p.m_prev[i].x(), p.m_prev[i].y(), 1.0);
    r1.emplace_back(p.m_cur[i].x(), p.m_cur[i].y(), 1.0);
  }
  ASSERT_GT(r0.size(), 10u);
  const RoadRotationResult r = estimateRoadRotation(-mnt.R_VtoC.col(0), r0[0], r0, r1, kFocal, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "rotation_degenerate");
  EXPECT_TRUE(r.R_VtoC.allFinite());
}

// GIVEN zero disparity (no motion) WHEN solved THEN rejected, never NaN.
TEST(RoadRotation, ZeroDisparityIsRejected) {
  std::mt19937_64 rng(16);
  const RoadScene s = roadScene(rng, kBases[0]);
  const RoadRotationResult r =
      estimateRoadRotation(-s.mnt.R_VtoC.col(0), s.z_hint, s.ray0, s.ray0, kFocal, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "too_few_road_features");
  EXPECT_TRUE(std::isfinite(r.theta));
}

// GIVEN features above the horizon (a plane above the camera) WHEN solved THEN rejected.
TEST(RoadRotation, FeaturesAboveTheHorizonAreRejected) {
  std::mt19937_64 rng(17);
  const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
  const Eigen::Vector3d r3 = mnt.R_VtoC.col(2);
  std::uniform_real_distribution<double> uv(-0.7, 0.7);
  std::vector<Eigen::Vector3d> P;
  while (P.size() < 60) {
    const double v = uv(rng), u = uv(rng);  // x86-64's draw order (synthetic_scene.h)
    const Eigen::Vector3d ray(u, v, 1.0);
    if (r3.dot(ray) > 0.05) P.push_back(ray * (3.0 / r3.dot(ray)));  // ceiling 3 m up
  }
  const test::SyntheticPairs p = test::moveAndProject(P, mnt.R_VtoC, kDs);
  std::vector<Eigen::Vector3d> r0, r1;
  for (size_t i = 0; i < p.m_prev.size(); ++i) {
    r0.emplace_back(p.m_prev[i].x(), p.m_prev[i].y(), 1.0);
    r1.emplace_back(p.m_cur[i].x(), p.m_cur[i].y(), 1.0);
  }
  ASSERT_GT(r0.size(), 10u);
  // The virtual camera looks at the road (below the horizon).
  const Eigen::Vector3d z_hint = Eigen::Vector3d(0, 0, 1) - 0.5 * r3;
  const RoadRotationResult r = estimateRoadRotation(-mnt.R_VtoC.col(0), z_hint, r0, r1, kFocal, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "road_above_horizon");
}

TEST(RoadRotation, HeightNeedsPositiveThetaAndDistance) {
  EXPECT_FALSE(heightFromTheta(0.5, 0.0).has_value());
  EXPECT_FALSE(heightFromTheta(0.0, 0.3).has_value());
  EXPECT_FALSE(heightFromTheta(0.5, std::nan("")).has_value());
  EXPECT_NEAR(*heightFromTheta(0.5, 0.25), 2.0, 1e-15);
}

}  // namespace
}  // namespace vcalib
