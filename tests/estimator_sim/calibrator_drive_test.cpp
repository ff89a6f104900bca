// Whole-calibrator tests on simulator drives: convergence, standstill, baseline side by side.
#include <gtest/gtest.h>

#include "drivers/sim/simulator.h"
#include "vcalib/estimator/calibrator.h"

namespace vcalib {
namespace {

// One short straight front-camera drive (4 s, 15 m/s), rendered once for all tests.
class CalibratorDrive : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new sim::Scenario(sim::frontCameraScenario(640, 480));
    scenario_->motion = {sim::MotionSegment{4.0, 15.0, 15.0, 0.0}};
    scenario_->odometer_scale = 1.01;
    sim_ = new sim::DriveSimulator(*scenario_);
    frames_ = new std::vector<Frame>();
    for (int64_t i = 0; i < sim_->frameCount(); ++i) frames_->push_back(sim_->render(i));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete sim_;
    delete scenario_;
  }
  /// The truth with 2 deg off in yaw, pitch and roll and 10% off in height.
  static Mounting offNominal() {
    Mounting m = scenario_->mounting;
    m.angles.yaw_deg += 2.0;
    m.angles.pitch_deg += 2.0;
    m.angles.roll_deg += 2.0;
    m.height_m *= 1.1;
    return m;
  }
  static PairMotion motionBetween(size_t i) {
    PairMotion m;
    const int64_t t0 = (*frames_)[i].t_ns, t1 = (*frames_)[i + 1].t_ns;
    double v = 0, w = 0;
    int n = 0;
    for (const VehicleSample& s : sim_->vehicleSamples(t0, t1))
      if (s.has_speed && s.has_yaw_rate) {
        v += s.speed_m_s;
        w += s.yaw_rate_rad_s;
        ++n;
      }
    m.speed_known = m.yaw_rate_known = n > 0;
    m.speed_m_s = n > 0 ? v / n : 0.0;
    m.yaw_rate_rad_s = n > 0 ? w / n : 0.0;
    m.distance_m = m.speed_m_s * static_cast<double>(t1 - t0) * 1e-9;
    return m;
  }

  static sim::Scenario* scenario_;
  static sim::DriveSimulator* sim_;
  static std::vector<Frame>* frames_;
};
sim::Scenario* CalibratorDrive::scenario_ = nullptr;
sim::DriveSimulator* CalibratorDrive::sim_ = nullptr;
std::vector<Frame>* CalibratorDrive::frames_ = nullptr;

// GIVEN a front camera whose initial guess is 2 deg off in every angle and 10% off in height,
// pixel noise and a 1% odometer error WHEN 4 s of straight driving are fed THEN the calibrator is
// calibrated, within 0.15 deg of the true rotation and 3% of the true height, with a consistent
// t_c and without NaNs.
TEST_F(CalibratorDrive, FrontCameraConvergesFromTwoDegreesOff) {
  ASSERT_GT(frames_->size(), 60u);
  auto cal = makeCalibrator(scenario_->camera, offNominal(), CalibratorOptions{});
  ASSERT_NE(cal, nullptr);
  std::optional<size_t> calibrated_at;
  for (size_t i = 0; i + 1 < frames_->size(); ++i) {
    const Calibration& c = cal->feed((*frames_)[i], (*frames_)[i + 1], motionBetween(i));
    ASSERT_TRUE(c.R_VtoC.allFinite());
    if (!calibrated_at && c.status == CalibrationStatus::kCalibrated) calibrated_at = i;
  }
  const Calibration& c = cal->calibration();
  const sim::FrameTruth truth = sim_->truth(sim_->frameCount() - 1);
  ASSERT_TRUE(calibrated_at.has_value()) << toString(c.status) << " " << c.progress_pct;
  EXPECT_EQ(c.status, CalibrationStatus::kCalibrated);
  EXPECT_LT(rotationAngleDeg(truth.R_VtoC, c.R_VtoC), 0.15);
  ASSERT_TRUE(c.height_m.has_value());
  EXPECT_NEAR(*c.height_m, truth.height_m, 0.03 * truth.height_m);
  EXPECT_LT((c.t_c + truth.R_VtoC.col(0)).norm(), 0.01);
  EXPECT_GE(c.measurements, CalibratorOptions{}.min_measurements);
  EXPECT_EQ(c.frame_pairs_fed, static_cast<int64_t>(frames_->size() - 1));
}

// GIVEN the same drive WHEN fed to the OpenCV baseline THEN it also ends near the truth (within
// 1 deg: it is the comparison, not the product) and never outputs a NaN.
TEST_F(CalibratorDrive, OpenCvBaselineRunsOnTheSameDrive) {
  auto base = makeOpenCvBaseline(scenario_->camera, offNominal(), CalibratorOptions{});
  ASSERT_NE(base, nullptr);
  for (size_t i = 0; i + 1 < frames_->size(); ++i)
    ASSERT_TRUE(base->feed((*frames_)[i], (*frames_)[i + 1], motionBetween(i)).R_VtoC.allFinite());
  const Calibration& c = base->calibration();
  EXPECT_GT(c.measurements, 0);
  EXPECT_LT(rotationAngleDeg(sim_->truth(sim_->frameCount() - 1).R_VtoC, c.R_VtoC), 1.0);
}

// GIVEN a standing car (the same frame twice, known zero distance) WHEN fed THEN no measurement is
// made, the status stays uncalibrated with the nominal and every pair is counted as rejected.
TEST_F(CalibratorDrive, StandstillGivesNoMeasurement) {
  auto cal = makeCalibrator(scenario_->camera, offNominal(), CalibratorOptions{});
  ASSERT_NE(cal, nullptr);
  PairMotion still;
  still.speed_known = true;
  Frame later = (*frames_)[0];
  for (int i = 1; i <= 5; ++i) {
    later.t_ns = (*frames_)[0].t_ns + i * 33'333'333;
    cal->feed((*frames_)[0], later, still);
  }
  const Calibration& c = cal->calibration();
  EXPECT_EQ(c.status, CalibrationStatus::kUncalibrated);
  EXPECT_EQ(c.measurements, 0);
  int64_t rejected = 0;
  for (const auto& [reason, count] : c.rejections) rejected += count;
  EXPECT_EQ(rejected, 5);
  EXPECT_LT(rotationAngleDeg(c.R_VtoC, rotationFromMounting(offNominal().angles)), 1e-9);
  EXPECT_FALSE(c.height_m.has_value());
}

}  // namespace
}  // namespace vcalib
