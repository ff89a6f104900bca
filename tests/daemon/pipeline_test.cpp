// Tests of the Pipeline with a fake calibrator: pairing, gating, motion handed over, restore.
#include "daemon/pipeline.h"

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr int64_t kMs = 1'000'000;

// Records what it is fed; calibrated after `converge_after` pairs.
class FakeCalibrator : public PairCalibrator {
 public:
  explicit FakeCalibrator(int converge_after) : converge_after_(converge_after) {
    cal_.R_VtoC = rotationFromMounting({0, 5, 0});
  }
  const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion& motion,
                          PairDiagnostics* diag) override {
    motions.push_back(motion);
    pairs.emplace_back(prev.sequence, cur.sequence);
    ++cal_.frame_pairs_fed;
    cal_.t_ns = cur.t_ns;
    if (diag) diag->stage_ms[0] = 1.0;
    if (cal_.frame_pairs_fed >= converge_after_)
      cal_.status = CalibrationStatus::kCalibrated;
    else
      cal_.status = CalibrationStatus::kCalibrating;
    return cal_;
  }
  const Calibration& calibration() const override { return cal_; }
  CalibratorState state() const override {
    CalibratorState s;
    s.status = cal_.status;
    s.measurements = cal_.frame_pairs_fed;
    return s;
  }
  bool restore(const CalibratorState& s, std::string* why) override {
    if (s.measurements < 0) {
      *why = "negative measurements";
      return false;
    }
    cal_.status = s.status;
    cal_.frame_pairs_fed = s.measurements;
    return true;
  }
  std::vector<PairMotion> motions;
  std::vector<std::pair<uint64_t, uint64_t>> pairs;

 private:
  int converge_after_;
  Calibration cal_;
};

PipelineOptions options() {
  PipelineOptions o;
  o.camera = "front";
  o.nominal.angles = {0, 5, 0};
  o.nominal.height_m = 1.4;
  return o;
}

VehicleSample sample(int64_t t_ns, double speed, double yaw = 0.0) {
  VehicleSample s;
  s.t_ns = t_ns;
  s.speed_m_s = speed;
  s.yaw_rate_rad_s = yaw;
  s.has_speed = s.has_yaw_rate = true;
  return s;
}

Frame frame(uint64_t seq, int64_t t_ns) {
  Frame f;
  f.sequence = seq;
  f.t_ns = t_ns;
  return f;
}

// Feeds a drive: CAN at 50 Hz from -1 s on (the acceleration gate needs 0.5 s of history),
// frames at 30 Hz from 0 s on, in time order; speed(t) and yaw(t) given by functions.
template <typename SpeedFn, typename YawFn>
void drive(Pipeline* p, int frames, SpeedFn speed, YawFn yaw, uint64_t skip_seq = 0) {
  int64_t can_t = -1000 * kMs;
  for (int i = 0; i < frames; ++i) {
    const int64_t t = static_cast<int64_t>(i) * 33 * kMs;
    while (can_t <= t) {
      p->addVehicleSample(sample(can_t, speed(can_t * 1e-9), yaw(can_t * 1e-9)));
      can_t += 20 * kMs;
    }
    if (skip_seq != 0 && static_cast<uint64_t>(i) == skip_seq) continue;
    p->addFrame(frame(static_cast<uint64_t>(i), t));
  }
}

TEST(Pipeline, FeedsConsecutiveStraightPairsWithTheirMotion) {
  auto cal = std::make_unique<FakeCalibrator>(1000);
  FakeCalibrator* fake = cal.get();
  Pipeline p(std::move(cal), options());
  drive(
      &p, 31, [](double) { return 15.0; }, [](double) { return 0.0; });
  EXPECT_EQ(p.counters().frames, 31);
  EXPECT_EQ(p.counters().frame_pairs_used, 30);
  ASSERT_EQ(fake->motions.size(), 30u);
  for (const PairMotion& m : fake->motions) {
    EXPECT_TRUE(m.speed_known);
    EXPECT_NEAR(m.distance_m, 15.0 * 0.033, 1e-9);
    EXPECT_NEAR(m.speed_m_s, 15.0, 1e-9);
  }
  EXPECT_EQ(fake->pairs.front(), std::make_pair(uint64_t{0}, uint64_t{1}));
  EXPECT_NEAR(p.counters().stage_ms_sum[0], 30.0, 1e-9);
}

TEST(Pipeline, CountsEachRejectionReason) {
  auto cal = std::make_unique<FakeCalibrator>(1000);
  FakeCalibrator* fake = cal.get();
  Pipeline p(std::move(cal), options());
  // 0..1 s slow, then a speed step (accelerating until 1.5 s), 1.5..2.5 s turning, then straight;
  // frame 80 dropped.
  drive(
      &p, 100, [](double t) { return t < 1.0 ? 2.0 : 15.0; },
      [](double t) { return t >= 1.5 && t < 2.5 ? 0.1 : 0.0; }, 80);
  const auto rej = p.gateRejections();
  EXPECT_GT(rej.at("speed_too_low"), 25);
  EXPECT_GT(rej.at("yaw_rate_too_high"), 25);
  EXPECT_EQ(rej.at("frames_not_consecutive"), 1);
  EXPECT_GT(rej.at("accel_too_high"), 10);
  int64_t total = 0;
  for (const auto& [k, n] : rej) total += n;
  EXPECT_EQ(total + p.counters().frame_pairs_used, p.counters().frame_pairs);
  EXPECT_EQ(static_cast<int64_t>(fake->motions.size()), p.counters().frame_pairs_used);
  for (const PairMotion& m : fake->motions) EXPECT_NEAR(m.speed_m_s, 15.0, 1e-9);
}

TEST(Pipeline, StaleVehicleDataIsRejected) {
  Pipeline p(std::make_unique<FakeCalibrator>(1000), options());
  for (int64_t t = -1000 * kMs; t <= 0; t += 20 * kMs) p.addVehicleSample(sample(t, 15.0));
  p.addFrame(frame(0, 0));
  p.addFrame(frame(1, 33 * kMs));
  p.addFrame(frame(2, 500 * kMs));  // vehicle data ended at 0 ms
  EXPECT_EQ(p.counters().frame_pairs_used, 1);
  EXPECT_EQ(p.gateRejections().at("vehicle_data_stale"), 1);
}

TEST(Pipeline, StatusChangeAndDriftReference) {
  Pipeline p(std::make_unique<FakeCalibrator>(10), options());
  int changes = 0;
  int64_t can_t = -1000 * kMs;
  for (int i = 0; i < 20; ++i) {
    const int64_t t = i * 33 * kMs;
    for (; can_t <= t; can_t += 20 * kMs) p.addVehicleSample(sample(can_t, 15.0));
    if (p.addFrame(frame(i, t)).status_changed) ++changes;
  }
  EXPECT_EQ(changes, 2);  // uncalibrated -> calibrating -> calibrated
  EXPECT_EQ(p.calibration().status, CalibrationStatus::kCalibrated);
  ASSERT_TRUE(p.drift().reference().has_value());
  EXPECT_NEAR(*p.drift().driftDeg(), 0.0, 1e-9);
  EXPECT_EQ(p.extras().drift_level, DriftLevel::kOk);
}

TEST(Pipeline, PersistAndRestore) {
  Pipeline a(std::make_unique<FakeCalibrator>(5), options());
  drive(
      &a, 20, [](double) { return 15.0; }, [](double) { return 0.0; });
  const PersistedState s = a.persistedState();
  EXPECT_EQ(s.calibrator.status, CalibrationStatus::kCalibrated);
  EXPECT_EQ(s.frames, 20);

  Pipeline b(std::make_unique<FakeCalibrator>(5), options());
  std::string why;
  ASSERT_TRUE(b.restore(s, &why)) << why;
  EXPECT_EQ(b.calibration().status, CalibrationStatus::kCalibrated);
  EXPECT_TRUE(b.drift().reference().has_value());
  EXPECT_EQ(b.persistedState().frames, 20);

  PersistedState other = s;
  other.camera = "rear";
  EXPECT_FALSE(b.restore(other, &why));
  EXPECT_NE(why.find("rear"), std::string::npos);
  other = s;
  other.nominal.angles.pitch_deg = 6.0;
  EXPECT_FALSE(b.restore(other, &why));
  EXPECT_NE(why.find("nominal"), std::string::npos);
  other = s;
  other.calibrator.measurements = -1;
  EXPECT_FALSE(b.restore(other, &why));
  EXPECT_NE(why.find("estimator"), std::string::npos);
}

// GIVEN a state saved while the estimate was 3 deg from its reference WHEN restored THEN the
// drift level is "alarm" at once, before any frame (a restart must not report "ok").
TEST(Pipeline, RestoredDriftLevelIsKnownBeforeTheFirstFrame) {
  Pipeline a(std::make_unique<FakeCalibrator>(5), options());
  drive(
      &a, 20, [](double) { return 15.0; }, [](double) { return 0.0; });
  PersistedState s = a.persistedState();
  s.reference_R_VtoC = rotationFromMounting({0, 8, 0});  // the fake estimates pitch 5

  Pipeline b(std::make_unique<FakeCalibrator>(5), options());
  std::string why;
  ASSERT_TRUE(b.restore(s, &why)) << why;
  ASSERT_TRUE(b.drift().driftDeg().has_value());
  EXPECT_NEAR(*b.drift().driftDeg(), 3.0, 1e-9);
  EXPECT_EQ(b.extras().drift_level, DriftLevel::kAlarm);
}

TEST(Pipeline, WithoutVehicleEveryConsecutivePairIsFedWithUnknownSpeed) {
  PipelineOptions o = options();
  o.gating.require_vehicle = false;
  auto cal = std::make_unique<FakeCalibrator>(1000);
  FakeCalibrator* fake = cal.get();
  Pipeline p(std::move(cal), o);
  for (int i = 0; i < 5; ++i) p.addFrame(frame(i, i * 33 * kMs));
  ASSERT_EQ(fake->motions.size(), 4u);
  EXPECT_FALSE(fake->motions[0].speed_known);
}

}  // namespace
}  // namespace vcalib
