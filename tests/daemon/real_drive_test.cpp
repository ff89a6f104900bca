// Replays of the real KITTI raw drives scored against truth computed from their own files: the
// real-roads targets (DISABLED_ where the estimator does not meet them yet) and today's figures as
// a floor.
#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>

#include <gtest/gtest.h>

#include "recorded/kitti_raw_truth.h"
#include "recorded/real_drive_score.h"
#include "test_paths.h"

namespace vcalib {
namespace {

using test::ReplayScore;

// What the real-roads target needs of the gate: KITTI's roads curve gently (~1 deg/s).
constexpr const char* kTargetGating = "gating: {max_yaw_rate_deg_s: 3, max_accel_m_s2: 1}";

struct DriveRun {
  test::KittiDriveTruth truth;
  test::RealDriveReference ref;
  ReplayScore score;
};

// Truth of `drive` (2011_09_26_drive_XXXX_sync), then a replay with the minimal configuration
// (nominal mounting at `start`) and `gating`, scored. Drive 0001 has no lidar: its height truth is
// 0013's (same car, same day, same calibration).
DriveRun replayScored(const std::string& drive, const std::string& method,
                      const std::string& gating, const std::string& estimator_extra = "",
                      const test::ReplayStart& start = {}) {
  const std::string date = test::sharedDataDir() + "/kitti_raw/2011_09_26/";
  DriveRun run;
  std::string why;
  test::KittiDriveTruth d13;
  EXPECT_TRUE(test::loadKittiDriveTruth(date + "2011_09_26_drive_0013_sync", &d13, &why)) << why;
  EXPECT_TRUE(test::loadKittiDriveTruth(date + drive, &run.truth, &why)) << why;
  run.ref = test::referenceOf(run.truth, test::meanRoadHeight(d13));
  nlohmann::json result;
  EXPECT_TRUE(test::replayDrive(
      date + drive, test::realDriveConfig(run.ref, method, gating, estimator_extra, start),
      test::scratchDir(), &result, &why))
      << why;
  if (!result.is_null()) run.score = test::scoreReplay(result, run.ref, run.truth.t0_s);
  return run;
}

double durationS(const test::KittiDriveTruth& truth) {
  return truth.frames.empty() ? 0.0 : truth.frames.back().t_s;
}

// What a replay of a drive must meet: the motion direction within motion_dir_max_deg, with lidar
// the road normal within road_normal_max_deg, the height within height_max_pct, >= 80% of the
// eligible pairs used and, when `calibrated` is asked, that status before the end of the drive.
struct Bounds {
  double motion_dir_max_deg;
  std::optional<double> road_normal_max_deg;
  double height_max_pct = 2.0;
  bool calibrated = false;
};

void expectWithin(const DriveRun& run, const Bounds& b) {
  const ReplayScore& s = run.score;
  EXPECT_LE(s.motion_dir_err_deg, b.motion_dir_max_deg);
  ASSERT_TRUE(s.height_err_pct.has_value());
  EXPECT_LE(std::abs(*s.height_err_pct), b.height_max_pct);
  EXPECT_GE(s.pairs_used, 0.8 * static_cast<double>(s.pairs_eligible));
  if (b.road_normal_max_deg) {
    ASSERT_TRUE(s.road_normal_err_deg.has_value());
    EXPECT_LE(*s.road_normal_err_deg, *b.road_normal_max_deg);
  }
  if (b.calibrated) {
    ASSERT_TRUE(s.first_calibrated_s.has_value());
    EXPECT_LT(*s.first_calibrated_s, durationS(run.truth));
  }
}

// The real-roads targets (issue 11) with lidar truth: motion direction <= 0.2 deg, road normal
// <= 0.25 deg, height <= 2%, >= 80% of the eligible pairs, calibrated before the end.
const Bounds kTargetsWithLidar{0.2, 0.25, 2.0, true};

// Replays drive 0013 from `start` with the defaults and checks the targets.
void expect0013Targets(const test::ReplayStart& start) {
  SCOPED_TRACE(testing::Message() << "start " << start.angle_off_deg << " deg, height x"
                                  << start.height_factor);
  expectWithin(replayScored("2011_09_26_drive_0013_sync", "vcalib", kTargetGating, "", start),
               kTargetsWithLidar);
}

// GIVEN the real drive 0013 (144 frames, ~11.7 m/s, gently curving, lidar) and the minimal
//   configuration with the nominal mounting 2 deg off in yaw, pitch and roll and 10% off in height
// WHEN it is replayed with the defaults (the gate the target names: 3 deg/s, 1 m/s^2; each pair's
//   motion direction from its tracks derotated by the vehicle's yaw rate)
// THEN the real-roads targets hold (measured 0.068 deg, 0.106 deg, +0.40%, 125 of 143 pairs,
//   calibrated at 11.2 s of 14.3; docs/BENCHMARKS.md, "Real drives (KITTI raw)")
TEST(RealDrive, Drive0013MeetsTheRealRoadsTargets) {
  VCALIB_REQUIRE_SHARED_DATA();
  expect0013Targets(test::kReplayStarts[0]);
}

// GIVEN drive 0013 and the other four starts of the real-drive figures (-2, 1, -1, 3 deg off in
//   every angle, height x0.9, 1.05, 0.95, 1.1)
// WHEN each is replayed with the defaults
// THEN the targets hold from each (measured: motion 0.087-0.170 deg, normal 0.160-0.214 deg,
//   height -1.10..+0.01%, calibrated at 10.8-12.6 s): the result does not hang on the start
TEST(RealDrive, Drive0013MeetsTheRealRoadsTargetsFromFourMoreStarts) {
  VCALIB_REQUIRE_SHARED_DATA();
  for (size_t i = 1; i < std::size(test::kReplayStarts); ++i)
    expect0013Targets(test::kReplayStarts[i]);
}

// GIVEN the real drive 0001 (108 frames, ~9.7 m/s, mostly straight, no lidar), the same setup
// WHEN it is replayed with the target's gate
// THEN the targets without lidar hold, the motion direction <= 0.2 deg (measured 0.535 against this
//   drive's OXTS truth, which lies 0.72 deg from drive 0013's: same car, camera and day; see
//   docs/BENCHMARKS.md)
TEST(RealDrive, DISABLED_Drive0001MeetsTheRealRoadsTargets) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectWithin(replayScored("2011_09_26_drive_0001_sync", "vcalib", kTargetGating),
               {0.2, std::nullopt});
}

// GIVEN drive 0001 and the targets' setup WHEN it is replayed
// THEN height and pairs hold, the motion direction is within 0.8 deg of this drive's OXTS truth
//   (measured 0.535 deg, 0.53-0.67 from the five starts; the images' rotation 0.62-0.75)
TEST(RealDrive, Drive0001Accuracy) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectWithin(replayScored("2011_09_26_drive_0001_sync", "vcalib", kTargetGating),
               {0.8, std::nullopt});
}

// GIVEN drive 0013 and the targets' setup with estimator.pair_rotation_source: images (each pair's
//   rotation refined by its tracks and used for the motion direction)
// WHEN it is replayed
// THEN the height and pairs hold, the motion direction is within 0.35 deg (measured 0.243,
//   0.23-0.27 from the five starts) and the road normal within 0.45 deg (measured 0.330): the
//   images' pitch and roll rates bias it (pitch -0.25, roll -0.22 deg), where the default's do not
TEST(RealDrive, Drive0013WithThePairRotationRefinedByTheImages) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectWithin(replayScored("2011_09_26_drive_0013_sync", "vcalib", kTargetGating,
                            ", pair_rotation_source: images"),
               {0.35, 0.45});
}

// GIVEN drives 0013 and 0001 and the targets' setup, with no time offset configured; the truth:
//   how late each drive's OXTS yaw rate is stamped against its own heading (yawRateLagMs: 58.3
//   and 56.9 ms; the heading is synchronous with the images, which the tracks' rotation agrees
//   with to ~7 ms)
// WHEN each is replayed
// THEN the camera-to-yaw-rate offset is estimated within 2.5 of its reported std of that, at most
//   25 ms (measured 51.2 ms, std 7.2, and 43.8 ms, std 9.5; with the rotation measured under the
//   CAN prior 0013 gave 37.3 ms, std 7.0, which follows the CAN's timing and fails this)
TEST(RealDrive, TimeOffsetMatchesTheOxtsYawRateLag) {
  VCALIB_REQUIRE_SHARED_DATA();
  for (const char* drive : {"2011_09_26_drive_0013_sync", "2011_09_26_drive_0001_sync"}) {
    SCOPED_TRACE(drive);
    const DriveRun run = replayScored(drive, "vcalib", kTargetGating);
    const double truth_ms = test::yawRateLagMs(run.truth);
    std::printf("%s: OXTS yaw rate lag %.1f ms; estimated %s %.1f ms (std %.1f)\n", drive, truth_ms,
                run.score.time_offset_status.c_str(), run.score.time_offset_ms.value_or(NAN),
                run.score.time_offset_std_ms.value_or(NAN));
    EXPECT_GT(truth_ms, 40.0);  // the truth itself: a lag of this size, not a failed fit
    EXPECT_LT(truth_ms, 80.0);
    EXPECT_NE(run.score.time_offset_status, "unknown");
    ASSERT_TRUE(run.score.time_offset_ms && run.score.time_offset_std_ms);
    EXPECT_NEAR(*run.score.time_offset_ms, truth_ms,
                std::min(25.0, 2.5 * *run.score.time_offset_std_ms));
  }
}

// The IEKF filter against the Miksch et al. 2010 filter on both drives, same setup and run:
// accuracy and the coverage of its published 95% interval (docs/BENCHMARKS.md, "The IEKF filter").
TEST(RealDrive, IekfFilterOnBothDrives) {
  VCALIB_REQUIRE_SHARED_DATA();
  for (const char* drive : {"2011_09_26_drive_0013_sync", "2011_09_26_drive_0001_sync"}) {
    const DriveRun p = replayScored(drive, "vcalib", kTargetGating, ", filter: paper003");
    const DriveRun k = replayScored(drive, "vcalib", kTargetGating, ", filter: iekf");
    const ReplayScore& a = p.score;
    const ReplayScore& b = k.score;
    std::printf(
        "%s paper003: %s motion %.3f normal %.3f height %.2f%% t_cal %.1f | iekf: %s motion %.3f "
        "normal %.3f height %.2f%% t_cal %.1f coverage (ypr) %.2f %.2f %.2f over %lld, NEES "
        "%.1f\n",
        drive, a.status.c_str(), a.motion_dir_err_deg, a.road_normal_err_deg.value_or(NAN),
        a.height_err_pct.value_or(NAN), a.first_calibrated_s.value_or(NAN), b.status.c_str(),
        b.motion_dir_err_deg, b.road_normal_err_deg.value_or(NAN), b.height_err_pct.value_or(NAN),
        b.first_calibrated_s.value_or(NAN), b.coverage(0), b.coverage(1), b.coverage(2),
        static_cast<long long>(b.covered_entries), b.nees);
    ASSERT_TRUE(b.height_err_pct.has_value());
    EXPECT_LE(std::abs(*b.height_err_pct), 2.0);
    EXPECT_GE(b.pairs_used, 0.8 * static_cast<double>(b.pairs_eligible));
  }
}

}  // namespace
}  // namespace vcalib
