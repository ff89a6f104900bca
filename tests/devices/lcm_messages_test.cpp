// Tests of the Calibration/health -> vcalib.extrinsics_t/status_t conversions.
#include "vcalib/drivers/output/lcm_messages.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "vcalib/estimator/mounting.h"

namespace vcalib {
namespace {

Calibration makeCalibration() {
  Calibration c;
  c.t_ns = 1'234'567'891'234;
  c.status = CalibrationStatus::kCalibrated;
  c.progress_pct = 100.0;
  c.R_VtoC = rotationFromMounting({2.0, 5.0, -1.0});
  c.height_m = 1.35;
  c.t_c = c.R_VtoC * Eigen::Vector3d(-1, 0, 0);
  c.spread_deg = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.height_spread_m = 0.02;
  c.frame_pairs_fed = 900;
  c.measurements = 850;
  c.rejections = {{"ransac_failed", 7}, {"too_few_matches", 3}};
  return c;
}

// GIVEN a calibrated snapshot WHEN converted THEN every field carries the same meaning.
TEST(LcmMessages, ExtrinsicsCarryRotationAnglesAndCounters) {
  const Calibration c = makeCalibration();
  ExtrinsicsExtras extras;
  extras.camera = "front";
  extras.frames = 12345;
  extras.frame_pairs_used = 900;
  extras.drift_deg = 0.7;
  extras.drift_level = DriftLevel::kWarning;
  extras.rejections = {{"yaw_rate_too_high", 11}, {"ransac_failed", 1}};
  const extrinsics_t m = toExtrinsicsMessage(c, extras);

  EXPECT_EQ(m.utime, 1'234'567'891);
  EXPECT_EQ(m.camera, "front");
  EXPECT_EQ(m.status, +extrinsics_t::STATUS_CALIBRATED);
  EXPECT_FLOAT_EQ(m.progress_pct, 100.0f);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.R_VtoC[3 * r + k], c.R_VtoC(r, k));
  // The quaternion rotates like R_VtoC and has w >= 0.
  const Eigen::Quaterniond q(m.q_VtoC[0], m.q_VtoC[1], m.q_VtoC[2], m.q_VtoC[3]);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  EXPECT_GE(q.w(), 0.0);
  EXPECT_TRUE(q.toRotationMatrix().isApprox(c.R_VtoC, 1e-12));
  EXPECT_NEAR(m.yaw_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.pitch_deg, 5.0, 1e-9);
  EXPECT_NEAR(m.roll_deg, -1.0, 1e-9);
  EXPECT_TRUE(m.height_valid);
  EXPECT_DOUBLE_EQ(m.height_m, 1.35);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(m.t_c[i], c.t_c[i]);
    EXPECT_DOUBLE_EQ(m.spread_deg[i], c.spread_deg[i]);
  }
  EXPECT_DOUBLE_EQ(m.height_spread_m, 0.02);
  EXPECT_EQ(m.measurements, 850);
  EXPECT_EQ(m.frame_pairs_used, 900);
  EXPECT_EQ(m.frames, 12345);
  EXPECT_DOUBLE_EQ(m.drift_deg, 0.7);
  EXPECT_EQ(m.drift_level, +extrinsics_t::DRIFT_WARNING);

  // Estimator and gate counters merged, a shared reason summed, sorted by reason.
  ASSERT_EQ(m.num_rejections, 3);
  ASSERT_EQ(m.rejection_reason.size(), 3u);
  ASSERT_EQ(m.rejection_count.size(), 3u);
  EXPECT_EQ(m.rejection_reason[0], "ransac_failed");
  EXPECT_EQ(m.rejection_count[0], 8);
  EXPECT_EQ(m.rejection_reason[1], "too_few_matches");
  EXPECT_EQ(m.rejection_count[1], 3);
  EXPECT_EQ(m.rejection_reason[2], "yaw_rate_too_high");
  EXPECT_EQ(m.rejection_count[2], 11);
}

TEST(LcmMessages, QuaternionSignIsCanonicalForLargeRotations) {
  Calibration c = makeCalibration();
  c.R_VtoC = rotationFromMounting({179.0, 10.0, 3.0});
  const extrinsics_t m = toExtrinsicsMessage(c, {});
  const Eigen::Quaterniond q(m.q_VtoC[0], m.q_VtoC[1], m.q_VtoC[2], m.q_VtoC[3]);
  EXPECT_GE(q.w(), 0.0);
  EXPECT_TRUE(q.toRotationMatrix().isApprox(c.R_VtoC, 1e-12));
}

TEST(LcmMessages, MissingHeightIsInvalidAndNotANumber) {
  Calibration c = makeCalibration();
  c.height_m.reset();
  const extrinsics_t m = toExtrinsicsMessage(c, {});
  EXPECT_FALSE(m.height_valid);
  EXPECT_TRUE(std::isnan(m.height_m));
}

TEST(LcmMessages, EveryStatusAndDriftLevelMapsToItsConstant) {
  EXPECT_EQ(toMessageStatus(CalibrationStatus::kUncalibrated), +extrinsics_t::STATUS_UNCALIBRATED);
  EXPECT_EQ(toMessageStatus(CalibrationStatus::kCalibrating), +extrinsics_t::STATUS_CALIBRATING);
  EXPECT_EQ(toMessageStatus(CalibrationStatus::kCalibrated), +extrinsics_t::STATUS_CALIBRATED);
  EXPECT_EQ(toMessageStatus(CalibrationStatus::kRecalibrating),
            +extrinsics_t::STATUS_RECALIBRATING);
  EXPECT_EQ(toMessageStatus(CalibrationStatus::kInvalid), +extrinsics_t::STATUS_INVALID);
  Calibration c = makeCalibration();
  ExtrinsicsExtras e;
  e.drift_level = DriftLevel::kOk;
  EXPECT_EQ(toExtrinsicsMessage(c, e).drift_level, +extrinsics_t::DRIFT_OK);
  e.drift_level = DriftLevel::kAlarm;
  EXPECT_EQ(toExtrinsicsMessage(c, e).drift_level, +extrinsics_t::DRIFT_ALARM);
  EXPECT_STREQ(toString(DriftLevel::kAlarm), "alarm");
}

// GIVEN a calibration with an observed lever arm, a pair rotation and an estimated time offset
// WHEN converted to extrinsics_v2_t THEN its encoding starts with exactly extrinsics_t's (same
// fields, same order, same values: v2 extends v1) and the new fields carry their meaning.
TEST(LcmMessages, ExtrinsicsV2ExtendsExtrinsicsWithLeverArmTimeOffsetAndRates) {
  Calibration c = makeCalibration();
  c.lever_arm = {ObservedStatus::kKnown, 1.85, 0.07, 640};
  c.pair_rotation.valid = true;
  c.pair_rotation.rate_v_rad_s = Eigen::Vector3d(0.01, -0.02, 0.05);
  ExtrinsicsExtras extras;
  extras.camera = "front";
  extras.frames = 12345;
  extras.drift_level = DriftLevel::kWarning;
  extras.rejections = {{"yaw_rate_too_high", 11}};
  extras.time_offset.status = ObservedStatus::kObserving;
  extras.time_offset.offset_ms = 48.5;
  extras.time_offset.std_ms = 3.5;
  extras.time_offset_configured_ms = 20.0;
  const extrinsics_t v1 = toExtrinsicsMessage(c, extras);
  const extrinsics_v2_t v2 = toExtrinsicsV2Message(c, extras);

  constexpr int kHash = 8;  // LCM's encoding starts with the type's fingerprint
  const int n1 = v1.getEncodedSize(), n2 = v2.getEncodedSize();
  ASSERT_GT(n2, n1);
  std::vector<uint8_t> b1(static_cast<size_t>(n1)), b2(static_cast<size_t>(n2));
  ASSERT_EQ(v1.encode(b1.data(), 0, n1), n1);
  ASSERT_EQ(v2.encode(b2.data(), 0, n2), n2);
  EXPECT_TRUE(std::equal(b1.begin() + kHash, b1.end(), b2.begin() + kHash));

  EXPECT_DOUBLE_EQ(v2.lever_arm_x_m, 1.85);
  EXPECT_DOUBLE_EQ(v2.lever_arm_std_m, 0.07);
  EXPECT_EQ(v2.lever_arm_status, +extrinsics_v2_t::OBSERVED_KNOWN);
  EXPECT_DOUBLE_EQ(v2.time_offset_ms, 48.5);
  EXPECT_DOUBLE_EQ(v2.time_offset_std_ms, 3.5);
  EXPECT_EQ(v2.time_offset_status, +extrinsics_v2_t::OBSERVED_OBSERVING);
  EXPECT_DOUBLE_EQ(v2.time_offset_configured_ms, 20.0);
  EXPECT_TRUE(v2.pair_rate_valid);
  EXPECT_NEAR(v2.pair_rate_deg_s[0], 0.01 * 180.0 / M_PI, 1e-12);
  EXPECT_NEAR(v2.pair_rate_deg_s[1], -0.02 * 180.0 / M_PI, 1e-12);
  EXPECT_NEAR(v2.pair_rate_deg_s[2], 0.05 * 180.0 / M_PI, 1e-12);
}

// GIVEN an unknown lever arm and time offset and a pair without rotation WHEN converted to v2
// THEN those values are NaN and the statuses OBSERVED_UNKNOWN (the configured offset is kept).
TEST(LcmMessages, ExtrinsicsV2UnknownValuesAreNotANumber) {
  Calibration c = makeCalibration();
  c.lever_arm = {ObservedStatus::kUnknown, 0.3, 9.0, 3};
  ExtrinsicsExtras extras;
  extras.time_offset.offset_ms = 17.0;
  extras.time_offset_configured_ms = -5.0;
  const extrinsics_v2_t m = toExtrinsicsV2Message(c, extras);
  EXPECT_EQ(m.lever_arm_status, +extrinsics_v2_t::OBSERVED_UNKNOWN);
  EXPECT_TRUE(std::isnan(m.lever_arm_x_m));
  EXPECT_TRUE(std::isnan(m.lever_arm_std_m));
  EXPECT_EQ(m.time_offset_status, +extrinsics_v2_t::OBSERVED_UNKNOWN);
  EXPECT_TRUE(std::isnan(m.time_offset_ms));
  EXPECT_TRUE(std::isnan(m.time_offset_std_ms));
  EXPECT_DOUBLE_EQ(m.time_offset_configured_ms, -5.0);
  EXPECT_FALSE(m.pair_rate_valid);
  for (double r : m.pair_rate_deg_s) EXPECT_TRUE(std::isnan(r));
  EXPECT_EQ(toMessageObserved(ObservedStatus::kKnown), +extrinsics_v2_t::OBSERVED_KNOWN);
}

// GIVEN an IEKF calibration with a covariance WHEN converted to v3 THEN its encoding starts with
// v2's byte for byte (a v2 consumer moves over by changing the type), followed by the filter's
// name, the 1-sigmas and the covariance.
TEST(LcmMessages, ExtrinsicsV3ExtendsV2WithTheUncertainty) {
  Calibration c = makeCalibration();
  c.lever_arm = {ObservedStatus::kKnown, 1.85, 0.07, 640};
  c.std_deg = {0.05, 0.04, 0.12};
  c.height_std_m = 0.008;
  Eigen::Matrix4d cov = Eigen::Vector4d(0.0025, 0.0016, 0.0144, 6.4e-5).asDiagonal();
  cov(1, 3) = cov(3, 1) = 1e-4;  // pitch-height correlation
  c.covariance = cov;
  ExtrinsicsExtras extras;
  extras.camera = "front";
  extras.rejections = {{"yaw_rate_too_high", 11}};
  extras.filter = "iekf";
  const extrinsics_v2_t v2 = toExtrinsicsV2Message(c, extras);
  const extrinsics_v3_t v3 = toExtrinsicsV3Message(c, extras);

  constexpr int kHash = 8;  // LCM's encoding starts with the type's fingerprint
  const int n2 = v2.getEncodedSize(), n3 = v3.getEncodedSize();
  // filter string (4-byte length + "iekf" + NUL), std_valid, 3 + 1 + 16 doubles
  ASSERT_EQ(n3 - n2, 4 + 5 + 1 + 8 * 20);
  std::vector<uint8_t> b2(static_cast<size_t>(n2)), b3(static_cast<size_t>(n3));
  ASSERT_EQ(v2.encode(b2.data(), 0, n2), n2);
  ASSERT_EQ(v3.encode(b3.data(), 0, n3), n3);
  EXPECT_TRUE(std::equal(b2.begin() + kHash, b2.end(), b3.begin() + kHash));

  EXPECT_EQ(v3.filter, "iekf");
  EXPECT_TRUE(v3.std_valid);
  EXPECT_DOUBLE_EQ(v3.std_deg[0], 0.05);
  EXPECT_DOUBLE_EQ(v3.std_deg[1], 0.04);
  EXPECT_DOUBLE_EQ(v3.std_deg[2], 0.12);
  EXPECT_DOUBLE_EQ(v3.height_std_m, 0.008);
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) EXPECT_DOUBLE_EQ(v3.covariance[4 * r + col], cov(r, col));
}

// GIVEN the paper003 filter (no uncertainty: NaN std) WHEN converted to v3 THEN std_valid is false
// and every uncertainty NaN; GIVEN an IEKF estimate without a height THEN the height's std and the
// covariance's height row and column are NaN and the angles' part is kept.
TEST(LcmMessages, ExtrinsicsV3WithoutUncertaintyIsNotANumber) {
  Calibration c = makeCalibration();
  const extrinsics_v3_t none = toExtrinsicsV3Message(c, {});
  EXPECT_EQ(none.filter, "paper003");
  EXPECT_FALSE(none.std_valid);
  for (double v : none.std_deg) EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(std::isnan(none.height_std_m));
  for (double v : none.covariance) EXPECT_TRUE(std::isnan(v));

  c.std_deg = {0.05, 0.04, 0.12};
  c.height_std_m = 0.008;
  c.covariance = Eigen::Vector4d(0.0025, 0.0016, 0.0144, 6.4e-5).asDiagonal();
  c.height_m.reset();
  const extrinsics_v3_t no_height = toExtrinsicsV3Message(c, {});
  EXPECT_TRUE(no_height.std_valid);
  EXPECT_TRUE(std::isnan(no_height.height_std_m));
  EXPECT_DOUBLE_EQ(no_height.covariance[4 * 2 + 2], 0.0144);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isnan(no_height.covariance[4 * i + 3]));
    EXPECT_TRUE(std::isnan(no_height.covariance[4 * 3 + i]));
  }

  c.std_deg[1] = -0.01;  // a negative sigma is never published
  EXPECT_FALSE(toExtrinsicsV3Message(c, {}).std_valid);
}

TEST(LcmMessages, StatusCarriesHealth) {
  HealthReport h;
  h.t_ns = 5'000'000'999;
  h.camera = "front";
  h.camera_state = SourceState::kStalled;
  h.vehicle_state = "stale";
  h.frame_rate_hz = 29.5;
  h.frames_received = 100;
  h.frames_dropped = 2;
  h.frames_queue_dropped = 1;
  h.can_age_ns = 12'500'000;
  h.can_frames = 5000;
  h.can_errors = 4;
  h.gated_fraction = 0.25;
  h.cpu_time_pct = 12.5;
  h.cpu_time_s = 3.25;
  h.processing_ms = 8.5;
  h.summary = "calibrating 40%";
  const status_t m = toStatusMessage(h);
  EXPECT_EQ(m.utime, 5'000'000);
  EXPECT_EQ(m.camera, "front");
  EXPECT_EQ(m.camera_state, "stalled");
  EXPECT_EQ(m.vehicle_state, "stale");
  EXPECT_FLOAT_EQ(m.frame_rate_hz, 29.5f);
  EXPECT_EQ(m.frames_received, 100);
  EXPECT_EQ(m.frames_dropped, 2);
  EXPECT_EQ(m.frames_queue_dropped, 1);
  EXPECT_FLOAT_EQ(m.can_age_ms, 12.5f);
  EXPECT_EQ(m.can_frames, 5000);
  EXPECT_EQ(m.can_errors, 4);
  EXPECT_FLOAT_EQ(m.gated_fraction, 0.25f);
  EXPECT_FLOAT_EQ(m.cpu_time_pct, 12.5f);
  EXPECT_DOUBLE_EQ(m.cpu_time_s, 3.25);
  EXPECT_FLOAT_EQ(m.processing_ms, 8.5f);
  EXPECT_EQ(m.summary, "calibrating 40%");
}

TEST(LcmMessages, StatusWithoutVehicleSampleHasNegativeAge) {
  HealthReport h;
  EXPECT_FLOAT_EQ(toStatusMessage(h).can_age_ms, -1.0f);
}

}  // namespace
}  // namespace vcalib
