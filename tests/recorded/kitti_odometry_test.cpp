// Tests of the KITTI odometry reader on the shared sequence and on synthetic files.
#include "vcalib/drivers/recorded/kitti_odometry.h"

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "test_paths.h"
#include "vcalib/drivers/recorded/image_folder_source.h"

namespace vcalib::recorded {
namespace {

constexpr double kPi = 3.14159265358979323846;
const char* kP0 = "7.188560e+02 0 6.071928e+02 0 0 7.188560e+02 1.852157e+02 0 0 0 1 0";
const char* kP1 = "7.188560e+02 0 6.071928e+02 -3.861448e+02 0 7.188560e+02 1.852157e+02 0 0 0 1 0";

TEST(KittiOdometry, SharedSequenceTurnsAbout98Degrees) {
  VCALIB_REQUIRE_SHARED_DATA();
  const std::string dir = test::sharedDataDir() + "/kitti_odometry_turn";
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(loadKittiOdometry(dir, {}, &drive, &why)) << why;
  ASSERT_TRUE(drive.camera.has_value());
  EXPECT_EQ(drive.camera->width, 1241);
  EXPECT_EQ(drive.camera->height, 376);
  EXPECT_DOUBLE_EQ(drive.camera->fx, 718.856);
  EXPECT_DOUBLE_EQ(drive.camera->fy, 718.856);
  EXPECT_DOUBLE_EQ(drive.camera->cx, 607.1928);
  EXPECT_DOUBLE_EQ(drive.camera->cy, 185.2157);
  EXPECT_FALSE(drive.camera->hasDistortion());
  ASSERT_TRUE(drive.frames);
  EXPECT_EQ(drive.frames->frameCount(), 51);
  EXPECT_EQ(drive.frames->framePeriodNs(), 100000000);  // no times.txt: 10 Hz
  ASSERT_EQ(drive.poses.size(), 51u);
  ASSERT_EQ(drive.vehicle.size(), 50u);

  // Heading change straight from the last pose: the camera's z axis in the world (x right,
  // z forward); a left turn moves it towards -x.
  const Eigen::Vector3d z = drive.poses.back().R_CtoW.col(2);
  const double heading_deg = std::atan2(-z.x(), z.z()) * 180 / kPi;
  double yaw_deg = 0, distance_m = 0;
  for (const auto& s : drive.vehicle) {
    ASSERT_TRUE(s.has_speed && s.has_yaw_rate);
    EXPECT_GT(s.speed_m_s, 1.0);   // the car keeps moving through the turn
    EXPECT_LT(s.speed_m_s, 25.0);  // urban KITTI driving
    EXPECT_LT(std::abs(s.yaw_rate_rad_s), 1.0);
    yaw_deg += s.yaw_rate_rad_s * 0.1 * 180 / kPi;
    distance_m += s.speed_m_s * 0.1;
  }
  EXPECT_NEAR(std::abs(yaw_deg), 98, 3);  // README: the car turns ~98 degrees (to the right)
  EXPECT_NEAR(yaw_deg, heading_deg, 1.0);
  EXPECT_LT(yaw_deg, 0);  // right turn: negative yaw (counter-clockwise positive)
  // The path is longer than the chord between the first and last positions, but not much.
  const double chord_m = (drive.poses.back().p_W - drive.poses.front().p_W).norm();
  EXPECT_GT(distance_m, chord_m);
  EXPECT_LT(distance_m, chord_m * 1.3);
  // Sample times lie in the middle of each frame interval.
  EXPECT_EQ(drive.vehicle[0].t_ns, 50000000);
  EXPECT_EQ(drive.vehicle[49].t_ns, 4950000000LL);

  Frame f;
  ASSERT_EQ(drive.frames->read(&f, 0), 0);
  EXPECT_EQ(f.gray.cols, 1241);
  EXPECT_EQ(f.t_ns, 0);
}

TEST(KittiOdometry, VehicleSamplesFromSyntheticPoses) {
  // A camera driving a left circle of radius 20 m at 10 m/s: yaw rate 0.5 rad/s.
  std::vector<PoseSample> poses;
  const double r = 20, v = 10, w = v / r;
  for (int i = 0; i < 5; ++i) {
    const double t = i * 0.1, a = w * t;
    PoseSample p;
    p.t_ns = static_cast<int64_t>(i) * 100000000;
    p.R_CtoW = Eigen::AngleAxisd(a, -Eigen::Vector3d::UnitY()).toRotationMatrix();
    p.p_W = Eigen::Vector3d(-r * (1 - std::cos(a)), 0, r * std::sin(a));  // turning to -x
    poses.push_back(p);
  }
  const auto s = vehicleSamplesFromPoses(poses);
  ASSERT_EQ(s.size(), 4u);
  const double chord_speed = 2 * r * std::sin(w * 0.1 / 2) / 0.1;
  for (const auto& x : s) {
    EXPECT_NEAR(x.speed_m_s, chord_speed, 1e-9);
    EXPECT_NEAR(x.yaw_rate_rad_s, w, 1e-9);
  }
  EXPECT_EQ(s[2].t_ns, 250000000);
  // Driving backwards gives negative speed.
  std::vector<PoseSample> back{poses[0], poses[0]};
  back[1].p_W = Eigen::Vector3d(0, 0, -1);
  back[1].t_ns = 500000000;
  EXPECT_NEAR(vehicleSamplesFromPoses(back)[0].speed_m_s, -2.0, 1e-12);
}

TEST(KittiOdometryCalib, LabelledAndUnlabelled) {
  std::vector<double> P;
  std::string why;
  const std::string unlabelled = std::string(kP0) + "\n" + kP1;  // no final newline
  ASSERT_TRUE(parseKittiOdometryCalib(unlabelled, "calib.txt", 1, &P, &why)) << why;
  EXPECT_DOUBLE_EQ(P[3], -386.1448);
  const std::string labelled =
      std::string("P0: ") + kP0 + "\nP1: " + kP1 + "\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  ASSERT_TRUE(parseKittiOdometryCalib(labelled, "calib.txt", 0, &P, &why)) << why;
  EXPECT_DOUBLE_EQ(P[0], 718.856);
  EXPECT_DOUBLE_EQ(P[3], 0);
  EXPECT_FALSE(parseKittiOdometryCalib(labelled, "calib.txt", 2, &P, &why));
  EXPECT_EQ(why, "calib.txt: no line P2:");
  EXPECT_FALSE(parseKittiOdometryCalib(unlabelled, "calib.txt", 3, &P, &why));
  EXPECT_EQ(why, "calib.txt: no line 4 (P3, unlabelled)");
  EXPECT_FALSE(parseKittiOdometryCalib("1 2 3\n", "calib.txt", 0, &P, &why));
  EXPECT_EQ(why, "calib.txt:1: P0 has 3 values, expected 12 (3x4 row-major)");
  EXPECT_FALSE(parseKittiOdometryCalib("1 0 2 0 0 1 x 0 0 0 1 0\n", "calib.txt", 0, &P, &why));
  EXPECT_EQ(why, "calib.txt:1: field 7 'x' is not a finite number");
  EXPECT_FALSE(parseKittiOdometryCalib("1 0 2 0 0 1 2 0 0 0 0 0\n", "calib.txt", 0, &P, &why));
  EXPECT_EQ(why, "calib.txt:1: P0 is not of the form [fx 0 cx tx; 0 fy cy ty; 0 0 1 tz]");
}

TEST(KittiPoses, ErrorsNameTheLine) {
  std::vector<PoseSample> p;
  std::string why;
  const std::string id = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  ASSERT_TRUE(parseKittiPoses(id + "1 0 0 0.5 0 1 0 0 0 0 1 2\n", "poses.txt", &p, &why)) << why;
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].p_W, Eigen::Vector3d(0.5, 0, 2));
  EXPECT_FALSE(parseKittiPoses("", "poses.txt", &p, &why));
  EXPECT_EQ(why, "poses.txt: no poses (empty file)");
  EXPECT_FALSE(parseKittiPoses(id + "1 0 0 0\n", "poses.txt", &p, &why));
  EXPECT_EQ(why, "poses.txt:2: 4 values, expected 12 (3x4 row-major)");
  EXPECT_FALSE(parseKittiPoses(id + "2 0 0 0 0 1 0 0 0 0 1 0\n", "poses.txt", &p, &why));
  EXPECT_EQ(why.rfind("poses.txt:2: rotation is not orthonormal", 0), 0u) << why;
  EXPECT_FALSE(parseKittiPoses(id + "-1 0 0 0 0 1 0 0 0 0 1 0\n", "poses.txt", &p, &why));
  EXPECT_EQ(why.rfind("poses.txt:2: rotation is not orthonormal", 0), 0u) << why;
  EXPECT_FALSE(parseKittiPoses(id + "1 0 0 0 0 1 0 0 0 0 1 nan\n", "poses.txt", &p, &why));
  EXPECT_EQ(why, "poses.txt:2: field 12 'nan' is not a finite number");
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A small sequence: image_0/ with n images, labelled calib.txt, times.txt, poses.txt.
std::string makeSequence(int n) {
  const std::string dir = test::scratchDir();
  std::filesystem::create_directories(dir + "/image_0");
  std::string times, poses;
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/image_0/%06d.png", i);
    cv::imwrite(dir + name, cv::Mat(20, 40, CV_8UC1, cv::Scalar(i)));
    times += std::to_string(i * 0.105) + "\n";
    poses += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(i * 1.05) + "\n";
  }
  writeFile(dir + "/calib.txt", std::string("P0: ") + kP0 + "\nP1: " + kP1 + "\n");
  writeFile(dir + "/times.txt", times);
  writeFile(dir + "/poses.txt", poses);
  return dir;
}

TEST(KittiOdometry, SyntheticSequenceWithTimes) {
  const std::string dir = makeSequence(4);
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(loadKittiOdometry(dir, {}, &drive, &why)) << why;
  EXPECT_EQ(drive.camera->width, 40);
  EXPECT_EQ(drive.camera->height, 20);
  ASSERT_EQ(drive.vehicle.size(), 3u);
  for (const auto& s : drive.vehicle) {
    EXPECT_NEAR(s.speed_m_s, 10.0, 1e-6);
    EXPECT_NEAR(s.yaw_rate_rad_s, 0.0, 1e-12);
  }
  EXPECT_EQ(drive.poses[3].t_ns, 315000000);
}

TEST(KittiOdometry, ErrorsNameTheFile) {
  const std::string dir = makeSequence(3);
  RecordedDrive drive;
  std::string why;
  KittiOdometryOptions opt;
  opt.camera = 2;
  EXPECT_FALSE(loadKittiOdometry(dir, opt, &drive, &why));
  EXPECT_EQ(why, dir + ": no image folder image_2/ for camera 2");
  opt.camera = 7;
  EXPECT_FALSE(loadKittiOdometry(dir, opt, &drive, &why));
  EXPECT_EQ(why, dir + ": invalid KITTI options: camera must be 0..3");

  writeFile(dir + "/poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 1\n");
  EXPECT_FALSE(loadKittiOdometry(dir, {}, &drive, &why));
  EXPECT_EQ(why, dir + "/poses.txt: 2 poses for 3 images in " + dir + "/image_0");
  writeFile(dir + "/times.txt", "0\n0.1\n0.1\n");
  EXPECT_FALSE(loadKittiOdometry(dir, {}, &drive, &why));
  EXPECT_EQ(why.rfind(dir + "/times.txt:3: timestamp 0.100000000 s is not after line 2", 0), 0u)
      << why;
  std::filesystem::remove(dir + "/calib.txt");
  EXPECT_FALSE(loadKittiOdometry(dir, {}, &drive, &why));
  EXPECT_EQ(why.rfind(dir + "/calib.txt: cannot open", 0), 0u) << why;
  EXPECT_FALSE(drive.frames) << "a failed load leaves the drive unchanged";
}

}  // namespace
}  // namespace vcalib::recorded
