// Exact-math tests of the pure-translation stage (t_c, eq. 15) on synthetic correspondences.
#include "vcalib/estimator/translation.h"

#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "estimator/synthetic_scene.h"

namespace vcalib {
namespace {

constexpr double kFocal = 500.0;
constexpr double kRad2Deg = 180.0 / M_PI;

struct Base {
  double yaw, pitch;
};
const Base kBases[] = {{0, 5}, {90, 30}, {-90, 30}, {180, 20}};

test::SyntheticPairs scene(std::mt19937_64& rng, const test::SyntheticMount& mnt) {
  std::vector<Eigen::Vector3d> P = test::randomRoadPoints(rng, mnt, 60);
  for (const auto& p : test::randomScenePoints(rng, 60)) P.push_back(p);
  return test::moveAndProject(P, mnt.R_VtoC, 0.5);
}

// Every third current-frame point jumped by up to 0.05 (normalised): gross mismatches. Returns
// which correspondences were moved.
std::vector<bool> addMismatches(std::mt19937_64& rng, test::SyntheticPairs* s) {
  std::uniform_real_distribution<double> jump(-0.05, 0.05);
  std::vector<bool> bad(s->m_cur.size(), false);
  for (size_t i = 0; i < s->m_cur.size(); i += 3) {
    const double dy = jump(rng);  // one draw per statement, in x86-64's order (synthetic_scene.h)
    const double dx = jump(rng);
    s->m_cur[i] += Eigen::Vector2d(dx + 0.02, dy - 0.02);
    bad[i] = true;
  }
  return bad;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRad2Deg;
}

// GIVEN noise-free correspondences for random mountings WHEN t_c is estimated THEN it equals
// R_e [-1, 0, 0] to 1e-9, with the sign from positive depths.
TEST(Translation, NoiseFreeRecoversDirectionAndSignForEveryMounting) {
  std::mt19937_64 rng(1);
  for (const Base& b : kBases) {
    for (int trial = 0; trial < 10; ++trial) {
      const test::SyntheticMount mnt = test::randomMount(rng, b.yaw, b.pitch);
      const test::SyntheticPairs s = scene(rng, mnt);
      // A misleading hint must not flip the sign: the depths decide.
      const TranslationResult r =
          estimateTranslation(s.m_prev, s.m_cur, kFocal, mnt.R_VtoC.col(0), TranslationOptions{});
      ASSERT_TRUE(r.ok) << r.rejection;
      const Eigen::Vector3d truth = -mnt.R_VtoC.col(0);
      EXPECT_LT((r.t_c - truth).norm(), 1e-9) << "base yaw " << b.yaw;
      EXPECT_EQ(r.inliers, static_cast<int>(s.m_prev.size()));
    }
  }
}

// GIVEN 30% gross mismatches WHEN estimated THEN they are outliers and t_c stays exact.
TEST(Translation, RejectsMismatchesAsOutliers) {
  std::mt19937_64 rng(2);
  const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
  test::SyntheticPairs s = scene(rng, mnt);
  const std::vector<bool> bad = addMismatches(rng, &s);
  const TranslationResult r =
      estimateTranslation(s.m_prev, s.m_cur, kFocal, Eigen::Vector3d::Zero(), {});
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT((r.t_c + mnt.R_VtoC.col(0)).norm(), 1e-9);
  for (size_t i = 0; i < bad.size(); ++i) {
    if (bad[i]) {
      EXPECT_FALSE(r.inlier[i]) << i;
    }
  }
}

// GIVEN 30% gross mismatches and a starting direction 0.01 deg off the truth (with its sign
// flipped) WHEN refineTranslation starts there (no RANSAC) THEN every exact track is an inlier,
// at most 3 of the 39 mismatches are (those that land within 1 px of their epipolar line), t_c
// is within 0.02 deg of the truth with the sign from the depths; a start 30 deg off leaves too few
// inliers.
TEST(Translation, RefineFromANearbyDirectionSkipsTheSearch) {
  std::mt19937_64 rng(5);
  const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
  test::SyntheticPairs s = scene(rng, mnt);
  const std::vector<bool> bad = addMismatches(rng, &s);
  const Eigen::Vector3d truth = -mnt.R_VtoC.col(0);
  const Eigen::Vector3d near =
      Eigen::AngleAxisd(0.01 / kRad2Deg, mnt.R_VtoC.col(2)).toRotationMatrix() * truth;
  const TranslationResult r =
      refineTranslation(s.m_prev, s.m_cur, kFocal, -near, Eigen::Vector3d::Zero(), {});
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT(angleDeg(r.t_c, truth), 0.02);
  int bad_inliers = 0;
  for (size_t i = 0; i < bad.size(); ++i) {
    if (bad[i])
      bad_inliers += r.inlier[i] ? 1 : 0;
    else
      EXPECT_TRUE(r.inlier[i]) << i;
  }
  EXPECT_LE(bad_inliers, 3);
  const Eigen::Vector3d far =
      Eigen::AngleAxisd(30.0 / kRad2Deg, mnt.R_VtoC.col(2)).toRotationMatrix() * truth;
  const TranslationResult f =
      refineTranslation(s.m_prev, s.m_cur, kFocal, far, Eigen::Vector3d::Zero(), {});
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.rejection, "too_few_epipolar_inliers");
}

// GIVEN pixel noise sigma WHEN estimated THEN the direction error grows with sigma and stays
// small (mean over trials).
TEST(Translation, ErrorGrowsWithPixelNoise) {
  const double sigmas[] = {0.1, 0.4, 1.0};
  double mean_err[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, sigmas[k] / kFocal);
    TranslationOptions o;
    o.inlier_threshold_px = 3 * sigmas[k] + 0.5;
    for (int trial = 0; trial < 20; ++trial) {
      const test::SyntheticMount mnt =
          test::randomMount(rng, kBases[trial % 4].yaw, kBases[trial % 4].pitch);
      test::SyntheticPairs s = scene(rng, mnt);
      for (auto& m : s.m_cur) {
        const double ny = noise(rng), nx = noise(rng);  // x86-64's draw order (synthetic_scene.h)
        m += Eigen::Vector2d(nx, ny);
      }
      const TranslationResult r =
          estimateTranslation(s.m_prev, s.m_cur, kFocal, -mnt.R_VtoC.col(0), o);
      ASSERT_TRUE(r.ok) << r.rejection;
      mean_err[k] += angleDeg(r.t_c, -mnt.R_VtoC.col(0)) / 20;
    }
  }
  EXPECT_LT(mean_err[0], mean_err[1]);
  EXPECT_LT(mean_err[1], mean_err[2]);
  EXPECT_LT(mean_err[2], 2.0);  // 1 px noise: a few tenths of a degree to ~1 degree
  EXPECT_GT(mean_err[0], 1e-6);
}

// GIVEN zero motion WHEN estimated THEN rejected as no_motion (no NaN).
TEST(Translation, ZeroMotionIsRejected) {
  std::mt19937_64 rng(4);
  const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
  const test::SyntheticPairs s = scene(rng, mnt);
  const TranslationResult r = estimateTranslation(s.m_prev, s.m_prev, kFocal, {0, 0, -1}, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "no_motion");
  EXPECT_TRUE(r.t_c.allFinite());
}

// GIVEN all features on one epipolar line WHEN estimated THEN rejected as epipolar_degenerate.
TEST(Translation, FeaturesOnOneEpipolarLineAreDegenerate) {
  std::mt19937_64 rng(5);
  const test::SyntheticMount mnt = test::randomMount(rng, 90, 30);
  const Eigen::Vector3d r1 = mnt.R_VtoC.col(0);
  // Points in one plane through the camera centre containing the motion direction.
  const Eigen::Vector3d a = Eigen::Vector3d(0, 0, 1) - r1.z() * r1;
  std::vector<Eigen::Vector3d> P;
  std::uniform_real_distribution<double> s1(-3, 3), s2(4, 20);
  for (int i = 0; i < 50; ++i) P.push_back(s1(rng) * r1 + s2(rng) * a.normalized());
  const test::SyntheticPairs s = test::moveAndProject(P, mnt.R_VtoC, 0.5);
  ASSERT_GT(s.m_prev.size(), 20u);
  const TranslationResult r =
      estimateTranslation(s.m_prev, s.m_cur, kFocal, Eigen::Vector3d::Zero(), {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "epipolar_degenerate");
  EXPECT_TRUE(r.t_c.allFinite());
}

TEST(Translation, TooFewTracksAreRejected) {
  const std::vector<Eigen::Vector2d> a{{0, 0}, {0.1, 0.1}}, b{{0.01, 0}, {0.11, 0.1}};
  const TranslationResult r = estimateTranslation(a, b, kFocal, {0, 0, -1}, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "too_few_tracks");
}

TEST(Translation, OptionsAreChecked) {
  std::string why;
  EXPECT_TRUE(TranslationOptions{}.isValid(&why));
  TranslationOptions o;
  o.inlier_threshold_px = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("inlier_threshold_px"), std::string::npos);
}

}  // namespace
}  // namespace vcalib
