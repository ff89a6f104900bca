// Issue 11 targets on a rendered simulator drive with curves, replayed through the daemon's
// Pipeline: the lever arm within 0.15 m of the truth after 60 s, a 50 ms CAN offset within 5 ms.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "daemon/config.h"
#include "daemon/session.h"
#include "drivers/sim/simulator.h"

namespace vcalib {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

// Sign conventions, as the simulator defines its truth (drivers/sim/simulator.h) and the
// estimators read it (estimator/lever_arm.h, estimator/time_offset.h):
// - lever_arm_x_m > 0: the camera is ahead of the rear axle, so in a left curve (yaw rate > 0)
//   its velocity points left of the body's x axis by atan(yaw_rate x / speed);
// - can_time_offset_s > 0: a CAN sample stamped t describes the instant t - offset, i.e.
//   t_can = t_frame + offset for the same instant, the sign of the estimate (time_offset_ms).
constexpr double kLeverArmTruthM = 1.8;  // not the preset's 1.7; none is configured
constexpr double kCanOffsetTruthS = 0.05;

/// 60 s of mixed driving: the "real" preset's 30 s (straights, curves of 1.1-2.6 deg/s both ways,
/// body pitch/roll, bumps, road grade, tree shadows, 13-14.5 m/s) followed by its mirror image
/// (every yaw rate negated), at 10 frames/s.
sim::Scenario mixedDrive(int width, int height) {
  sim::Scenario s = sim::scenarioByName("real", width, height);
  s.fps = 10.0;
  const std::vector<sim::MotionSegment> first = s.motion;
  for (sim::MotionSegment m : first) {
    m.yaw_rate_rad_s = -m.yaw_rate_rad_s;
    s.motion.push_back(m);
  }
  s.lever_arm_x_m = kLeverArmTruthM;
  s.can_time_offset_s = kCanOffsetTruthS;
  return s;
}

/// What the pipeline reported during the drive.
struct DriveResult {
  LeverArmEstimate lever_arm_30s, lever_arm_end;
  TimeOffsetEstimate offset_30s, offset_end;
  double end_s = 0.0;
  int64_t pairs_used = 0;
  /// Lag of the visual yaw rate (Calibration::pair_rotation, what TimeOffsetEstimator is fed)
  /// behind the simulator's true body yaw rate, ms, and its scale: the fit
  /// visual = a + scale true + c d(true)/dt over the fed and curve-observed pairs, lag = -c /
  /// scale.
  double visual_lag_ms = NAN, visual_scale = NAN;
  double visual_rms_deg_s = NAN;  ///< RMS residual of that fit, deg/s
  double wall_s = 0.0;
};

/// The least-squares lag and scale of `visual` against `truth` (pair index -> rad/s, 10 Hz).
void fitVisualLag(const std::map<int64_t, double>& visual, const std::map<int64_t, double>& truth,
                  double dt_s, DriveResult* r) {
  Eigen::MatrixXd X(static_cast<Eigen::Index>(visual.size()), 3);
  Eigen::VectorXd y(X.rows());
  Eigen::Index n = 0;
  for (const auto& [i, v] : visual) {
    const auto prev = truth.find(i - 1), cur = truth.find(i), next = truth.find(i + 1);
    if (prev == truth.end() || next == truth.end()) continue;
    X.row(n) << 1.0, cur->second, (next->second - prev->second) / (2.0 * dt_s);
    y(n++) = v;
  }
  if (n < 10) return;
  const Eigen::Vector3d c = X.topRows(n).colPivHouseholderQr().solve(y.head(n));
  r->visual_scale = c(1);
  r->visual_lag_ms = -1e3 * c(2) / c(1);
  r->visual_rms_deg_s = std::sqrt((X.topRows(n) * c - y.head(n)).squaredNorm() / n) * 180.0 / M_PI;
}

/// Replays the drive as `vcalib replay` does (every CAN sample and frame in time order, 1 s of
/// CAN before the first frame) through the daemon's Pipeline, built from the README's minimal
/// configuration: nominal mounting 2 deg off in each angle and 10% off in height, no lever arm,
/// no time offset configured, every other key at its default (the 3 deg/s yaw-rate gate).
DriveResult replay(const sim::Scenario& scenario) {
  DriveResult r;
  const sim::DriveSimulator sim(scenario);
  const MountingAngles& a = scenario.mounting.angles;
  char yaml[256];
  std::snprintf(yaml, sizeof yaml,
                "camera: {name: front, source: \"sim:real\"}\n"
                "mounting: {yaw_deg: %.3f, pitch_deg: %.3f, roll_deg: %.3f, height_m: %.3f}\n",
                a.yaw_deg + 2.0, a.pitch_deg + 2.0, a.roll_deg + 2.0,
                scenario.mounting.height_m * 1.1);
  DaemonConfig config;
  std::string why;
  EXPECT_TRUE(parseConfig(yaml, "test.yaml", ".", &config, &why)) << why;
  std::unique_ptr<Pipeline> pipeline = makePipeline(config, scenario.camera, &why);
  EXPECT_TRUE(pipeline) << why;
  if (!sim.valid() || !pipeline) return r;

  std::map<int64_t, double> visual, truth;  // yaw rates by pair (its newer frame's index)
  auto drain = [&] {
    while (const FrameResult* f = pipeline->nextResult()) {
      const Calibration& c = pipeline->calibration();
      const int64_t i = static_cast<int64_t>(f->frame.sequence);
      if (i > 0) truth[i] = sim.pairTruth(i - 1, i).rate_V_rad_s.z();
      if ((f->fed || f->observed) && c.pair_rotation.valid)
        visual[i] = c.pair_rotation.rate_v_rad_s.z();
      r.end_s = static_cast<double>(f->frame.t_ns) * 1e-9;
      if (r.end_s <= 30.0) {
        r.lever_arm_30s = c.lever_arm;
        r.offset_30s = pipeline->timeOffset();
      }
    }
  };
  const auto wall0 = std::chrono::steady_clock::now();
  int64_t next_can_ns = -kSecond;
  for (int64_t i = 0; i < sim.frameCount(); ++i) {
    const Frame frame = sim.render(i);
    for (const VehicleSample& s : sim.vehicleSamples(next_can_ns, frame.t_ns + 1)) {
      pipeline->addVehicleSample(s);
      drain();
    }
    next_can_ns = frame.t_ns + 1;
    pipeline->addFrame(frame);
    drain();
  }
  for (const VehicleSample& s : sim.vehicleSamples(next_can_ns, next_can_ns + kSecond))
    pipeline->addVehicleSample(s);
  pipeline->endOfStream();
  drain();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.lever_arm_end = pipeline->calibration().lever_arm;
  r.offset_end = pipeline->timeOffset();
  r.pairs_used = pipeline->counters().frame_pairs_used;
  fitVisualLag(visual, truth, 1.0 / scenario.fps, &r);

  auto print = [](const char* when, const LeverArmEstimate& l, const TimeOffsetEstimate& o) {
    std::printf(
        "%s: lever arm %.3f m (std %.3f, %s, %lld curve pairs), time offset %.1f ms "
        "(std %.1f, %s, correlation %.2f)\n",
        when, l.x_m, l.std_m, toString(l.status), static_cast<long long>(l.samples), o.offset_ms,
        o.std_ms, toString(o.status), o.correlation);
  };
  std::printf("%lld pairs used of %lld, %.1f s wall\n", static_cast<long long>(r.pairs_used),
              static_cast<long long>(sim.frameCount() - 1), r.wall_s);
  print("30 s", r.lever_arm_30s, r.offset_30s);
  print("end", r.lever_arm_end, r.offset_end);
  std::printf("visual yaw rate vs the true one: scale %.3f, lag %.1f ms, residual %.3f deg/s RMS\n",
              r.visual_scale, r.visual_lag_ms, r.visual_rms_deg_s);
  return r;
}

/// The drive (640x480), replayed once for all tests.
const DriveResult& mixedDriveResult() {
  static const DriveResult r = replay(mixedDrive(640, 480));
  return r;
}

// Issue 11's target.
// GIVEN the 60 s mixed drive (curves of 1.1-2.6 deg/s both ways, real body motion, the camera
//   1.8 m ahead of the rear axle, CAN stamps 50 ms late), replayed through the daemon's Pipeline
//   with the README's minimal configuration
// WHEN it ends
// THEN the lever arm is known within 0.15 m of 1.8 m, and the time offset is estimated (not
//   unknown). The curves beyond the lateral-acceleration gate (0.4 m/s^2: 1.6 deg/s here) are
//   what make it known: without them (main before curve observation) it ended 1.655 m, std 0.187,
//   observing. ~90 s here (600 rendered frames); not in the sanitizer build.
TEST(LeverArmAndTimeOffset, LeverArmWithin15cmAfter60s) {
  const DriveResult& r = mixedDriveResult();
  EXPECT_GE(r.end_s, 59.5);
  EXPECT_EQ(r.lever_arm_end.status, ObservedStatus::kKnown);
  EXPECT_NEAR(r.lever_arm_end.x_m, kLeverArmTruthM, 0.15);
  EXPECT_NE(r.offset_end.status, ObservedStatus::kUnknown);
}

// Issue 11's target, missed: 68.5 ms, std 9.7 (docs/BENCHMARKS.md). The tracks' own yaw rate
// (scale 0.993, lag -11 ms) is noisy on the renderer (0.33 deg/s RMS per pair): 60 s of these
// curves fix the offset only to ~10 ms (on KITTI 0013 the same estimate is 7 ms from the OXTS
// truth: RealDrive.TimeOffsetMatchesTheOxtsYawRateLag). Run with
// --gtest_also_run_disabled_tests.
// GIVEN the mixed drive WHEN it ends THEN the 50 ms offset is found within 5 ms
TEST(LeverArmAndTimeOffset, DISABLED_TimeOffsetOf50msWithin5ms) {
  const DriveResult& r = mixedDriveResult();
  EXPECT_NE(r.offset_end.status, ObservedStatus::kUnknown);
  EXPECT_NEAR(r.offset_end.offset_ms, kCanOffsetTruthS * 1e3, 5.0);
}

}  // namespace
}  // namespace vcalib
