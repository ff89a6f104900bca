// Tests of writeDrive: the files of a simulated drive and their contents.
#include "drivers/sim/drive_writer.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_paths.h"
#include "vcalib/drivers/can/candump_log.h"

namespace vcalib::sim {
namespace {

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(DriveWriter, WritesFramesTimestampsIntrinsicsCanMotionAndTruth) {
  Scenario s = frontCameraScenario(96, 72);
  s.camera.k1 = -0.1;
  s.fps = 10.0;
  s.motion = {MotionSegment{0.3, 12.0, 12.0, 0.0}};
  DriveSimulator sim(s);
  const std::string dir = test::scratchDir();
  std::string why;
  ASSERT_TRUE(writeDrive(sim, dir, &why)) << why;

  const std::vector<std::string> ts = lines(dir + "/frames/timestamps.txt");
  ASSERT_EQ(ts.size(), 3u);
  EXPECT_EQ(ts[0], "1700000000.000000000");
  EXPECT_EQ(ts[1], "1700000000.100000000");
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/frames/%06d.png", i);
    const cv::Mat png = cv::imread(dir + name, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(png.empty()) << name;
    EXPECT_EQ(cv::norm(png, sim.render(i).gray, cv::NORM_INF), 0.0) << name;
  }

  cv::FileStorage fs(dir + "/intrinsics.yaml", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat K, D;
  fs["camera_matrix"] >> K;
  fs["distortion_coefficients"] >> D;
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 96);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 72);
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), s.camera.fx);
  EXPECT_DOUBLE_EQ(K.at<double>(1, 2), s.camera.cy);
  EXPECT_DOUBLE_EQ(D.at<double>(0), -0.1);

  const std::vector<std::string> motion = lines(dir + "/motion.csv");
  ASSERT_GE(motion.size(), 2u);
  EXPECT_EQ(motion[0], "t,speed_m_s,yaw_rate_rad_s");
  EXPECT_EQ(motion.size() - 1, sim.vehicleSamples(0, 400'000'000).size());
  EXPECT_EQ(motion[1].rfind("1700000000.000000000,", 0), 0u);

  const std::vector<std::string> can = lines(dir + "/can.log");
  ASSERT_FALSE(can.empty());
  CanFrame frame;
  std::string iface;
  ASSERT_TRUE(parseCandumpLine(can.front(), &frame, &iface, &why)) << why << ": " << can.front();
  EXPECT_EQ(iface, "vcan0");
  EXPECT_GE(frame.t_ns, kDriveEpochS * 1'000'000'000);  // the frames' clock
  EXPECT_LT(frame.t_ns, kDriveEpochS * 1'000'000'000 + 400'000'000);
  EXPECT_FALSE(lines(dir + "/vehicle.dbc").empty());

  const std::vector<std::string> truth = lines(dir + "/truth.csv");
  ASSERT_EQ(truth.size(), 4u);
  EXPECT_EQ(truth[0],
            "t,yaw_deg,pitch_deg,roll_deg,height_m,speed_m_s,yaw_rate_rad_s,body_pitch_deg,"
            "body_roll_deg,road_pitch_deg,velocity_yaw_deg,lever_arm_x_m,can_time_offset_s");
  std::stringstream row(truth[2]);
  std::vector<double> v;
  for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 13u);
  EXPECT_NEAR(v[0], 1700000000.1, 1e-6);
  EXPECT_DOUBLE_EQ(v[2], 5.0);    // pitch
  EXPECT_DOUBLE_EQ(v[4], 1.4);    // height
  EXPECT_NEAR(v[5], 12.0, 1e-9);  // true speed
}

TEST(DriveWriter, FailsWithTheFileNameWhenTheFolderCannotBeCreated) {
  DriveSimulator sim(frontCameraScenario(32, 24));
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/file") << "x";
  std::string why;
  EXPECT_FALSE(writeDrive(sim, dir + "/file/drive", &why));
  EXPECT_NE(why.find("file/drive"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib::sim
