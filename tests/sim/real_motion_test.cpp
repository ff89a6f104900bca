// Tests of the simulator's real-car motion: rates like OXTS's, lever arm, CAN offset, truth vs
// image.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "drivers/sim/simulator.h"

namespace vcalib::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Body rotation rate (roll, pitch, yaw about VCS x, y, z), rad/s, at t_s: central difference of
/// the truth's body orientation over +-5 ms (what a gyro such as the OXTS's measures).
Eigen::Vector3d bodyRate(const DriveSimulator& sim, double t_s) {
  constexpr double kHalfS = 0.005;
  const double t0 = std::max(0.0, t_s - kHalfS), t1 = std::min(sim.durationS(), t_s + kHalfS);
  const Eigen::AngleAxisd r(sim.truthAt(t0).R_VtoW.transpose() * sim.truthAt(t1).R_VtoW);
  return r.axis() * r.angle() / (t1 - t0);
}

/// The rate statistics of the OXTS figures, over every frame of a drive.
struct RateStats {
  Eigen::Vector3d rms_deg_s = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw
  double max_pitch_deg_s = 0.0;
  double yaw_below_0_57 = 0.0, yaw_below_2 = 0.0;  ///< fractions of frames, |yaw rate| below
  double max_body_pitch_deg = 0.0, max_body_roll_deg = 0.0;
};

RateStats measureRates(const DriveSimulator& sim) {
  RateStats s;
  const int64_t n = sim.frameCount();
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d w = bodyRate(sim, static_cast<double>(i) / sim.scenario().fps) / kDeg;
    s.rms_deg_s += w.cwiseProduct(w);
    s.max_pitch_deg_s = std::max(s.max_pitch_deg_s, std::abs(w.y()));
    s.yaw_below_0_57 += std::abs(w.z()) < 0.57 ? 1.0 : 0.0;
    s.yaw_below_2 += std::abs(w.z()) < 2.0 ? 1.0 : 0.0;
    const FrameTruth t = sim.truth(i);
    s.max_body_pitch_deg = std::max(s.max_body_pitch_deg, std::abs(t.body_pitch_rad) / kDeg);
    s.max_body_roll_deg = std::max(s.max_body_roll_deg, std::abs(t.body_roll_rad) / kDeg);
  }
  s.rms_deg_s = (s.rms_deg_s / static_cast<double>(n)).cwiseSqrt();
  s.yaw_below_0_57 /= static_cast<double>(n);
  s.yaw_below_2 /= static_cast<double>(n);
  return s;
}

// GIVEN the "real" scenario (30 s) and, for comparison, the calm front scenario
// WHEN the body rates are measured per frame as on the KITTI OXTS recordings
// THEN they are in the range of the real drives (OXTS, KITTI raw 0013 / 0001: RMS pitch 0.98 /
// 0.53, roll 0.77 / 0.65, yaw 1.2 / 1.1 deg/s; max pitch rate 3.9 deg/s; 33-48% of frames with
// |yaw rate| < 0.57 deg/s, 88-94% < 2 deg/s), the body angles stay within 1 deg, and the calm
// front scenario is far calmer (what the estimator was tuned on).
TEST(RealMotion, BodyRatesAreLikeTheOxtsRecordings) {
  const DriveSimulator real(scenarioByName("real", 64, 48));
  ASSERT_TRUE(real.valid());
  const RateStats r = measureRates(real);
  std::printf(
      "real: RMS roll %.2f pitch %.2f yaw %.2f deg/s, max pitch rate %.2f deg/s, "
      "|yaw| < 0.57: %.0f%%, < 2: %.0f%%, max body pitch %.2f roll %.2f deg\n",
      r.rms_deg_s.x(), r.rms_deg_s.y(), r.rms_deg_s.z(), r.max_pitch_deg_s, 100 * r.yaw_below_0_57,
      100 * r.yaw_below_2, r.max_body_pitch_deg, r.max_body_roll_deg);
  EXPECT_GT(r.rms_deg_s.y(), 0.7);
  EXPECT_LT(r.rms_deg_s.y(), 1.3);
  EXPECT_GT(r.rms_deg_s.x(), 0.5);
  EXPECT_LT(r.rms_deg_s.x(), 1.0);
  EXPECT_GT(r.rms_deg_s.z(), 0.8);
  EXPECT_LT(r.rms_deg_s.z(), 1.6);
  EXPECT_GT(r.max_pitch_deg_s, 2.5);
  EXPECT_LT(r.max_pitch_deg_s, 6.0);
  EXPECT_GT(r.yaw_below_0_57, 0.25);
  EXPECT_LT(r.yaw_below_0_57, 0.55);
  EXPECT_GT(r.yaw_below_2, 0.80);
  EXPECT_LT(r.yaw_below_2, 0.97);
  EXPECT_LT(r.max_body_pitch_deg, 1.0);
  EXPECT_LT(r.max_body_roll_deg, 1.0);

  const RateStats calm = measureRates(DriveSimulator(frontCameraScenario(64, 48)));
  std::printf("front: RMS roll %.2f pitch %.2f yaw %.2f deg/s\n", calm.rms_deg_s.x(),
              calm.rms_deg_s.y(), calm.rms_deg_s.z());
  EXPECT_LT(calm.rms_deg_s.y(), 0.5);
  EXPECT_GT(calm.yaw_below_0_57, 0.99);
}

// GIVEN the "real" scenario WHEN the road's grade is followed along the drive THEN the road pitch
// changes by about 1 deg over 50 m at most (0.5..1.2 deg) and the grade stays within 2 deg.
TEST(RealMotion, RoadPitchChangesAboutOneDegreeOverFiftyMetres) {
  const DriveSimulator sim(scenarioByName("real", 64, 48));
  double max_change = 0.0, max_grade = 0.0;
  for (double x = 0.0; x < 350.0; x += 1.0) {
    auto grade = [&](double xm) {
      return std::atan((sim.roadHeightM(xm + 0.05) - sim.roadHeightM(xm - 0.05)) / 0.1);
    };
    max_change = std::max(max_change, std::abs(grade(x + 50.0) - grade(x)) / kDeg);
    max_grade = std::max(max_grade, std::abs(grade(x)) / kDeg);
  }
  EXPECT_GT(max_change, 0.5);
  EXPECT_LT(max_change, 1.2);
  EXPECT_LT(max_grade, 2.0);
}

// GIVEN the "real" scenario (lever arm 1.7 m) WHEN the truth is read in a curve THEN the camera's
// velocity is the forward axis rotated by atan(omega x_c / v) in the body, the rear axle (x_c
// behind the camera) moves along the heading, the camera's positions are the integral of its
// velocity, and the CAN speed is the rear axle's.
TEST(RealMotion, LeverArmMovesTheCameraSidewaysInCurves) {
  Scenario s = scenarioByName("real", 64, 48);
  s.speed_noise_m_s = 0.0;
  const DriveSimulator sim(s);
  int curves = 0;
  for (double t = 1.0; t < sim.durationS() - 1.0; t += 0.5) {
    const FrameTruth a = sim.truthAt(t), b = sim.truthAt(t + 0.002);
    // In the road frame below the vehicle (heading-aligned; the body's pitch and roll apart).
    const Eigen::Vector3d v_V = a.R_RoadToC.transpose() * a.velocity_C_m_s;
    const double expected = std::atan(a.yaw_rate_rad_s * s.lever_arm_x_m / a.speed_m_s);
    EXPECT_NEAR(std::atan2(v_V.y(), v_V.x()), expected, 2e-4) << "t " << t;
    if (std::abs(expected) > 0.1 * kDeg) ++curves;
    // Finite difference of the camera centre vs the reported velocity (world).
    const Eigen::Vector3d v_W = a.R_WtoC.transpose() * a.velocity_C_m_s;
    EXPECT_LT(((b.C_W - a.C_W) / 0.002 - v_W).norm(), 2e-3 * v_W.norm()) << "t " << t;
    // The rear axle's velocity has no sideways component.
    auto rear = [&](const FrameTruth& f) {
      return Eigen::Vector2d(f.position_W.x() - s.lever_arm_x_m * std::cos(f.heading_rad),
                             f.position_W.y() - s.lever_arm_x_m * std::sin(f.heading_rad));
    };
    const Eigen::Vector2d v_rear = (rear(b) - rear(a)) / 0.002;
    const Eigen::Vector2d left(-std::sin(a.heading_rad), std::cos(a.heading_rad));
    EXPECT_LT(std::abs(v_rear.dot(left)), 2e-3) << "t " << t;
    // CAN speed (noise off, odometer scale 1) is the rear axle's, not the camera's.
    const std::vector<VehicleSample> can =
        sim.vehicleSamples(std::llround((t + s.can_time_offset_s) * 1e9),
                           std::llround((t + s.can_time_offset_s) * 1e9) + 1);
    ASSERT_EQ(can.size(), 1u) << "t " << t;
    EXPECT_NEAR(can[0].speed_m_s, a.speed_m_s, 1e-9);
  }
  EXPECT_GT(curves, 10);
}

// GIVEN a CAN time offset of 0.02 s and noise-free sensors WHEN samples are read THEN a sample
// stamped t reports the vehicle state of t - 0.02 s (t_can = t_frame + offset), not of t.
TEST(RealMotion, CanTimestampsCarryTheOffset) {
  Scenario s = scenarioByName("real", 64, 48);
  s.speed_noise_m_s = 0.0;
  s.yaw_rate_noise_rad_s = 0.0;
  const DriveSimulator sim(s);
  const std::vector<VehicleSample> v = sim.vehicleSamples(1'000'000'000, 29'000'000'000);
  ASSERT_GT(v.size(), 1000u);
  double max_err = 0.0, max_err_unshifted = 0.0;
  for (const VehicleSample& x : v) {
    const double t = static_cast<double>(x.t_ns) * 1e-9;
    max_err = std::max(max_err, std::abs(x.yaw_rate_rad_s - sim.truthAt(t - 0.02).yaw_rate_rad_s));
    max_err_unshifted =
        std::max(max_err_unshifted, std::abs(x.yaw_rate_rad_s - sim.truthAt(t).yaw_rate_rad_s));
  }
  EXPECT_LT(max_err, 1e-9);
  EXPECT_GT(max_err_unshifted, 1e-4);  // the yaw rate changes in 20 ms: the test can fail
  EXPECT_DOUBLE_EQ(sim.truth(0).can_time_offset_s, 0.02);
  EXPECT_DOUBLE_EQ(sim.truth(0).lever_arm_x_m, 1.7);
}

/// The world point on the road seen at pixel (u, v) of a frame with truth t (no distortion):
/// bisection on the ray for the road height roadHeightM(x).
Eigen::Vector3d roadPointAt(const DriveSimulator& sim, const FrameTruth& t, double u, double v) {
  const CameraModel& cam = sim.scenario().camera;
  const Eigen::Vector3d d =
      t.R_WtoC.transpose() * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  auto above = [&](double s) {
    const Eigen::Vector3d p = t.C_W + s * d;
    return p.z() - sim.roadHeightM(p.x());
  };
  double lo = 0.0, hi = 200.0;
  for (int it = 0; it < 60; ++it) (above(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  return t.C_W + 0.5 * (lo + hi) * d;
}

Eigen::Vector2d project(const DriveSimulator& sim, const FrameTruth& t,
                        const Eigen::Vector3d& p_W) {
  const CameraModel& cam = sim.scenario().camera;
  const Eigen::Vector3d p = t.R_WtoC * (p_W - t.C_W);
  return {cam.fx * p.x() / p.z() + cam.cx, cam.fy * p.y() / p.z() + cam.cy};
}

double bilinear(const cv::Mat& g, const Eigen::Vector2d& p) {
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  const double fx = p.x() - x, fy = p.y() - y;
  auto at = [&](int r, int c) { return static_cast<double>(g.at<uint8_t>(r, c)); };
  return (1 - fy) * ((1 - fx) * at(y, x) + fx * at(y, x + 1)) +
         fy * ((1 - fx) * at(y + 1, x) + fx * at(y + 1, x + 1));
}

/// The road's centreline (the camera's path, docs/architecture.md: the VCS origin) as y(x), from
/// the truth positions of the drive from t0_s on.
struct Centreline {
  std::vector<double> x, y;
  Centreline(const DriveSimulator& sim, double t0_s) {
    for (double t = t0_s; t <= sim.durationS(); t += 0.01) {
      const Eigen::Vector3d p = sim.truthAt(t).position_W;
      x.push_back(p.x());
      y.push_back(p.y());
    }
  }
  double at(double xq) const {
    const size_t k = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
    const size_t i = std::clamp<size_t>(k, 1, x.size() - 1);
    return y[i - 1] + (y[i] - y[i - 1]) * (xq - x[i - 1]) / (x[i] - x[i - 1]);
  }
};

// GIVEN the "real" scenario without pixel noise or tree shadows (curved and graded road, lever
// arm, body motion), 640x480
// WHEN the solid edge lines (y = centreline -+ 5.25 m, on the road surface z = roadHeightM(x))
// are projected with the reported truth (R_WtoC, C_W) row by row
// THEN the rendered lines are there within 0.75 px (centroids of oblique anti-aliased lines on
// asphalt), and the prediction of a plane, straight road
// (tangent to the road below the camera) is several pixels off in the curves (the test sees
// the curved road).
TEST(RealMotion, RenderedLanesFollowTheReportedTruth) {
  Scenario s = scenarioByName("real", 640, 480);
  s.pixel_noise_sigma = 0.0;
  s.tree_shadows = false;
  const DriveSimulator sim(s);
  for (int64_t frame : {60, 150, 450}) {  // straight, curve left, curve right
    const FrameTruth t = sim.truth(frame);
    const cv::Mat g = sim.render(frame).gray;
    const Centreline centre(sim, static_cast<double>(t.t_ns) * 1e-9);
    const double x0 = t.position_W.x(), y0 = t.position_W.y(), z0 = t.position_W.z();
    const double slope_y = std::tan(t.heading_rad);
    const double slope_z = (sim.roadHeightM(x0 + 0.05) - sim.roadHeightM(x0 - 0.05)) / 0.1;
    double max_plane_shift = 0.0;
    int rows = 0;
    for (double side : {-5.25, 5.25}) {
      auto point = [&](double x, bool plane) {
        return plane ? Eigen::Vector3d(x, y0 + slope_y * (x - x0) + side, z0 + slope_z * (x - x0))
                     : Eigen::Vector3d(x, centre.at(x) + side, sim.roadHeightM(x));
      };
      auto lineAtRow = [&](int row, bool plane) {  // bisection on x: v falls with distance
        double lo = x0 + 4.0, hi = x0 + 80.0;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          (project(sim, t, point(mid, plane)).y() > row ? lo : hi) = mid;
        }
        return project(sim, t, point(0.5 * (lo + hi), plane)).x();
      };
      for (int row = 225; row <= 275; row += 10) {
        const double u_expected = lineAtRow(row, false);
        if (u_expected < 12 || u_expected > g.cols - 12) continue;
        double sw = 0, su = 0;
        for (int u = static_cast<int>(u_expected) - 8; u <= static_cast<int>(u_expected) + 8; ++u) {
          const double w = std::max(0.0, g.at<uint8_t>(row, u) - 140.0);  // paint 215, road 100
          sw += w;
          su += w * u;
        }
        ASSERT_GT(sw, 0.0) << "frame " << frame << ": no line near u " << u_expected << " row "
                           << row;
        EXPECT_NEAR(su / sw, u_expected, 0.75) << "frame " << frame << " row " << row;
        max_plane_shift = std::max(max_plane_shift, std::abs(lineAtRow(row, true) - u_expected));
        ++rows;
      }
    }
    std::printf("frame %lld: %d rows; a plane straight road would be %.1f px off\n",
                static_cast<long long>(frame), rows, max_plane_shift);
    EXPECT_GE(rows, 8) << "frame " << frame;
    if (frame != 60) {
      EXPECT_GT(max_plane_shift, 3.0) << "frame " << frame;
    }
  }
}

// GIVEN the "real" scenario without pixel noise, with and without tree shadows
// WHEN the shadow factor (grey with / without) is compared at the same world road points in two
// frames 0.1 s apart THEN the shadows are there (a share of the road is darker by > 20%) and they
// stay on the same world points (static in the world, unlike the car-fixed `shadows`).
TEST(RealMotion, TreeShadowsAreFixedInTheWorld) {
  Scenario s = scenarioByName("real", 320, 240);
  s.pixel_noise_sigma = 0.0;
  Scenario bare = s;
  bare.tree_shadows = false;
  const DriveSimulator sim(s), sim_bare(bare);
  const int64_t a = 300, b = 303;
  const cv::Mat ga = sim.render(a).gray, gb = sim.render(b).gray;
  const cv::Mat ba = sim_bare.render(a).gray, bb = sim_bare.render(b).gray;
  const FrameTruth ta = sim.truth(a), tb = sim.truth(b);
  int n = 0, shadowed = 0;
  double diff = 0.0;
  for (int v = 110; v < 236; v += 2)
    for (int u = 60; u < 260; u += 3) {
      const Eigen::Vector2d q = project(sim, tb, roadPointAt(sim, ta, u, v));
      if (q.x() < 1 || q.y() < 1 || q.x() > 318 || q.y() > 238) continue;
      const double fa = (ga.at<uint8_t>(v, u) + 1.0) / (ba.at<uint8_t>(v, u) + 1.0);
      const double fb = (bilinear(gb, q) + 1.0) / (bilinear(bb, q) + 1.0);
      diff += std::abs(fa - fb);
      shadowed += fa < 0.8 ? 1 : 0;
      ++n;
    }
  ASSERT_GT(n, 500);
  EXPECT_GT(static_cast<double>(shadowed) / n, 0.05);
  EXPECT_LT(diff / n, 0.03);
}

// GIVEN a straight drive without body motion or wander, and the "real" scenario
// WHEN the per-pair truth is read
// THEN on the straight drive the camera does not rotate and moves along R_e [-1,0,0] (t_c sign),
// and on the real drive the pair's rotation in camera coordinates is the body rotation seen
// through the mounting, the mid-time motion direction is within 0.05 deg of the pair's
// baseline direction and at most 2 deg off the body's forward axis.
TEST(RealMotion, PairTruthDescribesTheCameraMotion) {
  Scenario quiet = frontCameraScenario(64, 48);
  quiet.yaw_wander_rad_s = quiet.body_pitch_amplitude_rad = quiet.body_roll_amplitude_rad = 0.0;
  const DriveSimulator straight(quiet);
  const PairTruth q = straight.pairTruth(10, 11);
  EXPECT_LT((q.R_AtoB - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_LT((q.t_c_mid + straight.truth(10).R_VtoC.col(0)).norm(), 1e-9);
  EXPECT_NEAR(q.baseline_m, 15.0 / quiet.fps, 1e-6);

  const DriveSimulator sim(scenarioByName("real", 64, 48));
  double max_rate = 0.0;
  for (int64_t a = 0; a + 1 < sim.frameCount(); a += 13) {
    const PairTruth p = sim.pairTruth(a, a + 1);
    const Eigen::Matrix3d R_VtoC = sim.truth(a).R_VtoC;
    const double dt = static_cast<double>(p.t1_ns - p.t0_ns) * 1e-9;
    const Eigen::Vector3d r = p.rate_V_rad_s * dt;
    const Eigen::Matrix3d body = Eigen::AngleAxisd(r.norm(), r.normalized()).matrix();
    EXPECT_LT((p.R_AtoB - R_VtoC * body.transpose() * R_VtoC.transpose()).norm(), 1e-9);
    EXPECT_LT(std::acos(std::min(1.0, p.t_c_mid.dot(p.t_B.normalized()))), 0.05 * kDeg);
    EXPECT_LT(std::acos(std::min(1.0, -p.t_c_mid.dot(R_VtoC.col(0)))), 2.0 * kDeg);
    max_rate = std::max(max_rate, p.rate_V_rad_s.norm());
  }
  EXPECT_GT(max_rate, 1.0 * kDeg);  // the pairs do rotate
}

// GIVEN out-of-range real-motion options WHEN validated THEN each is refused naming its key.
TEST(RealMotion, InvalidOptionsAreRefusedByName) {
  auto why = [](void (*edit)(Scenario*)) {
    Scenario s = frontCameraScenario(64, 48);
    edit(&s);
    std::string w;
    EXPECT_FALSE(s.isValid(&w));
    return w;
  };
  EXPECT_NE(why([](Scenario* s) {
              s->body_pitch_rate_rms_rad_s = -0.01;
            }).find("body_pitch_rate_rms_rad_s"),
            std::string::npos);
  EXPECT_NE(why([](Scenario* s) { s->lever_arm_x_m = NAN; }).find("lever_arm_x_m"),
            std::string::npos);
  EXPECT_NE(why([](Scenario* s) { s->can_time_offset_s = 5.0; }).find("can_time_offset_s"),
            std::string::npos);
  EXPECT_NE(why([](Scenario* s) {
              s->road_vertical_curvature_1_m = 0.1;
            }).find("road_vertical_curvature_1_m"),
            std::string::npos);
  EXPECT_NE(why([](Scenario* s) {
              s->road_follows_path = true;
              s->other_vehicles = {OtherVehicle{}};
            }).find("other_vehicles"),
            std::string::npos);
  EXPECT_TRUE(isScenarioName("real"));
  EXPECT_TRUE(isScenarioName("front_real"));
  EXPECT_FALSE(isScenarioName("Real"));
  std::string w;
  EXPECT_TRUE(scenarioByName("real").isValid(&w)) << w;
}

}  // namespace
}  // namespace vcalib::sim
