// Real-car motion (sim "real"): the pure-translation pair model (Miksch et al. 2010) is biased by
// the body rotation, the rotation-aware one is not; per pair and at the end of a drive.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "estimator_sim/rendered_drive.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/pair_measurer.h"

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

/// Measurer options that let curve pairs through (the daemon's gate is separate), with the pair
/// rotation estimated (today's estimator) or not (Miksch et al.'s (2010) pure-translation model);
/// `refine` false: derotated by the CAN yaw rate alone (estimator.pair_rotation_source: vehicle).
MeasurerOptions curvesAllowed(bool pair_rotation, bool refine = true) {
  MeasurerOptions o;
  o.max_yaw_rate_rad_s = 0.1;  // 5.7 deg/s: every pair of the "real" drive
  o.motion.estimate_rotation = pair_rotation;
  o.motion.refine_rotation = refine;
  return o;
}

/// Per-pair t_c errors of the measurer against the truth, in camera coordinates.
struct PairErrors {
  std::vector<double> err_u, err_v;          ///< t_c error along camera x and y, rad
  std::vector<double> pitch_rate, yaw_rate;  ///< body rates over the pair, rad/s
  double rms_deg = 0.0;                      ///< RMS angle between measured and true t_c
};

PairErrors measurePairs(const test::RenderedDrive& d, bool pair_rotation) {
  const sim::Scenario& sc = d.simulator().scenario();
  PairMeasurer measurer(sc.camera, curvesAllowed(pair_rotation));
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
// WHEN the per-pair measurer measures t_c for every pair (curves allowed), with Miksch et al.'s
// (2010) purely translating camera (eq. 15) and with the pair rotation estimated, and it is
// compared with the true motion direction at the pair's mid time (sim::PairTruth::t_c_mid) THEN the
// pure-translation model's horizontal error follows the yaw rate and its vertical error the body
// pitch rate (the rotation between the frames is read as translation; measured correlations 0.57
// and -0.22: the yaw part dominates on the winding road), its RMS error several times the calm
// drive's; the rotation-aware model's errors do not follow the rates
// (|correlation| < 0.3) and its RMS error is below the pure-translation model's (measured 1.03
// against 1.18 deg; what remains is noise that the filter averages, not a bias)
TEST(RealMotionBias, PairTranslationErrorFollowsTheBodyRotationUnlessEstimated) {
  const test::RenderedDrive real(sim::scenarioByName("real", 320, 240), 90, 151);
  const test::RenderedDrive calm(sim::scenarioByName("front", 320, 240), 90, 151);
  double pure_rms_deg = 0.0;
  for (const bool pair_rotation : {false, true}) {
    SCOPED_TRACE(pair_rotation ? "rotation-aware" : "pure translation");
    const PairErrors r = measurePairs(real, pair_rotation), c = measurePairs(calm, pair_rotation);
    ASSERT_GT(r.err_u.size(), 120u);
    ASSERT_GT(c.err_u.size(), 120u);
    const double corr_pitch = correlation(r.err_v, r.pitch_rate);
    const double corr_yaw = correlation(r.err_u, r.yaw_rate);
    std::printf(
        "%s: real: %zu pairs, t_c RMS error %.3f deg, corr(vertical error, pitch rate) %.2f, "
        "corr(horizontal error, yaw rate) %.2f; calm: %zu pairs, RMS %.3f deg\n",
        pair_rotation ? "rotation-aware" : "pure translation", r.err_u.size(), r.rms_deg,
        corr_pitch, corr_yaw, c.err_u.size(), c.rms_deg);
    if (!pair_rotation) {
      EXPECT_GT(std::abs(corr_pitch), 0.15);
      EXPECT_GT(std::abs(corr_yaw), 0.4);
      EXPECT_GT(r.rms_deg, 2.0 * c.rms_deg);
      pure_rms_deg = r.rms_deg;
    } else {
      EXPECT_LT(std::abs(corr_pitch), 0.3);
      EXPECT_LT(std::abs(corr_yaw), 0.3);
      EXPECT_LT(r.rms_deg, pure_rms_deg);
    }
  }
}

/// Final rotation error (deg) of the calibrator fed every pair of the drive, curves allowed,
/// from an initial guess 2 deg off in every angle and 10% off in height.
double finalRotationErrorDeg(const test::RenderedDrive& d, bool pair_rotation, bool refine,
                             std::string* status) {
  const sim::Scenario& sc = d.simulator().scenario();
  Mounting nominal = sc.mounting;
  nominal.angles.yaw_deg += 2.0;
  nominal.angles.pitch_deg += 2.0;
  nominal.angles.roll_deg += 2.0;
  nominal.height_m *= 1.1;
  CalibratorOptions options;
  options.measurer = curvesAllowed(pair_rotation, refine);
  auto cal = makeCalibrator(sc.camera, nominal, options);
  if (!cal) return NAN;
  for (size_t i = 0; i < d.pairs(); ++i)
    cal->feed(d.frames()[i], d.frames()[i + 1], d.motion(i, sc.can_time_offset_s));
  *status = toString(cal->calibration().status);
  return rotationAngleDeg(d.frameTruth(d.pairs()).R_VtoC, cal->calibration().R_VtoC);
}

// GIVEN 8 s of the "real" drive and of the calm front drive (320x240)
// WHEN the calibrator is fed every pair (curves allowed in the measurer), with the pure-translation
// pair model, with the rotation-aware one, and with the pair derotated by the CAN yaw rate alone
// THEN all end near the truth on the calm drive (< 0.2 deg); on the real drive the
// pure-translation model ends clearly further (the bias seen on KITTI: 0.4-0.5 deg there), the
// two others within the calm drive's bound (measured 0.196 and 0.178 deg; calm 0.063, 0.088):
// on this simulator the yaw is what the pure-translation model misses, the body pitch and roll
// average out
TEST(RealMotionBias, CalibratorIsBiasedOnRealMotionUnlessThePairRotationIsEstimated) {
  const test::RenderedDrive real_drive(sim::scenarioByName("real", 320, 240), 60, 241);
  const test::RenderedDrive calm_drive(sim::scenarioByName("front", 320, 240), 60, 241);
  const struct {
    const char* name;
    bool pair_rotation, refine;
  } models[] = {{"pure translation", false, true},
                {"rotation-aware", true, true},
                {"derotated by the CAN yaw", true, false}};
  for (const auto& model : models) {
    SCOPED_TRACE(model.name);
    std::string real_status, calm_status;
    const double real =
        finalRotationErrorDeg(real_drive, model.pair_rotation, model.refine, &real_status);
    const double calm =
        finalRotationErrorDeg(calm_drive, model.pair_rotation, model.refine, &calm_status);
    std::printf("%s: final rotation error: real %.3f deg (%s), calm front %.3f deg (%s)\n",
                model.name, real, real_status.c_str(), calm, calm_status.c_str());
    EXPECT_LT(calm, 0.2);
    if (!model.pair_rotation) {
      EXPECT_GT(real, 2.0 * calm);
      EXPECT_GT(real, 0.1);
    } else {
      EXPECT_LT(real, 0.2);
    }
  }
}

}  // namespace
}  // namespace vcalib
