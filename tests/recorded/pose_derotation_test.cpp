// Tests of pose derotation, and of the per-pair estimator on real KITTI frames against the poses.
#include "vcalib/drivers/recorded/pose_derotation.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "test_paths.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/pair_measurer.h"

namespace vcalib::recorded {
namespace {

CameraModel kittiLikeCamera() {
  CameraModel c;
  c.width = 640, c.height = 360;
  c.fx = c.fy = 500, c.cx = 320, c.cy = 180;
  return c;
}

cv::Mat texture(const CameraModel& c) {
  cv::Mat img(c.height, c.width, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
  return img;
}

double meanAbsDiffInside(const cv::Mat& a, const cv::Mat& b, int margin) {
  const cv::Rect roi(margin, margin, a.cols - 2 * margin, a.rows - 2 * margin);
  return cv::mean(cv::abs(cv::Mat(a(roi)) - cv::Mat(b(roi))))[0];
}

// GIVEN camera b rotated 3 deg (yaw and pitch) from camera a at the same place, its image
// rendered by the rotation homography WHEN derotated THEN it is camera a's image again, and
// the rotation removed is 3 deg; the opposite rotation would leave it far off.
TEST(PoseDerotation, UndoesAKnownRotation) {
  const CameraModel cam = kittiLikeCamera();
  const cv::Mat img_a = texture(cam);
  PoseSample pa, pb;
  pb.R_CtoW = Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d(0.6, 0.8, 0)).toRotationMatrix();
  pb.t_ns = 100'000'000;
  Eigen::Matrix3d K;
  cv::cv2eigen(cv::Mat(cam.K()), K);
  // x_b = K R_ab^T K^-1 x_a, with R_ab = pb.R_CtoW here (pa is the identity).
  cv::Mat H_ba, img_b;
  cv::eigen2cv(Eigen::Matrix3d(K * pb.R_CtoW.transpose() * K.inverse()), H_ba);
  cv::warpPerspective(img_a, img_b, H_ba, img_a.size());
  Frame a{0, 1, img_a}, b{pb.t_ns, 2, img_b};

  const DerotatedPair d = derotatePair(cam, pa, pb, a, b);
  EXPECT_NEAR(d.turn_deg, 3.0, 1e-9);
  EXPECT_EQ(d.cur.t_ns, b.t_ns);
  EXPECT_EQ(d.cur.sequence, b.sequence);
  const int margin = 60;  // > the 3 deg shift (~26 px): the warped borders are black
  EXPECT_LT(meanAbsDiffInside(d.cur.gray, img_a, margin), 3.0);

  PoseSample wrong = pb;
  wrong.R_CtoW.transposeInPlace();
  EXPECT_GT(meanAbsDiffInside(derotatePair(cam, pa, wrong, a, b).cur.gray, img_a, margin), 10.0);
}

// GIVEN camera b 1.2 m ahead and 0.1 m right of camera a, 0.1 s later WHEN derotated THEN the
// motion is the poses' displacement: its length, speed and direction in camera a's frame.
TEST(PoseDerotation, MotionFromThePoses) {
  const CameraModel cam = kittiLikeCamera();
  PoseSample pa, pb;
  pa.R_CtoW = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pb.R_CtoW = pa.R_CtoW;
  const Eigen::Vector3d move_C(0.1, 0, 1.2);
  pb.p_W = pa.p_W + pa.R_CtoW * move_C;
  pb.t_ns = 100'000'000;
  const cv::Mat img = texture(cam);
  const DerotatedPair d = derotatePair(cam, pa, pb, Frame{0, 1, img}, Frame{pb.t_ns, 2, img});
  EXPECT_TRUE(d.motion.speed_known);
  EXPECT_NEAR(d.motion.distance_m, move_C.norm(), 1e-12);
  EXPECT_NEAR(d.motion.speed_m_s, move_C.norm() / 0.1, 1e-9);
  EXPECT_LT((d.motion_dir_C - move_C.normalized()).norm(), 1e-12);
  EXPECT_NEAR(d.turn_deg, 0.0, 1e-6);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// GIVEN the real KITTI turn (51 frames, ~2.5 deg of yaw per pair) derotated with its poses WHEN
// each pair is measured from a level nominal mounting THEN nearly every pair gives a measurement,
// the motion direction agrees with the poses (median error < 1.5 deg) and the height with KITTI's
// 1.65 m camera height (median within 10%). Measured: 49 of 50 pairs, 0.62 deg, 1.568 m.
TEST(KittiPerPair, MotionDirectionAndHeightMatchThePoses) {
  VCALIB_REQUIRE_SHARED_DATA();
  RecordedDrive drive;
  std::string why;
  ASSERT_TRUE(
      openRecordedDrive(vcalib::test::sharedDataDir() + "/kitti_odometry_turn", {}, &drive, &why))
      << why;
  ASSERT_TRUE(drive.camera);
  ASSERT_EQ(drive.frames->open(), 0);
  std::vector<Frame> frames;
  for (Frame f; drive.frames->read(&f, 0) == 0;) frames.push_back(f);
  ASSERT_EQ(frames.size(), drive.poses.size());

  MeasurerOptions options = CalibratorOptions{}.measurer;
  options.rectify.roi_min_range_m = 5.0;  // a narrow vertical field of view: road from ~6 m on
  options.rectify.roi_max_range_m = 20.0;
  PairMeasurer measurer(*drive.camera, options);
  const Eigen::Matrix3d R_nominal = rotationFromMounting({});
  std::vector<double> dir_err_deg, height_m;
  for (size_t i = 0; i + 1 < frames.size(); ++i) {
    const DerotatedPair p =
        derotatePair(*drive.camera, drive.poses[i], drive.poses[i + 1], frames[i], frames[i + 1]);
    const PairMeasurement m = measurer.measure(frames[i], p.cur, p.motion, R_nominal, 1.65);
    if (!m.ok) continue;
    // t_c is the scene's motion relative to the camera: minus the camera's motion.
    dir_err_deg.push_back(std::acos(std::clamp(-m.t_c.dot(p.motion_dir_C), -1.0, 1.0)) * 180 /
                          M_PI);
    ASSERT_TRUE(m.height_m);
    height_m.push_back(*m.height_m);
  }
  ASSERT_GE(dir_err_deg.size(), 45u);
  EXPECT_LT(median(dir_err_deg), 1.5);
  EXPECT_NEAR(median(height_m), 1.65, 0.165);
}

}  // namespace
}  // namespace vcalib::recorded
