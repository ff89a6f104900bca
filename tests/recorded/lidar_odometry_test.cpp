// The test-side lidar odometry (recorded/lidar_odometry) on a synthetic scene with a known motion
// and on the real drive 0013 against its OXTS record, and the vertical-angle correction's effect.
#include "recorded/lidar_odometry.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_paths.h"

namespace vcalib::test {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A street seen from the velodyne (x forward, y left, z up, 1.73 m above the road): the road and
// two house fronts 8 m left and 9 m right, with 1 m deep doorways 2 m wide every 7 m (their
// sides face along the street), sampled every 20 cm.
std::vector<Eigen::Vector3d> street() {
  std::vector<Eigen::Vector3d> w;
  for (double x = -40; x <= 60; x += 0.2) {
    for (double y = -9; y <= 8; y += 0.2) w.emplace_back(x, y, -1.73);
    const double recess = std::fmod(x + 100.0, 7.0) < 2.0 ? 1.0 : 0.0;
    for (double z = -1.73; z <= 4; z += 0.2) {
      w.emplace_back(x, 8.0 + recess, z);
      w.emplace_back(x, -9.0 - recess, z);
    }
  }
  for (double x0 = -40; x0 <= 60; x0 += 7.0)  // the doorways' sides
    for (double x : {x0 + 2.0 - std::fmod(100.0, 7.0), x0 - std::fmod(100.0, 7.0)})
      for (double d = 0; d <= 1.0; d += 0.2)
        for (double z = -1.73; z <= 4; z += 0.2) {
          w.emplace_back(x, 8.0 + d, z);
          w.emplace_back(x, -9.0 - d, z);
        }
  return w;
}

std::vector<Eigen::Vector3f> seenFrom(const std::vector<Eigen::Vector3d>& world,
                                      const Eigen::Isometry3d& pose) {
  std::vector<Eigen::Vector3f> out;
  const Eigen::Isometry3d inv = pose.inverse();
  for (const Eigen::Vector3d& p : world) out.push_back((inv * p).cast<float>());
  return out;
}

// GIVEN the synthetic street seen from two poses 11 m apart with a 1.5 deg turn, a 0.3 deg pitch
//   and a 3 cm rise, the velodyne -> camera calibration the identity, and an OXTS record that
//   says 10.5 m straight ahead (the initial guess 0.5 m and 1.5 deg off)
// WHEN the second scan is registered onto the first
// THEN the motion comes back within 5 mm and 0.005 deg, and its direction within 0.01 deg
TEST(LidarOdometry, SyntheticStreetMotionIsRecovered) {
  const std::vector<Eigen::Vector3d> world = street();
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.linear() = (Eigen::AngleAxisd(1.5 * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.3 * kDeg, Eigen::Vector3d::UnitY()))
                   .matrix();
  b.translation() = Eigen::Vector3d(11.0, 0.15, 0.03);
  KittiDriveTruth truth;  // R_VeloToC = I: camera and velodyne coincide
  for (int k = 0; k <= 10; ++k) {
    KittiFrameTruth f;
    f.t_s = 0.1 * k;
    f.speed_m_s = 10.5;
    f.motion_dir_C = Eigen::Vector3d::UnitX();
    truth.frames.push_back(f);
  }
  LidarChord c;
  ASSERT_TRUE(registerScans(seenFrom(world, Eigen::Isometry3d::Identity()), seenFrom(world, b), 0,
                            10, truth, 0, &c));
  EXPECT_LT((c.d_C - b.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(c.R_C.transpose() * b.linear()).angle(), 0.005 * kDeg);
  EXPECT_NEAR(c.yaw_rad, 1.5 * kDeg, 0.005 * kDeg);
  const Eigen::Matrix3d half = Eigen::AngleAxisd(0.75 * kDeg, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.15 * kDeg, Eigen::Vector3d::UnitY()).matrix();
  EXPECT_LT(angleDeg(c.dir_mid_C, half.transpose() * b.translation()), 0.01);
}

/// The chords of drive 0013, computed once for the tests below.
const std::vector<LidarChord>& drive0013Chords(KittiDriveTruth* truth_out) {
  static KittiDriveTruth truth;
  static std::vector<LidarChord> chords;
  static bool done = false;
  const std::string dir = sharedDataDir() + "/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";
  if (!done) {
    std::string why;
    EXPECT_TRUE(loadKittiDriveTruth(dir, &truth, &why)) << why;
    EXPECT_TRUE(lidarChords(dir, truth, +1, &chords, &why)) << why;
    done = true;
  }
  *truth_out = truth;
  return chords;
}

// GIVEN drive 0013's lidar scans (every 10th frame) and its OXTS record
// WHEN consecutive scans are registered
// THEN each 1 s chord agrees with OXTS: the distance within 1.5% of the integrated speed, the
//   heading change within 0.15 deg of the OXTS yaw's, the pitch change within 0.15 deg of the OXTS
//   pitch's (measured: 0.02-0.73%, 0.02-0.08 deg, 0.003-0.09 deg), with ~3 cm point-to-plane
//   residuals
TEST(LidarOdometry, Drive0013ChordsAgreeWithOxts) {
  VCALIB_REQUIRE_SHARED_DATA();
  KittiDriveTruth truth;
  const std::vector<LidarChord>& chords = drive0013Chords(&truth);
  ASSERT_EQ(chords.size(), truth.roads.size() - 1);
  for (const LidarChord& c : chords) {
    SCOPED_TRACE("chord " + std::to_string(c.from_frame) + "-" + std::to_string(c.to_frame));
    double distance_m = 0;
    for (int64_t k = c.from_frame; k < c.to_frame; ++k)
      distance_m += truth.frames[k].speed_m_s * (truth.frames[k + 1].t_s - truth.frames[k].t_s);
    const KittiFrameTruth &a = truth.frames[c.from_frame], &b = truth.frames[c.to_frame];
    EXPECT_NEAR(c.distance_m / distance_m, 1.0, 0.015);
    EXPECT_NEAR(c.yaw_rad, b.heading_rad - a.heading_rad, 0.15 * kDeg);
    // Body (IMU) axes: rotation about +y (left) is nose down, as OXTS's pitch.
    const Eigen::Matrix3d R_body = truth.R_ImuToC.transpose() * c.R_C * truth.R_ImuToC;
    const Eigen::AngleAxisd aa(R_body);
    EXPECT_NEAR((aa.angle() * aa.axis()).y(), b.pitch_rad - a.pitch_rad, 0.15 * kDeg);
    EXPECT_LT(c.rms_m, 0.05);
    EXPECT_GT(c.inliers, 2000);
  }
}

// GIVEN drive 0013
// WHEN the lidar odometry's mean motion direction is compared with OXTS's and with the road plane
// THEN it lies within 0.15 deg of OXTS's (measured 0.075: two truths, one without the IMU) and
//   within 0.08 deg of the corrected road plane (measured -0.023 deg), where the raw scans put the
//   plane 0.15 deg or more off the motion (measured 0.18): a car drives along its road, so the raw
//   plane is tilted and the correction (kVerticalAngleOffsetRad) is needed
TEST(LidarOdometry, Drive0013MotionRunsAlongTheCorrectedRoadPlane) {
  VCALIB_REQUIRE_SHARED_DATA();
  KittiDriveTruth truth;
  const Eigen::Vector3d forward = meanChordDirection(drive0013Chords(&truth));
  EXPECT_LT(angleDeg(forward, meanMotionDirection(truth, 5.0)), 0.15);
  const double elevation_deg = std::asin(forward.dot(meanRoadUp(truth))) / kDeg;
  EXPECT_LT(std::abs(elevation_deg), 0.08);

  Eigen::Vector3d raw_up = Eigen::Vector3d::Zero();
  const std::string dir = sharedDataDir() + "/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync/";
  for (const KittiRoadTruth& r : truth.roads) {
    char name[32];
    std::snprintf(name, sizeof name, "%010lld.bin", static_cast<long long>(r.frame));
    std::vector<Eigen::Vector3f> points;
    std::string why;
    ASSERT_TRUE(readVelodyne(dir + "velodyne_points/data/" + name, &points, &why)) << why;
    KittiRoadTruth raw;
    ASSERT_TRUE(fitRoadPlane(points, truth, &raw));
    raw_up += raw.up_C;
  }
  const double raw_elevation_deg = std::asin(forward.dot(raw_up.normalized())) / kDeg;
  EXPECT_GT(raw_elevation_deg, 0.15);
}

}  // namespace
}  // namespace vcalib::test
