// IekfFilter on exact and noisy synthetic feature-level pairs: convergence, honest 95% bounds,
// robustness to outlier pairs and features, bad input, and restore.
#include "vcalib/estimator/iekf_filter.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "vcalib/estimator/calibrator_core.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d expSo3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

// A drive of feature-level pairs: a front camera whose momentary mounting is the true one turned
// by a body nuisance (first-order Gauss-Markov, sigma per axis, time constant tau), plus heave.
struct SyntheticDrive {
  MountingAngles nominal{0.0, 5.0, 0.0};
  double nominal_height_m = 1.4;
  MountingAngles truth{1.0, 6.2, -0.7};
  double height_m = 1.3;
  double body_sigma_deg = 0.0;
  double heave_sigma_frac = 0.0;
  double tau_s = 0.3;
  double pixel_sigma_px = 0.0;
  double dt_s = 0.1;
  double distance_m = 1.0;
  double focal_px = 700.0;

  std::mt19937_64 rng{1};
  Eigen::Vector3d nu = Eigen::Vector3d::Zero();
  double heave = 0.0;
  int64_t t_ns = 0;

  Eigen::Matrix3d R_nominal() const { return rotationFromMounting(nominal); }
  Eigen::Vector3d psiTrue() const {
    return rotationCorrection(R_nominal(), rotationFromMounting(truth), nominal.yaw_deg);
  }

  // One pair's features and its pair-level values (psi of the momentary frame, noisy).
  IekfPair next(PairFeatures* pf) {
    std::normal_distribution<double> g(0.0, 1.0);
    const double rho = std::exp(-dt_s / tau_s), q = std::sqrt(1.0 - rho * rho);
    for (int k = 0; k < 3; ++k) nu(k) = rho * nu(k) + q * body_sigma_deg * kDeg * g(rng);
    heave = rho * heave + q * heave_sigma_frac * g(rng);
    t_ns += static_cast<int64_t>(dt_s * 1e9);
    const Eigen::Matrix3d R = rotationFromMounting(truth) * expSo3(nu);  // momentary R_VtoC
    const double h = height_m * (1.0 + heave);
    const Eigen::Vector3d f = R.col(0), up = R.col(2);
    *pf = PairFeatures{};
    pf->focal_px = focal_px;
    pf->speed_known = true;
    pf->distance_m = distance_m;
    pf->theta = distance_m / h;
    pf->track_rms_px = pixel_sigma_px;
    pf->road_rms_px = pixel_sigma_px;
    const double sm = pixel_sigma_px / focal_px;
    std::uniform_real_distribution<double> uv(-0.6, 0.6), depth(4.0, 40.0);
    for (int i = 0; i < 150; ++i) {
      const double z = depth(rng);
      const double y = uv(rng);  // x86-64's draw order (synthetic_scene.h)
      const double x = uv(rng);
      const Eigen::Vector3d X(x * z, y * z - 2.0, z);
      const Eigen::Vector3d X1 = X - distance_m * f;
      if (X1.z() < 1.0) continue;
      const double ey0 = g(rng), ex0 = g(rng), ey1 = g(rng), ex1 = g(rng);
      pf->track_prev.push_back(X.head<2>() / X.z() + sm * Eigen::Vector2d(ex0, ey0));
      pf->track_cur.push_back(X1.head<2>() / X1.z() + sm * Eigen::Vector2d(ex1, ey1));
    }
    // Virtual camera: x along the nominal forward axis, looking down at the road.
    const Eigen::Matrix3d Rn = rotationFromMounting(nominal);
    const Eigen::Vector3d vx = Rn.col(0);
    const Eigen::Vector3d vz = (-Rn.col(2) - (-Rn.col(2)).dot(vx) * vx).normalized();
    pf->virt.R_T << vx, vz.cross(vx), vz;
    pf->virt.f = 300.0;
    pf->virt.cu = 0.0;
    pf->virt.cv = 0.0;
    std::uniform_real_distribution<double> px(-150.0, 150.0), py(-100.0, 100.0);
    for (int i = 0; i < 120; ++i) {
      const double x = px(rng), y = py(rng);
      const Eigen::Vector3d ray = pf->virt.ray(x, y);
      const double down = -up.dot(ray);
      if (down < 1e-3) continue;
      const Eigen::Vector3d X = ray * (h / down);
      const Eigen::Vector3d w = pf->virt.R_T.transpose() * (X - distance_m * f);
      const double x1 = pf->virt.f * w.x() / w.z() + pf->virt.cu;
      pf->road.push_back({x, y, x1 - x + pixel_sigma_px * g(rng)});
    }
    IekfPair p;
    p.t_ns = t_ns;
    const double wz = g(rng), wy = g(rng), wx = g(rng);  // x86-64's draw order (synthetic_scene.h)
    p.psi = rotationCorrection(R_nominal(), R, nominal.yaw_deg) +
            0.05 * kDeg * Eigen::Vector3d(wx, wy, wz);
    p.height_m = h * (1.0 + 0.005 * g(rng));
    p.features = pf;
    return p;
  }
};

IekfFilter makeFilter(const SyntheticDrive& d, IekfOptions o = {}) {
  return IekfFilter(o, d.R_nominal(), d.nominal.yaw_deg, d.nominal_height_m);
}

TEST(IekfFilter, ExactFeaturesConvergeToTheMounting) {
  SyntheticDrive d;  // no body motion, no pixel noise: the features are exact
  IekfFilter f = makeFilter(d);
  PairFeatures pf;
  int accepted = 0;
  for (int i = 0; i < 40; ++i) {
    const IekfFilter::Result r = f.update(d.next(&pf));
    if (r.verdict == IekfFilter::Verdict::kAccepted) ++accepted;
    EXPECT_NE(r.verdict, IekfFilter::Verdict::kRejected) << "pair " << i << ": " << r.reason;
  }
  ASSERT_TRUE(f.initialized());
  EXPECT_GE(accepted, 30);
  // The pair-level values carry 0.05 deg of noise; the exact features must win over them.
  EXPECT_LT((f.psi() - d.psiTrue()).norm() / kDeg, 0.005);
  EXPECT_NEAR(f.heightM(), d.height_m, 0.001 * d.height_m);
  EXPECT_TRUE(f.heightKnown());
  const Eigen::Matrix4d P = f.covariance();
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix4d>(P).info(), Eigen::Success);
}

// Over many noisy drives, the truth lies within the filter's 95% bound in about 95% of them:
// the uncertainty is neither too small (overconfident) nor far too large.
TEST(IekfFilter, NinetyFivePercentBoundCoversTheTruthOnNoisyDrives) {
  int inside[4] = {0, 0, 0, 0};
  double nees_sum = 0.0;
  const int seeds = 40;
  for (int seed = 0; seed < seeds; ++seed) {
    SyntheticDrive d;
    d.rng.seed(static_cast<uint64_t>(seed) + 100);
    d.body_sigma_deg = 0.15;  // the filter starts at its 0.02 deg floor: it must learn this
    d.heave_sigma_frac = 0.005;
    d.pixel_sigma_px = 0.5;
    IekfFilter f = makeFilter(d);
    PairFeatures pf;
    for (int i = 0; i < 300; ++i) f.update(d.next(&pf));
    ASSERT_TRUE(f.initialized());
    Eigen::Vector4d err;
    err << f.psi() - d.psiTrue(), f.heightM() - d.height_m;
    const Eigen::Matrix4d P = f.covariance();
    for (int k = 0; k < 4; ++k)
      if (std::abs(err(k)) <= 1.96 * std::sqrt(P(k, k))) ++inside[k];
    nees_sum += err.dot(P.ldlt().solve(err));
  }
  for (int k = 0; k < 4; ++k) EXPECT_GE(inside[k], static_cast<int>(0.85 * seeds)) << "axis " << k;
  // NEES of a 4-dof Gaussian averages 4; a consistent filter stays within a factor ~1.6 (below:
  // too conservative, above: overconfident).
  const double nees = nees_sum / seeds;
  EXPECT_GT(nees, 4.0 / 1.6);
  EXPECT_LT(nees, 4.0 * 1.6);
}

TEST(IekfFilter, AnOutlierPairIsRejectedWholeAndOutlierFeaturesAreGated) {
  SyntheticDrive d;
  d.body_sigma_deg = 0.05;
  d.pixel_sigma_px = 0.3;
  IekfFilter f = makeFilter(d);
  PairFeatures pf;
  for (int i = 0; i < 60; ++i) f.update(d.next(&pf));
  const Eigen::Vector3d before = f.psi();
  // A pair seen from a mounting 3 deg off (e.g. a moving truck filling the view).
  const MountingAngles keep = d.truth;
  d.truth.pitch_deg += 3.0;
  IekfPair bad = d.next(&pf);
  d.truth = keep;
  const IekfFilter::Result r = f.update(bad);
  EXPECT_EQ(r.verdict, IekfFilter::Verdict::kRejected);
  EXPECT_EQ(r.reason, "filter_innovation_gate");
  EXPECT_LT((f.psi() - before).norm() / kDeg, 1e-9);
  // A good pair with a few wild tracks: the tracks are gated, the pair is used.
  IekfPair good = d.next(&pf);
  for (int i = 0; i < 5; ++i) pf.track_cur[static_cast<size_t>(i)] += Eigen::Vector2d(0.05, 0.0);
  const IekfFilter::Result g = f.update(good);
  EXPECT_EQ(g.verdict, IekfFilter::Verdict::kAccepted) << g.reason;
  EXPECT_GE(g.features_gated, 5);
  EXPECT_LT((f.psi() - d.psiTrue()).norm() / kDeg, 0.05);
}

TEST(IekfFilter, NonFiniteInputNeverReachesTheState) {
  SyntheticDrive d;
  d.pixel_sigma_px = 0.3;
  IekfFilter f = makeFilter(d);
  PairFeatures pf;
  for (int i = 0; i < 20; ++i) f.update(d.next(&pf));
  const Eigen::Vector3d before = f.psi();
  IekfPair p = d.next(&pf);
  p.psi(1) = std::nan("");
  EXPECT_EQ(f.update(p).reason, "invalid_measurement");
  p = d.next(&pf);
  for (auto& m : pf.track_prev) m.x() = std::nan("");
  for (auto& m : pf.road) m.d = INFINITY;
  const IekfFilter::Result r = f.update(p);
  EXPECT_NE(r.verdict, IekfFilter::Verdict::kAccepted);
  EXPECT_EQ(r.reason, "filter_too_few_features");
  EXPECT_TRUE(f.psi().allFinite());
  EXPECT_TRUE(f.covariance().allFinite());
  EXPECT_LT((f.psi() - before).norm(), 1e-3);
}

TEST(IekfFilter, RestoreRefusesABrokenCovarianceAndKeepsAGoodOne) {
  SyntheticDrive d;
  IekfFilter f = makeFilter(d);
  std::string why;
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity() * 1e-6;
  P(0, 0) = -1e-6;
  EXPECT_FALSE(f.restore(Eigen::Vector3d::Zero(), 1.4, P, true, &why));
  EXPECT_NE(why.find("positive definite"), std::string::npos) << why;
  P(0, 0) = std::nan("");
  EXPECT_FALSE(f.restore(Eigen::Vector3d::Zero(), 1.4, P, true, &why));
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
  P = Eigen::Matrix4d::Identity() * 1e-6;
  P(0, 1) = 5e-7;  // not symmetric
  EXPECT_FALSE(f.restore(Eigen::Vector3d::Zero(), 1.4, P, true, &why));
  EXPECT_FALSE(f.initialized());
  P(1, 0) = 5e-7;
  ASSERT_TRUE(f.restore(Eigen::Vector3d(0.01, 0.0, 0.0), 1.35, P, true, &why)) << why;
  EXPECT_TRUE(f.initialized());
  EXPECT_DOUBLE_EQ(f.heightM(), 1.35);
  EXPECT_TRUE(f.covariance().isApprox(P));
}

}  // namespace
}  // namespace vcalib
