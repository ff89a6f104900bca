// Tests of the Pipeline with a fake calibrator: pairing, gating, motion handed over, restore.
#include "vcalib/core/pipeline.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr int64_t kMs = 1'000'000;

// Records what it is fed; calibrated after `converge_after` pairs.
class FakeCalibrator : public PairCalibrator {
 public:
  explicit FakeCalibrator(int converge_after, bool observes_curves = true)
      : converge_after_(converge_after), observes_curves_(observes_curves) {
    cal_.R_VtoC = rotationFromMounting({0, 5, 0});
  }
  const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion& motion,
                          PairDiagnostics* diag) override {
    motions.push_back(motion);
    pairs.emplace_back(prev.sequence, cur.sequence);
    ++cal_.frame_pairs_fed;
    cal_.t_ns = cur.t_ns;
    if (visual_yaw_rate) {
      cal_.pair_rotation.valid = true;
      cal_.pair_rotation.t0_ns = prev.t_ns;
      cal_.pair_rotation.t1_ns = cur.t_ns;
      cal_.pair_rotation.rate_v_rad_s = {0.0, 0.0, visual_yaw_rate(prev.t_ns, cur.t_ns)};
    }
    if (diag) diag->stage_ms[0] = 1.0;
    if (cal_.frame_pairs_fed >= converge_after_)
      cal_.status = CalibrationStatus::kCalibrated;
    else
      cal_.status = CalibrationStatus::kCalibrating;
    return cal_;
  }
  bool observesCurves() const override { return observes_curves_; }
  const Calibration& observeCurve(const Frame& prev, const Frame& cur, const PairMotion& motion,
                                  PairDiagnostics* diag) override {
    observed_motions.push_back(motion);
    observed.emplace_back(prev.sequence, cur.sequence);
    if (diag) diag->stage_ms[0] = 1.0;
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
  /// When set: the pair's visual yaw rate (mean over [t0, t1]), published as pair_rotation.
  std::function<double(int64_t, int64_t)> visual_yaw_rate;
  std::vector<PairMotion> motions, observed_motions;
  std::vector<std::pair<uint64_t, uint64_t>> pairs, observed;

 private:
  int converge_after_;
  bool observes_curves_;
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

// The results the pipeline has ready, in order.
std::vector<FrameResult> drain(Pipeline* p) {
  std::vector<FrameResult> out;
  while (const FrameResult* r = p->nextResult()) out.push_back(*r);
  return out;
}

// Feeds a drive: CAN at 50 Hz from -1 s on (the acceleration gate needs 0.5 s of history),
// frames at 30 Hz from 0 s on, in time order, then the end of the stream; speed(t) and yaw(t)
// given by functions. The results, in order.
template <typename SpeedFn, typename YawFn>
std::vector<FrameResult> drive(Pipeline* p, int frames, SpeedFn speed, YawFn yaw,
                               uint64_t skip_seq = 0) {
  std::vector<FrameResult> results;
  auto keep = [&] {
    for (const FrameResult& r : drain(p)) results.push_back(r);
  };
  int64_t can_t = -1000 * kMs;
  for (int i = 0; i < frames; ++i) {
    const int64_t t = static_cast<int64_t>(i) * 33 * kMs;
    while (can_t <= t) {
      p->addVehicleSample(sample(can_t, speed(can_t * 1e-9), yaw(can_t * 1e-9)));
      can_t += 20 * kMs;
      keep();
    }
    if (skip_seq != 0 && static_cast<uint64_t>(i) == skip_seq) continue;
    p->addFrame(frame(static_cast<uint64_t>(i), t));
    keep();
  }
  p->endOfStream();
  keep();
  return results;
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

// GIVEN 1 s straight, then 1 s in a curve of 2.3 deg/s at 15 m/s (0.6 m/s^2 of lateral
//   acceleration: past the 0.4 m/s^2 gate, within the 3 deg/s yaw-rate gate), then 1 s in a
//   curve of 5.7 deg/s (past the yaw-rate gate)
// WHEN driven through the pipeline
// THEN the first curve's pairs are not fed but observed (the lever arm and time offset see them),
//   counted as lateral_accel_too_high and as curve_pairs_observed, with their motion and time;
//   the sharper curve's pairs are neither
TEST(Pipeline, PairsPastOnlyTheLateralAccelerationGateAreObservedNotFed) {
  auto cal = std::make_unique<FakeCalibrator>(1000);
  FakeCalibrator* fake = cal.get();
  Pipeline p(std::move(cal), options());
  const std::vector<FrameResult> results = drive(
      &p, 91, [](double) { return 15.0; },
      [](double t) { return t < 1.0   ? 0.0
                            : t < 2.0 ? 0.04
                                      : 0.1; });
  const PipelineCounters& n = p.counters();
  const auto rej = p.gateRejections();
  EXPECT_GT(n.curve_pairs_observed, 25);
  EXPECT_EQ(rej.at("lateral_accel_too_high"), n.curve_pairs_observed);
  EXPECT_GT(rej.at("yaw_rate_too_high"), 25);
  EXPECT_GT(n.frame_pairs_used, 25);
  EXPECT_EQ(static_cast<int64_t>(fake->observed.size()), n.curve_pairs_observed);
  EXPECT_EQ(static_cast<int64_t>(fake->pairs.size()), n.frame_pairs_used);
  EXPECT_EQ(n.measuredPairs(), n.frame_pairs_used + n.curve_pairs_observed);
  EXPECT_NEAR(n.stage_ms_sum[0], static_cast<double>(n.measuredPairs()), 1e-9);
  // Observed: past 0.4 m/s^2 (0.0267 rad/s at 15 m/s), within 3 deg/s; fed: within 0.4 m/s^2.
  for (const PairMotion& m : fake->observed_motions) {
    EXPECT_TRUE(m.yaw_rate_known);
    EXPECT_GT(m.yaw_rate_rad_s * 15.0, 0.4);
    EXPECT_LE(m.yaw_rate_rad_s, 3.0 * M_PI / 180.0);
  }
  for (const PairMotion& m : fake->motions) EXPECT_LE(std::abs(m.yaw_rate_rad_s) * 15.0, 0.4);
  int observed = 0;
  for (const FrameResult& r : results) {
    EXPECT_FALSE(r.fed && r.observed);
    if (!r.observed) continue;
    ++observed;
    EXPECT_EQ(r.gate, GateReason::kLateralAccelTooHigh);
  }
  EXPECT_EQ(observed, n.curve_pairs_observed);

  // A calibrator that does not observe curves (the OpenCV baseline) is not asked to.
  auto plain = std::make_unique<FakeCalibrator>(1000, false);
  FakeCalibrator* plain_fake = plain.get();
  Pipeline q(std::move(plain), options());
  drive(
      &q, 91, [](double) { return 15.0; },
      [](double t) { return t < 1.0   ? 0.0
                            : t < 2.0 ? 0.04
                                      : 0.1; });
  EXPECT_EQ(q.counters().curve_pairs_observed, 0);
  EXPECT_TRUE(plain_fake->observed.empty());
  EXPECT_EQ(q.gateRejections().at("lateral_accel_too_high"), rej.at("lateral_accel_too_high"));
}

TEST(Pipeline, StaleVehicleDataIsRejected) {
  Pipeline p(std::make_unique<FakeCalibrator>(1000), options());
  for (int64_t t = -1000 * kMs; t <= 0; t += 20 * kMs) p.addVehicleSample(sample(t, 15.0));
  p.addFrame(frame(0, 0));
  p.addFrame(frame(1, 33 * kMs));
  p.addFrame(frame(2, 500 * kMs));  // vehicle data ended at 0 ms
  p.endOfStream();
  EXPECT_EQ(drain(&p).size(), 3u);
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
    p.addFrame(frame(i, t));
    for (const FrameResult& r : drain(&p)) changes += r.status_changed;
  }
  p.endOfStream();
  for (const FrameResult& r : drain(&p)) changes += r.status_changed;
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
  for (int i = 0; i < 5; ++i) {
    p.addFrame(frame(i, i * 33 * kMs));
    EXPECT_EQ(drain(&p).size(), 1u);  // nothing to wait for
  }
  ASSERT_EQ(fake->motions.size(), 4u);
  EXPECT_FALSE(fake->motions[0].speed_known);
}

// KITTI raw timing: frames every 104 ms (KITTI: 100-107 ms), the vehicle sample of each frame
// 3 ms after it (OXTS and camera are within +-5 ms), so the newest sample before a frame is 101 ms
// older than it: more than VehicleBufferOptions::max_extrapolation_ns (100 ms) can hold.
void kittiLikeDrive(Pipeline* p, int frames, std::vector<FrameResult>* results) {
  for (int i = -10; i < frames; ++i) {
    const int64_t t = i * 104 * kMs;
    if (i >= 0) p->addFrame(frame(i, t));
    for (const FrameResult& r : drain(p)) results->push_back(r);
    p->addVehicleSample(sample(t + 3 * kMs, 12.0));  // the next event: just after the frame
    for (const FrameResult& r : drain(p)) results->push_back(r);
  }
  p->endOfStream();
  for (const FrameResult& r : drain(p)) results->push_back(r);
}

// GIVEN 10 Hz frames whose vehicle sample comes 3 ms after each frame
// WHEN the frames wait for the sample after them (the default wait) and, for comparison, do not
// THEN with the wait every pair is fed with the true distance, one result per frame in order;
//   without it every pair is judged before its sample arrives and rejected as stale (the cause of
//   the vehicle_data_stale rejections on the KITTI raw drives)
TEST(Pipeline, FrameWaitsForTheVehicleSampleJustAfterIt) {
  auto cal = std::make_unique<FakeCalibrator>(1000);
  FakeCalibrator* fake = cal.get();
  Pipeline p(std::move(cal), options());
  std::vector<FrameResult> results;
  kittiLikeDrive(&p, 20, &results);
  ASSERT_EQ(results.size(), 20u);
  for (size_t i = 0; i < results.size(); ++i) EXPECT_EQ(results[i].frame.sequence, i);
  EXPECT_EQ(p.counters().frame_pairs, 19);
  EXPECT_EQ(p.counters().frame_pairs_used, 19);
  ASSERT_EQ(fake->motions.size(), 19u);
  for (const PairMotion& m : fake->motions) EXPECT_NEAR(m.distance_m, 12.0 * 0.104, 1e-9);

  PipelineOptions o = options();
  o.gating.max_vehicle_wait_ns = 0;
  Pipeline no_wait(std::make_unique<FakeCalibrator>(1000), o);
  results.clear();
  kittiLikeDrive(&no_wait, 20, &results);
  ASSERT_EQ(results.size(), 20u);
  EXPECT_EQ(no_wait.counters().frame_pairs_used, 0);
  EXPECT_EQ(no_wait.gateRejections().at("vehicle_data_stale"), 19);
}

// GIVEN vehicle data that stops at 1 s while 30 Hz frames go on
// WHEN frames arrive after the stop
// THEN each waits until the clock (the newer frames) has passed it by the wait, then is judged
//   stale; at the end of the stream the frames still waiting are judged; every pair gets one
//   reason, in frame order
TEST(Pipeline, WaitEndsAfterTheBoundWhenVehicleDataStops) {
  Pipeline p(std::make_unique<FakeCalibrator>(1000), options());
  int64_t can_t = -1000 * kMs;
  std::vector<FrameResult> results;
  const int64_t wait_ns = options().gating.max_vehicle_wait_ns;
  for (int i = 0; i < 60; ++i) {
    const int64_t t = i * 33 * kMs;
    for (; can_t <= t && can_t <= 1000 * kMs; can_t += 20 * kMs) {
      p.addVehicleSample(sample(can_t, 15.0));
      for (const FrameResult& r : drain(&p)) results.push_back(r);
    }
    p.addFrame(frame(i, t));
    for (const FrameResult& r : drain(&p)) {
      // A frame after the stop is judged only once this frame's time has passed it by the wait.
      if (r.frame.t_ns > 1000 * kMs) {
        EXPECT_GE(t - r.frame.t_ns, wait_ns);
      }
      results.push_back(r);
    }
  }
  EXPECT_EQ(p.pendingFrames(), 5u);  // 150 ms at 33 ms
  p.endOfStream();
  for (const FrameResult& r : drain(&p)) results.push_back(r);
  EXPECT_EQ(p.pendingFrames(), 0u);
  ASSERT_EQ(results.size(), 60u);
  int64_t stale = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].frame.sequence, i);
    // Held for at most 100 ms past the last sample (1 s): later ends are stale.
    const bool expect_stale = results[i].frame.t_ns > 1100 * kMs;
    EXPECT_EQ(results[i].gate == GateReason::kVehicleStale, expect_stale) << i;
    stale += expect_stale;
  }
  EXPECT_EQ(p.counters().frame_pairs, 59);
  EXPECT_EQ(p.counters().frame_pairs_used + stale, 59);
  EXPECT_EQ(p.gateRejections().at("vehicle_data_stale"), stale);
}

// GIVEN a frame waiting for vehicle data and no further event
// WHEN the clock is advanced (live: CLOCK_MONOTONIC) to just before and then to the end of the wait
// THEN the frame is released only at the end of the wait
TEST(Pipeline, AdvancingTheClockEndsTheWait) {
  Pipeline p(std::make_unique<FakeCalibrator>(1000), options());
  for (int64_t t = -1000 * kMs; t <= 0; t += 20 * kMs) p.addVehicleSample(sample(t, 15.0));
  p.addFrame(frame(0, 0));
  ASSERT_EQ(drain(&p).size(), 1u);  // the first frame has no pair: nothing to wait for
  p.addFrame(frame(1, 33 * kMs));
  p.advanceClock(33 * kMs + 149 * kMs);
  EXPECT_EQ(p.nextResult(), nullptr);
  p.advanceClock(33 * kMs + 150 * kMs);
  const FrameResult* r = p.nextResult();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->frame.sequence, 1u);
  EXPECT_TRUE(r->fed);  // held 33 ms past the last sample: within the extrapolation limit
}

// GIVEN a frame stamped far in the future (a bad timestamp) followed by normal frames
// WHEN no vehicle sample ever covers it
// THEN it blocks no more than kMaxPendingFrames frames and every frame still gets its result
TEST(Pipeline, BadFutureTimestampDoesNotBlockTheStream) {
  Pipeline p(std::make_unique<FakeCalibrator>(1000), options());
  for (int64_t t = -1000 * kMs; t <= 0; t += 20 * kMs) p.addVehicleSample(sample(t, 15.0));
  p.addFrame(frame(0, 0));
  p.addFrame(frame(1, 3'600'000 * kMs));  // an hour ahead
  size_t results = drain(&p).size();
  for (int i = 2; i < 200; ++i) {
    p.addFrame(frame(i, i * 33 * kMs));
    results += drain(&p).size();
    EXPECT_LE(p.pendingFrames(), Pipeline::kMaxPendingFrames);
  }
  p.endOfStream();
  results += drain(&p).size();
  EXPECT_EQ(results, 200u);
  EXPECT_EQ(p.counters().frame_pairs, 199);
}

// A drive with a speed ramp and a yaw-rate ramp (so that a time shift changes the motion), its
// vehicle samples stamped `stamp_shift_ns` late, replayed in time order on a pipeline with the
// given time offset. The motion of each judged pair.
std::vector<IntervalMotion> shiftedDrive(int64_t stamp_shift_ns, int64_t offset_ns) {
  PipelineOptions o = options();
  o.vehicle_time_offset_ns = offset_ns;
  o.gating.max_accel_m_s2 = 10.0;
  Pipeline p(std::make_unique<FakeCalibrator>(1000), o);
  std::vector<IntervalMotion> out;
  auto keep = [&] {
    for (const FrameResult& r : drain(&p))
      if (r.paired) out.push_back(r.motion);
  };
  int64_t can_t = -1000 * kMs;
  for (int i = 0; i < 30; ++i) {
    const int64_t t = i * 33 * kMs;
    for (; can_t <= t + 40 * kMs; can_t += 20 * kMs) {
      const double s = can_t * 1e-9;
      p.addVehicleSample(sample(can_t + stamp_shift_ns, 10.0 + 2.0 * s, 0.001 * s));
      keep();
    }
    p.addFrame(frame(i, t));
    keep();
  }
  p.endOfStream();
  keep();
  return out;
}

// GIVEN vehicle samples stamped 37 ms late (t_can = t_frame + 37 ms) and the same samples on
//   the frame clock
// WHEN the late ones go through a pipeline with vehicle.time_offset_ms = 37 and the others through
//   one without an offset
// THEN every pair's motion is the same; without the offset the late stamps change it (a shift of
//   37 ms on a 2 m/s^2 ramp is 0.074 m/s)
TEST(Pipeline, TimeOffsetMovesVehicleSamplesOntoTheFrameClock) {
  const std::vector<IntervalMotion> ref = shiftedDrive(0, 0);
  const std::vector<IntervalMotion> shifted = shiftedDrive(37 * kMs, 37 * kMs);
  const std::vector<IntervalMotion> uncorrected = shiftedDrive(37 * kMs, 0);
  ASSERT_EQ(ref.size(), 29u);
  ASSERT_EQ(shifted.size(), ref.size());
  ASSERT_EQ(uncorrected.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) {
    ASSERT_TRUE(ref[i].speed_known && ref[i].yaw_rate_known && ref[i].accel_known);
    EXPECT_EQ(shifted[i].speed_known, ref[i].speed_known);
    EXPECT_NEAR(shifted[i].distance_m, ref[i].distance_m, 1e-12);
    EXPECT_NEAR(shifted[i].speed_m_s, ref[i].speed_m_s, 1e-12);
    EXPECT_NEAR(shifted[i].yaw_rate_rad_s, ref[i].yaw_rate_rad_s, 1e-15);
    EXPECT_NEAR(shifted[i].accel_m_s2, ref[i].accel_m_s2, 1e-9);
    EXPECT_EQ(shifted[i].speed_gap_ns, ref[i].speed_gap_ns);
    EXPECT_GT(std::abs(uncorrected[i].speed_m_s - ref[i].speed_m_s), 0.07);
  }
}

// GIVEN a weaving drive (yaw rate 2 deg/s x sin(2 pi 0.3 Hz t), 10 m/s) whose CAN stamps are 40 ms
//   late, the images' yaw rate exact, no offset configured
// WHEN it goes through a pipeline with vehicle.apply_estimated_time_offset on, and one with it off
// THEN with it on the vehicle data is read with the estimate (40 ms within 1 ms) once it is in,
//   and the pairs' CAN yaw rate before the end matches the images' within 0.5%; with it off the
//   estimate is the same and the applied offset stays the configured 0
TEST(Pipeline, TheEstimatedTimeOffsetIsAppliedWhenAsked) {
  constexpr double kAmp = 2.0 * M_PI / 180.0, kOmega = 2.0 * M_PI * 0.3, kLateS = 0.04;
  auto visual = [](int64_t t0, int64_t t1) {
    const double a = t0 * 1e-9, b = t1 * 1e-9;
    return kAmp * (std::cos(kOmega * a) - std::cos(kOmega * b)) / (kOmega * (b - a));
  };
  for (const bool apply : {true, false}) {
    SCOPED_TRACE(apply ? "applied" : "not applied");
    auto fake = std::make_unique<FakeCalibrator>(1000);
    fake->visual_yaw_rate = visual;
    FakeCalibrator* f = fake.get();
    PipelineOptions o = options();
    o.apply_estimated_time_offset = apply;
    Pipeline p(std::move(fake), o);
    drive(
        &p, 450, [](double) { return 10.0; },
        [&](double t) { return kAmp * std::sin(kOmega * (t - kLateS)); });
    ASSERT_NE(p.timeOffset().status, ObservedStatus::kUnknown);
    EXPECT_NEAR(p.timeOffset().offset_ms, 40.0, 1.0);
    if (!apply) {
      EXPECT_EQ(p.timeOffsetAppliedNs(), 0);
      EXPECT_EQ(p.extras().time_offset_applied_ms, 0.0);
      continue;
    }
    EXPECT_NEAR(p.timeOffsetAppliedNs() * 1e-6, 40.0, 1.0);
    EXPECT_NEAR(p.extras().time_offset_applied_ms, 40.0, 1.0);
    ASSERT_EQ(f->motions.size(), f->pairs.size());
    // The last pairs before the end (at the very end the CAN stops at the last frame's stamp).
    for (size_t i = f->pairs.size() - 40; i + 5 < f->pairs.size(); ++i) {
      const int64_t t0 = static_cast<int64_t>(f->pairs[i].first) * 33 * kMs;
      const int64_t t1 = static_cast<int64_t>(f->pairs[i].second) * 33 * kMs;
      EXPECT_NEAR(f->motions[i].yaw_rate_rad_s, visual(t0, t1), 0.005 * kAmp) << i;
    }
  }
}

TEST(Pipeline, TimeOffsetBeyondOneSecondIsInvalid) {
  PipelineOptions o = options();
  std::string why;
  o.vehicle_time_offset_ns = -1000 * kMs;
  EXPECT_TRUE(o.isValid(&why)) << why;
  o.vehicle_time_offset_ns = 1001 * kMs;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("vehicle.time_offset_ms"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib
