// Sanity of the test-side KITTI raw truth (recorded/kitti_raw_truth) on the real drives and on
// synthetic inputs with a known answer.
#include "recorded/kitti_raw_truth.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_paths.h"

namespace vcalib::test {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string rawDrive(const char* name) {
  return sharedDataDir() + "/kitti_raw/2011_09_26/" + name;
}

KittiDriveTruth load(const std::string& dir) {
  KittiDriveTruth truth;
  std::string why;
  EXPECT_TRUE(loadKittiDriveTruth(dir, &truth, &why)) << why;
  return truth;
}

// GIVEN the real drive 0013 (144 OXTS records, a lidar scan every 10th frame: 0, 10, ..., 90)
// WHEN its truth is computed
// THEN every scan gives a road plane with KITTI's published camera height (1.65 m, Geiger et al.
//   2013, Fig. 3) within 5 cm, thousands of inliers with ~cm residuals, and a normal within 2 deg
//   of the IMU's up axis, their mean within 1.5 deg (measured 0.4-1.5 and 0.93 deg: the body
//   pitches on its suspension, and the IMU-to-velodyne calibration is good to a few tenths)
TEST(KittiRawTruth, Drive0013RoadPlaneMatchesPublishedHeightAndImuUp) {
  VCALIB_REQUIRE_SHARED_DATA();
  const KittiDriveTruth truth = load(rawDrive("2011_09_26_drive_0013_sync"));
  ASSERT_EQ(truth.frames.size(), 144u);
  ASSERT_GE(truth.roads.size(), 10u);
  const Eigen::Vector3d body_up_C = truth.R_ImuToC.col(2);
  for (const KittiRoadTruth& r : truth.roads) {
    SCOPED_TRACE("scan " + std::to_string(r.frame));
    EXPECT_NEAR(r.height_m, 1.65, 0.05);
    EXPECT_GT(r.inliers, 2000);
    EXPECT_LT(r.rms_m, 0.025);
    EXPECT_LT(angleDeg(r.up_C, body_up_C), 2.0);
    EXPECT_LT(r.up_C.y(), -0.9);  // up is -y in the camera (y points down)
  }
  EXPECT_LT(angleDeg(meanRoadUp(truth), body_up_C), 1.5);
}

// GIVEN each real drive
// WHEN the per-frame motion directions are computed from OXTS and the calibration
// THEN they point forward (+z in the camera) and scatter about their mean by 0.05-0.5 deg RMS, as
//   the README describes for the frame-to-frame noise of the OXTS velocities
TEST(KittiRawTruth, MotionDirectionScatterIsSmall) {
  VCALIB_REQUIRE_SHARED_DATA();
  for (const char* name : {"2011_09_26_drive_0013_sync", "2011_09_26_drive_0001_sync"}) {
    SCOPED_TRACE(name);
    const KittiDriveTruth truth = load(rawDrive(name));
    const Eigen::Vector3d mean = meanMotionDirection(truth, 5.0);
    EXPECT_GT(mean.z(), 0.99);
    double sum2 = 0;
    int n = 0;
    for (const KittiFrameTruth& f : truth.frames) {
      if (f.speed_m_s < 5.0) continue;
      sum2 += std::pow(angleDeg(f.motion_dir_C, mean), 2);
      ++n;
    }
    ASSERT_GT(n, 100);
    const double rms_deg = std::sqrt(sum2 / n);
    EXPECT_GT(rms_deg, 0.05);
    EXPECT_LT(rms_deg, 0.5);
    // The body's forward axis and its motion agree within a degree (no sideslip to speak of).
    EXPECT_LT(angleDeg(mean, truth.R_ImuToC.col(0)), 1.0);
  }
}

// GIVEN the real drives, whose README figures are ~11.7 m/s (0013) and ~9.7 m/s (0001)
// WHEN speed, yaw rate and acceleration are read per frame
// THEN the mean speeds match, 0013's mean |yaw rate| is ~1 deg/s, wu and af agree with the
//   heading's and the speed's rates of change, and every pair of 0013 is eligible at 3 deg/s and
//   1 m/s^2 while the 0.57 deg/s default keeps about a third
TEST(KittiRawTruth, SpeedYawRateAndEligibilityMatchTheReadme) {
  VCALIB_REQUIRE_SHARED_DATA();
  const KittiDriveTruth d13 = load(rawDrive("2011_09_26_drive_0013_sync"));
  const KittiDriveTruth d01 = load(rawDrive("2011_09_26_drive_0001_sync"));
  ASSERT_EQ(d01.frames.size(), 108u);
  EXPECT_TRUE(d01.roads.empty());
  double v13 = 0, v01 = 0, w13 = 0;
  for (const KittiFrameTruth& f : d13.frames) v13 += f.speed_m_s, w13 += std::abs(f.yaw_rate_rad_s);
  for (const KittiFrameTruth& f : d01.frames) v01 += f.speed_m_s;
  EXPECT_NEAR(v13 / d13.frames.size(), 11.7, 0.3);
  EXPECT_NEAR(v01 / d01.frames.size(), 9.7, 0.3);
  EXPECT_NEAR(w13 / d13.frames.size() / kDeg, 1.0, 0.3);
  // The fields are the ones meant: wu is the heading's rate, af the speed's (central differences).
  double yaw_rate_err = 0, accel_err = 0;
  for (size_t k = 1; k + 1 < d13.frames.size(); ++k) {
    const KittiFrameTruth &a = d13.frames[k - 1], &f = d13.frames[k], &b = d13.frames[k + 1];
    const double dt_s = b.t_s - a.t_s;
    yaw_rate_err +=
        std::abs(std::remainder(b.heading_rad - a.heading_rad, 2 * M_PI) / dt_s - f.yaw_rate_rad_s);
    accel_err += std::abs((b.speed_m_s - a.speed_m_s) / dt_s - f.accel_m_s2);
  }
  EXPECT_LT(yaw_rate_err / (d13.frames.size() - 2) / kDeg, 0.2);  // measured 0.10 deg/s
  EXPECT_LT(accel_err / (d13.frames.size() - 2), 0.1);  // measured 0.03; mean |af| is 0.31
  const int64_t pairs = static_cast<int64_t>(d13.frames.size()) - 1;
  EXPECT_GE(eligiblePairs(d13, 5.0, 3.0 * kDeg, 1.0), pairs - 5);
  const int64_t strict = eligiblePairs(d13, 5.0, 0.573 * kDeg, 1.0);
  EXPECT_GT(strict, pairs / 6);
  EXPECT_LT(strict, pairs / 2);
}

// GIVEN 15 s of records at 10 Hz (+-5 ms jitter) of a heading that weaves (0.4 Hz, 3 deg/s peak)
//   and a yaw rate that is its derivative 40 ms earlier
// WHEN the lag is fitted
// THEN it is 40 ms within 1 ms; with the rate unshifted, 0 within 1 ms
TEST(KittiRawTruth, YawRateLagOfASyntheticDrive) {
  for (const double lag_s : {0.04, 0.0}) {
    KittiDriveTruth truth;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> jitter(-0.005, 0.005);
    const double w = 2.0 * M_PI * 0.4, amp = 3.0 * M_PI / 180.0;
    for (int k = 0; k < 150; ++k) {
      KittiFrameTruth f;
      f.t_s = 0.1 * k + jitter(rng);
      // About pi, wrapped into [-pi, pi] as OXTS gives it: the fit unwraps.
      f.heading_rad = std::remainder(amp / w * std::sin(w * f.t_s) + 3.13, 2.0 * M_PI);
      f.yaw_rate_rad_s = amp * std::cos(w * (f.t_s - lag_s));
      truth.frames.push_back(f);
    }
    EXPECT_NEAR(yawRateLagMs(truth), 1e3 * lag_s, 1.0);
  }
}

// GIVEN a synthetic scan: a road plane tilted 0.3 deg about the velodyne's y axis and 1 deg about
//   its x axis at 1.73 m below the sensor with 1 cm noise, plus 30% clutter (cars, kerbs) up to
//   0.3 m above it
// WHEN the plane is fitted with an identity velodyne-to-camera calibration
// THEN the normal is within 0.05 deg of the truth and the height within 5 mm: the clutter is
//   rejected
TEST(KittiRawTruth, PlaneFitRejectsClutter) {
  KittiDriveTruth calib;
  calib.R_VeloToC.setIdentity();
  calib.t_VeloToC.setZero();
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.3 * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d::UnitX()) *
                            Eigen::Vector3d::UnitZ();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(4.0, 25.0), y(-4.0, 4.0), u(0.0, 1.0), up(0.08, 0.3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 6000; ++i) {
    const double px = x(rng), py = y(rng);
    // On the plane n.p = -1.73.
    double pz = (-1.73 - n.x() * px - n.y() * py) / n.z() + noise(rng);
    if (u(rng) < 0.3) pz += up(rng);
    points.emplace_back(px, py, pz);
  }
  points.emplace_back(NAN, 0.f, 0.f);  // a broken return must be ignored
  KittiRoadTruth road;
  ASSERT_TRUE(fitRoadPlane(points, calib, &road));
  EXPECT_LT(angleDeg(road.up_C, n), 0.05);
  EXPECT_NEAR(road.height_m, 1.73, 0.005);
}

// GIVEN a drive folder whose parent has no calib files, and one with a truncated OXTS record
// WHEN the truth is loaded
// THEN it fails naming the missing or malformed file
TEST(KittiRawTruth, MissingOrMalformedFilesAreNamed) {
  const std::string root = scratchDir();
  const std::string drive = root + "/2011_09_26/2011_09_26_drive_0001_sync";
  std::filesystem::create_directories(drive + "/oxts/data");
  KittiDriveTruth truth;
  std::string why;
  EXPECT_FALSE(loadKittiDriveTruth(drive, &truth, &why));
  EXPECT_NE(why.find("calib_cam_to_cam.txt: cannot open"), std::string::npos) << why;

  std::ofstream(root + "/2011_09_26/calib_cam_to_cam.txt") << "R_rect_00: 1 0 0 0 1 0 0 0 1\n";
  std::ofstream(root + "/2011_09_26/calib_velo_to_cam.txt") << "R: 1 0 0 0 1 0 0 0 1\nT: 0 0 0\n";
  std::ofstream(root + "/2011_09_26/calib_imu_to_velo.txt") << "R: 1 0 0 0 1 0 0 0 1\nT: 0 0 0\n";
  std::ofstream(drive + "/oxts/timestamps.txt") << "2011-09-26 13:02:25.000000000\n";
  std::ofstream(drive + "/oxts/data/0000000000.txt") << "1 2 3\n";
  EXPECT_FALSE(loadKittiDriveTruth(drive, &truth, &why));
  EXPECT_NE(why.find("0000000000.txt: 3 numbers, expected 30"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib::test
