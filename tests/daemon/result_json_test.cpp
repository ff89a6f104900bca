// Tests of the result JSON's lever-arm, time-offset and pair-rate fields, and of the pipeline's
// time-offset wiring (CAN samples in, the calibrator's pair rotation in, the estimate out).
#include "daemon/result_json.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr double kDeg = M_PI / 180.0;

// A winding road's yaw rate, rad/s: two sines (2 deg/s over 5 s, 1 deg/s over 3.3 s).
double yawRate(double t_s) {
  return 2.0 * kDeg * std::sin(2 * M_PI * t_s / 5.0) + 1.0 * kDeg * std::sin(2 * M_PI * t_s / 3.3);
}
// Its exact mean over [t0, t1].
double meanYawRate(double t0_s, double t1_s) {
  auto integral = [](double t) {
    return -2.0 * kDeg * 5.0 / (2 * M_PI) * std::cos(2 * M_PI * t / 5.0) -
           1.0 * kDeg * 3.3 / (2 * M_PI) * std::cos(2 * M_PI * t / 3.3);
  };
  return (integral(t1_s) - integral(t0_s)) / (t1_s - t0_s);
}

// Returns `calibration` for every pair, with the pair's times and its true mean yaw rate as the
// visual rotation (roll and pitch rates fixed).
class VisualRateCalibrator : public PairCalibrator {
 public:
  explicit VisualRateCalibrator(const Calibration& calibration) : cal_(calibration) {}
  const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion&,
                          PairDiagnostics*) override {
    cal_.t_ns = cur.t_ns;
    cal_.pair_rotation.valid = true;
    cal_.pair_rotation.t0_ns = prev.t_ns;
    cal_.pair_rotation.t1_ns = cur.t_ns;
    cal_.pair_rotation.rate_v_rad_s =
        Eigen::Vector3d(0.1 * kDeg, -0.2 * kDeg, meanYawRate(prev.t_ns * 1e-9, cur.t_ns * 1e-9));
    return cal_;
  }
  const Calibration& calibration() const override { return cal_; }
  CalibratorState state() const override { return {}; }
  bool restore(const CalibratorState&, std::string*) override { return true; }

 private:
  Calibration cal_;
};

PipelineOptions options() {
  PipelineOptions o;
  o.camera = "front";
  o.gating.max_yaw_rate_rad_s = 0.2;      // curves pass: the offset needs them
  o.gating.max_lateral_accel_m_s2 = 3.0;  // 12 m/s x 0.2 rad/s
  o.vehicle_time_offset_ns = 12'500'000;
  return o;
}

// Frames at 10 Hz from 0 s to duration_s; CAN at 50 Hz (12 m/s, the yaw rate above) stamped
// can_late_ns after the true time, every sample up to a frame's stamp before the frame.
void driveWindingRoad(Pipeline* p, double duration_s, int64_t can_late_ns) {
  int64_t can_true = -1000 * kMs;
  for (int i = 0; i * 100 * kMs <= static_cast<int64_t>(duration_s * 1e9); ++i) {
    const int64_t t = i * 100 * kMs;
    for (; can_true + can_late_ns <= t; can_true += 20 * kMs) {
      VehicleSample s;
      s.t_ns = can_true + can_late_ns;
      s.speed_m_s = 12.0;
      s.yaw_rate_rad_s = yawRate(can_true * 1e-9);
      s.has_speed = s.has_yaw_rate = true;
      p->addVehicleSample(s);
    }
    Frame f;
    f.t_ns = t;
    f.sequence = static_cast<uint64_t>(i);
    p->addFrame(f);
    while (p->nextResult()) {
    }
  }
}

// GIVEN a fresh pipeline (no pair fed, lever arm and time offset unknown)
// WHEN the result JSON is built THEN the new fields are present, null where unknown, with
// statuses "unknown" and the sign of the offset named.
TEST(ResultJson, UnknownLeverArmAndTimeOffsetAreNull) {
  Pipeline p(std::make_unique<VisualRateCalibrator>(Calibration{}), options());
  const nlohmann::json j = resultJson(p, {timelineEntry(p.calibration(), 0.0)}, RunTiming{});
  EXPECT_TRUE(j["lever_arm_x_m"].is_null());
  EXPECT_TRUE(j["lever_arm_std_m"].is_null());
  EXPECT_EQ(j["lever_arm_status"], "unknown");
  EXPECT_TRUE(j["time_offset_ms"].is_null());
  EXPECT_TRUE(j["time_offset_std_ms"].is_null());
  EXPECT_EQ(j["time_offset_status"], "unknown");
  EXPECT_EQ(j["time_offset_sign"], "t_can = t_frame + time_offset_ms");
  EXPECT_DOUBLE_EQ(j["time_offset_configured_ms"].get<double>(), 12.5);
  ASSERT_EQ(j["timeline"].size(), 1u);
  EXPECT_TRUE(j["timeline"][0]["lever_arm_x_m"].is_null());
  EXPECT_EQ(j["timeline"][0]["lever_arm_status"], "unknown");
  EXPECT_TRUE(j["timeline"][0]["pair_rate_deg_s"].is_null());
}

// GIVEN a run that ended normally, and one that stopped early after dropping frames
// WHEN the result JSON is built THEN complete, stopped_reason (null when complete) and
//   frames_dropped say so, next to every other key
TEST(ResultJson, OutcomeSaysWhetherTheRunIsCompleteAndWhatItDropped) {
  Pipeline p(std::make_unique<VisualRateCalibrator>(Calibration{}), options());
  const nlohmann::json done = resultJson(p, {}, RunTiming{});
  EXPECT_EQ(done["complete"], true);
  EXPECT_TRUE(done["stopped_reason"].is_null());
  EXPECT_EQ(done["frames_dropped"], 0);
  RunOutcome stopped;
  stopped.complete = false;
  stopped.stopped_reason = "frame 50: x.png: cannot decode image";
  stopped.frames_dropped = 3;
  const nlohmann::json j = resultJson(p, {}, RunTiming{}, stopped);
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["stopped_reason"], "frame 50: x.png: cannot decode image");
  EXPECT_EQ(j["frames_dropped"], 3);
  for (const auto& [key, value] : done.items()) EXPECT_TRUE(j.contains(key)) << key;
}

// GIVEN a calibration with an observed lever arm WHEN it is a timeline entry and the result
// THEN the lever arm and its std are there in metres, the status named.
TEST(ResultJson, ObservedLeverArmIsReported) {
  Calibration c;
  c.lever_arm = {ObservedStatus::kObserving, 1.9, 0.4, 321};
  Pipeline p(std::make_unique<VisualRateCalibrator>(c), options());
  const nlohmann::json j = resultJson(p, {timelineEntry(c, 1.0)}, RunTiming{});
  EXPECT_DOUBLE_EQ(j["lever_arm_x_m"].get<double>(), 1.9);
  EXPECT_DOUBLE_EQ(j["lever_arm_std_m"].get<double>(), 0.4);
  EXPECT_EQ(j["lever_arm_status"], "observing");
  EXPECT_EQ(j["lever_arm_samples"], 321);
  EXPECT_DOUBLE_EQ(j["timeline"][0]["lever_arm_x_m"].get<double>(), 1.9);
  EXPECT_EQ(j["timeline"][0]["lever_arm_status"], "observing");
}

// GIVEN 90 s of a winding road with the CAN stamped 40 ms late, fed through the pipeline whose
// calibrator reports each pair's visual yaw rate
// WHEN the result JSON is built THEN the time offset is known at 40 +- 5 ms, and the timeline
// entry carries the newest pair's rates in deg/s (roll, pitch, yaw).
TEST(ResultJson, PipelineEstimatesTheTimeOffsetFromThePairRotations) {
  Pipeline p(std::make_unique<VisualRateCalibrator>(Calibration{}), options());
  driveWindingRoad(&p, 90.0, 40 * kMs);
  EXPECT_GT(p.counters().frame_pairs_used, 850);
  EXPECT_EQ(p.extras().time_offset.status, ObservedStatus::kKnown);
  const Calibration& c = p.calibration();
  const nlohmann::json j = resultJson(p, {timelineEntry(c, c.t_ns * 1e-9)}, RunTiming{});
  EXPECT_EQ(j["time_offset_status"], "known");
  ASSERT_TRUE(j["time_offset_ms"].is_number());
  EXPECT_NEAR(j["time_offset_ms"].get<double>(), 40.0, 5.0);
  EXPECT_GT(j["time_offset_std_ms"].get<double>(), 0.0);
  EXPECT_GT(j["time_offset_excitation_deg_s"].get<double>(), 1.0);
  const nlohmann::json& rate = j["timeline"][0]["pair_rate_deg_s"];
  ASSERT_EQ(rate.size(), 3u);
  EXPECT_NEAR(rate[0].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(rate[1].get<double>(), -0.2, 1e-12);
  EXPECT_NEAR(rate[2].get<double>(), meanYawRate((c.t_ns - 100 * kMs) * 1e-9, c.t_ns * 1e-9) / kDeg,
              1e-9);
}

}  // namespace
}  // namespace vcalib
