// Deterministic road-scene drive simulator with known truth (frames, vehicle signals, CAN).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "drivers/can/can_frame.h"
#include "estimator/camera_model.h"
#include "estimator/mounting.h"
#include "estimator/types.h"

namespace vcalib::sim {

/// One segment of the drive's motion profile; segments follow each other in time.
struct MotionSegment {
  double duration_s = 10.0;
  double speed_start_m_s = 15.0;  ///< speed at the start; linear ramp to speed_end_m_s
  double speed_end_m_s = 15.0;
  double yaw_rate_rad_s = 0.0;  ///< constant yaw rate of the segment (curves)
};

/// An independently moving vehicle (a box on the road).
struct OtherVehicle {
  double start_x_m = -20.0;       ///< initial position relative to the ego vehicle (VCS at t=0)
  double lateral_y_m = 3.5;       ///< lane offset, m (left positive)
  double relative_speed_m_s = 5;  ///< speed relative to the ego vehicle (positive: overtaking)
  double length_m = 4.5, width_m = 1.8, height_m = 1.5;
  uint8_t grey = 60;
};

struct Scenario {
  uint64_t seed = 1;
  CameraModel camera;  ///< intrinsics incl. distortion, image size
  Mounting mounting;   ///< the true mounting (angles and height)
  double fps = 30.0;
  std::vector<MotionSegment> motion{MotionSegment{}};
  double pixel_noise_sigma = 2.0;  ///< grey levels, Gaussian, per pixel
  int supersampling = 2;           ///< samples per pixel per axis (anti-aliasing)
  // Suspension: body pitch/roll (rad) as low-frequency oscillation, plus pitch from braking.
  double body_pitch_amplitude_rad = 0.0;
  double body_roll_amplitude_rad = 0.0;
  double braking_pitch_rad_per_m_s2 = 0.004;  ///< body pitch per m/s^2 of deceleration
  double yaw_wander_rad_s = 0.0;              ///< small random yaw-rate wander while "straight"
  // A step change of the mounting (a bump), applied from mount_step_time_s on.
  double mount_step_time_s = -1.0;  ///< < 0: no step
  MountingAngles mount_step_delta;  ///< added to the mounting angles at the step
  std::vector<OtherVehicle> other_vehicles;
  bool shadows = false;  ///< dark regions that move with the car
  bool walls = true;     ///< off-road structure (walls/buildings)
  // Vehicle sensors (what CAN reports).
  double odometer_scale = 1.0;  ///< reported speed = true speed * scale
  double speed_noise_m_s = 0.02;
  double yaw_rate_noise_rad_s = 0.001;
  double can_rate_hz = 50.0;

  bool isValid(std::string* why) const;
};

/// Truth at one frame.
struct FrameTruth {
  int64_t t_ns = 0;
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();  ///< true R_e: mounting vs the body at rest
  MountingAngles mount;                                  ///< the same as mounting angles
  Eigen::Matrix3d R_RoadToC =
      Eigen::Matrix3d::Identity();  ///< instantaneous, incl. body pitch/roll
  double height_m = 0.0;
  double speed_m_s = 0.0;       ///< true speed
  double yaw_rate_rad_s = 0.0;  ///< true yaw rate
  double accel_m_s2 = 0.0;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  ///< vehicle origin in the world, m
  double heading_rad = 0.0;
};

/// Renders a scenario frame by frame. Same scenario and seed: same frames, bit for bit.
/// World: road plane z = 0, the vehicle starts at the origin heading +x; lane lines along world x
/// at y = +-1.75 m (dashed) and +-5.25 m (solid), walls at y = 8 m and -9 m. Body pitch/roll
/// rotate the body about the camera centre (the camera stays height_m above the road).
/// Thread-safe: the const functions may be called concurrently.
class DriveSimulator {
 public:
  explicit DriveSimulator(const Scenario& scenario);
  ~DriveSimulator();
  DriveSimulator(const DriveSimulator&) = delete;
  DriveSimulator& operator=(const DriveSimulator&) = delete;

  const Scenario& scenario() const;
  /// False when the scenario was invalid (logged); then there are no frames and no samples.
  bool valid() const;
  int64_t frameCount() const;
  double durationS() const;
  /// Truth at frame `index` (0-based).
  FrameTruth truth(int64_t index) const;
  /// Renders frame `index` (grey 8-bit, t_ns = index / fps, sequence = index).
  Frame render(int64_t index) const;
  /// True road homography (pixels, undistorted) mapping frame a to frame b, for tests.
  Eigen::Matrix3d roadHomography(int64_t a, int64_t b) const;
  /// Vehicle-sensor samples (with noise and odometer scale) in [t0_ns, t1_ns), at can_rate_hz.
  std::vector<VehicleSample> vehicleSamples(int64_t t0_ns, int64_t t1_ns) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Common scenarios used by tests, benchmarks and the demo: 20 s straight drive with small yaw
/// wander and body motion, walls on, no other vehicles or shadows, pixel noise 2, principal point
/// at the image centre.
/// Front: fx = fy = 0.9 * width, no distortion, 15 m/s.
Scenario frontCameraScenario(int width = 640, int height = 480);  ///< pitch 5 deg, h 1.4 m
/// Side: fx = fy = 0.6 * width, barrel distortion (k1 -0.15, k2 0.03), 6 m/s.
Scenario sideCameraScenario(int width = 640, int height = 480);  ///< yaw 90, pitch 30, h 1.0 m
/// Rear: fx = fy = 0.6 * width, barrel distortion (k1 -0.15, k2 0.03), 10 m/s.
Scenario rearCameraScenario(int width = 640, int height = 480);  ///< yaw 180, pitch 20, h 1.1 m
/// The preset named "side" or "rear"; any other name gives the front camera (callers check names:
/// the configuration's sim:<scenario> and `vcalib sim-export --scenario`).
Scenario scenarioByName(const std::string& name, int width = 640, int height = 480);

}  // namespace vcalib::sim
