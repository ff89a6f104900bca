// Tests of the virtual camera (epipolar lines become rows for every mounting) and its maps.
#include "vcalib/estimator/rectification.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "estimator/synthetic_scene.h"

namespace vcalib {
namespace {

CameraModel camera640(double k1 = 0.0) {
  CameraModel c;
  c.width = 640, c.height = 480;
  c.fx = c.fy = 500, c.cx = 319.5, c.cy = 239.5;
  c.k1 = k1;
  return c;
}

struct Base {
  double yaw, pitch;
};
const Base kBases[] = {{0, 5}, {90, 30}, {-90, 30}, {180, 20}};

// GIVEN random mountings WHEN the virtual camera is chosen from the true motion direction
// THEN road points keep their row exactly and their disparity is affine in the row.
TEST(Rectification, RoadPointsMoveAlongRowsWithAffineDisparity) {
  std::mt19937_64 rng(21);
  const CameraModel cam = camera640();
  for (const Base& b : kBases) {
    for (int trial = 0; trial < 5; ++trial) {
      const test::SyntheticMount mnt = test::randomMount(rng, b.yaw, b.pitch);
      std::string why;
      const auto V = chooseVirtualCamera(cam, mnt.R_VtoC.col(0), mnt.R_VtoC, mnt.height_m,
                                         RectifyOptions{}, nullptr, &why);
      ASSERT_TRUE(V.has_value()) << why;
      EXPECT_LE(V->width, RectifyOptions{}.max_width_px);
      EXPECT_LE(V->height, RectifyOptions{}.max_height_px);
      EXPECT_LT((V->R_T.transpose() * V->R_T - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(V->R_T.determinant(), 1.0, 1e-12);
      // The virtual camera looks down at the road.
      EXPECT_LT(V->R_T.col(2).dot(mnt.R_VtoC.col(2)), 0.0);
      const auto P = test::randomRoadPoints(rng, mnt, 40);
      std::vector<double> rows, disp;
      for (const Eigen::Vector3d& M : P) {
        const Eigen::Vector3d p = V->R_T.transpose() * M;
        const Eigen::Vector3d q = V->R_T.transpose() * (M - 0.5 * mnt.R_VtoC.col(0));
        if (p.z() <= 0 || q.z() <= 0) continue;
        const double y0 = V->f * p.y() / p.z() + V->cv, y1 = V->f * q.y() / q.z() + V->cv;
        EXPECT_NEAR(y0, y1, 1e-9);
        rows.push_back(y0);
        disp.push_back(V->f * (q.x() / q.z() - p.x() / p.z()));
      }
      ASSERT_GE(rows.size(), 3u);
      // Affine: the line through the first two samples predicts all others.
      const double a = (disp[1] - disp[0]) / (rows[1] - rows[0]), c = disp[0] - a * rows[0];
      for (size_t i = 2; i < rows.size(); ++i) EXPECT_NEAR(disp[i], a * rows[i] + c, 1e-8);
    }
  }
}

// GIVEN a distorted camera WHEN maps are built THEN each valid virtual pixel maps to the
// projection of its ray (to the 1/32 px map resolution) and rays above the horizon are invalid.
TEST(Rectification, MapsFoldInDistortionAndMaskTheSky) {
  const CameraModel cam = camera640(-0.25);
  const Eigen::Matrix3d R = rotationFromMounting({0, 5, 0});
  std::string why;
  const auto V = chooseVirtualCamera(cam, R.col(0), R, 1.4, RectifyOptions{}, nullptr, &why);
  ASSERT_TRUE(V.has_value()) << why;
  const RectificationMaps m = buildRectificationMaps(cam, *V, R.col(2), 3.0);
  cv::Mat mx, my;
  cv::convertMaps(m.map1, m.map2, mx, my, CV_32FC1);
  int valid = 0;
  for (int y = 0; y < V->height; y += 7) {
    for (int x = 0; x < V->width; x += 7) {
      const Eigen::Vector3d r = V->ray(x, y);
      if (!m.valid.at<uint8_t>(y, x)) continue;
      ++valid;
      EXPECT_LT(r.dot(R.col(2)), 0.0);
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.projectPoint(r, &px));
      EXPECT_NEAR(mx.at<float>(y, x), px.x(), 1.0 / 32 + 1e-3);
      EXPECT_NEAR(my.at<float>(y, x), px.y(), 1.0 / 32 + 1e-3);
    }
  }
  EXPECT_GT(valid, 100);
}

// GIVEN a Rectifier WHEN the direction moves less / more than rebuild_angle_deg THEN the
// maps are kept / rebuilt.
TEST(Rectification, RebuildsOnlyWhenTheDirectionMoves) {
  const CameraModel cam = camera640();
  const Eigen::Matrix3d R = rotationFromMounting({90, 30, 0});
  Rectifier rect(cam, RectifyOptions{});
  std::string why;
  ASSERT_TRUE(rect.update(R.col(0), R, 1.0, &why)) << why;
  EXPECT_EQ(rect.version(), 1);
  const Eigen::Matrix3d small = rotationFromMounting({90.2, 30, 0});
  ASSERT_TRUE(rect.update(small.col(0), R, 1.0, &why));
  EXPECT_EQ(rect.version(), 1);
  const Eigen::Matrix3d big = rotationFromMounting({91, 30, 0});
  ASSERT_TRUE(rect.update(big.col(0), R, 1.0, &why));
  EXPECT_EQ(rect.version(), 2);
  cv::Mat src(480, 640, CV_8UC1, cv::Scalar(200)), dst;
  rect.rectify(src, &dst);
  EXPECT_EQ(dst.cols, rect.maps().virt.width);
  EXPECT_EQ(cv::countNonZero(dst), cv::countNonZero(rect.maps().valid));
}

// GIVEN a camera looking at the sky WHEN the ROI is chosen THEN no_road_in_view.
TEST(Rectification, NoRoadInViewIsReported) {
  const CameraModel cam = camera640();
  const Eigen::Matrix3d R = rotationFromMounting({0, -60, 0});
  std::string why;
  EXPECT_FALSE(
      chooseVirtualCamera(cam, R.col(0), R, 1.4, RectifyOptions{}, nullptr, &why).has_value());
  EXPECT_EQ(why, "no_road_in_view");
}

}  // namespace
}  // namespace vcalib
