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

}  // namespace
}  // namespace vcalib::sim
