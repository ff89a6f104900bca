// CalibratorCore with the IEKF filter on synthetic pair-level streams: status from the 95% bounds,
// published uncertainty, drift by CUSUM, persisted state with its covariance.
#include <cmath>

#include <gtest/gtest.h>

#include "estimator/measurement_stream.h"
#include "vcalib/estimator/calibrator_core.h"

namespace vcalib {
namespace {

constexpr int64_t kPeriodNs = 100'000'000;  // 10 measurements/s

Mounting frontNominal() {
  Mounting m;
  m.angles = {0.0, 5.0, 0.0};
  m.height_m = 1.4;
  return m;
}

CalibratorOptions iekfOptions() {
  CalibratorOptions o;
  o.filter = CalibratorOptions::Filter::kIekf;
  return o;
}

// GIVEN pair-level measurements 0.3 deg noisy with 30% gross outliers, the nominal 1 deg off
// WHEN 60 s of them are fed at 10/s THEN the status is calibrated, the estimate is within its
//   published 3-sigma of the truth, and std_deg / height_std_m / covariance are finite and agree
TEST(CalibratorIekf, CalibratesWithAPublishedUncertaintyThatCoversTheTruth) {
  const Mounting nominal = frontNominal();
  const MountingAngles truth{1.0, 5.5, -0.5};
  const Eigen::Matrix3d R_true = rotationFromMounting(truth);
  CalibratorCore core(nominal, iekfOptions());
  EXPECT_FALSE(std::isfinite(core.calibration().std_deg(0)));  // nothing known yet
  MeasurementStream s(3, 0.3, 0.3);
  std::optional<int> calibrated_at;
  for (int i = 0; i < 600; ++i) {
    const Calibration& c = core.update(i * kPeriodNs, s.next(R_true, 1.35));
    if (!calibrated_at && c.status == CalibrationStatus::kCalibrated) calibrated_at = i;
  }
  const Calibration& c = core.calibration();
  ASSERT_TRUE(calibrated_at.has_value());
  EXPECT_GE(*calibrated_at, iekfOptions().min_measurements - 1);
  EXPECT_EQ(c.status, CalibrationStatus::kCalibrated);
  ASSERT_TRUE(c.std_deg.allFinite());
  ASSERT_TRUE(std::isfinite(c.height_std_m));
  const Eigen::Vector3d err(c.mount.yaw_deg - truth.yaw_deg, c.mount.pitch_deg - truth.pitch_deg,
                            c.mount.roll_deg - truth.roll_deg);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(c.std_deg(k), 0.0);
    EXPECT_LE(1.96 * c.std_deg(k), iekfOptions().calibrated_bound_deg);
    EXPECT_LT(std::abs(err(k)), 3.0 * c.std_deg(k)) << "axis " << k;
    EXPECT_NEAR(c.covariance(k, k), c.std_deg(k) * c.std_deg(k), 1e-12);
  }
  ASSERT_TRUE(c.height_m.has_value());
  EXPECT_LT(std::abs(*c.height_m - 1.35), 3.0 * c.height_std_m);
  EXPECT_NEAR(c.covariance(3, 3), c.height_std_m * c.height_std_m, 1e-12);
  EXPECT_GT(c.rejections.count("filter_innovation_gate"), 0u);  // the outliers
}

// GIVEN a calibrated IEKF at 10/s WHEN the mounting steps by 1 deg in pitch THEN the CUSUM
//   decides drift within 10 s and the estimate is within 0.2 deg of the new truth, calibrated
//   again; the same stream without the step decides nothing
TEST(CalibratorIekf, AStepIsDetectedByTheCusumAndASteadyMountingIsNot) {
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_before = rotationFromMounting({0.5, 5.5, 0.0});
  const Eigen::Matrix3d R_after = rotationFromMounting({0.5, 6.5, 0.0});
  for (const double sigma : {0.05, 0.3}) {
    CalibratorCore core(nominal, iekfOptions()), steady(nominal, iekfOptions());
    MeasurementStream s(17, sigma, sigma > 0.1 ? 0.3 : 0.0);
    int i = 0;
    for (; i < 1000 && core.calibration().status != CalibrationStatus::kCalibrated; ++i) {
      core.update(i * kPeriodNs, s.next(R_before, 1.4));
      steady.update(i * kPeriodNs, s.next(R_before, 1.4));
    }
    ASSERT_EQ(core.calibration().status, CalibrationStatus::kCalibrated) << sigma;
    for (const int end = i + 80; i < end; ++i) {
      core.update(i * kPeriodNs, s.next(R_before, 1.4));
      steady.update(i * kPeriodNs, s.next(R_before, 1.4));
    }
    const int step = i;
    std::optional<double> recal_s;
    for (; i < step + 1200; ++i) {
      const Calibration& c = core.update(i * kPeriodNs, s.next(R_after, 1.4));
      steady.update(i * kPeriodNs, s.next(R_before, 1.4));
      if (!recal_s && c.status == CalibrationStatus::kRecalibrating) recal_s = (i - step) * 0.1;
    }
    ASSERT_TRUE(recal_s.has_value()) << sigma;
    EXPECT_LT(*recal_s, 10.0) << sigma;
    EXPECT_LT(rotationAngleDeg(R_after, core.calibration().R_VtoC), 0.2) << sigma;
    EXPECT_EQ(core.calibration().status, CalibrationStatus::kCalibrated) << sigma;
    EXPECT_EQ(core.calibration().rejections.at("drift_detected"), 1) << sigma;
    EXPECT_EQ(steady.calibration().rejections.count("drift_detected"), 0u) << sigma;
  }
}

// GIVEN a calibrated IEKF WHEN its state is restored into a new calibrator THEN estimate,
//   covariance and status carry over; a paper003 state (version 1) is set aside with a reason
//   that names the filter, and a broken covariance is refused
TEST(CalibratorIekf, StateCarriesTheCovarianceAndAnotherFiltersStateIsRefused) {
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_true = rotationFromMounting({0.7, 5.8, 0.2});
  CalibratorCore core(nominal, iekfOptions());
  MeasurementStream s(9, 0.2, 0.0);
  for (int i = 0; i < 300; ++i) core.update(i * kPeriodNs, s.next(R_true, 1.4));
  const CalibratorState st = core.state();
  EXPECT_EQ(st.version, 2);
  EXPECT_EQ(st.filter, "iekf");
  CalibratorCore restored(nominal, iekfOptions());
  std::string why;
  ASSERT_TRUE(restored.restore(st, &why)) << why;
  EXPECT_EQ(restored.calibration().status, core.calibration().status);
  EXPECT_LT(rotationAngleDeg(restored.calibration().R_VtoC, core.calibration().R_VtoC), 1e-9);
  EXPECT_TRUE(restored.calibration().covariance.isApprox(core.calibration().covariance, 1e-9));

  CalibratorCore paper(nominal, CalibratorOptions{});
  for (int i = 0; i < 100; ++i) paper.update(i * kPeriodNs, s.next(R_true, 1.4));
  EXPECT_FALSE(restored.restore(paper.state(), &why));
  EXPECT_NE(why.find("paper003"), std::string::npos) << why;
  EXPECT_FALSE(paper.restore(st, &why));  // and the other way round
  EXPECT_NE(why.find("iekf"), std::string::npos) << why;

  CalibratorState broken = st;
  broken.covariance(1, 1) = -1e-6;
  EXPECT_FALSE(restored.restore(broken, &why));
  EXPECT_NE(why.find("positive definite"), std::string::npos) << why;
  broken.covariance(1, 1) = std::nan("");
  EXPECT_FALSE(restored.restore(broken, &why));
  EXPECT_TRUE(restored.calibration().std_deg.allFinite());  // the good state stays
}

// GIVEN 0.1 deg noisy pair-level measurements at 10/s, in turn 10 s straight and 10 s in a curve
//   (k = 0.002 / m) whose yaw the camera's lever arm of 1.7 m turns by atan(1.7 k) = 0.195 deg,
//   no lever arm configured and its fit kept from becoming known
// WHEN 60 s are fed with the curvature given, and again without it (the correction unknown to be
//   uncertain)
// THEN with it the curve pairs weigh less in yaw (their correction is uncertain by k x 2 m =
//   0.23 deg against the pairs' 0.1: a sixth of the weight) and the final yaw error is under half
//   of that without it (measured: 0.0006 against 0.059 deg)
TEST(CalibratorIekf, ACurvePairWhoseCorrectionIsUncertainWeighsLessInYaw) {
  const Mounting nominal = frontNominal();
  const MountingAngles truth{0.5, 5.5, 0.0};
  const Eigen::Matrix3d R_true = rotationFromMounting(truth);
  CalibratorOptions o = iekfOptions();
  o.lever_arm.min_curve_samples = 1'000'000;
  o.iekf.pair_sigma_deg = 0.1;
  auto final_yaw_error = [&](bool give_curvature) {
    CalibratorCore core(nominal, o);
    MeasurementStream s(21, 0.1, 0.0);
    for (int i = 0; i < 600; ++i) {
      PairMeasurement m = s.next(R_true, 1.4);
      if ((i / 100) % 2 == 1) {
        constexpr double k = 0.002;
        m.R_VtoC = m.R_VtoC * Eigen::AngleAxisd(std::atan(1.7 * k), Eigen::Vector3d::UnitZ());
        m.t_c = -m.R_VtoC.col(0);
        if (give_curvature) m.curvature_1_m = k;
      } else if (give_curvature) {
        m.curvature_1_m = 0.0;
      }
      core.update(i * kPeriodNs, m);
    }
    EXPECT_EQ(core.calibration().lever_arm.status, ObservedStatus::kUnknown);
    return std::abs(core.calibration().mount.yaw_deg - truth.yaw_deg);
  };
  const double ignored = final_yaw_error(false);
  const double weighed = final_yaw_error(true);
  EXPECT_GT(ignored, 0.04);  // the curves' 0.195 deg, at full weight for half the pairs
  EXPECT_LT(weighed, 0.5 * ignored) << "ignored " << ignored << ", weighed " << weighed;
}

// GIVEN a calibrated IEKF with a known speed WHEN the published height uncertainty is read THEN
//   it is at least iekf.speed_scale_std_frac of the height (the speed's scale error, which the
//   images cannot see), and without that term it is the filter's own, far smaller one
TEST(CalibratorIekf, PublishedHeightUncertaintyIncludesTheSpeedScale) {
  const Mounting nominal = frontNominal();
  const Eigen::Matrix3d R_true = rotationFromMounting({0.5, 5.5, 0.0});
  auto height_std_frac = [&](double scale_std) {
    CalibratorOptions o = iekfOptions();
    o.iekf.speed_scale_std_frac = scale_std;
    CalibratorCore core(nominal, o);
    MeasurementStream s(5, 0.2, 0.0);
    for (int i = 0; i < 300; ++i) core.update(i * kPeriodNs, s.next(R_true, 1.4));
    const Calibration& c = core.calibration();
    EXPECT_EQ(c.status, CalibrationStatus::kCalibrated) << "speed_scale_std_frac " << scale_std;
    return c.height_m ? c.height_std_m / *c.height_m : std::nan("");
  };
  const double own = height_std_frac(0.0);
  const double with_scale = height_std_frac(0.02);
  EXPECT_LT(own, 0.005);
  EXPECT_GE(with_scale, 0.02);
  EXPECT_NEAR(with_scale * with_scale, own * own + 0.02 * 0.02, 0.1 * own * own);
}

// GIVEN 0.1 deg noisy pair-level measurements at 10/s, all in one long curve (k = 0.002 / m)
//   whose yaw the unknown lever arm of 1.7 m turns by 0.195 deg WHEN 60 s are fed THEN the yaw
//   is off by about that (no straight pair tells it apart), and the published yaw uncertainty
//   says so: its 95% bound holds the truth, because the lever arm's error turns every pair alike
//   (consider term k x 2 m = 0.23 deg), not an error that averages out over the pairs
TEST(CalibratorIekf, OneLeverArmForAllCurvePairsIsInThePublishedYawUncertainty) {
  const Mounting nominal = frontNominal();
  const MountingAngles truth{0.5, 5.5, 0.0};
  const Eigen::Matrix3d R_true = rotationFromMounting(truth);
  CalibratorOptions o = iekfOptions();
  o.lever_arm.min_curve_samples = 1'000'000;
  o.iekf.pair_sigma_deg = 0.1;
  CalibratorCore core(nominal, o);
  MeasurementStream s(23, 0.1, 0.0);
  constexpr double k = 0.002;
  for (int i = 0; i < 600; ++i) {
    PairMeasurement m = s.next(R_true, 1.4);
    m.R_VtoC = m.R_VtoC * Eigen::AngleAxisd(std::atan(1.7 * k), Eigen::Vector3d::UnitZ());
    m.t_c = -m.R_VtoC.col(0);
    m.curvature_1_m = k;
    core.update(i * kPeriodNs, m);
  }
  const Calibration& c = core.calibration();
  const double err = std::abs(c.mount.yaw_deg - truth.yaw_deg);
  EXPECT_GT(err, 0.1);
  EXPECT_GT(c.std_deg(0), 0.8 * k * 2.0 * 180.0 / M_PI) << "yaw error " << err;
  EXPECT_LT(err, 1.96 * c.std_deg(0));
}

}  // namespace
}  // namespace vcalib
