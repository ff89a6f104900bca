// Tests of openRecordedDrive: layout detection and the parts each layout provides.
#include "vcalib/drivers/recorded/recorded_drive.h"

#include <cerrno>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_paths.h"
#include "vcalib/drivers/recorded/intrinsics.h"

namespace vcalib::recorded {
namespace {

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

CameraModel smallCamera(int w, int h) {
  CameraModel c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 50;
  c.cx = w / 2.0;
  c.cy = h / 2.0;
  c.k1 = -0.1;
  return c;
}

// The simulator drive layout: frames/%06d.png + frames/timestamps.txt, intrinsics.yaml,
// motion.csv, can.log, vehicle.dbc.
std::string makeSimLayout(int w, int h, int camera_w, int camera_h) {
  const std::string dir = test::scratchDir();
  std::filesystem::create_directories(dir + "/frames");
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/frames/%06d.png", i);
    cv::imwrite(dir + name, cv::Mat(h, w, CV_8UC1, cv::Scalar(i)));
  }
  writeFile(dir + "/frames/timestamps.txt", "0.000000000\n0.033333333\n0.066666667\n");
  std::string why;
  EXPECT_TRUE(saveIntrinsicsOpenCv(dir + "/intrinsics.yaml", smallCamera(camera_w, camera_h), &why))
      << why;
  writeFile(dir + "/motion.csv", "t,speed_m_s,yaw_rate_rad_s\n0,15,0\n0.02,15.1,0.001\n");
  writeFile(dir + "/can.log", "(0.000000) vcan0 0B4#0000000000001234\n");
  writeFile(dir + "/vehicle.dbc", "VERSION \"\"\n");
  return dir;
}

TEST(RecordedDrive, SimulatorLayoutProvidesEverything) {
  const std::string dir = makeSimLayout(40, 30, 40, 30);
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(openRecordedDrive(dir, {}, &drive, &why)) << why;
  ASSERT_TRUE(drive.frames);
  EXPECT_EQ(drive.frames->frameCount(), 3);
  ASSERT_TRUE(drive.camera);
  EXPECT_DOUBLE_EQ(drive.camera->k1, -0.1);
  ASSERT_EQ(drive.vehicle.size(), 2u);
  EXPECT_DOUBLE_EQ(drive.vehicle[1].speed_m_s, 15.1);
  EXPECT_EQ(drive.can_log_path, dir + "/can.log");
  EXPECT_EQ(drive.dbc_path, dir + "/vehicle.dbc");
  EXPECT_TRUE(drive.poses.empty());
  Frame f;
  ASSERT_EQ(drive.frames->read(&f, 0), 0);
  ASSERT_EQ(drive.frames->read(&f, 0), 0);
  EXPECT_EQ(f.t_ns, 33333333);
}

TEST(RecordedDrive, ImageSizeMustMatchTheIntrinsics) {
  const std::string dir = makeSimLayout(40, 30, 64, 48);
  RecordedDrive drive;
  std::string why;
  EXPECT_FALSE(openRecordedDrive(dir, {}, &drive, &why));
  EXPECT_EQ(why, dir + "/frames/000000.png: image is 40x30, expected 64x48");
}

TEST(RecordedDrive, OverridesAndErrors) {
  const std::string dir = makeSimLayout(40, 30, 40, 30);
  RecordedDriveOptions opt;
  opt.motion_csv_path = dir + "/other.csv";
  RecordedDrive drive;
  std::string why;
  EXPECT_FALSE(openRecordedDrive(dir, opt, &drive, &why));
  EXPECT_EQ(why.rfind(dir + "/other.csv: cannot open", 0), 0u) << why;
  writeFile(dir + "/other.csv", "t,speed_m_s,yaw_rate_rad_s\n0,3,0\n");
  ASSERT_TRUE(openRecordedDrive(dir, opt, &drive, &why)) << why;
  ASSERT_EQ(drive.vehicle.size(), 1u);
  EXPECT_DOUBLE_EQ(drive.vehicle[0].speed_m_s, 3);

  opt = {};
  opt.intrinsics_path = dir + "/cam.yaml";
  writeFile(opt.intrinsics_path, "image_width: 40\n");
  EXPECT_FALSE(openRecordedDrive(dir, opt, &drive, &why));
  EXPECT_EQ(why, dir + "/cam.yaml: key image_height is missing");
  EXPECT_FALSE(openRecordedDrive(dir + "/nothing", {}, &drive, &why));
  EXPECT_EQ(why, dir + "/nothing: no such file or folder");
  opt = {};
  opt.kitti_camera = 4;
  EXPECT_FALSE(openRecordedDrive(dir, opt, &drive, &why));
  EXPECT_EQ(why, dir + ": invalid options: kitti_camera must be 0..3");
  writeFile(dir + "/motion.csv", "t,speed_m_s,yaw_rate_rad_s\n0,15,0\n0,15,0\n");
  EXPECT_FALSE(openRecordedDrive(dir, {}, &drive, &why));
  EXPECT_EQ(why.rfind(dir + "/motion.csv:3: time", 0), 0u) << why;
}

TEST(RecordedDrive, DetectsKittiOdometryAndVideo) {
  VCALIB_REQUIRE_SHARED_DATA();
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(openRecordedDrive(test::sharedDataDir() + "/kitti_odometry_turn", {}, &drive, &why))
      << why;
  EXPECT_EQ(drive.description.rfind("KITTI odometry sequence", 0), 0u);
  EXPECT_EQ(drive.poses.size(), 51u);
  EXPECT_EQ(drive.vehicle.size(), 50u);
  ASSERT_TRUE(drive.camera);

  RecordedDriveOptions opt;
  opt.intrinsics_path = test::scratchDir() + "/cam.yaml";
  ASSERT_TRUE(saveIntrinsicsOpenCv(opt.intrinsics_path, smallCamera(640, 480), &why)) << why;
  EXPECT_FALSE(
      openRecordedDrive(test::sharedDataDir() + "/kitti_odometry_turn", opt, &drive, &why));
  EXPECT_EQ(why, test::sharedDataDir() +
                     "/kitti_odometry_turn/image_l/000000.png: image is 1241x376 but the "
                     "intrinsics are for 640x480");
  EXPECT_FALSE(openRecordedDrive(test::sharedDataDir() + "/highway_video/solidWhiteRight.mp4", opt,
                                 &drive, &why));
  EXPECT_EQ(why, test::sharedDataDir() +
                     "/highway_video/solidWhiteRight.mp4: frames are 960x540, expected 640x480");

  ASSERT_TRUE(openRecordedDrive(test::sharedDataDir() + "/highway_video/solidWhiteRight.mp4", {},
                                &drive, &why))
      << why;
  EXPECT_EQ(drive.description.rfind("video", 0), 0u);
  EXPECT_FALSE(drive.camera);
  EXPECT_TRUE(drive.vehicle.empty());
  EXPECT_EQ(drive.frames->frameCount(), 221);
}

}  // namespace
}  // namespace vcalib::recorded
