// Scenario validation and the preset scenarios: front, side, rear and real-car motion.
#include <algorithm>
#include <cmath>
#include <string>

#include "drivers/sim/simulator.h"

namespace vcalib::sim {

bool Scenario::isValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  auto finite = [](double v) { return std::isfinite(v); };
  std::string cam_why;
  if (!camera.isValid(&cam_why)) return fail("camera: " + cam_why);
  if (!(mounting.height_m > 0.05) || !finite(mounting.height_m))
    return fail("mounting.height_m must be > 0.05 m");
  for (double a : {mounting.angles.yaw_deg, mounting.angles.pitch_deg, mounting.angles.roll_deg,
                   mount_step_delta.yaw_deg, mount_step_delta.pitch_deg, mount_step_delta.roll_deg})
    if (!finite(a)) return fail("mounting angles must be finite");
  if (!(fps > 0) || !finite(fps)) return fail("fps must be positive");
  if (motion.empty()) return fail("motion must hold at least one segment");
  for (size_t i = 0; i < motion.size(); ++i) {
    const MotionSegment& s = motion[i];
    const std::string where = "motion[" + std::to_string(i) + "]";
    if (!(s.duration_s > 0) || !finite(s.duration_s))
      return fail(where + ".duration_s must be positive");
    if (!(s.speed_start_m_s >= 0) || !(s.speed_end_m_s >= 0) || !finite(s.speed_start_m_s) ||
        !finite(s.speed_end_m_s))
      return fail(where + ": speeds must be finite and >= 0");
    if (!finite(s.yaw_rate_rad_s)) return fail(where + ".yaw_rate_rad_s must be finite");
  }
  if (!(pixel_noise_sigma >= 0) || !finite(pixel_noise_sigma))
    return fail("pixel_noise_sigma must be >= 0");
  if (supersampling < 1 || supersampling > 8) return fail("supersampling must be in 1..8");
  for (double v : {body_pitch_amplitude_rad, body_roll_amplitude_rad, braking_pitch_rad_per_m_s2,
                   yaw_wander_rad_s, mount_step_time_s})
    if (!finite(v)) return fail("body motion, wander and mount step values must be finite");
  if (std::abs(body_pitch_amplitude_rad) > 0.2 || std::abs(body_roll_amplitude_rad) > 0.2)
    return fail("body pitch/roll amplitudes must be <= 0.2 rad");
  for (size_t i = 0; i < other_vehicles.size(); ++i) {
    const OtherVehicle& v = other_vehicles[i];
    if (!(v.length_m > 0) || !(v.width_m > 0) || !(v.height_m > 0) || !finite(v.start_x_m) ||
        !finite(v.lateral_y_m) || !finite(v.relative_speed_m_s) || !finite(v.length_m) ||
        !finite(v.width_m) || !finite(v.height_m))
      return fail("other_vehicles[" + std::to_string(i) + "]: finite position, positive size");
  }
  if (!(odometer_scale > 0) || !finite(odometer_scale)) return fail("odometer_scale must be > 0");
  if (!(speed_noise_m_s >= 0) || !(yaw_rate_noise_rad_s >= 0) || !finite(speed_noise_m_s) ||
      !finite(yaw_rate_noise_rad_s))
    return fail("sensor noise values must be >= 0");
  if (!(can_rate_hz > 0) || !finite(can_rate_hz)) return fail("can_rate_hz must be positive");
  // Real-car motion and road.
  auto inRange = [&](double v, double lo, double hi, const char* name) {
    if (finite(v) && v >= lo && v <= hi) return true;
    fail(std::string(name) + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
         "]");
    return false;
  };
  if (!inRange(body_pitch_rate_rms_rad_s, 0.0, 0.2, "body_pitch_rate_rms_rad_s") ||
      !inRange(body_roll_rate_rms_rad_s, 0.0, 0.2, "body_roll_rate_rms_rad_s") ||
      !inRange(bump_pitch_rate_rad_s, 0.0, 0.5, "bump_pitch_rate_rad_s") ||
      !inRange(bump_interval_s, 0.1, 1e6, "bump_interval_s") ||
      !inRange(roll_gradient_rad_per_m_s2, 0.0, 0.05, "roll_gradient_rad_per_m_s2") ||
      !inRange(yaw_rate_transition_s, 0.0, 60.0, "yaw_rate_transition_s") ||
      !inRange(road_vertical_curvature_1_m, 0.0, 0.002, "road_vertical_curvature_1_m") ||
      !inRange(lever_arm_x_m, -10.0, 10.0, "lever_arm_x_m") ||
      !inRange(can_time_offset_s, -1.0, 1.0, "can_time_offset_s"))
    return false;
  if ((road_follows_path || road_vertical_curvature_1_m > 0) && !other_vehicles.empty())
    return fail(
        "other_vehicles stand on a straight plane road: not with road_follows_path or "
        "road_vertical_curvature_1_m");
  return true;
}

namespace {
Scenario baseScenario(int width, int height, double f_per_width) {
  Scenario s;
  s.camera.width = width;
  s.camera.height = height;
  s.camera.fx = s.camera.fy = f_per_width * width;
  s.camera.cx = width / 2.0;
  s.camera.cy = height / 2.0;
  s.motion = {MotionSegment{20.0, 15.0, 15.0, 0.0}};
  s.yaw_wander_rad_s = 0.002;
  s.body_pitch_amplitude_rad = 0.001;
  s.body_roll_amplitude_rad = 0.0007;
  return s;
}
}  // namespace

Scenario frontCameraScenario(int width, int height) {
  Scenario s = baseScenario(width, height, 0.9);
  s.mounting.angles = {0.0, 5.0, 0.0};
  s.mounting.height_m = 1.4;
  return s;
}

Scenario sideCameraScenario(int width, int height) {
  Scenario s = baseScenario(width, height, 0.6);
  s.camera.k1 = -0.15;
  s.camera.k2 = 0.03;
  s.mounting.angles = {90.0, 30.0, 0.0};
  s.mounting.height_m = 1.0;
  s.motion = {MotionSegment{20.0, 6.0, 6.0, 0.0}};  // the road moves fast across a side view
  return s;
}

Scenario rearCameraScenario(int width, int height) {
  Scenario s = baseScenario(width, height, 0.6);
  s.camera.k1 = -0.15;
  s.camera.k2 = 0.03;
  s.mounting.angles = {180.0, 20.0, 0.0};
  s.mounting.height_m = 1.1;
  s.motion = {MotionSegment{20.0, 10.0, 10.0, 0.0}};
  return s;
}

Scenario withRealCarMotion(Scenario s, double seconds, double speed_scale) {
  constexpr double kDeg = M_PI / 180.0;
  // 30 s: straight parts and curves of 1-3 deg/s both ways, gentle speed changes (rear axle);
  // repeated mirrored (left curves become right ones) until `seconds` are filled.
  const std::vector<MotionSegment> leg = {
      MotionSegment{4.0, 14.0, 14.0, 0.0},         MotionSegment{5.0, 14.0, 13.0, 1.6 * kDeg},
      MotionSegment{3.0, 13.0, 13.0, 0.2 * kDeg},  MotionSegment{3.5, 13.0, 13.0, -2.6 * kDeg},
      MotionSegment{2.5, 13.0, 14.5, 0.0},         MotionSegment{4.0, 14.5, 14.5, 1.1 * kDeg},
      MotionSegment{3.0, 14.5, 14.5, -0.3 * kDeg}, MotionSegment{5.0, 14.5, 13.5, -1.4 * kDeg},
      MotionSegment{0.5, 13.5, 14.0, 0.0}};
  s.motion.clear();
  double total = 0.0;
  for (int k = 0; total < seconds - 1e-9; ++k)
    for (const MotionSegment& m : leg) {
      if (total >= seconds - 1e-9) break;
      MotionSegment seg = m;
      seg.duration_s = std::min(m.duration_s, seconds - total);
      seg.speed_start_m_s *= speed_scale;
      seg.speed_end_m_s *= speed_scale;
      if (k % 2 == 1) seg.yaw_rate_rad_s = -seg.yaw_rate_rad_s;
      s.motion.push_back(seg);
      total += seg.duration_s;
    }
  s.yaw_rate_transition_s = 1.5;
  s.yaw_wander_rad_s = 0.3 * kDeg;
  s.body_pitch_amplitude_rad = 0.0;
  s.body_roll_amplitude_rad = 0.0;
  s.body_pitch_rate_rms_rad_s = 0.85 * kDeg;
  s.body_roll_rate_rms_rad_s = 0.7 * kDeg;
  s.bump_pitch_rate_rad_s = 4.5 * kDeg;
  s.bump_interval_s = 4.0;
  s.roll_gradient_rad_per_m_s2 = 4.0 * kDeg / 9.81;
  s.road_vertical_curvature_1_m = 1.0 * kDeg / 50.0;
  s.road_follows_path = true;
  s.tree_shadows = true;
  s.lever_arm_x_m = 1.7;
  s.can_time_offset_s = 0.02;
  return s;
}

Scenario realFrontScenario(int width, int height) {
  return withRealCarMotion(frontCameraScenario(width, height), 30.0, 1.0);
}

Scenario scenarioByName(const std::string& name, int width, int height) {
  if (name == "side") return sideCameraScenario(width, height);
  if (name == "rear") return rearCameraScenario(width, height);
  if (name == "real" || name == "front_real") return realFrontScenario(width, height);
  return frontCameraScenario(width, height);
}

bool isScenarioName(const std::string& name) {
  for (const char* n : {"front", "side", "rear", "real", "front_real"})
    if (name == n) return true;
  return false;
}

}  // namespace vcalib::sim
