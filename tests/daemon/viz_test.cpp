// Tests of the --viz drawings: pair overlays at geometrically predicted pixels, convergence plots.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "daemon/viz.h"
#include "test_paths.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;

CameraModel makeCamera() {
  CameraModel cam;
  cam.width = 1280;
  cam.height = 960;
  cam.fx = cam.fy = 1000;
  cam.cx = 640;
  cam.cy = 480;
  return cam;
}

Calibration makeCalibration(double pitch_deg, double yaw_deg = 0) {
  Calibration cal;
  cal.status = CalibrationStatus::kCalibrated;
  cal.progress_pct = 100;
  cal.mount = MountingAngles{yaw_deg, pitch_deg, 0};
  cal.R_VtoC = rotationFromMounting(cal.mount);
  cal.height_m = 1.4;
  return cal;
}

Frame makeFrame(const CameraModel& cam) {
  Frame f;
  f.t_ns = 12'345'000'000;
  f.gray = cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(60));
  return f;
}

// Colour predicates with tolerances for anti-aliasing.
bool isHorizon(const cv::Vec3b& p) {
  return p[0] > 180 && p[1] > 180 && p[2] < 120;
}
bool isLane(const cv::Vec3b& p) {
  return p[0] < 110 && p[1] > 90 && p[1] < 190 && p[2] > 190;
}
bool isGreen(const cv::Vec3b& p) {
  return p[1] > 150 && p[0] < 90 && p[2] < 90;
}
bool isRed(const cv::Vec3b& p) {
  return p[2] > 170 && p[0] < 90 && p[1] < 90;
}
bool isRoadInlier(const cv::Vec3b& p) {
  return p[0] > 200 && p[1] > 110 && p[1] < 200 && p[2] < 90;
}
bool isRoadOutlier(const cv::Vec3b& p) {
  return p[0] > 150 && p[2] > 150 && p[1] < 90;
}
bool isRoi(const cv::Vec3b& p) {
  return p[0] < 110 && p[1] > 160 && p[2] > 160;
}

// True if pred holds for a pixel within radius of (x, y).
template <class Pred>
bool near(const cv::Mat& img, double x, double y, int radius, Pred pred) {
  const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int px = xi + dx, py = yi + dy;
      if (px >= 0 && py >= 0 && px < img.cols && py < img.rows && pred(img.at<cv::Vec3b>(py, px)))
        return true;
    }
  return false;
}

Eigen::Vector2d pinhole(const CameraModel& cam, const Eigen::Vector3d& p_C) {
  return {cam.cx + cam.fx * p_C.x() / p_C.z(), cam.cy + cam.fy * p_C.y() / p_C.z()};
}

TEST(DrawPairViz, HorizonAtTheRowPredictedByThePitch) {
  const CameraModel cam = makeCamera();
  const double pitch = 5.0;
  const cv::Mat img = drawPairViz(makeFrame(cam), PairDiagnostics{}, makeCalibration(pitch), cam);
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(img.cols, cam.width);
  ASSERT_EQ(img.rows, cam.height);
  // A camera pitched down by p sees the horizon f tan(p) above the principal point.
  const double row = cam.cy - cam.fy * std::tan(pitch * kDeg);
  for (double x : {900.0, 1100.0, 1250.0}) {
    EXPECT_TRUE(near(img, x, row, 2, isHorizon)) << "x " << x << " row " << row;
    EXPECT_FALSE(near(img, x, row + 25, 3, isHorizon)) << "x " << x;
    EXPECT_FALSE(near(img, x, row - 25, 3, isHorizon)) << "x " << x;
  }
}

TEST(DrawPairViz, LaneLinesAndVanishingPointFollowTheEstimate) {
  const CameraModel cam = makeCamera();
  const double yaw = 4.0, pitch = 3.0;
  const Calibration cal = makeCalibration(pitch, yaw);
  const cv::Mat img = drawPairViz(makeFrame(cam), PairDiagnostics{}, cal, cam);
  // A road point on the lane line y = +1.75 m, 12 m ahead, seen by a pinhole camera.
  const Eigen::Vector3d p_C = cal.R_VtoC * Eigen::Vector3d(12.0, 1.75, -*cal.height_m);
  const Eigen::Vector2d px = pinhole(cam, p_C);
  EXPECT_TRUE(near(img, px.x(), px.y(), 2, isLane)) << px.transpose();
  const Eigen::Vector2d px_wrong = pinhole(cam, cal.R_VtoC * Eigen::Vector3d(12.0, 1.0, -1.4));
  EXPECT_FALSE(near(img, px_wrong.x(), px_wrong.y(), 2, isLane)) << px_wrong.transpose();
  // The forward vanishing point: yaw +4 (looking left) puts it f tan(yaw) / cos(pitch) right of
  // the centre, pitch 3 down f tan(pitch) above it. Its marker has a 12 px circle around it.
  const Eigen::Vector2d vp(cam.cx + cam.fx * std::tan(yaw * kDeg) / std::cos(pitch * kDeg),
                           cam.cy - cam.fy * std::tan(pitch * kDeg));
  EXPECT_TRUE(near(img, vp.x() + 12, vp.y(), 2, isLane));
  EXPECT_TRUE(near(img, vp.x(), vp.y() - 12, 2, isLane));
}

TEST(DrawPairViz, TracksRoadFeaturesAndRoiInTheirColours) {
  const CameraModel cam = makeCamera();
  PairDiagnostics diag;
  diag.flow_prev_px = {{1000, 800}, {1090, 840}};
  diag.flow_cur_px = {{1010, 810}, {1100, 850}};
  diag.flow_inlier = {true, false};
  diag.road_prev_px = {{895, 895}, {795, 895}};
  diag.road_cur_px = {{900, 900}, {800, 900}};
  diag.road_inlier = {true, false};
  diag.road_roi_px = {{100, 600}, {500, 600}, {500, 900}, {100, 900}};
  diag.measurement_ok = false;
  diag.rejection = "too_few_inliers";
  const cv::Mat img = drawPairViz(makeFrame(cam), diag, makeCalibration(5.0), cam);
  EXPECT_TRUE(isGreen(img.at<cv::Vec3b>(810, 1010)));
  EXPECT_TRUE(isRed(img.at<cv::Vec3b>(850, 1100)));
  EXPECT_TRUE(isRoadInlier(img.at<cv::Vec3b>(900, 900)));
  EXPECT_TRUE(isRoadOutlier(img.at<cv::Vec3b>(900, 800)));
  EXPECT_TRUE(near(img, 300, 600, 1, isRoi));
  EXPECT_TRUE(near(img, 500, 750, 1, isRoi));
  EXPECT_FALSE(near(img, 300, 750, 3, isRoi)) << "the ROI is an outline";
  // The text box darkens the top-left corner of the uniform grey frame.
  EXPECT_LT(img.at<cv::Vec3b>(2, 2)[1], 40);

  PairVizOptions no_text;
  no_text.draw_text = false;
  const cv::Mat plain = drawPairViz(makeFrame(cam), diag, makeCalibration(5.0), cam, no_text);
  EXPECT_EQ(plain.at<cv::Vec3b>(2, 2), cv::Vec3b(60, 60, 60));
}

TEST(DrawPairViz, DistortedCameraDrawsNoFoldedBackLines) {
  CameraModel cam = makeCamera();
  cam.k1 = -0.1;
  PairVizOptions opt;
  opt.draw_text = false;
  const cv::Mat img =
      drawPairViz(makeFrame(cam), PairDiagnostics{}, makeCalibration(0.0), cam, opt);
  // Level camera: the horizon is the principal row and every lane line lies below it (the
  // vanishing-point marker, 24 px around the principal point, excepted).
  EXPECT_TRUE(near(img, 1000, cam.cy, 2, isHorizon));
  int above = 0;
  for (int y = 0; y < cam.cy - 20; ++y)
    for (int x = 0; x < img.cols; ++x) {
      if (std::abs(x - cam.cx) < 30) continue;
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (isLane(p) || isHorizon(p)) ++above;
    }
  EXPECT_EQ(above, 0);
}

TEST(DrawPairViz, MalformedInputsNeverThrow) {
  CameraModel cam = makeCamera();
  PairDiagnostics diag;
  diag.flow_prev_px = {{1, 1}, {2, 2}, {std::nan(""), 5}};
  diag.flow_cur_px = {{3, 3}, {4, 4}, {5, 5}, {6, 6}};
  diag.flow_inlier = {true};  // shorter than the tracks
  diag.road_prev_px = {{1e12, -1e12}};
  diag.road_cur_px = {{-1e12, 1e12}};
  diag.road_roi_px = {{0, 0}, {std::numeric_limits<double>::infinity(), 0}};
  Calibration cal = makeCalibration(5.0);
  cal.height_m.reset();
  const cv::Mat a = drawPairViz(Frame{}, diag, cal, cam);  // empty frame
  EXPECT_EQ(a.cols, cam.width);
  EXPECT_EQ(a.rows, cam.height);
  cal.R_VtoC(0, 0) = std::nan("");
  const cv::Mat b = drawPairViz(makeFrame(cam), diag, cal, CameraModel{});  // invalid camera
  EXPECT_EQ(b.cols, cam.width);
  EXPECT_EQ(b.type(), CV_8UC3);
}

TEST(NiceTicks, OneTwoFiveSteps) {
  const std::vector<double> a = niceTicks(0, 10, 5);
  ASSERT_EQ(a.size(), 6u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], 2.0 * i, 1e-12);
  const std::vector<double> b = niceTicks(-0.33, 0.41, 4);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_NEAR(b[0], -0.2, 1e-12);
  EXPECT_EQ(b[1], 0.0);
  EXPECT_NEAR(b[3], 0.4, 1e-12);
  const std::vector<double> c = niceTicks(103, 1190, 4);  // step 200 (raw 272)
  ASSERT_EQ(c.size(), 5u);
  EXPECT_NEAR(c[0], 200, 1e-9);
  EXPECT_NEAR(c[4], 1000, 1e-9);
  EXPECT_EQ(niceTicks(5, 5, 4), std::vector<double>{5});
  EXPECT_TRUE(niceTicks(std::nan(""), 1, 4).empty());
  EXPECT_EQ(niceTicks(10, 0, 5).size(), 6u);  // reversed bounds
}

std::vector<TimelineEntry> ramp(double spread_deg, CalibrationStatus second_half) {
  std::vector<TimelineEntry> tl;
  for (int i = 0; i <= 100; ++i) {
    TimelineEntry e;
    e.t_s = 0.1 * i;
    e.status = i < 50 ? CalibrationStatus::kCalibrating : second_half;
    e.mount = MountingAngles{0.2 * i * 0.1, 5.0, -0.5};  // yaw ramps 0 -> 2 deg
    e.R_VtoC = rotationFromMounting(e.mount);
    if (i > 10) e.height_m = 1.4;
    e.spread_deg = Eigen::Vector3d::Constant(spread_deg);
    tl.push_back(e);
  }
  return tl;
}

int countColour(const cv::Mat& img, const cv::Scalar& c) {
  const cv::Vec3b v(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) n += img.at<cv::Vec3b>(y, x) == v ? 1 : 0;
  return n;
}

TEST(DrawConvergencePlot, BandOnlyWithSpreadAndStatusStrip) {
  ConvergencePlotOptions opt;
  const cv::Mat with = drawConvergencePlot(ramp(0.3, CalibrationStatus::kCalibrated), opt);
  const cv::Mat without = drawConvergencePlot(ramp(0.0, CalibrationStatus::kCalibrating), opt);
  ASSERT_EQ(with.type(), CV_8UC3);
  ASSERT_EQ(with.cols, opt.width_px);
  ASSERT_EQ(with.rows, opt.height_px);
  // Yaw band colour: 35 % of the yaw colour (200, 90, 0) on white.
  const cv::Scalar band(std::round(0.35 * 200 + 0.65 * 255), std::round(0.35 * 90 + 0.65 * 255),
                        std::round(0.65 * 255));
  EXPECT_GT(countColour(with, band), 5000);
  EXPECT_EQ(countColour(without, band), 0);
  // Half of the run calibrated: a strip of ~half the plot width in the calibrated colour, on top
  // of the legend block that both pictures have.
  const int calibrated_with = countColour(with, cv::Scalar(0, 170, 0));
  const int calibrated_without = countColour(without, cv::Scalar(0, 170, 0));
  EXPECT_GT(calibrated_with - calibrated_without, 0.4 * (opt.width_px - 120) * 10);
}

TEST(DrawConvergencePlot, RisingYawRisesInThePicture) {
  ConvergencePlotOptions opt;
  const cv::Mat img = drawConvergencePlot(ramp(0.0, CalibrationStatus::kCalibrated), opt);
  // Yaw is the top panel: its line pixels, away from the panel label, in the top quarter.
  auto isYaw = [](const cv::Vec3b& p) {
    return std::abs(p[0] - 200) < 40 && std::abs(p[1] - 90) < 40 && p[2] < 40;
  };
  double row_left = 0, row_right = 0;
  int n_left = 0, n_right = 0;
  for (int y = 0; y < opt.height_px / 4; ++y)
    for (int x = 250; x < opt.width_px; ++x) {
      if (!isYaw(img.at<cv::Vec3b>(y, x))) continue;
      if (x < 500) row_left += y, ++n_left;
      if (x > opt.width_px - 300) row_right += y, ++n_right;
    }
  ASSERT_GT(n_left, 20);
  ASSERT_GT(n_right, 20);
  EXPECT_GT(row_left / n_left, row_right / n_right + 50) << "larger yaw must be drawn higher";
}

// GIVEN a timeline on a recording clock of epoch seconds (KITTI raw: 1317042145 s), the same
//   timeline starting at 0 s, and one starting at 2 s
// WHEN plotted, the first with no origin and then with the recording's start 2 s before its
//   first entry as the origin
// THEN the pictures equal those of the 0 s and the 2 s timelines: the time axis shows seconds
//   from the start, not epoch seconds
TEST(DrawConvergencePlot, TimeAxisShowsSecondsFromTheStart) {
  const std::vector<TimelineEntry> base = ramp(0.1, CalibrationStatus::kCalibrated);
  std::vector<TimelineEntry> epoch = base, zero = base, two = base;
  const double start = 1317042145.25 - 2.0;
  for (TimelineEntry& e : epoch) e.t_s += 1317042145.25;
  for (size_t i = 0; i < base.size(); ++i) {
    zero[i].t_s = epoch[i].t_s - epoch[0].t_s;
    two[i].t_s = epoch[i].t_s - start;
  }
  ConvergencePlotOptions from_zero;
  from_zero.t_origin_s = 0.0;
  const cv::Mat epoch_img = drawConvergencePlot(epoch);
  EXPECT_EQ(cv::norm(epoch_img, drawConvergencePlot(zero), cv::NORM_INF), 0.0);
  ConvergencePlotOptions from_start;
  from_start.t_origin_s = start;
  const cv::Mat two_img = drawConvergencePlot(two, from_zero);
  EXPECT_EQ(cv::norm(drawConvergencePlot(epoch, from_start), two_img, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(epoch_img, two_img, cv::NORM_INF), 0.0);  // the labels differ
}

// GIVEN a frame at an epoch time and the same frame 12.3 s after a zero start
// WHEN drawn with the recording's start as t_origin_ns, and the other from 0
// THEN the pictures are identical (the text box shows seconds from the start)
TEST(DrawPairViz, TimeInTheTextBoxIsFromTheStart) {
  const CameraModel cam = makeCamera();
  const int64_t start_ns = 1'317'042'145'250'000'000;
  Frame epoch = makeFrame(cam), zero = makeFrame(cam);
  epoch.t_ns = start_ns + 12'300'000'000;
  zero.t_ns = 12'300'000'000;
  PairVizOptions from_start;
  from_start.t_origin_ns = start_ns;
  const Calibration cal = makeCalibration(5.0);
  const cv::Mat a = drawPairViz(epoch, PairDiagnostics{}, cal, cam, from_start);
  const cv::Mat b = drawPairViz(zero, PairDiagnostics{}, cal, cam);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(drawPairViz(epoch, PairDiagnostics{}, cal, cam), b, cv::NORM_INF), 0.0);
}

TEST(DrawConvergencePlot, EmptyAndDegenerateTimelinesDoNotThrow) {
  const cv::Mat empty = drawConvergencePlot({});
  EXPECT_EQ(empty.cols, ConvergencePlotOptions{}.width_px);
  std::vector<TimelineEntry> one(1);
  one[0].mount.yaw_deg = std::nan("");
  one[0].spread_deg = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  ConvergencePlotOptions opt;
  opt.reference = Mounting{};
  const cv::Mat single = drawConvergencePlot(one, opt);
  EXPECT_EQ(single.rows, opt.height_px);
  opt.width_px = 5;  // invalid: falls back to the defaults
  EXPECT_EQ(drawConvergencePlot(one, opt).cols, ConvergencePlotOptions{}.width_px);
}

TEST(WriteVizPng, WritesAReadablePngOrNamesThePath) {
  const std::string dir = test::scratchDir();
  const cv::Mat img = drawConvergencePlot(ramp(0.1, CalibrationStatus::kCalibrated));
  std::string why;
  ASSERT_TRUE(writeVizPng(dir + "/plot.png", img, &why)) << why;
  const cv::Mat back = cv::imread(dir + "/plot.png", cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  EXPECT_FALSE(writeVizPng(dir + "/missing/plot.png", img, &why));
  EXPECT_NE(why.find("missing/plot.png"), std::string::npos) << why;
  EXPECT_FALSE(writeVizPng(dir + "/empty.png", cv::Mat(), &why));
}

}  // namespace
}  // namespace vcalib
