// Tests of the drive simulator: determinism, road geometry, truth, distortion, vehicle samples.
#include "drivers/sim/simulator.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace vcalib::sim {
namespace {

Scenario smallFront(int w = 320, int h = 240) {
  Scenario s = frontCameraScenario(w, h);
  s.motion = {MotionSegment{2.0, 15.0, 15.0, 0.0}};
  return s;
}

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b, const cv::Rect& roi) {
  cv::Mat d;
  cv::absdiff(a(roi), b(roi), d);
  return cv::mean(d)[0];
}

TEST(DriveSimulator, SameSeedGivesIdenticalFramesDifferentSeedDoesNot) {
  Scenario s = smallFront(160, 120);
  DriveSimulator a(s), b(s);
  s.seed = 2;
  DriveSimulator c(s);
  for (int64_t i : {0, 7}) {
    const Frame fa = a.render(i), fb = b.render(i), fc = c.render(i);
    ASSERT_EQ(fa.gray.type(), CV_8UC1);
    ASSERT_EQ(fa.gray.size(), cv::Size(160, 120));
    EXPECT_EQ(cv::norm(fa.gray, fb.gray, cv::NORM_INF), 0.0) << "frame " << i;
    EXPECT_GT(meanAbsDiff(fa.gray, fc.gray, cv::Rect(0, 0, 160, 120)), 5.0) << "frame " << i;
    EXPECT_EQ(fa.t_ns, std::llround(i * 1e9 / s.fps));
    EXPECT_EQ(fa.sequence, static_cast<uint64_t>(i));
  }
}

TEST(DriveSimulator, RoadHomographyWarpsOneFrameOntoTheNextAtTheNoiseLevel) {
  // GIVEN a front camera without distortion, 640x480 (texture well resolved), pixel noise
  // sigma 2, body motion on
  Scenario s = smallFront(640, 480);
  s.pixel_noise_sigma = 2.0;
  s.body_pitch_amplitude_rad = 0.003;
  s.body_roll_amplitude_rad = 0.002;
  DriveSimulator sim(s);
  const int64_t k = 10;
  const Frame a = sim.render(k), b = sim.render(k + 1);
  const Eigen::Matrix3d H = sim.roadHomography(k, k + 1);
  // WHEN frame k is warped onto frame k+1 with the true road homography
  auto residual = [&](const Eigen::Matrix3d& M) {
    cv::Mat Mcv(3, 3, CV_64F), warped;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Mcv.at<double>(r, c) = M(r, c);
    cv::warpPerspective(a.gray, warped, Mcv, a.gray.size(), cv::INTER_LINEAR);
    // Road near the car: lower part of the image, away from the borders.
    return meanAbsDiff(warped, b.gray, cv::Rect(120, 340, 400, 120));
  };
  const double good = residual(H);
  // THEN the residual is at the noise level (two images with sigma 2: E|diff| ~ 2.3)
  EXPECT_LT(good, 3.0);
  // AND a homography 0.5 degrees off in pitch gives a clearly larger residual
  const CameraModel& cam = s.camera;
  Eigen::Matrix3d K;
  K << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1;
  const Eigen::Matrix3d Rp = Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitX()).matrix();
  const double bad = residual(K * Rp * K.inverse() * H);
  EXPECT_GT(bad, 1.5 * good);
  EXPECT_GT(bad, 4.0);
}

// A straight drive without wander or body motion (exact truth checks).
Scenario quietFront(int w, int h) {
  Scenario s = smallFront(w, h);
  s.yaw_wander_rad_s = 0.0;
  s.body_pitch_amplitude_rad = 0.0;
  s.body_roll_amplitude_rad = 0.0;
  return s;
}

TEST(DriveSimulator, DistanceTravelledIsTheIntegralOfTheSpeedProfile) {
  // GIVEN accelerate 10 -> 20 m/s in 5 s, cruise 3 s, brake to standstill in 2 s
  Scenario s = quietFront(64, 48);
  s.motion = {{5.0, 10.0, 20.0, 0.0}, {3.0, 20.0, 20.0, 0.0}, {2.0, 20.0, 0.0, 0.0}};
  s.fps = 10.0;
  DriveSimulator sim(s);
  EXPECT_DOUBLE_EQ(sim.durationS(), 10.0);
  EXPECT_EQ(sim.frameCount(), 100);
  // THEN positions follow the analytic integrals (trapezoids of the speed profile)
  EXPECT_NEAR(sim.truth(50).position_W.x(), 75.0, 1e-3);          // t = 5
  EXPECT_NEAR(sim.truth(80).position_W.x(), 135.0, 1e-3);         // t = 8
  EXPECT_NEAR(sim.truth(90).position_W.x(), 135.0 + 15.0, 1e-3);  // t = 9, braking at 10 m/s^2
  EXPECT_NEAR(sim.truth(25).speed_m_s, 15.0, 1e-9);
  EXPECT_NEAR(sim.truth(25).accel_m_s2, 2.0, 1e-9);
  EXPECT_NEAR(sim.truth(90).accel_m_s2, -10.0, 1e-9);
  EXPECT_NEAR(sim.truth(90).position_W.y(), 0.0, 1e-9);
  // AND braking pitches the body nose down (R_RoadToC differs from the mounting)
  const FrameTruth braking = sim.truth(95);
  EXPECT_NEAR(rotationAngleDeg(braking.R_VtoC, braking.R_RoadToC),
              10.0 * s.braking_pitch_rad_per_m_s2 * 180.0 / M_PI, 0.05);
  const FrameTruth cruising = sim.truth(75);
  EXPECT_LT(rotationAngleDeg(cruising.R_VtoC, cruising.R_RoadToC), 0.01);
}

TEST(DriveSimulator, ConstantYawRateTurnsTheHeading) {
  Scenario s = quietFront(64, 48);
  s.motion = {{2.0, 10.0, 10.0, 0.1}};
  s.fps = 10.0;
  DriveSimulator sim(s);
  const FrameTruth t = sim.truth(15);  // t = 1.5 s
  EXPECT_NEAR(t.heading_rad, 0.15, 1e-9);
  EXPECT_NEAR(t.yaw_rate_rad_s, 0.1, 1e-12);
  // Arc of radius 100 m: chord end point.
  EXPECT_NEAR(t.position_W.x(), 100.0 * std::sin(0.15), 1e-4);
  EXPECT_NEAR(t.position_W.y(), 100.0 * (1.0 - std::cos(0.15)), 1e-4);
}

TEST(DriveSimulator, MountStepChangesTheTruthAtTheStepTime) {
  Scenario s = quietFront(64, 48);
  s.mount_step_time_s = 1.0;
  s.mount_step_delta = {0.5, 1.0, -0.3};
  DriveSimulator sim(s);
  const FrameTruth before = sim.truth(29), at = sim.truth(30);  // 30 fps: t = 0.967 s, 1.0 s
  EXPECT_DOUBLE_EQ(before.mount.pitch_deg, s.mounting.angles.pitch_deg);
  EXPECT_DOUBLE_EQ(at.mount.yaw_deg, s.mounting.angles.yaw_deg + 0.5);
  EXPECT_DOUBLE_EQ(at.mount.pitch_deg, s.mounting.angles.pitch_deg + 1.0);
  EXPECT_DOUBLE_EQ(at.mount.roll_deg, s.mounting.angles.roll_deg - 0.3);
  EXPECT_LT(rotationAngleDeg(before.R_VtoC, rotationFromMounting(s.mounting.angles)), 1e-9);
  const MountingAngles back = mountingFromRotation(at.R_VtoC);
  EXPECT_NEAR(back.pitch_deg, s.mounting.angles.pitch_deg + 1.0, 1e-9);
  // The rendered frames change with the mounting: the homography across the step is not the
  // pure-motion one.
  EXPECT_GT((sim.roadHomography(29, 30) - sim.roadHomography(28, 29)).norm(), 1e-2);
}

TEST(DriveSimulator, RendererFollowsTheDistortionModel) {
  // GIVEN strong barrel distortion, no noise, no walls
  Scenario s = quietFront(320, 240);
  s.camera.k1 = -0.3;
  s.camera.k2 = 0.08;
  s.camera.p1 = 0.002;
  s.pixel_noise_sigma = 0.0;
  s.walls = false;
  DriveSimulator sim(s);
  const Frame f = sim.render(0);
  const FrameTruth t = sim.truth(0);
  // The centre of the solid right edge line (y = -5.25 m) as a function of the distance ahead.
  auto project = [&](double x, bool distorted) {
    const Eigen::Vector3d p_C =
        t.R_RoadToC * (Eigen::Vector3d(x, -5.25, 0.0) - Eigen::Vector3d(0, 0, t.height_m));
    Eigen::Vector2d px;
    if (distorted) {
      EXPECT_TRUE(s.camera.projectPoint(p_C, &px));
    } else {
      px = Eigen::Vector2d(s.camera.fx * p_C.x() / p_C.z() + s.camera.cx,
                           s.camera.fy * p_C.y() / p_C.z() + s.camera.cy);
    }
    return px;
  };
  double max_shift = 0.0;  // distorted vs undistorted prediction
  for (int row : {112, 122, 132}) {
    // WHEN the line's crossing of this row is predicted with the model (bisection on x)
    double lo = 3.0, hi = 60.0;  // v decreases with x
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (project(mid, true).y() > row ? lo : hi) = mid;
    }
    const double u_expected = project(0.5 * (lo + hi), true).x();
    // THEN the rendered line's centroid along the row is there
    double sw = 0, su = 0;
    for (int u = static_cast<int>(u_expected) - 10; u <= static_cast<int>(u_expected) + 10; ++u) {
      ASSERT_GE(u, 0);
      ASSERT_LT(u, f.gray.cols);
      const double w = std::max(0.0, f.gray.at<uint8_t>(row, u) - 160.0);
      sw += w;
      su += w * u;
    }
    ASSERT_GT(sw, 0.0) << "no lane marking near u = " << u_expected << " on row " << row;
    EXPECT_NEAR(su / sw, u_expected, 0.5) << "row " << row;
    // (and the prediction without distortion would be clearly elsewhere)
    double lo2 = 3.0, hi2 = 60.0;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo2 + hi2);
      (project(mid, false).y() > row ? lo2 : hi2) = mid;
    }
    max_shift = std::max(max_shift, std::abs(project(0.5 * (lo2 + hi2), false).x() - u_expected));
  }
  EXPECT_GT(max_shift, 3.0);
}

TEST(DriveSimulator, VehicleSamplesHaveTheRateNoiseAndOdometerScale) {
  Scenario s = quietFront(64, 48);
  s.odometer_scale = 1.05;
  s.motion = {{4.0, 15.0, 15.0, 0.02}};
  DriveSimulator sim(s);
  const std::vector<VehicleSample> v = sim.vehicleSamples(1'000'000'000, 3'000'000'000);
  ASSERT_EQ(v.size(), 100u);  // 50 Hz over 2 s
  EXPECT_EQ(v.front().t_ns, 1'000'000'000);
  double speed = 0, yaw = 0, speed2 = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_TRUE(v[i].has_speed && v[i].has_yaw_rate);
    if (i > 0) {
      EXPECT_EQ(v[i].t_ns - v[i - 1].t_ns, 20000000);
    }
    speed += v[i].speed_m_s;
    speed2 += v[i].speed_m_s * v[i].speed_m_s;
    yaw += v[i].yaw_rate_rad_s;
  }
  const double n = static_cast<double>(v.size());
  EXPECT_NEAR(speed / n, 15.0 * 1.05, 0.01);  // noise 0.02 / sqrt(100)
  const double sd = std::sqrt(speed2 / n - (speed / n) * (speed / n));
  EXPECT_GT(sd, 0.01);
  EXPECT_LT(sd, 0.04);
  EXPECT_NEAR(yaw / n, 0.02, 0.0005);
  // The same sample whatever the queried interval.
  const std::vector<VehicleSample> w = sim.vehicleSamples(1'500'000'000, 1'600'000'000);
  ASSERT_EQ(w.size(), 5u);
  EXPECT_EQ(w[0].t_ns, v[25].t_ns);
  EXPECT_EQ(w[0].speed_m_s, v[25].speed_m_s);
}

TEST(DriveSimulator, InvalidScenarioGivesNoFrames) {
  Scenario s = quietFront(64, 48);
  s.motion.clear();
  std::string why;
  EXPECT_FALSE(s.isValid(&why));
  EXPECT_NE(why.find("motion"), std::string::npos);
  DriveSimulator sim(s);
  EXPECT_FALSE(sim.valid());
  EXPECT_EQ(sim.frameCount(), 0);
  EXPECT_TRUE(sim.render(0).gray.empty());
  EXPECT_TRUE(sim.vehicleSamples(0, 1'000'000'000).empty());
  Scenario bad = quietFront(64, 48);
  bad.supersampling = 0;
  EXPECT_FALSE(bad.isValid(&why));
  EXPECT_NE(why.find("supersampling"), std::string::npos);
}

TEST(DriveSimulator, PresetsAreValidAndSeeTheRoad) {
  for (const Scenario& s : {frontCameraScenario(160, 120), sideCameraScenario(160, 120),
                            rearCameraScenario(160, 120)}) {
    std::string why;
    ASSERT_TRUE(s.isValid(&why)) << why;
    DriveSimulator sim(s);
    const cv::Mat g = sim.render(3).gray;
    // Textured: the lower half (road) has a clear grey-level spread.
    cv::Scalar mean, sd;
    cv::meanStdDev(g(cv::Rect(0, 60, 160, 60)), mean, sd);
    EXPECT_GT(sd[0], 10.0) << "yaw " << s.mounting.angles.yaw_deg;
  }
}

}  // namespace
}  // namespace vcalib::sim
