// Tests of the intrinsics readers (OpenCV FileStorage, ROS camera_info) and the OpenCV writer.
#include "vcalib/drivers/recorded/intrinsics.h"

#include <fstream>

#include <gtest/gtest.h>

#include "test_paths.h"

namespace vcalib::recorded {
namespace {

// As OpenCV's calibration sample writes it.
const char* kOpenCvYaml = R"(%YAML:1.0
---
calibration_time: "Sat 12 Dec 2026"
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.1e+02, 0., 6.4e+02, 0., 9.2e+02, 3.6e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -0.3, 0.1, 0.001, -0.002, 0.02 ]
)";

// As ROS camera_calibration writes it (ost.yaml).
const char* kRosYaml = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [500.5, 0, 320.25, 0, 501.5, 240.75, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.2, 0.003, 0.004, 0.05]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0]
)";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

std::string errorOf(const std::string& text) {
  CameraModel c;
  c.fx = 123;
  std::string why;
  EXPECT_FALSE(parseIntrinsics(text, "cam.yaml", &c, &why));
  EXPECT_EQ(c.fx, 123) << "the model must be unchanged on failure";
  return why;
}

TEST(Intrinsics, ReadsOpenCvFileStorage) {
  CameraModel c;
  std::string why;
  ASSERT_TRUE(parseIntrinsics(kOpenCvYaml, "cam.yaml", &c, &why)) << why;
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  EXPECT_DOUBLE_EQ(c.fx, 910);
  EXPECT_DOUBLE_EQ(c.fy, 920);
  EXPECT_DOUBLE_EQ(c.cx, 640);
  EXPECT_DOUBLE_EQ(c.cy, 360);
  EXPECT_DOUBLE_EQ(c.k1, -0.3);
  EXPECT_DOUBLE_EQ(c.k2, 0.1);
  EXPECT_DOUBLE_EQ(c.p1, 0.001);
  EXPECT_DOUBLE_EQ(c.p2, -0.002);
  EXPECT_DOUBLE_EQ(c.k3, 0.02);
}

TEST(Intrinsics, ReadsRosCameraInfo) {
  CameraModel c;
  std::string why;
  ASSERT_TRUE(parseIntrinsics(kRosYaml, "cam.yaml", &c, &why)) << why;
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.fx, 500.5);
  EXPECT_DOUBLE_EQ(c.fy, 501.5);
  EXPECT_DOUBLE_EQ(c.cx, 320.25);
  EXPECT_DOUBLE_EQ(c.cy, 240.75);
  EXPECT_DOUBLE_EQ(c.k1, 0.1);
  EXPECT_DOUBLE_EQ(c.k2, -0.2);
  EXPECT_DOUBLE_EQ(c.p1, 0.003);
  EXPECT_DOUBLE_EQ(c.p2, 0.004);
  EXPECT_DOUBLE_EQ(c.k3, 0.05);
}

TEST(Intrinsics, FourAndEightCoefficients) {
  CameraModel c;
  std::string why;
  ASSERT_TRUE(parseIntrinsics(replaced(kRosYaml, "cols: 5\n  data: [0.1, -0.2, 0.003, 0.004, 0.05]",
                                       "cols: 4\n  data: [0.1, -0.2, 0.003, 0.004]"),
                              "cam.yaml", &c, &why))
      << why;
  EXPECT_EQ(c.k3, 0);
  ASSERT_TRUE(parseIntrinsics(replaced(replaced(kRosYaml, "plumb_bob", "rational_polynomial"),
                                       "cols: 5\n  data: [0.1, -0.2, 0.003, 0.004, 0.05]",
                                       "cols: 8\n  data: [0.1, -0.2, 0.003, 0.004, 0.05, 0, 0, 0]"),
                              "cam.yaml", &c, &why))
      << why;
  EXPECT_DOUBLE_EQ(c.k3, 0.05);
}

TEST(Intrinsics, OpenCvErrorsNameTheKey) {
  const std::string base = kOpenCvYaml;
  EXPECT_EQ(errorOf(replaced(base, "image_width: 1280\n", "")),
            "cam.yaml: key image_width is missing");
  EXPECT_EQ(errorOf(replaced(base, "image_height: 720", "image_height: 7.5")),
            "cam.yaml: key image_height is not an integer");
  EXPECT_EQ(errorOf(replaced(base, "distortion_coefficients:", "dist_coeffs:")),
            "cam.yaml: key distortion_coefficients is missing");
  EXPECT_EQ(errorOf(replaced(base,
                             "rows: 3\n   cols: 3\n   dt: d\n   data: [ 9.1e+02, 0., 6.4e+02, "
                             "0., 9.2e+02, 3.6e+02, 0., 0., 1. ]",
                             "rows: 1\n   cols: 3\n   dt: d\n   data: [ 1., 2., 3. ]")),
            "cam.yaml: key camera_matrix is 1x3, expected 3x3");
  EXPECT_EQ(errorOf(replaced(base, "9.1e+02, 0., 6.4e+02", "9.1e+02, 0.5, 6.4e+02")),
            "cam.yaml: camera_matrix: skew (element 0,1) is not supported");
  EXPECT_EQ(errorOf(replaced(base, "0., 0., 1. ]", "0., 0., 2. ]")),
            "cam.yaml: camera_matrix: not of the form [fx 0 cx; 0 fy cy; 0 0 1]");
  EXPECT_EQ(errorOf(replaced(base, "9.1e+02, 0.", "-9.1e+02, 0.")),
            "cam.yaml: focal lengths fx, fy must be positive");
  EXPECT_EQ(errorOf(replaced(
                base, "rows: 5\n   cols: 1\n   dt: d\n   data: [ -0.3, 0.1, 0.001, -0.002, 0.02 ]",
                "rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.3, 0.1, 0.001 ]")),
            "cam.yaml: distortion_coefficients: 3 values (expected 4, 5, 8, 12 or 14)");
  const std::string broken = errorOf(replaced(base, "image_height: 720", "image_height: [720"));
  EXPECT_EQ(broken.rfind("cam.yaml: ", 0), 0u) << broken;
}

TEST(Intrinsics, RosErrorsNameTheKeyAndLine) {
  const std::string base = kRosYaml;
  EXPECT_EQ(errorOf(replaced(base, "image_height: 480\n", "")),
            "cam.yaml: key image_height is missing");
  EXPECT_EQ(errorOf(replaced(base, "image_width: 640", "image_width: wide")),
            "cam.yaml:1: key image_width is not an integer");
  EXPECT_EQ(errorOf(replaced(base, "plumb_bob", "equidistant")),
            "cam.yaml:8: key distortion_model 'equidistant' is not supported (plumb_bob, "
            "rational_polynomial)");
  EXPECT_EQ(errorOf(replaced(base, "distortion_model: plumb_bob\n", "")),
            "cam.yaml: key distortion_model is missing");
  EXPECT_EQ(errorOf(replaced(base, "data: [500.5, 0, 320.25, 0, 501.5, 240.75, 0, 0, 1]",
                             "data: [500.5, 0, 320.25, 0, 501.5, 240.75, 0, 0]")),
            "cam.yaml:7: key camera_matrix: rows x cols does not match the data size");
  EXPECT_EQ(errorOf(replaced(base, "data: [500.5, 0, 320.25", "data: [abc, 0, 320.25")),
            "cam.yaml:7: key camera_matrix.data holds a value that is not a number");
  EXPECT_EQ(errorOf(replaced(replaced(base, "plumb_bob", "rational_polynomial"),
                             "cols: 5\n  data: [0.1, -0.2, 0.003, 0.004, 0.05]",
                             "cols: 8\n  data: [0.1, -0.2, 0.003, 0.004, 0.05, 0, 0.5, 0]")),
            "cam.yaml: distortion_coefficients: coefficient 7 is non-zero; only k1 k2 p1 p2 k3 "
            "are supported");
  EXPECT_EQ(errorOf("image_width: 640\nimage_height: [480\n").rfind("cam.yaml:", 0), 0u);
  EXPECT_EQ(errorOf("just text"), "cam.yaml: neither OpenCV FileStorage nor ROS camera_info YAML");
  EXPECT_EQ(errorOf(""), "cam.yaml: neither OpenCV FileStorage nor ROS camera_info YAML");
}

TEST(Intrinsics, OpenCvWriterRoundTripsExactly) {
  CameraModel c;
  c.width = 1241;
  c.height = 376;
  c.fx = 718.856;
  c.fy = 718.8560000001;
  c.cx = 607.1928;
  c.cy = 185.2157;
  c.k1 = -0.1 / 3;
  c.k2 = 1e-17;
  c.p1 = 0.00123;
  c.p2 = -0.000456;
  c.k3 = 0.7;
  const std::string path = test::scratchDir() + "/intrinsics.yaml";
  std::string why;
  ASSERT_TRUE(saveIntrinsicsOpenCv(path, c, &why)) << why;
  CameraModel r;
  ASSERT_TRUE(loadIntrinsics(path, &r, &why)) << why;
  EXPECT_EQ(r.width, c.width);
  EXPECT_EQ(r.height, c.height);
  for (auto m :
       {&CameraModel::fx, &CameraModel::fy, &CameraModel::cx, &CameraModel::cy, &CameraModel::k1,
        &CameraModel::k2, &CameraModel::p1, &CameraModel::p2, &CameraModel::k3})
    EXPECT_EQ(r.*m, c.*m);
}

TEST(Intrinsics, WriterAndLoaderReportFileProblems) {
  CameraModel c;
  std::string why;
  EXPECT_FALSE(saveIntrinsicsOpenCv(test::scratchDir() + "/x.yaml", c, &why));
  EXPECT_NE(why.find("not written: image width and height must be positive"), std::string::npos)
      << why;
  const std::string missing = test::scratchDir() + "/none.yaml";
  EXPECT_FALSE(loadIntrinsics(missing, &c, &why));
  EXPECT_EQ(why.rfind(missing + ": cannot open", 0), 0u) << why;
}

TEST(Intrinsics, ImageSizeCheck) {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  std::string why;
  EXPECT_TRUE(checkImageSize(c, 640, 480, "f.png", &why));
  EXPECT_FALSE(checkImageSize(c, 480, 640, "f.png", &why));
  EXPECT_EQ(why, "f.png: image is 480x640 but the intrinsics are for 640x480");
}

}  // namespace
}  // namespace vcalib::recorded
