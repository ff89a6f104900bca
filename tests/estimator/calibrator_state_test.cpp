// Tests of the calibrator state machine (CalibratorCore) on synthetic measurement streams.
#include "estimator/measurement_stream.h"
#include "vcalib/estimator/calibrator_core.h"
#include "vcalib/estimator/opencv_baseline.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int64_t kFrameNs = 33'333'333;  // 30 fps

Mounting frontNominal() {
  Mounting m;
  m.angles = {0.0, 5.0, 0.0};
  m.height_m = 1.4;
  return m;
}

TEST(CalibratorOptions, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(validateCalibratorTunables(CalibratorOptions{}, &why)) << why;
  CalibratorOptions o;
  o.invalid_hysteresis_deg = o.max_rotation_from_nominal_deg + 1;
  EXPECT_FALSE(validateCalibratorTunables(o, &why));
  EXPECT_NE(why.find("invalid_hysteresis_deg"), std::string::npos);
  o = {};
  o.filter_accept_fraction = 0.0;
  EXPECT_FALSE(validateCalibratorTunables(o, &why));
  EXPECT_NE(why.find("accept_fraction"), std::string::npos);
  o = {};
  o.drift_window_s = 0.0;
  EXPECT_FALSE(validateCalibratorTunables(o, &why));
  EXPECT_NE(why.find("drift_window_s"), std::string::npos);
  o = {};
  o.min_measurements = 0;
  EXPECT_FALSE(validateCalibratorTunables(o, &why));
  o = {};
  o.roll_gradient_deg_per_m_s2 = std::nan("");
  EXPECT_FALSE(validateCalibratorTunables(o, &why));
  EXPECT_NE(why.find("roll_gradient_deg_per_m_s2"), std::string::npos);
}

// The correction parameterisation: z is a yaw change and y a pitch change for every mounting.
TEST(RotationCorrection, ComponentsAreYawAndPitchChangesAndRoundTrip) {
  for (const MountingAngles a : {MountingAngles{0, 5, 0}, MountingAngles{90, 30, 2},
                                 MountingAngles{180, 20, -1}, MountingAngles{-90, 25, 0}}) {
    const Eigen::Matrix3d R0 = rotationFromMounting(a);
    const Eigen::Matrix3d Ry = rotationFromMounting({a.yaw_deg + 1.5, a.pitch_deg, a.roll_deg});
    const Eigen::Matrix3d Rp = rotationFromMounting({a.yaw_deg, a.pitch_deg - 0.7, a.roll_deg});
    const Eigen::Vector3d py = rotationCorrection(R0, Ry, a.yaw_deg);
    const Eigen::Vector3d pp = rotationCorrection(R0, Rp, a.yaw_deg);
    EXPECT_TRUE(py.isApprox(Eigen::Vector3d(0, 0, 1.5 * kDeg), 1e-9)) << py.transpose();
    EXPECT_TRUE(pp.isApprox(Eigen::Vector3d(0, -0.7 * kDeg, 0), 1e-9)) << pp.transpose();
    const Eigen::Vector3d psi(0.01, -0.02, 0.03);
    const Eigen::Matrix3d R = applyRotationCorrection(R0, psi, a.yaw_deg);
    EXPECT_TRUE(rotationCorrection(R0, R, a.yaw_deg).isApprox(psi, 1e-12));
    EXPECT_NEAR(rotationAngleDeg(R0, R), psi.norm() / kDeg, 1e-9);
  }
}

// GIVEN no measurements WHEN only rejected pairs arrive THEN the status stays uncalibrated, the
// estimate is the nominal, no height is claimed and every reason is counted.
TEST(CalibratorCore, NoMeasurementsStaysUncalibratedAndCountsReasons) {
  CalibratorCore core(frontNominal(), CalibratorOptions{});
  EXPECT_EQ(core.calibration().status, CalibrationStatus::kUncalibrated);
  PairMeasurement bad;
  bad.rejection = "too_few_tracks";
  for (int i = 0; i < 5; ++i) core.update(i * kFrameNs, bad);
  bad.rejection = "no_motion";
  core.update(6 * kFrameNs, bad);
  core.reject(7 * kFrameNs, "turning");
  const Calibration& c = core.calibration();
  EXPECT_EQ(c.status, CalibrationStatus::kUncalibrated);
  EXPECT_EQ(c.progress_pct, 0.0);
  EXPECT_FALSE(c.height_m.has_value());
  EXPECT_EQ(c.measurements, 0);
  EXPECT_EQ(c.frame_pairs_fed, 7);
  EXPECT_EQ(c.rejections.at("too_few_tracks"), 5);
  EXPECT_EQ(c.rejections.at("no_motion"), 1);
  EXPECT_EQ(c.rejections.at("turning"), 1);
  EXPECT_NEAR(rotationAngleDeg(c.R_VtoC, rotationFromMounting(frontNominal().angles)), 0.0, 1e-12);
  EXPECT_EQ(core.heightPrior(), frontNominal().height_m);
}

// GIVEN a broken measurement (non-finite or not a rotation) WHEN fed THEN it is counted as
// invalid and the output never holds a NaN.
TEST(CalibratorCore, NonFiniteMeasurementIsRejectedNeverNaN) {
  CalibratorCore core(frontNominal(), CalibratorOptions{});
  PairMeasurement m;
  m.ok = true;
  m.R_VtoC(0, 0) = std::nan("");
  core.update(0, m);
  m.R_VtoC = 2.0 * Eigen::Matrix3d::Identity();
  core.update(kFrameNs, m);
  const Calibration& c = core.calibration();
  EXPECT_EQ(c.rejections.at("invalid_measurement"), 2);
  EXPECT_TRUE(c.R_VtoC.allFinite());
  EXPECT_EQ(c.status, CalibrationStatus::kUncalibrated);
}

struct ConvergenceCase {
  double outlier_fraction;
};
class CalibratorConvergence : public ::testing::TestWithParam<ConvergenceCase> {};

// GIVEN the truth 2 deg off the nominal in yaw, pitch and roll and 10% off in height, 0.3 deg
// noise and up to 40% gross outliers WHEN 20 s of measurements at 30 Hz arrive THEN the calibrator
// goes uncalibrated -> calibrating -> calibrated with monotonic progress, and ends within 0.08 deg
// and 1% of the truth with a spread that reflects the noise. (Without outliers the 50% window is
// +-0.67 sigma, the accepted spread 0.38 sigma and the restoring force of a window centred on the
// estimate 14% of the offset, so a gain-0.01 average has a standard deviation of
// sqrt(0.01 / (2 * 0.14)) * 0.38 * 0.3 = 0.02 deg per axis, 0.04 deg as an angle: 0.08 is 2x.)
TEST_P(CalibratorConvergence, ConvergesFromTwoDegreesOff) {
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_true = rotationFromMounting({2.0, 7.0, -2.0});
  const double h_true = nominal.height_m * 1.1;
  CalibratorCore core(nominal, CalibratorOptions{});
  MeasurementStream s(11, 0.3, GetParam().outlier_fraction);
  double last_progress = 0.0;
  std::optional<int> calibrated_at;
  for (int i = 0; i < 600; ++i) {
    const Calibration& c = core.update(i * kFrameNs, s.next(R_true, h_true));
    if (!calibrated_at) {
      ASSERT_NE(c.status, CalibrationStatus::kRecalibrating) << "at pair " << i;
      EXPECT_GE(c.progress_pct, last_progress);
      last_progress = c.progress_pct;
      if (c.status == CalibrationStatus::kCalibrated) calibrated_at = i;
    } else {
      EXPECT_EQ(c.status, CalibrationStatus::kCalibrated) << "at pair " << i;
    }
  }
  ASSERT_TRUE(calibrated_at.has_value());
  EXPECT_LT(*calibrated_at, 400);
  const Calibration& c = core.calibration();
  EXPECT_LT(rotationAngleDeg(R_true, c.R_VtoC), 0.08);
  ASSERT_TRUE(c.height_m.has_value());
  EXPECT_NEAR(*c.height_m, h_true, 0.01 * h_true);
  EXPECT_EQ(c.progress_pct, 100.0);
  EXPECT_GE(c.measurements, CalibratorOptions{}.min_measurements);
  EXPECT_TRUE(c.t_c.isApprox(-R_true.col(0), 1e-3));
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(c.spread_deg(k), 0.03);
    EXPECT_LT(c.spread_deg(k), 0.45);
  }
  if (GetParam().outlier_fraction > 0) {
    EXPECT_GT(c.rejections.at("outside_filter_window"), 100);
  }
}

INSTANTIATE_TEST_SUITE_P(Outliers, CalibratorConvergence,
                         ::testing::Values(ConvergenceCase{0.0}, ConvergenceCase{0.2},
                                           ConvergenceCase{0.4}));

// A measurement taken while the body rolls by phi_deg (left side up) on its suspension: the road
// normal seen from the camera is the body's (0, sin phi, cos phi), the motion direction the body's
// forward axis; the measured frame is built from those two.
PairMeasurement rolledBodyMeasurement(const Eigen::Matrix3d& R_true, double phi_deg,
                                      double lateral_accel_m_s2) {
  const Eigen::Vector3d up_B(0.0, std::sin(phi_deg * kDeg), std::cos(phi_deg * kDeg));
  const Eigen::Vector3d forward_B = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d R_measured_to_B;
  R_measured_to_B << forward_B, up_B.cross(forward_B), up_B;
  PairMeasurement m;
  m.ok = true;
  m.R_VtoC = R_true * R_measured_to_B;
  m.lateral_accel_m_s2 = lateral_accel_m_s2;
  m.height_m = 1.5;
  return m;
}

// GIVEN the truth 2 deg off the nominal, a body rolling outward by 0.5 deg per m/s^2 and 300 pairs
//   in left curves with a lateral acceleration of 0.1-0.4 m/s^2 (body roll 0.05-0.2 deg), plus
//   0.05 deg of measurement noise
// WHEN they are fed with the roll gradient configured (0.5), and without it (0)
// THEN the configured gradient ends within 0.02 deg of the truth; without it the estimate is left
//   rolled by about the mean body roll (0.125 deg)
TEST(CalibratorCore, ConfiguredRollGradientRemovesTheBodyRollInCurves) {
  const Eigen::Matrix3d R_true = rotationFromMounting({2.0, 7.0, -2.0});
  const double gradient_deg_per_m_s2 = 0.5;
  auto run = [&](double configured_gradient) {
    CalibratorOptions o;
    o.roll_gradient_deg_per_m_s2 = configured_gradient;
    CalibratorCore core(frontNominal(), o);
    MeasurementStream noise(5, 0.05, 0.0);
    for (int i = 0; i < 300; ++i) {
      const double a_lat = 0.1 + 0.1 * (i % 4);
      const PairMeasurement noisy = noise.next(Eigen::Matrix3d::Identity(), 1.5);
      const Eigen::Matrix3d R_noisy_true = R_true * noisy.R_VtoC;
      core.update(i * kFrameNs,
                  rolledBodyMeasurement(R_noisy_true, gradient_deg_per_m_s2 * a_lat, a_lat));
    }
    return rotationAngleDeg(R_true, core.calibration().R_VtoC);
  };
  EXPECT_LT(run(gradient_deg_per_m_s2), 0.02);
  EXPECT_GT(run(0.0), 0.09);
}

// GIVEN a calibrated estimate WHEN the mounting steps by 1 deg THEN the status is recalibrating
// within 10 s and the estimate is within 0.2 deg of the new truth within 30 s, then calibrated.
TEST(CalibratorCore, StepChangeTriggersRecalibration) {
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_before = rotationFromMounting({0.5, 5.5, 0.0});
  const Eigen::Matrix3d R_after = rotationFromMounting({1.5, 5.5, 0.0});
  CalibratorCore core(nominal, CalibratorOptions{});
  MeasurementStream s(5, 0.3, 0.3);
  int i = 0;
  for (; i < 600; ++i) core.update(i * kFrameNs, s.next(R_before, 1.4));
  ASSERT_EQ(core.calibration().status, CalibrationStatus::kCalibrated);
  ASSERT_LT(rotationAngleDeg(R_before, core.calibration().R_VtoC), 0.05);
  const int step = i;
  std::optional<double> recal_s;
  for (; i < step + 900; ++i) {
    const Calibration& c = core.update(i * kFrameNs, s.next(R_after, 1.4));
    if (!recal_s && c.status == CalibrationStatus::kRecalibrating) recal_s = (i - step) / 30.0;
  }
  ASSERT_TRUE(recal_s.has_value());
  EXPECT_LT(*recal_s, 10.0);
  EXPECT_GT(*recal_s, 1.0);  // not on the first disagreeing measurements
  EXPECT_LT(rotationAngleDeg(R_after, core.calibration().R_VtoC), 0.2);
  EXPECT_EQ(core.calibration().status, CalibrationStatus::kCalibrated);
  EXPECT_EQ(core.calibration().rejections.at("drift_detected"), 1);
}

// A measurement stream at a given rate and noise, as the daemon sees it: a simulator drive with
// clean images gives ~0.05 deg noise and no outliers at up to 30 measurements/s; a slow computer
// or heavy gating gives 1-3 measurements/s.
struct RateCase {
  double rate_hz;
  double sigma_deg;
  double outlier_fraction;
  double drift_window_s = CalibratorOptions{}.drift_window_s;
};
class CalibratorDriftRate : public ::testing::TestWithParam<RateCase> {};

// GIVEN a calibrated estimate at any measurement rate from 1 to 30 per second, with clean or noisy
// measurements, WHEN the mounting steps by 1 deg in pitch THEN the status goes recalibrating (the
// filter following the step must not hide it) within the drift window plus the confirmation
// time, and the estimate ends within 0.2 deg of the new truth, calibrated again; without a step
// there is no drift decision over the same time.
TEST_P(CalibratorDriftRate, StepIsDetectedAtEveryRate) {
  const RateCase rc = GetParam();
  const auto period_ns = static_cast<int64_t>(1e9 / rc.rate_hz);
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_before = rotationFromMounting({0.5, 5.5, 0.0});
  const Eigen::Matrix3d R_after = rotationFromMounting({0.5, 6.5, 0.0});
  CalibratorOptions o;
  o.drift_window_s = rc.drift_window_s;
  MeasurementStream s(17, rc.sigma_deg, rc.outlier_fraction);
  CalibratorCore core(nominal, o), steady(nominal, o);
  // The step comes soon after "calibrated" (as in the VM test), while the filter window is still
  // wide and the filter follows a step fastest.
  int i = 0;
  for (; core.calibration().status != CalibrationStatus::kCalibrated && i < 1000; ++i) {
    core.update(i * period_ns, s.next(R_before, 1.4));
    steady.update(i * period_ns, s.next(R_before, 1.4));
  }
  ASSERT_EQ(core.calibration().status, CalibrationStatus::kCalibrated);
  for (const int end = i + 80; i < end; ++i) {
    core.update(i * period_ns, s.next(R_before, 1.4));
    steady.update(i * period_ns, s.next(R_before, 1.4));
  }
  const int calib_n = i, after_n = 400;  // measurements before and after the step
  std::optional<double> recal_s;
  for (; i < calib_n + after_n; ++i) {
    const Calibration& c = core.update(i * period_ns, s.next(R_after, 1.4));
    steady.update(i * period_ns, s.next(R_before, 1.4));
    if (!recal_s && c.status == CalibrationStatus::kRecalibrating)
      recal_s = static_cast<double>(i - calib_n) / rc.rate_hz;
  }
  ASSERT_TRUE(recal_s.has_value()) << "pitch ended at " << core.calibration().mount.pitch_deg;
  // The window is drift_window_s or drift_min_samples measurements, whichever is longer; its
  // median turns after half of it, then the disagreement must last drift_min_duration_s and
  // drift_min_samples measurements. Outliers may delay that by a quarter window.
  const double window_s = std::max(o.drift_window_s, o.drift_min_samples / rc.rate_hz);
  const double confirm_s = std::max(o.drift_min_duration_s, o.drift_min_samples / rc.rate_hz);
  EXPECT_LT(*recal_s, 0.75 * window_s + confirm_s + 2.0 / rc.rate_hz);
  EXPECT_LT(rotationAngleDeg(R_after, core.calibration().R_VtoC), 0.2);
  EXPECT_EQ(core.calibration().status, CalibrationStatus::kCalibrated);
  EXPECT_EQ(core.calibration().rejections.at("drift_detected"), 1);
  EXPECT_EQ(steady.calibration().status, CalibrationStatus::kCalibrated);
  EXPECT_EQ(steady.calibration().rejections.count("drift_detected"), 0u);
}

INSTANTIATE_TEST_SUITE_P(Rates, CalibratorDriftRate,
                         ::testing::Values(RateCase{1, 0.05, 0.0}, RateCase{3, 0.05, 0.0},
                                           RateCase{10, 0.05, 0.0}, RateCase{20, 0.05, 0.0},
                                           RateCase{30, 0.05, 0.0}, RateCase{1, 0.3, 0.3},
                                           RateCase{3, 0.3, 0.3}, RateCase{10, 0.3, 0.3},
                                           RateCase{30, 0.3, 0.3}, RateCase{20, 0.05, 0.0, 10.0},
                                           RateCase{20, 0.3, 0.3, 10.0},
                                           RateCase{30, 0.5, 0.0, 10.0}),
                         [](const ::testing::TestParamInfo<RateCase>& info) {
                           const RateCase& c = info.param;  // e.g. 20Hz_sigma30_outliers30_window2s
                           auto i = [](double v) { return std::to_string(std::lround(v)); };
                           return i(c.rate_hz) + "Hz_sigma" + i(100 * c.sigma_deg) + "_outliers" +
                                  i(100 * c.outlier_fraction) + "_window" + i(c.drift_window_s) +
                                  "s";
                         });

// GIVEN a calibrated estimate WHEN the mounting drifts slowly (0.2 deg per minute in pitch) THEN
// the estimate follows with a small lag and no jumps.
TEST(CalibratorCore, FollowsSlowDrift) {
  const Mounting nominal = frontNominal();
  CalibratorCore core(nominal, CalibratorOptions{});
  MeasurementStream s(8, 0.3, 0.2);
  double worst = 0.0;
  for (int i = 0; i < 3600; ++i) {
    const double pitch = 5.0 + (i > 600 ? 0.2 * (i - 600) / 1800.0 : 0.0);
    const Eigen::Matrix3d R_true = rotationFromMounting({0.0, pitch, 0.0});
    const Calibration& c = core.update(i * kFrameNs, s.next(R_true, 1.4));
    if (i > 700) worst = std::max(worst, rotationAngleDeg(R_true, c.R_VtoC));
  }
  EXPECT_LT(worst, 0.15);
}

// GIVEN a mounting 12 deg from the nominal WHEN calibrated THEN the status is invalid; it stays
// invalid at 9.5 deg (hysteresis) and leaves invalid below 9 deg.
TEST(CalibratorCore, InvalidBeyondLimitsWithHysteresis) {
  const Mounting nominal = frontNominal();
  CalibratorOptions o;
  o.max_rotation_from_nominal_deg = 10.0;
  o.invalid_hysteresis_deg = 1.0;
  o.drift_min_duration_s = 1.0;
  CalibratorCore core(nominal, o);
  MeasurementStream s(3, 0.2, 0.1);
  int i = 0;
  auto run = [&](double pitch_deg, int pairs) {
    const Eigen::Matrix3d R = rotationFromMounting({0.0, pitch_deg, 0.0});
    for (int k = 0; k < pairs; ++k, ++i) core.update(i * kFrameNs, s.next(R, 1.4));
    return core.calibration().status;
  };
  EXPECT_EQ(run(5.0 + 12.0, 600), CalibrationStatus::kInvalid);
  EXPECT_EQ(run(5.0 + 9.5, 900), CalibrationStatus::kInvalid);
  EXPECT_NEAR(rotationAngleDeg(rotationFromMounting({0.0, 14.5, 0.0}), core.calibration().R_VtoC),
              0.0, 0.2);  // the estimate itself is still reported
  EXPECT_NE(run(5.0 + 8.0, 900), CalibrationStatus::kInvalid);
  // Height 60% above the nominal is also invalid.
  CalibratorCore high(nominal, o);
  const Eigen::Matrix3d R = rotationFromMounting(nominal.angles);
  for (int k = 0; k < 300; ++k) high.update(k * kFrameNs, s.next(R, 1.6 * nominal.height_m));
  EXPECT_EQ(high.calibration().status, CalibrationStatus::kInvalid);
}

// GIVEN a calibrated core WHEN its state is restored into a new one THEN the new one reports the
// same calibration and goes on from it; inconsistent states are refused with a reason.
TEST(CalibratorCore, RestoreResumesAndRefusesBadStates) {
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_true = rotationFromMounting({1.0, 6.0, 1.0});
  CalibratorCore a(nominal, CalibratorOptions{});
  MeasurementStream s(21, 0.3, 0.2);
  for (int i = 0; i < 600; ++i) a.update(i * kFrameNs, s.next(R_true, 1.3));
  ASSERT_EQ(a.calibration().status, CalibrationStatus::kCalibrated);
  const CalibratorState st = a.state();

  CalibratorCore b(nominal, CalibratorOptions{});
  std::string why;
  ASSERT_TRUE(b.restore(st, &why)) << why;
  EXPECT_EQ(b.calibration().status, CalibrationStatus::kCalibrated);
  EXPECT_LT(rotationAngleDeg(b.calibration().R_VtoC, a.calibration().R_VtoC), 1e-9);
  ASSERT_TRUE(b.calibration().height_m.has_value());
  EXPECT_NEAR(*b.calibration().height_m, *a.calibration().height_m, 1e-12);
  EXPECT_TRUE(b.calibration().spread_deg.isApprox(a.calibration().spread_deg, 1e-9));
  for (int i = 600; i < 700; ++i) b.update(i * kFrameNs, s.next(R_true, 1.3));
  EXPECT_EQ(b.calibration().status, CalibrationStatus::kCalibrated);
  EXPECT_LT(rotationAngleDeg(R_true, b.calibration().R_VtoC), 0.08);

  auto refused = [&](CalibratorState bad, const char* word) {
    CalibratorCore c(nominal, CalibratorOptions{});
    std::string reason;
    EXPECT_FALSE(c.restore(bad, &reason)) << word;
    EXPECT_NE(reason.find(word), std::string::npos) << reason;
    EXPECT_EQ(c.calibration().status, CalibrationStatus::kUncalibrated);
  };
  CalibratorState bad = st;
  bad.version = 2;
  refused(bad, "version");
  bad = st;
  bad.rotvec_est(1) = std::nan("");
  refused(bad, "finite");
  bad = st;
  bad.rotvec_est = Eigen::Vector3d(0, 30 * kDeg, 0);
  refused(bad, "implausible");
  bad = st;
  bad.height_est_m = -1.0;
  refused(bad, "height");
  bad = st;
  bad.rotvec_window(0) = 0.0;
  refused(bad, "window");
  bad = st;
  bad.measurements = 0;
  refused(bad, "no accepted measurements");
  bad = st;
  bad.status = static_cast<CalibrationStatus>(17);
  refused(bad, "status");

  // A fresh (uncalibrated) state restores to uncalibrated.
  CalibratorCore d(nominal, CalibratorOptions{});
  ASSERT_TRUE(d.restore(CalibratorState{}, &why)) << why;
  EXPECT_EQ(d.calibration().status, CalibrationStatus::kUncalibrated);
}

CameraModel vgaCamera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  return c;
}

// GIVEN invalid options, camera or nominal WHEN the estimators are made THEN they are refused
// (nullptr) instead of running on nonsense; valid input gives an uncalibrated estimator.
TEST(MakeCalibrator, RefusesInvalidInputAndStartsUncalibrated) {
  CalibratorOptions o;
  std::string why;
  ASSERT_TRUE(o.isValid(&why)) << why;
  auto cal = makeCalibrator(vgaCamera(), frontNominal(), o);
  ASSERT_NE(cal, nullptr);
  EXPECT_EQ(cal->calibration().status, CalibrationStatus::kUncalibrated);
  auto base = makeOpenCvBaseline(vgaCamera(), frontNominal(), o);
  ASSERT_NE(base, nullptr);
  EXPECT_EQ(base->calibration().status, CalibrationStatus::kUncalibrated);
  EXPECT_FALSE(base->restore(base->state(), &why));

  o.filter_min_gain = 2.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("min_gain"), std::string::npos);
  EXPECT_EQ(makeCalibrator(vgaCamera(), frontNominal(), o), nullptr);
  EXPECT_EQ(makeOpenCvBaseline(vgaCamera(), frontNominal(), o), nullptr);
  CameraModel bad = vgaCamera();
  bad.fx = 0;
  EXPECT_EQ(makeCalibrator(bad, frontNominal(), CalibratorOptions{}), nullptr);
  Mounting sunk = frontNominal();
  sunk.height_m = 0.0;
  EXPECT_EQ(makeCalibrator(vgaCamera(), sunk, CalibratorOptions{}), nullptr);
}

// GIVEN empty or mismatched frames WHEN fed THEN both estimators reject the pair with a reason.
TEST(MakeCalibrator, BadFramesAreRejectedWithAReason) {
  for (auto& cal : {makeCalibrator(vgaCamera(), frontNominal(), CalibratorOptions{}),
                    makeOpenCvBaseline(vgaCamera(), frontNominal(), CalibratorOptions{})}) {
    ASSERT_NE(cal, nullptr);
    Frame a, b;
    a.gray = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
    b.t_ns = kFrameNs;
    const Calibration& c = cal->feed(a, b, PairMotion{});
    EXPECT_EQ(c.status, CalibrationStatus::kUncalibrated);
    EXPECT_EQ(c.frame_pairs_fed, 1);
    EXPECT_EQ(c.rejections.size(), 1u);
    EXPECT_TRUE(c.R_VtoC.allFinite());
  }
}

}  // namespace
}  // namespace vcalib
