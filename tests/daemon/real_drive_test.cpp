// Replays of the real KITTI raw drives scored against truth computed from their own files: the
// real-roads targets (DISABLED_ until the estimator meets them) and today's figures as a floor.
#include <cmath>
#include <cstdio>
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
// (nominal 2 deg and 10% off the truth) and `gating`, scored. Drive 0001 has no lidar: its height
// truth is 0013's (same car, same day, same calibration).
DriveRun replayScored(const std::string& drive, const std::string& method,
                      const std::string& gating, const std::string& estimator_extra = "") {
  const std::string date = test::sharedDataDir() + "/kitti_raw/2011_09_26/";
  DriveRun run;
  std::string why;
  test::KittiDriveTruth d13;
  EXPECT_TRUE(test::loadKittiDriveTruth(date + "2011_09_26_drive_0013_sync", &d13, &why)) << why;
  EXPECT_TRUE(test::loadKittiDriveTruth(date + drive, &run.truth, &why)) << why;
  run.ref = test::referenceOf(run.truth, test::meanRoadHeight(d13));
  nlohmann::json result;
  EXPECT_TRUE(test::replayDrive(date + drive,
                                test::realDriveConfig(run.ref, method, gating, estimator_extra),
                                test::scratchDir(), &result, &why))
      << why;
  if (!result.is_null()) run.score = test::scoreReplay(result, run.ref, run.truth.t0_s);
  return run;
}

double durationS(const test::KittiDriveTruth& truth) {
  return truth.frames.empty() ? 0.0 : truth.frames.back().t_s;
}

// The real-roads targets on a replayed drive, the motion direction within motion_dir_max_deg and,
// with lidar, the road normal within road_normal_max_deg: height <= 2%, >= 80% of the eligible
// pairs used and, when `calibrated` is asked, that status before the end of the drive.
void expectTargets(const std::string& drive, double motion_dir_max_deg,
                   std::optional<double> road_normal_max_deg, bool calibrated) {
  const DriveRun run = replayScored(drive, "vcalib", kTargetGating);
  const ReplayScore& s = run.score;
  EXPECT_LE(s.motion_dir_err_deg, motion_dir_max_deg);
  ASSERT_TRUE(s.height_err_pct.has_value());
  EXPECT_LE(std::abs(*s.height_err_pct), 2.0);
  EXPECT_GE(s.pairs_used, 0.8 * static_cast<double>(s.pairs_eligible));
  if (road_normal_max_deg) {
    ASSERT_TRUE(s.road_normal_err_deg.has_value());
    EXPECT_LE(*s.road_normal_err_deg, *road_normal_max_deg);
  }
  if (calibrated) {
    ASSERT_TRUE(s.first_calibrated_s.has_value());
    EXPECT_LT(*s.first_calibrated_s, durationS(run.truth));
  }
}

// GIVEN the real drive 0013 (144 frames, ~11.7 m/s, gently curving, lidar) and the minimal
//   configuration with the nominal mounting 2 deg off in yaw, pitch and roll and 10% off in height
// WHEN it is replayed with the gate the target needs (3 deg/s, 1 m/s^2)
// THEN the real-roads targets hold, the motion direction <= 0.2 deg
TEST(RealDrive, DISABLED_Drive0013MeetsTheRealRoadsTargets) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectTargets("2011_09_26_drive_0013_sync", 0.2, 0.25, true);
}

// GIVEN the real drive 0001 (108 frames, ~9.7 m/s, mostly straight, no lidar), the same setup
// WHEN it is replayed with the target's gate
// THEN the targets without lidar hold, the motion direction <= 0.2 deg
TEST(RealDrive, DISABLED_Drive0001MeetsTheRealRoadsTargets) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectTargets("2011_09_26_drive_0001_sync", 0.2, std::nullopt, false);
}

// The rotation-aware estimator, measured with the same setup (docs/BENCHMARKS.md, "Real drives
// (KITTI raw)", 2026-12-18: the road truth after KITTI's vertical-angle correction), asserted with
// a margin over the measured figures so that a regression fails. The nominal mounting starts 2.39
// deg off in motion direction.

// GIVEN drive 0013 and the targets' setup WHEN it is replayed
// THEN height and pairs hold, the motion direction is within 0.35 deg (measured 0.243 deg; the
//   pure-translation pair model 0.76) and the road normal within 0.45 deg (measured 0.330: the
//   pitch -0.25 and roll -0.22 deg off; 0.113 against the road plane of the uncorrected scans,
//   where it was also calibrated at 11.6 s; now it ends `calibrating`)
TEST(RealDrive, Drive0013Accuracy) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectTargets("2011_09_26_drive_0013_sync", 0.35, 0.45, false);
}

// GIVEN drive 0013 and the targets' setup with estimator.pair_rotation_source: vehicle (each pair
//   derotated by the vehicle's yaw rate alone, no visual refinement of its rotation)
// WHEN it is replayed
// THEN the motion direction and road-normal targets hold (measured 0.053 and 0.074 deg, 0.05-0.15
//   and 0.05-0.25 from five starts) and it is calibrated before the end, but the height is only
//   within 4% (measured +3.12%; -0.6..+3.2% from the five starts, where the refined rotation
//   keeps it within 1%): docs/BENCHMARKS.md, "Real drives (KITTI raw)"
TEST(RealDrive, Drive0013WithPairsDerotatedByTheVehicleYawRate) {
  VCALIB_REQUIRE_SHARED_DATA();
  const DriveRun run = replayScored("2011_09_26_drive_0013_sync", "vcalib", kTargetGating,
                                    ", pair_rotation_source: vehicle");
  const ReplayScore& s = run.score;
  EXPECT_LE(s.motion_dir_err_deg, 0.2);
  ASSERT_TRUE(s.road_normal_err_deg.has_value());
  EXPECT_LE(*s.road_normal_err_deg, 0.25);
  ASSERT_TRUE(s.height_err_pct.has_value());
  EXPECT_LE(std::abs(*s.height_err_pct), 4.0);
  EXPECT_GE(s.pairs_used, 0.8 * static_cast<double>(s.pairs_eligible));
  ASSERT_TRUE(s.first_calibrated_s.has_value());
  EXPECT_LT(*s.first_calibrated_s, durationS(run.truth));
}

// GIVEN drive 0001 and the targets' setup WHEN it is replayed
// THEN height and pairs hold, the motion direction is within 1.0 deg of this drive's OXTS truth
//   (measured 0.751 deg; but 0.05 deg from drive 0013's truth, same car, camera and day, whose
//   OXTS truth lies 0.72 deg from this drive's: see BENCHMARKS)
TEST(RealDrive, Drive0001Accuracy) {
  VCALIB_REQUIRE_SHARED_DATA();
  expectTargets("2011_09_26_drive_0001_sync", 1.0, std::nullopt, false);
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
