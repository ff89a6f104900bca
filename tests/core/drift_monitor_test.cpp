// Tests of the drift monitor: reference choice, thresholds and hysteresis.
#include "vcalib/core/drift_monitor.h"

#include <gtest/gtest.h>

#include "vcalib/estimator/mounting.h"

namespace vcalib {
namespace {

Calibration calibrated(double pitch_deg,
                       CalibrationStatus status = CalibrationStatus::kCalibrated) {
  Calibration c;
  c.status = status;
  c.R_VtoC = rotationFromMounting({0.0, pitch_deg, 0.0});
  return c;
}

TEST(DriftMonitor, HysteresisBetweenLevels) {
  DriftOptions o;  // warning 1, alarm 2, hysteresis 0.2
  EXPECT_EQ(nextDriftLevel(DriftLevel::kOk, 0.99, o), DriftLevel::kOk);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kOk, 1.0, o), DriftLevel::kWarning);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kWarning, 0.85, o), DriftLevel::kWarning);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kWarning, 0.79, o), DriftLevel::kOk);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kWarning, 2.0, o), DriftLevel::kAlarm);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kAlarm, 1.85, o), DriftLevel::kAlarm);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kAlarm, 1.79, o), DriftLevel::kWarning);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kAlarm, 0.5, o), DriftLevel::kOk);
  EXPECT_EQ(nextDriftLevel(DriftLevel::kOk, 5.0, o), DriftLevel::kAlarm);
}

TEST(DriftMonitor, FirstCalibratedEstimateBecomesTheReference) {
  DriftMonitor m(DriftOptions{}, std::nullopt);
  EXPECT_FALSE(m.update(calibrated(3.0, CalibrationStatus::kCalibrating)));
  EXPECT_FALSE(m.reference().has_value());
  EXPECT_FALSE(m.driftDeg().has_value());
  m.update(calibrated(5.0));
  ASSERT_TRUE(m.reference().has_value());
  EXPECT_NEAR(*m.driftDeg(), 0.0, 1e-9);
  EXPECT_TRUE(m.update(calibrated(6.5, CalibrationStatus::kRecalibrating)));
  EXPECT_NEAR(*m.driftDeg(), 1.5, 1e-9);
  EXPECT_EQ(m.level(), DriftLevel::kWarning);
}

TEST(DriftMonitor, ConfiguredReferenceAndAlarm) {
  DriftMonitor m(DriftOptions{}, rotationFromMounting({0.0, 5.0, 0.0}));
  EXPECT_TRUE(m.update(calibrated(7.5)));
  EXPECT_EQ(m.level(), DriftLevel::kAlarm);
  EXPECT_NEAR(*m.driftDeg(), 2.5, 1e-9);
  // Uncalibrated updates do not clear the alarm.
  EXPECT_FALSE(m.update(calibrated(5.0, CalibrationStatus::kUncalibrated)));
  EXPECT_EQ(m.level(), DriftLevel::kAlarm);
  EXPECT_TRUE(m.update(calibrated(5.1)));
  EXPECT_EQ(m.level(), DriftLevel::kOk);
}

TEST(DriftMonitor, OptionsValidation) {
  DriftOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.alarm_deg = 0.5;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("drift.alarm_deg"), std::string::npos);
}

}  // namespace
}  // namespace vcalib
