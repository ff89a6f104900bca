// Shi-Tomasi + SAD block matching on simulator frames vs the true road flow; moving vehicles vs
// t_c.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "drivers/sim/simulator.h"
#include "vcalib/estimator/block_matcher.h"
#include "vcalib/estimator/feature_tracking.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/translation.h"

namespace vcalib {
namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

TrackerOptions blockMatching() {
  TrackerOptions o;
  o.method = TrackerOptions::Method::kBlockMatching;
  return o;
}

/// The flow a prior 2 degrees off in yaw, pitch and roll and 10% off in height predicts for road
/// points (the same model as PairMeasurer's prediction; independent code).
FlowPrediction offPriorPrediction(const sim::Scenario& sc, double distance_m) {
  MountingAngles a = sc.mounting.angles;
  a.yaw_deg += 2, a.pitch_deg += 2, a.roll_deg += 2;
  const Eigen::Matrix3d R = rotationFromMounting(a);
  const double h = 1.1 * sc.mounting.height_m;
  const CameraModel cam = sc.camera;
  return [R, h, cam, distance_m](const cv::Point2f& p, cv::Point2f* q) {
    const Eigen::Vector2d m = cam.normalize({p.x, p.y});
    const Eigen::Vector3d ray(m.x(), m.y(), 1.0);
    const double up = R.col(2).dot(ray);
    if (!(up < -1e-3)) return false;
    const Eigen::Vector3d M1 = ray * (-h / up) - distance_m * R.col(0);
    Eigen::Vector2d px;
    if (!cam.projectPoint(M1, &px)) return false;
    *q = cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
    return true;
  };
}

double distanceM(const sim::DriveSimulator& s, int64_t a, int64_t b) {
  return (s.truth(b).position_W - s.truth(a).position_W).norm();
}

/// Errors |cur - H prev| (px) of the tracks whose previous point lies on the road under the
/// truth (walls off: everything below the horizon is road, closer than max_dist_m).
std::vector<double> roadFlowErrors(const sim::DriveSimulator& s, int64_t a, const Tracks& tr,
                                   double max_dist_m) {
  const sim::FrameTruth t = s.truth(a);
  const Eigen::Matrix3d H = s.roadHomography(a, a + 1);
  const CameraModel& cam = s.scenario().camera;
  std::vector<double> err;
  for (size_t k = 0; k < tr.prev_px.size(); ++k) {
    const Eigen::Vector2d m = cam.normalize({tr.prev_px[k].x, tr.prev_px[k].y});
    const Eigen::Vector3d ray(m.x(), m.y(), 1.0);
    const double up = t.R_RoadToC.col(2).dot(ray);
    if (!(up < 0) || (ray * (-t.height_m / up)).norm() > max_dist_m) continue;
    // H maps undistorted pixels: undistort, map, distort again.
    const Eigen::Vector3d u =
        H * Eigen::Vector3d(cam.fx * m.x() + cam.cx, cam.fy * m.y() + cam.cy, 1.0);
    Eigen::Vector2d q;
    if (!cam.projectPoint(Eigen::Vector3d((u.x() / u.z() - cam.cx) / cam.fx,
                                          (u.y() / u.z() - cam.cy) / cam.fy, 1.0),
                          &q))
      continue;
    err.push_back(std::hypot(q.x() - tr.cur_px[k].x, q.y() - tr.cur_px[k].y));
  }
  std::sort(err.begin(), err.end());
  return err;
}

double quantile(const std::vector<double>& sorted, double q) {
  return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()))];
}

/// Road-flow errors of both trackers on pair (i, i + 1), BM counts printed.
struct BothErrors {
  std::vector<double> bm, klt;
};
BothErrors bothTrackers(const sim::DriveSimulator& s, int64_t i, const FlowPrediction& predict,
                        const BlockMatchOptions& bo = BlockMatchOptions{}) {
  BothErrors e;
  const TrackerOptions o;
  BlockMatcher bm(bo, o.max_corners, o.grid_cols, o.grid_rows, o.border_px);
  Tracks tr;
  bm.match(s.render(i), s.render(i + 1), predict, &tr.prev_px, &tr.cur_px);
  e.bm = roadFlowErrors(s, i, tr, 40.0);
  const BlockMatchStats& st = bm.stats();
  std::printf(
      "[ pair %ld ] BM corners %d, no prediction %d, out of window %d, not unique %d, "
      "lr %d, residual %d, matched %d\n",
      static_cast<long>(i), st.corners, st.no_prediction, st.out_of_window, st.not_unique,
      st.lr_inconsistent, st.high_residual, st.matched);
  FeatureTracker klt(o);
  e.klt = roadFlowErrors(s, i, klt.track(s.render(i), s.render(i + 1), predict), 40.0);
  for (const auto* v : {&e.bm, &e.klt})
    if (!v->empty())
      std::printf("[ pair %ld ] %s road matches %zu, median %.3f px, p90 %.3f px\n",
                  static_cast<long>(i), v == &e.bm ? "BM " : "KLT", v->size(), quantile(*v, 0.5),
                  quantile(*v, 0.9));
  return e;
}

class BlockMatcherOnSim : public ::testing::TestWithParam<std::string> {};

// GIVEN a straight drive on a flat road without walls (pixel noise sigma 2) and the flow a prior
// 2 deg / 10% off predicts WHEN corners are block-matched THEN the matches agree with the true
// road homography: median < 0.7 px, 90% within 2 px, >= 30 road matches, and the median is at
// most 2x KLT's against the same truth. (KLT itself shows 0.25-0.6 px median, p90 up to 1.7 px
// against this truth: the image's texture filtering and the perspective change of a block within
// one frame; a systematic 1 px matching error or a wrong sub-pixel sign fails these bounds.)
TEST_P(BlockMatcherOnSim, RoadFlowMatchesTruthWithPrediction) {
  sim::Scenario sc = sim::scenarioByName(GetParam());
  sc.walls = false;
  const sim::DriveSimulator s(sc);
  for (int64_t i = 10; i <= 12; ++i) {
    const BothErrors e = bothTrackers(s, i, offPriorPrediction(sc, distanceM(s, i, i + 1)));
    ASSERT_GE(e.bm.size(), 30u) << "pair " << i;
    ASSERT_GE(e.klt.size(), 30u) << "pair " << i;
    EXPECT_LT(quantile(e.bm, 0.5), 0.7) << "pair " << i;
    EXPECT_LT(quantile(e.bm, 0.9), 2.0) << "pair " << i;
    EXPECT_LT(quantile(e.bm, 0.5), 2.0 * quantile(e.klt, 0.5)) << "pair " << i;
  }
}

// GIVEN the same drives WHEN matched without any prediction (half-size search +-32 px, then
// +-2 px at full size; the default +-16 px is for the few corners above the prior horizon) THEN
// the matches still agree with the truth (same bounds, >= 20 matches).
TEST_P(BlockMatcherOnSim, RoadFlowMatchesTruthWithoutPrediction) {
  sim::Scenario sc = sim::scenarioByName(GetParam());
  sc.walls = false;
  const sim::DriveSimulator s(sc);
  BlockMatchOptions wide;
  wide.search_radius_no_prediction_px = 32;
  const BothErrors e = bothTrackers(s, 10, nullptr, wide);
  ASSERT_GE(e.bm.size(), 20u);
  EXPECT_LT(quantile(e.bm, 0.5), 0.7);
  EXPECT_LT(quantile(e.bm, 0.9), 2.0);
}

// GIVEN a simulated drive with walls WHEN block-matched tracks feed the 2-point RANSAC THEN t_c
// is within 0.5 deg of the true motion direction (as the KLT path in pair_stages_test).
TEST_P(BlockMatcherOnSim, TranslationMatchesTruth) {
  const sim::Scenario sc = sim::scenarioByName(GetParam());
  const sim::DriveSimulator s(sc);
  FeatureTracker tracker(blockMatching());
  for (int64_t i = 5; i <= 6; ++i) {
    const Tracks tr =
        tracker.track(s.render(i), s.render(i + 1), offPriorPrediction(sc, distanceM(s, i, i + 1)));
    std::vector<Eigen::Vector2d> a, b;
    for (size_t k = 0; k < tr.prev_px.size(); ++k) {
      a.push_back(sc.camera.normalize({tr.prev_px[k].x, tr.prev_px[k].y}));
      b.push_back(sc.camera.normalize({tr.cur_px[k].x, tr.cur_px[k].y}));
    }
    const TranslationResult r =
        estimateTranslation(a, b, sc.camera.fx, Eigen::Vector3d::Zero(), TranslationOptions{});
    ASSERT_TRUE(r.ok) << r.rejection;
    const Eigen::Vector3d truth = -s.truth(i).R_RoadToC.col(0);
    EXPECT_LT(std::acos(std::min(1.0, r.t_c.dot(truth))) * kRad2Deg, 0.5) << "pair " << i;
    EXPECT_GT(r.inliers, 50);
  }
}

INSTANTIATE_TEST_SUITE_P(Mountings, BlockMatcherOnSim, ::testing::Values("front", "side", "rear"));

/// t_c from block-matched tracks (RANSAC, sign hint from the truth's forward direction).
TranslationResult translationOf(const CameraModel& cam, const Tracks& tr,
                                const Eigen::Vector3d& hint) {
  std::vector<Eigen::Vector2d> a, b;
  for (size_t k = 0; k < tr.prev_px.size(); ++k) {
    a.push_back(cam.normalize({tr.prev_px[k].x, tr.prev_px[k].y}));
    b.push_back(cam.normalize({tr.cur_px[k].x, tr.cur_px[k].y}));
  }
  return estimateTranslation(a, b, cam.fx, hint, TranslationOptions{});
}

// GIVEN a textured object crossing the front view (moving 12 px right and 3 px down per frame,
// which violates the static scene's epipolar geometry) WHEN block-matched tracks feed the 2-point
// RANSAC THEN the object's tracks are matched (to 0.5 px) but all are outliers, and t_c stays
// within 0.5 deg.
TEST(BlockMatcherMovingObject, CrossingObjectIsAnOutlier) {
  const sim::Scenario sc = sim::frontCameraScenario();
  const sim::DriveSimulator s(sc);
  const int64_t i = 5;
  Frame prev = s.render(i), cur = s.render(i + 1);
  prev.gray = prev.gray.clone();
  cur.gray = cur.gray.clone();
  cv::Mat patch(100, 160, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(patch, cv::RNG::UNIFORM, 40, 220);
  cv::GaussianBlur(patch, patch, cv::Size(5, 5), 1.2);
  const cv::Rect box0(200, 300, 160, 100), box1(212, 303, 160, 100);
  patch.copyTo(prev.gray(box0));
  patch.copyTo(cur.gray(box1));
  // No prediction: the road prediction would place the object's search window 25 px off.
  FeatureTracker tracker(blockMatching());
  const Tracks tr = tracker.track(prev, cur, nullptr);
  const Eigen::Vector3d truth = -s.truth(i).R_RoadToC.col(0);
  const TranslationResult r = translationOf(sc.camera, tr, -truth);
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT(std::acos(std::min(1.0, r.t_c.dot(truth))) * kRad2Deg, 0.5);
  int on_object = 0, inliers_on_object = 0;
  const cv::Rect inner(box0.x + 8, box0.y + 8, box0.width - 16, box0.height - 16);
  for (size_t k = 0; k < tr.prev_px.size(); ++k) {
    if (!inner.contains(cv::Point(cvRound(tr.prev_px[k].x), cvRound(tr.prev_px[k].y)))) continue;
    ++on_object;
    EXPECT_NEAR(tr.cur_px[k].x - tr.prev_px[k].x, 12.0, 0.5);
    EXPECT_NEAR(tr.cur_px[k].y - tr.prev_px[k].y, 3.0, 0.5);
    if (r.inlier[k]) ++inliers_on_object;
  }
  EXPECT_GE(on_object, 5) << "the object has no tracks: the test checks nothing";
  EXPECT_EQ(inliers_on_object, 0) << "of " << on_object;
}

// GIVEN a vehicle just ahead in the own lane pulling away at 4 m/s WHEN block-matched tracks feed
// the 2-point RANSAC THEN t_c keeps its direction (within 0.5 deg) and its forward sign. (A
// vehicle moving parallel to the car moves along the same epipolar lines, so its tracks are
// epipolar inliers; they must not flip the positive-depth sign vote.)
TEST(BlockMatcherMovingObject, VehicleAheadDoesNotFlipTranslation) {
  sim::Scenario sc = sim::frontCameraScenario();
  const sim::DriveSimulator s_static(sc);
  sim::OtherVehicle v;
  v.start_x_m = 5.0;
  v.lateral_y_m = 0.0;
  v.relative_speed_m_s = 4.0;
  sc.other_vehicles = {v};
  const sim::DriveSimulator s(sc);
  TrackerOptions o = blockMatching();
  o.block_matching.search_radius_no_prediction_px = 32;  // no prediction for the road either
  FeatureTracker tracker(o);
  const int64_t i = 5;
  const Frame prev = s.render(i), cur = s.render(i + 1);
  // The vehicle's pixels: where the frame differs from the same frame without it (same noise).
  cv::Mat diff;
  cv::absdiff(prev.gray, s_static.render(i).gray, diff);
  // No prediction: the road prediction keeps most vehicle points out of their search windows.
  const Tracks tr = tracker.track(prev, cur, nullptr);
  int on_vehicle = 0;
  for (const cv::Point2f& p : tr.prev_px)
    if (diff.at<uchar>(cvRound(p.y), cvRound(p.x)) != 0) ++on_vehicle;
  EXPECT_GE(on_vehicle, 5) << "the vehicle has no tracks: the test checks nothing";
  const Eigen::Vector3d truth = -s.truth(i).R_RoadToC.col(0);
  const TranslationResult r = translationOf(sc.camera, tr, Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT(std::acos(std::min(1.0, r.t_c.dot(truth))) * kRad2Deg, 0.5);
}

// GIVEN invalid block-matching options WHEN checked THEN isValid names the field.
TEST(BlockMatchOptions, InvalidFieldsAreNamed) {
  TrackerOptions o = blockMatching();
  std::string why;
  EXPECT_TRUE(o.isValid(&why)) << why;
  o.block_matching.search_radius_px = 1;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("tracker.block_matching.search_radius_px"), std::string::npos) << why;
  o = blockMatching();
  o.block_matching.uniqueness_ratio = 1.5;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("uniqueness_ratio"), std::string::npos) << why;
  o = blockMatching();
  o.block_matching.detect_level = 2;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("detect_level"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib
