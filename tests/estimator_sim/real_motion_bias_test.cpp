// Today's estimator on real-car motion (sim "real"): per-pair t_c bias vs the body rotation, and
// the final rotation error against the calm front drive.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/calibrator.h"
#include "estimator/mounting.h"
#include "estimator/pair_measurer.h"
#include "estimator_sim/rendered_drive.h"

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/// Measurer options that let curve pairs through (the daemon's gate is separate).
MeasurerOptions curvesAllowed() {
  MeasurerOptions o;
  o.max_yaw_rate_rad_s = 0.1;  // 5.7 deg/s: every pair of the "real" drive
  return o;
}

/// Per-pair t_c errors of today's measurer against the truth, in camera coordinates.
struct PairErrors {
  std::vector<double> err_u, err_v;          ///< t_c error along camera x and y, rad
  std::vector<double> pitch_rate, yaw_rate;  ///< body rates over the pair, rad/s
  double rms_deg = 0.0;                      ///< RMS angle between measured and true t_c
};

PairErrors measurePairs(const test::RenderedDrive& d) {
  const sim::Scenario& sc = d.simulator().scenario();
  PairMeasurer measurer(sc.camera, curvesAllowed());
  PairErrors e;
  double sum2 = 0.0;
  for (size_t i = 0; i < d.pairs(); ++i) {
    const sim::FrameTruth t = d.frameTruth(i);
    const PairMeasurement m = measurer.measure(
        d.frames()[i], d.frames()[i + 1], d.motion(i, sc.can_time_offset_s), t.R_VtoC, t.height_m);
    if (m.t_c.norm() < 0.5) continue;  // the epipolar stage gave no t_c
    const sim::PairTruth p = d.truth(i);
    const Eigen::Vector3d delta = m.t_c - p.t_c_mid;
    e.err_u.push_back(delta.x());
    e.err_v.push_back(delta.y());
    e.pitch_rate.push_back(p.rate_V_rad_s.y());
    e.yaw_rate.push_back(p.rate_V_rad_s.z());
    const double angle = std::acos(std::min(1.0, m.t_c.dot(p.t_c_mid)));
    sum2 += angle * angle;
  }
  e.rms_deg = std::sqrt(sum2 / std::max<size_t>(1, e.err_u.size())) / kDeg;
  return e;
}

// GIVEN 5 s of the "real" drive (320x240; body pitch/roll like KITTI's OXTS, curves, lever arm)
// and 5 s of the calm front drive
// WHEN today's per-pair measurer (a purely translating camera: paper 003 eq. 15) measures t_c for
// every pair (curves allowed) and it is compared with the true motion direction at the pair's
// mid time (sim::PairTruth::t_c_mid)
// THEN on the real drive its vertical error follows the body pitch rate and its horizontal error
// the yaw rate (the rotation between the frames is read as translation), and its RMS error is
// several times the calm drive's. This documents today's bias: a rotation-aware per-pair
// estimator should turn it into |correlation| < 0.3 and an RMS error near the calm drive's.
TEST(RealMotionBias, PairTranslationErrorFollowsTheBodyRotation) {
  const test::RenderedDrive real(sim::scenarioByName("real", 320, 240), 90, 151);
  const test::RenderedDrive calm(sim::scenarioByName("front", 320, 240), 90, 151);
  const PairErrors r = measurePairs(real), c = measurePairs(calm);
  ASSERT_GT(r.err_u.size(), 120u);
  ASSERT_GT(c.err_u.size(), 120u);
  const double corr_pitch = correlation(r.err_v, r.pitch_rate);
  const double corr_yaw = correlation(r.err_u, r.yaw_rate);
  std::printf(
      "real: %zu pairs, t_c RMS error %.3f deg, corr(vertical error, pitch rate) %.2f, "
      "corr(horizontal error, yaw rate) %.2f; calm: %zu pairs, RMS %.3f deg\n",
      r.err_u.size(), r.rms_deg, corr_pitch, corr_yaw, c.err_u.size(), c.rms_deg);
  EXPECT_GT(std::abs(corr_pitch), 0.5);
  EXPECT_GT(std::abs(corr_yaw), 0.4);
  EXPECT_GT(r.rms_deg, 2.0 * c.rms_deg);
}

/// Final rotation error (deg) of today's calibrator fed every pair of the drive, curves allowed,
/// from an initial guess 2 deg off in every angle and 10% off in height.
double finalRotationErrorDeg(const test::RenderedDrive& d, std::string* status) {
  const sim::Scenario& sc = d.simulator().scenario();
  Mounting nominal = sc.mounting;
  nominal.angles.yaw_deg += 2.0;
  nominal.angles.pitch_deg += 2.0;
  nominal.angles.roll_deg += 2.0;
  nominal.height_m *= 1.1;
  CalibratorOptions options;
  options.measurer = curvesAllowed();
  auto cal = makeCalibrator(sc.camera, nominal, options);
  if (!cal) return NAN;
  for (size_t i = 0; i < d.pairs(); ++i)
    cal->feed(d.frames()[i], d.frames()[i + 1], d.motion(i, sc.can_time_offset_s));
  *status = toString(cal->calibration().status);
  return rotationAngleDeg(d.frameTruth(d.pairs()).R_VtoC, cal->calibration().R_VtoC);
}

// GIVEN 8 s of the "real" drive and of the calm front drive (320x240)
// WHEN today's calibrator is fed every pair (curves allowed in the measurer)
// THEN it ends near the truth on the calm drive (< 0.2 deg) but clearly further on the real one
// (the bias seen on KITTI: 0.4-0.5 deg there). Documents today's estimator; the rotation-aware
// estimator should end within the calm drive's error here too.
TEST(RealMotionBias, CalibratorEndsFurtherFromTheTruthOnRealMotion) {
  std::string real_status, calm_status;
  const double real = finalRotationErrorDeg(
      test::RenderedDrive(sim::scenarioByName("real", 320, 240), 60, 241), &real_status);
  const double calm = finalRotationErrorDeg(
      test::RenderedDrive(sim::scenarioByName("front", 320, 240), 60, 241), &calm_status);
  std::printf("final rotation error: real %.3f deg (%s), calm front %.3f deg (%s)\n", real,
              real_status.c_str(), calm, calm_status.c_str());
  EXPECT_LT(calm, 0.2);
  EXPECT_GT(real, 2.0 * calm);
  EXPECT_GT(real, 0.1);
}

}  // namespace
}  // namespace vcalib
