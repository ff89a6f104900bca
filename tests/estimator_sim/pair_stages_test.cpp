// Per-pair stages on simulator frames vs truth: t_c, road disparities, one-pair rotation/height.
#include <cmath>

#include <gtest/gtest.h>

#include "drivers/sim/simulator.h"
#include "vcalib/estimator/feature_tracking.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/pair_measurer.h"
#include "vcalib/estimator/rectification.h"
#include "vcalib/estimator/road_disparity.h"
#include "vcalib/estimator/translation.h"

namespace vcalib {
namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

PairMotion motionOf(const sim::DriveSimulator& s, int64_t a, int64_t b, double scale = 1.01) {
  const sim::FrameTruth ta = s.truth(a), tb = s.truth(b);
  PairMotion m;
  m.speed_known = m.yaw_rate_known = true;
  m.distance_m = (tb.position_W - ta.position_W).norm() * scale;
  m.speed_m_s = ta.speed_m_s * scale;
  m.yaw_rate_rad_s = s.pairTruth(a, b).rate_V_rad_s.z();
  return m;
}

// Initial guess 2 degrees off in yaw, pitch and roll.
Eigen::Matrix3d offPrior(const sim::Scenario& sc) {
  MountingAngles a = sc.mounting.angles;
  a.yaw_deg += 2, a.pitch_deg += 2, a.roll_deg += 2;
  return rotationFromMounting(a);
}

class PairStagesOnSim : public ::testing::TestWithParam<std::string> {};

// GIVEN a straight simulated drive WHEN corners are tracked and t_c estimated THEN t_c is
// within 0.5 degrees of the true motion direction.
TEST_P(PairStagesOnSim, TranslationMatchesTruth) {
  const sim::Scenario sc = sim::scenarioByName(GetParam());
  const sim::DriveSimulator s(sc);
  FeatureTracker tracker(TrackerOptions{});
  Frame prev = s.render(5);
  for (int64_t i = 6; i <= 7; ++i) {
    const Frame cur = s.render(i);
    const Tracks tr = tracker.track(prev, cur, nullptr);
    std::vector<Eigen::Vector2d> a, b;
    for (size_t k = 0; k < tr.prev_px.size(); ++k) {
      a.push_back(sc.camera.normalize({tr.prev_px[k].x, tr.prev_px[k].y}));
      b.push_back(sc.camera.normalize({tr.cur_px[k].x, tr.cur_px[k].y}));
    }
    const TranslationResult r =
        estimateTranslation(a, b, sc.camera.fx, Eigen::Vector3d::Zero(), TranslationOptions{});
    ASSERT_TRUE(r.ok) << r.rejection;
    const Eigen::Vector3d truth = -s.truth(i - 1).R_RoadToC.col(0);
    EXPECT_LT(std::acos(std::min(1.0, r.t_c.dot(truth))) * kRad2Deg, 0.5) << "pair " << i;
    EXPECT_GT(r.inliers, 50);
    prev = cur;
  }
}

// GIVEN the true motion direction and road WHEN the pair is rectified and matched THEN the
// disparities agree with the truth (median < 0.3 px, 80% within 1 px).
TEST_P(PairStagesOnSim, DisparitiesMatchTruth) {
  const sim::Scenario sc = sim::scenarioByName(GetParam());
  const sim::DriveSimulator s(sc);
  const sim::FrameTruth t = s.truth(10);
  Rectifier rect(sc.camera, RectifyOptions{});
  std::string why;
  ASSERT_TRUE(rect.update(t.R_RoadToC.col(0), t.R_RoadToC, t.height_m, &why)) << why;
  const VirtualCamera& V = rect.maps().virt;
  cv::Mat a, b;
  rect.rectify(s.render(10).gray, &a);
  rect.rectify(s.render(11).gray, &b);
  const double theta = motionOf(s, 10, 11, 1.0).distance_m / t.height_m;
  const Eigen::Vector3d n = V.R_T.transpose() * t.R_RoadToC.col(2);
  const DisparityPrediction truth{theta * n.y(), V.f * theta * n.z() - theta * n.y() * V.cv};
  // Search around a prediction 10% off (as from a 10% wrong height).
  const DisparityPrediction pred{truth.a * 1.1, truth.b * 1.1};
  DisparityStats st;
  const std::vector<RoadMatch> m =
      matchRoadFeatures(a, b, rect.maps().valid, pred, DisparityOptions{}, &st);
  ASSERT_GT(m.size(), 80u) << "candidates " << st.candidates;
  std::vector<double> err;
  for (const RoadMatch& r : m) err.push_back(std::abs(r.d - (truth.a * r.y + truth.b)));
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.3);
  EXPECT_LT(err[err.size() * 8 / 10], 1.0);
}

// GIVEN a prior 2 degrees and 10% off and a 1% odometer error WHEN one pair is measured THEN
// R_e is within 0.6 degrees and h within 5% of the truth, with inliers and a small residual.
TEST_P(PairStagesOnSim, OnePairRotationAndHeightMatchTruth) {
  const sim::Scenario sc = sim::scenarioByName(GetParam());
  const sim::DriveSimulator s(sc);
  PairMeasurer pm(sc.camera, MeasurerOptions{});
  const Eigen::Matrix3d prior = offPrior(sc);
  Frame prev = s.render(20);
  for (int64_t i = 21; i <= 22; ++i) {
    const Frame cur = s.render(i);
    PairDiagnostics diag;
    const PairMeasurement r =
        pm.measure(prev, cur, motionOf(s, i - 1, i), prior, 1.1 * sc.mounting.height_m, &diag);
    ASSERT_TRUE(r.ok) << r.rejection;
    EXPECT_TRUE(diag.measurement_ok);
    EXPECT_LT(rotationAngleDeg(r.R_VtoC, s.truth(i - 1).R_RoadToC), 0.6) << "pair " << i;
    ASSERT_TRUE(r.height_m.has_value());
    EXPECT_NEAR(*r.height_m / sc.mounting.height_m, 1.0, 0.05);
    EXPECT_GT(r.road_inliers, 50);
    EXPECT_LT(r.residual_px, 0.6);
    EXPECT_EQ(diag.road_prev_px.size(), diag.road_inlier.size());
    EXPECT_GE(diag.road_roi_px.size(), 3u);
    prev = cur;
  }
}

INSTANTIATE_TEST_SUITE_P(Mountings, PairStagesOnSim, ::testing::Values("front", "side", "rear"));

// GIVEN unknown speed WHEN measured THEN the rotation is still measured, without a height.
TEST(PairMeasurerOnSim, UnknownSpeedGivesRotationWithoutHeight) {
  const sim::Scenario sc = sim::frontCameraScenario();
  const sim::DriveSimulator s(sc);
  PairMeasurer pm(sc.camera, MeasurerOptions{});
  const PairMeasurement r = pm.measure(s.render(30), s.render(31), PairMotion{}, offPrior(sc),
                                       1.1 * sc.mounting.height_m);
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_FALSE(r.height_m.has_value());
  EXPECT_LT(rotationAngleDeg(r.R_VtoC, s.truth(30).R_RoadToC), 0.6);
}

// GIVEN a pair of the real-motion drive (body pitch and roll between the frames) and the default
//   pair_rotation_source (vehicle)
// WHEN measured without vehicle data, with it, and with the speed but no yaw rate
// THEN without vehicle data or without the yaw rate (none to derotate by) the result is exactly
//   that of the images' rotation (pair_rotation_source: images) and the yaw-rate field is not
//   read; with vehicle data the two differ (the default's motion direction is derotated by the
//   vehicle's yaw rate alone)
TEST(PairMeasurerOnSim, WithoutVehicleDataThePairRotationComesFromTheImages) {
  const sim::Scenario sc = sim::realFrontScenario(320, 240);
  const sim::DriveSimulator s(sc);
  MeasurerOptions images;
  images.motion.refine_rotation = true;
  ASSERT_FALSE(MeasurerOptions{}.motion.refine_rotation);
  PairMeasurer by_default(sc.camera, MeasurerOptions{}), by_images(sc.camera, images);
  const Frame a = s.render(40), b = s.render(41);
  const double h = 1.1 * sc.mounting.height_m;
  const PairMeasurement d0 = by_default.measure(a, b, PairMotion{}, offPrior(sc), h);
  const PairMeasurement i0 = by_images.measure(a, b, PairMotion{}, offPrior(sc), h);
  ASSERT_TRUE(d0.ok) << d0.rejection;
  ASSERT_TRUE(i0.ok) << i0.rejection;
  EXPECT_LT(rotationAngleDeg(d0.R_VtoC, i0.R_VtoC), 1e-9);
  const PairMeasurement d1 = by_default.measure(a, b, motionOf(s, 40, 41), offPrior(sc), h);
  const PairMeasurement i1 = by_images.measure(a, b, motionOf(s, 40, 41), offPrior(sc), h);
  ASSERT_TRUE(d1.ok) << d1.rejection;
  ASSERT_TRUE(i1.ok) << i1.rejection;
  EXPECT_GT(rotationAngleDeg(d1.R_VtoC, i1.R_VtoC), 1e-4);
  // The speed without a yaw rate: the yaw rate field (here a wrong 3 deg/s) is not used, the
  // rotation comes from the images and no curve correction is asked for.
  PairMotion no_yaw = motionOf(s, 40, 41);
  no_yaw.yaw_rate_known = false;
  no_yaw.yaw_rate_rad_s = 3.0 * M_PI / 180.0;
  const PairMeasurement d2 = by_default.measure(a, b, no_yaw, offPrior(sc), h);
  no_yaw.yaw_rate_rad_s = 0.0;
  const PairMeasurement i2 = by_images.measure(a, b, no_yaw, offPrior(sc), h);
  ASSERT_TRUE(d2.ok) << d2.rejection;
  ASSERT_TRUE(i2.ok) << i2.rejection;
  EXPECT_LT(rotationAngleDeg(d2.R_VtoC, i2.R_VtoC), 1e-9);
  EXPECT_FALSE(d2.curvature_1_m.has_value());
  EXPECT_FALSE(d2.lateral_accel_m_s2.has_value());
  EXPECT_TRUE(d1.curvature_1_m.has_value());
}

// GIVEN a standing vehicle (the same frame twice) WHEN measured THEN "no_motion", never a
// measurement.
TEST(PairMeasurerOnSim, StandstillIsRejected) {
  const sim::Scenario sc = sim::frontCameraScenario();
  const sim::DriveSimulator s(sc);
  PairMeasurer pm(sc.camera, MeasurerOptions{});
  const Frame f = s.render(3);
  PairMotion stopped;
  stopped.speed_known = true;
  EXPECT_EQ(pm.measure(f, f, stopped, offPrior(sc), 1.4).rejection, "no_motion");
  const PairMeasurement r = pm.measure(f, f, PairMotion{}, offPrior(sc), 1.4);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.rejection, "no_motion");
}

// GIVEN an overtaking vehicle in the road ROI WHEN measured THEN the rotation is not dragged
// by it (its features are outliers).
TEST(PairMeasurerOnSim, OvertakingVehicleIsAnOutlier) {
  sim::Scenario sc = sim::frontCameraScenario();
  sim::OtherVehicle v;
  v.start_x_m = 2.0;  // just ahead, in the next lane, pulling away
  v.lateral_y_m = 2.0;
  v.relative_speed_m_s = 4.0;
  sc.other_vehicles = {v};
  const sim::DriveSimulator s(sc);
  PairMeasurer pm(sc.camera, MeasurerOptions{});
  const PairMeasurement r =
      pm.measure(s.render(5), s.render(6), motionOf(s, 5, 6), offPrior(sc), 1.1 * 1.4);
  ASSERT_TRUE(r.ok) << r.rejection;
  EXPECT_LT(rotationAngleDeg(r.R_VtoC, s.truth(5).R_RoadToC), 0.6);
}

// GIVEN a frame of the wrong size WHEN measured THEN "bad_frame".
TEST(PairMeasurerOnSim, WrongFrameSizeIsRejected) {
  const sim::Scenario sc = sim::frontCameraScenario();
  PairMeasurer pm(sc.camera, MeasurerOptions{});
  Frame a, b;
  a.gray = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  b.gray = a.gray;
  EXPECT_EQ(pm.measure(a, b, PairMotion{}, Eigen::Matrix3d::Identity(), 1.4).rejection,
            "bad_frame");
}

}  // namespace
}  // namespace vcalib
