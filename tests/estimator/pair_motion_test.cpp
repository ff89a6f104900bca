// Exact-math tests of the rotation-aware pair motion and the road homography of a rotated pair.
#include "vcalib/estimator/pair_motion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "estimator/synthetic_scene.h"
#include "vcalib/estimator/road_rotation.h"

namespace vcalib {
namespace {

constexpr double kFocal = 500.0;
constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.1;  // s between the frames (10 Hz)

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// A rotated pair: M_cur = R (M_prev - ds r1), the camera rotating by R = Exp(omega) while it
// moves by ds along the vehicle's forward axis r1 (previous-frame coordinates).
struct RotatedPair {
  std::vector<Eigen::Vector2d> m_prev, m_cur;
  std::vector<Eigen::Vector3d> P_prev;
  bool road = false;
};

RotatedPair moveRotated(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& r1, double ds,
                        const Eigen::Vector3d& omega) {
  RotatedPair s;
  const Eigen::Matrix3d R = rotationExp(omega);
  for (const Eigen::Vector3d& M : P) {
    const Eigen::Vector3d M1 = R * (M - ds * r1);
    if (!(M.z() > 0.5) || !(M1.z() > 0.5)) continue;
    const Eigen::Vector2d a = M.head<2>() / M.z(), b = M1.head<2>() / M1.z();
    if (a.cwiseAbs().maxCoeff() > 0.8 || b.cwiseAbs().maxCoeff() > 0.8) continue;
    s.m_prev.push_back(a);
    s.m_cur.push_back(b);
    s.P_prev.push_back(M);
  }
  return s;
}

// The motion direction the estimator reports: in the mid frame, M_cur' = M_prev' + s t with
// M_prev' = R_half M_prev, M_cur' = R_half^T M_cur, so t = -R_half r1 (unit).
Eigen::Vector3d midFrameDirection(const Eigen::Vector3d& r1, const Eigen::Vector3d& omega) {
  return -(rotationExp(0.5 * omega) * r1).normalized();
}

struct Case {
  double yaw, pitch;  // base mounting
};
const Case kCases[] = {{0, 5}, {90, 30}, {-90, 30}, {180, 20}};

// A random body rotation of 0.05..0.3 deg per pair about a random axis, in camera coordinates.
Eigen::Vector3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> mag(0.05, 0.3);
  const double m = mag(rng);  // x86-64's draw order (synthetic_scene.h)
  const double z = g(rng), y = g(rng), x = g(rng);
  return Eigen::Vector3d(x, y, z).normalized() * m * kDeg;
}

// The images' rotation refined and used for the whole pair (estimator.pair_rotation_source:
// images).
PairMotionOptions refinedByTheImages() {
  PairMotionOptions o;
  o.refine_rotation = true;
  return o;
}

RotatedPair scene(std::mt19937_64& rng, const test::SyntheticMount& mnt, const Eigen::Vector3d& w) {
  std::vector<Eigen::Vector3d> P = test::randomRoadPoints(rng, mnt, 80);
  for (const auto& p : test::randomScenePoints(rng, 80)) P.push_back(p);
  return moveRotated(P, mnt.R_VtoC.col(0), 0.8, w);
}

// GIVEN noise-free tracks of a pair that rotates by 0.05-0.3 deg, for every mounting, and a prior
//   that knows only the yaw about the vehicle's up axis
// WHEN the pair motion is estimated
// THEN without a prior weight the rotation and the mid-frame motion direction are recovered to
//   1e-6 deg; with the default priors (a zero-mean prior on pitch and roll) to 0.03 deg; the
//   pure-translation model (Miksch et al. 2010) misses the direction by far more
TEST(PairMotion, NoiseFreeRecoversRotationAndDirectionForEveryMounting) {
  std::mt19937_64 rng(11);
  for (const Case& c : kCases) {
    for (int trial = 0; trial < 5; ++trial) {
      const test::SyntheticMount mnt = test::randomMount(rng, c.yaw, c.pitch);
      const Eigen::Vector3d w = randomRotation(rng);
      const RotatedPair s = scene(rng, mnt, w);
      const Eigen::Vector3d up = mnt.R_VtoC.col(2);
      const Eigen::Vector3d prior = up.dot(w) * up;  // the CAN yaw: the up component only
      const Eigen::Vector3d truth = midFrameDirection(mnt.R_VtoC.col(0), w);
      PairMotionOptions free = refinedByTheImages();
      free.prior_yaw_rate_sigma_rad_s = free.prior_tilt_rate_sigma_rad_s = 1e6;
      for (const PairMotionOptions& o : {free, refinedByTheImages()}) {
        // The default priors pull rotations of up to 3 deg/s (0.3 deg at 10 Hz) by up to ~0.015
        // deg.
        const double tol_deg = o.prior_tilt_rate_sigma_rad_s > 1 ? 1e-6 : 0.03;
        const PairMotionResult r =
            estimatePairMotion(s.m_prev, s.m_cur, kFocal, prior, up, kDt, -mnt.R_VtoC.col(0), o);
        ASSERT_TRUE(r.ok) << r.rejection;
        EXPECT_LT((r.omega_c - w).norm() / kDeg, tol_deg) << "base yaw " << c.yaw;
        EXPECT_LT(angleDeg(r.translation.t_c, truth), tol_deg) << "base yaw " << c.yaw;
        EXPECT_EQ(r.translation.inliers, static_cast<int>(s.m_prev.size()));
      }

      PairMotionOptions pure;
      pure.estimate_rotation = false;
      const PairMotionResult p =
          estimatePairMotion(s.m_prev, s.m_cur, kFocal, prior, up, kDt, -mnt.R_VtoC.col(0), pure);
      if (p.ok) {
        EXPECT_GT(angleDeg(p.translation.t_c, truth), 0.05) << "base yaw " << c.yaw;
      }
    }
  }
}

// GIVEN noise-free tracks of front-camera pairs that turn by 0.2 deg about the vehicle's up axis
//   (the prior knows it), once without and once with 0.1 deg of pitch on top
// WHEN estimated with refine_rotation off (the vehicle's yaw rate alone derotates the pair)
// THEN the pair is derotated by the prior's rotation exactly, and the images' rotation is still
//   measured (within 0.03 deg); without pitch the mid-frame direction is exact (1e-6 deg), with
//   it the unmodelled pitch moves the direction by more than 0.05 deg, which the refined
//   rotation recovers to 0.03 deg; the road stage's derotation is the measured tilt with the
//   prior's yaw, and its direction within 0.03 deg as well
TEST(PairMotion, WithoutRefinementThePriorAloneDerotates) {
  std::mt19937_64 rng(13);
  PairMotionOptions prior_only;
  prior_only.refine_rotation = false;
  for (int trial = 0; trial < 5; ++trial) {
    const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
    const Eigen::Vector3d up = mnt.R_VtoC.col(2);
    const Eigen::Vector3d yaw = 0.2 * kDeg * up;
    for (const double pitch_deg : {0.0, 0.1}) {
      const Eigen::Vector3d w = yaw + pitch_deg * kDeg * mnt.R_VtoC.col(1);
      const RotatedPair s = scene(rng, mnt, w);
      const Eigen::Vector3d truth = midFrameDirection(mnt.R_VtoC.col(0), w);
      const PairMotionResult p = estimatePairMotion(s.m_prev, s.m_cur, kFocal, yaw, up, kDt,
                                                    -mnt.R_VtoC.col(0), prior_only);
      ASSERT_TRUE(p.ok) << p.rejection;
      EXPECT_EQ(p.omega_c, yaw);
      ASSERT_TRUE(p.omega_seen_c.has_value());  // measured beside, as the refinement gives it
      EXPECT_LT((*p.omega_seen_c - w).norm() / kDeg, 0.03);
      const Eigen::Vector3d road_w = rotationLog(p.road_R_half * p.road_R_half);
      EXPECT_LT((road_w - w).norm() / kDeg, 0.03);
      EXPECT_LT(std::abs(up.dot(road_w - yaw)) / kDeg, 1e-9);  // the yaw is the prior's
      EXPECT_LT(angleDeg(p.road_t_c, truth), 0.03);
      if (pitch_deg == 0.0) {
        EXPECT_LT(angleDeg(p.translation.t_c, truth), 1e-6);
        continue;
      }
      EXPECT_GT(angleDeg(p.translation.t_c, truth), 0.05);
      const PairMotionResult r = estimatePairMotion(s.m_prev, s.m_cur, kFocal, yaw, up, kDt,
                                                    -mnt.R_VtoC.col(0), refinedByTheImages());
      ASSERT_TRUE(r.ok) << r.rejection;
      EXPECT_LT(angleDeg(r.translation.t_c, truth), 0.03);
    }
  }
}

// GIVEN noise-free tracks of front-camera pairs turning by 0.3 deg about the up axis, and a prior
//   of 0.2 deg (a yaw rate stamped late in a curve that tightens)
// WHEN estimated with the default options
// THEN the rotation of the tracks alone is the true one (1e-6 deg), free of the prior, while the
//   rotation measured under the prior is pulled toward it by more than 0.001 deg (the time offset
//   measured from it would follow the CAN's timing)
TEST(PairMotion, TheTracksAloneRotationIgnoresTheCanPrior) {
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 5; ++trial) {
    const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
    const Eigen::Vector3d up = mnt.R_VtoC.col(2);
    const Eigen::Vector3d w = 0.3 * kDeg * up, prior = 0.2 * kDeg * up;
    const RotatedPair s = scene(rng, mnt, w);
    const PairMotionResult p = estimatePairMotion(s.m_prev, s.m_cur, kFocal, prior, up, kDt,
                                                  -mnt.R_VtoC.col(0), PairMotionOptions{});
    ASSERT_TRUE(p.ok) << p.rejection;
    ASSERT_TRUE(p.omega_seen_c && p.omega_tracks_c);
    EXPECT_LT((*p.omega_tracks_c - w).norm() / kDeg, 1e-6);
    EXPECT_GT(up.dot(w - *p.omega_seen_c) / kDeg, 1e-3);
  }
}

// GIVEN 0.3 px track noise and 25% gross mismatches on front cameras pitching by 0.1 deg
// WHEN estimated from a yaw-only prior, and with the pure-translation model
// THEN every mismatch more than 3 px off its true epipolar line is an outlier; the median
//   rotation error is below a fifth of the rotation, and the median direction error below half
//   that of the pure-translation model, which the unmodelled pitch biases
TEST(PairMotion, NoisyTracksWithOutliers) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> noise(0, 0.3 / kFocal);
  std::uniform_real_distribution<double> jump(-0.05, 0.05);
  std::vector<double> err_w, err_t, err_pure;
  PairMotionOptions pure;
  pure.estimate_rotation = false;
  for (int trial = 0; trial < 21; ++trial) {
    const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
    const Eigen::Vector3d w = 0.1 * kDeg * mnt.R_VtoC.col(1);  // about the lateral axis
    RotatedPair s = scene(rng, mnt, w);
    std::vector<bool> bad(s.m_cur.size(), false);
    for (size_t i = 0; i < s.m_cur.size(); ++i) {
      const double ny = noise(rng), nx = noise(rng);  // x86-64's draw order (synthetic_scene.h)
      s.m_cur[i] += Eigen::Vector2d(nx, ny);
      if (i % 4 == 0) {
        const double jy = jump(rng), jx = jump(rng);
        s.m_cur[i] += Eigen::Vector2d(jx + 0.02, jy - 0.02);
        bad[i] = true;
      }
    }
    const Eigen::Vector3d up = mnt.R_VtoC.col(2), hint = -mnt.R_VtoC.col(0);
    const Eigen::Vector3d truth = midFrameDirection(mnt.R_VtoC.col(0), w);
    const PairMotionResult r = estimatePairMotion(
        s.m_prev, s.m_cur, kFocal, Eigen::Vector3d::Zero(), up, kDt, hint, refinedByTheImages());
    ASSERT_TRUE(r.ok) << r.rejection;
    const Eigen::Matrix3d R = rotationExp(w);
    const Eigen::Vector3d t = -(R * mnt.R_VtoC.col(0));
    for (size_t i = 0; i < bad.size(); ++i) {
      if (bad[i] && epipolarSampsonError(R, t, s.m_prev[i], s.m_cur[i]) * kFocal > 3.0) {
        EXPECT_FALSE(r.translation.inlier[i]) << "trial " << trial << " track " << i;
      }
    }
    err_w.push_back((r.omega_c - w).norm() / kDeg);
    err_t.push_back(angleDeg(r.translation.t_c, truth));
    const PairMotionResult p =
        estimatePairMotion(s.m_prev, s.m_cur, kFocal, Eigen::Vector3d::Zero(), up, kDt, hint, pure);
    ASSERT_TRUE(p.ok) << p.rejection;
    err_pure.push_back(angleDeg(p.translation.t_c, truth));
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  EXPECT_LT(median(err_w), 0.02);
  EXPECT_LT(median(err_t), 0.5 * median(err_pure));
  std::printf("median errors: rotation %.4f deg, direction %.3f deg (pure translation %.3f deg)\n",
              median(err_w), median(err_t), median(err_pure));
}

// GIVEN a rotation beyond max_rotation_rad (a sharp turn) WHEN estimated THEN rejected by name
TEST(PairMotion, LargeRotationIsRejected) {
  std::mt19937_64 rng(13);
  const test::SyntheticMount mnt = test::randomMount(rng, 0, 5);
  const Eigen::Vector3d up = mnt.R_VtoC.col(2);
  const Eigen::Vector3d w = 5.0 * kDeg * up;
  const RotatedPair s = scene(rng, mnt, w);
  const PairMotionResult r = estimatePairMotion(s.m_prev, s.m_cur, kFocal, w, up, kDt,
                                                -mnt.R_VtoC.col(0), PairMotionOptions{});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "rotation_too_large");
}

// GIVEN road points of a rotated pair
// WHEN mapped by the road homography H = R_half (I + theta r1 r3^T) R_half (mid-frame r1, r3,
//   docs/estimator.md) and, derotated into the mid frame, given to the road-rotation stage
// THEN H maps every previous point onto its current point (1e-12), and the stage recovers the
//   mid-frame R_e and theta = ds / h to 1e-9
TEST(PairMotion, RoadHomographyOfARotatedPair) {
  std::mt19937_64 rng(14);
  for (const Case& c : kCases) {
    const test::SyntheticMount mnt = test::randomMount(rng, c.yaw, c.pitch);
    const Eigen::Vector3d w = randomRotation(rng);
    const double ds = 0.8;
    const RotatedPair s =
        moveRotated(test::randomRoadPoints(rng, mnt, 60), mnt.R_VtoC.col(0), ds, w);
    ASSERT_GT(s.m_prev.size(), 20u);
    const Eigen::Matrix3d R_half = rotationExp(0.5 * w);
    const Eigen::Vector3d r1m = R_half * mnt.R_VtoC.col(0), r3m = R_half * mnt.R_VtoC.col(2);
    const double theta = ds / mnt.height_m;
    const Eigen::Matrix3d H =
        R_half * (Eigen::Matrix3d::Identity() + theta * r1m * r3m.transpose()) * R_half;
    std::vector<Eigen::Vector3d> ray0, ray1;
    for (size_t i = 0; i < s.m_prev.size(); ++i) {
      const Eigen::Vector3d x0(s.m_prev[i].x(), s.m_prev[i].y(), 1),
          x1(s.m_cur[i].x(), s.m_cur[i].y(), 1);
      const Eigen::Vector3d Hx = H * x0;
      EXPECT_LT((Hx.head<2>() / Hx.z() - s.m_cur[i]).norm(), 1e-12);
      ray0.push_back(R_half * x0);
      ray1.push_back(R_half.transpose() * x1);
    }
    const RoadRotationResult rr =
        estimateRoadRotation(-r1m, -r3m, ray0, ray1, kFocal, RoadRotationOptions{});
    ASSERT_TRUE(rr.ok) << rr.rejection;
    EXPECT_LT((rr.R_VtoC.col(0) - r1m).norm(), 1e-9);
    EXPECT_LT((rr.R_VtoC.col(2) - r3m).norm(), 1e-9);
    EXPECT_NEAR(rr.theta, theta, 1e-9);
  }
}

}  // namespace
}  // namespace vcalib
