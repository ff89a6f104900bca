// Tests of the KITTI raw reader on a synthetic drive laid out like the KITTI raw devkit's.
#include "vcalib/drivers/recorded/kitti_raw.h"

#include <cerrno>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_paths.h"

namespace vcalib::recorded {
namespace {

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// As in 2011_09_26/calib_cam_to_cam.txt, camera 00 only, sizes made to match small images.
const char* kCalib = R"(calib_time: 09-Jan-2012 13:57:47
corner_dist: 9.950000e-02
S_00: 6.400000e+01 4.800000e+01
K_00: 9.842439e+02 0.000000e+00 6.900000e+02 0.000000e+00 9.808141e+02 2.331966e+02 0.000000e+00 0.000000e+00 1.000000e+00
D_00: -3.728755e-01 2.037299e-01 2.219027e-03 1.383707e-03 -7.233722e-02
R_00: 1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00
T_00: 2.573699e-16 -1.059758e-16 1.614870e-16
S_rect_00: 6.200000e+01 4.700000e+01
R_rect_00: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 -4.278459e-03 7.402527e-03 4.351614e-03 9.999631e-01
P_rect_00: 7.215377e+02 0.000000e+00 6.095593e+02 0.000000e+00 0.000000e+00 7.215377e+02 1.728540e+02 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00
)";

// An oxts line of 30 values with vf (field 9) and wu (field 23) set.
std::string oxtsLine(double vf, double wu) {
  std::string s;
  for (int i = 0; i < 30; ++i) {
    const double v = i == 8 ? vf : i == 22 ? wu : i * 0.5 + 0.25;
    s += (i ? " " : "") + std::to_string(v);
  }
  return s + "\n";
}

// date/drive_sync with image_00 (n frames of w x h), oxts, calib in the date folder.
std::string makeDrive(int n, int w, int h) {
  const std::string date = test::scratchDir() + "/2011_09_26";
  const std::string drive = date + "/2011_09_26_drive_0001_sync";
  std::filesystem::create_directories(drive + "/image_00/data");
  std::filesystem::create_directories(drive + "/oxts/data");
  std::string ts;
  for (int i = 0; i < n; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/image_00/data/%010d.png", i);
    cv::imwrite(drive + name, cv::Mat(h, w, CV_8UC1, cv::Scalar(10 * i)));
    std::snprintf(name, sizeof(name), "/oxts/data/%010d.txt", i);
    writeFile(drive + name, oxtsLine(10 + i, 0.01 * i));
    std::snprintf(name, sizeof(name), "2011-09-26 13:02:25.%09d\n", 100000000 * i + 12345);
    ts += name;
  }
  writeFile(drive + "/image_00/timestamps.txt", ts);
  writeFile(drive + "/oxts/timestamps.txt", ts);
  writeFile(date + "/calib_cam_to_cam.txt", kCalib);
  return drive;
}

TEST(KittiRaw, RectifiedDriveUsesPRect) {
  const std::string dir = makeDrive(3, 62, 47);
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(loadKittiRaw(dir, {}, &drive, &why)) << why;
  ASSERT_TRUE(drive.camera);
  EXPECT_EQ(drive.camera->width, 62);
  EXPECT_DOUBLE_EQ(drive.camera->fx, 721.5377);
  EXPECT_DOUBLE_EQ(drive.camera->cx, 609.5593);
  EXPECT_DOUBLE_EQ(drive.camera->cy, 172.854);
  EXPECT_FALSE(drive.camera->hasDistortion());
  ASSERT_EQ(drive.vehicle.size(), 3u);
  const int64_t t0 = 1317042145000012345LL;  // 2011-09-26 13:02:25.000012345 UTC
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(drive.vehicle[i].t_ns, t0 + 100000000LL * i);
    EXPECT_DOUBLE_EQ(drive.vehicle[i].speed_m_s, 10 + i);
    EXPECT_DOUBLE_EQ(drive.vehicle[i].yaw_rate_rad_s, 0.01 * i);
  }
  Frame f;
  ASSERT_EQ(drive.frames->read(&f, 0), 0);
  EXPECT_EQ(f.t_ns, t0);
  ASSERT_EQ(drive.frames->read(&f, 0), 0);
  EXPECT_EQ(f.t_ns, t0 + 100000000);
  EXPECT_EQ(f.gray.at<uint8_t>(0, 0), 10);
}

TEST(KittiRaw, UnrectifiedDriveUsesKAndD) {
  const std::string dir = makeDrive(2, 64, 48);
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(loadKittiRaw(dir, {}, &drive, &why)) << why;
  ASSERT_TRUE(drive.camera);
  EXPECT_DOUBLE_EQ(drive.camera->fx, 984.2439);
  EXPECT_DOUBLE_EQ(drive.camera->fy, 980.8141);
  EXPECT_DOUBLE_EQ(drive.camera->k1, -0.3728755);
  EXPECT_DOUBLE_EQ(drive.camera->k3, -0.07233722);
}

TEST(KittiRaw, ErrorsNameTheFileLineAndKey) {
  const std::string dir = makeDrive(2, 50, 40);
  const std::string calib =
      std::filesystem::path(dir).parent_path().string() + "/calib_cam_to_cam.txt";
  RecordedDrive drive;
  std::string why;
  EXPECT_FALSE(loadKittiRaw(dir, {}, &drive, &why));
  EXPECT_EQ(why, calib + ": images are 50x40, neither S_rect_00 (62x47) nor S_00 (64x48)");
  KittiRawOptions opt;
  opt.camera = 1;
  EXPECT_FALSE(loadKittiRaw(dir, opt, &drive, &why));
  EXPECT_EQ(why, dir + ": no image folder image_01/data/");

  CameraModel m;
  EXPECT_FALSE(parseKittiRawCalib("S_00: 1 2\n", "c.txt", 0, 1, 2, &m, &why));
  EXPECT_EQ(why, "c.txt: key S_rect_00 is missing");
  EXPECT_FALSE(parseKittiRawCalib("S_00: 1 2\nS_rect_00: 1 2 3\n", "c.txt", 0, 1, 2, &m, &why));
  EXPECT_EQ(why, "c.txt:2: key S_rect_00: 3 values, expected 2");
  EXPECT_FALSE(parseKittiRawCalib("S_00: 1 2\nS_rect_00: 1 2\nP_rect_00: 1 0 a\n", "c.txt", 0, 1, 2,
                                  &m, &why));
  EXPECT_EQ(why, "c.txt:3: key P_rect_00: field 3 'a' is not a finite number");
  EXPECT_FALSE(parseKittiRawCalib("S_00: 1 2\nS_00: 1 2\n", "c.txt", 0, 1, 2, &m, &why));
  EXPECT_EQ(why, "c.txt:2: key S_00 appears twice");
  EXPECT_FALSE(parseKittiRawCalib("S_00 1 2\n", "c.txt", 0, 1, 2, &m, &why));
  EXPECT_EQ(why, "c.txt:1: not a 'KEY: values' line");
}

TEST(KittiRaw, OxtsErrors) {
  const std::string dir = makeDrive(3, 62, 47);
  RecordedDrive drive;
  std::string why;
  writeFile(dir + "/oxts/data/0000000001.txt", "1 2 3\n");
  EXPECT_FALSE(loadKittiRaw(dir, {}, &drive, &why));
  EXPECT_EQ(why.rfind(dir + "/oxts/data/0000000001.txt:1: 3 values, expected 30", 0), 0u) << why;
  writeFile(dir + "/oxts/data/0000000001.txt", "");
  EXPECT_FALSE(loadKittiRaw(dir, {}, &drive, &why));
  EXPECT_EQ(why, dir + "/oxts/data/0000000001.txt: empty oxts file");
  // A lost OXTS file (a timestamp line without its file) is a gap in the vehicle data: file k
  // keeps timestamp line k + 1.
  std::filesystem::remove(dir + "/oxts/data/0000000001.txt");
  ASSERT_TRUE(loadKittiRaw(dir, {}, &drive, &why)) << why;
  ASSERT_EQ(drive.vehicle.size(), 2u);
  const int64_t t0 = 1317042145000012345LL;
  EXPECT_EQ(drive.vehicle[1].t_ns, t0 + 200000000LL);
  EXPECT_DOUBLE_EQ(drive.vehicle[1].speed_m_s, 12);
  // A file whose number has no timestamp line cannot be placed.
  std::filesystem::rename(dir + "/oxts/data/0000000002.txt", dir + "/oxts/data/0000000009.txt");
  EXPECT_FALSE(loadKittiRaw(dir, {}, &drive, &why));
  EXPECT_EQ(why, dir + "/oxts/timestamps.txt: 3 timestamps for 2 files in " + dir + "/oxts/data");
  drive = RecordedDrive{};
  writeFile(dir + "/oxts/timestamps.txt", "2011-09-26 13:02:25.1\n2011-09-26 13:02:25.0\n");
  EXPECT_FALSE(loadKittiRaw(dir, {}, &drive, &why));
  EXPECT_EQ(why.rfind(dir + "/oxts/timestamps.txt:2: timestamp", 0), 0u) << why;
  writeFile(dir + "/image_00/timestamps.txt", "2011-09-26 13:02:25.1\n");
  EXPECT_FALSE(loadKittiRaw(dir, {}, &drive, &why));
  EXPECT_EQ(why, dir + "/image_00/timestamps.txt: 1 timestamps for 3 images in " + dir +
                     "/image_00/data");
  EXPECT_FALSE(drive.frames);
}

}  // namespace
}  // namespace vcalib::recorded
