// Deterministic road-scene drive simulator with known truth (frames, vehicle signals, CAN).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/drivers/can/can_frame.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/types.h"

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
  // Real-car motion and road (docs/simulator.md "Real-car motion"); every option is off by
  // default, and then the drive is the same as without them.
  double body_pitch_rate_rms_rad_s = 0.0;   ///< RMS of seeded pitch waves at 0.5-3 Hz (rate)
  double body_roll_rate_rms_rad_s = 0.0;    ///< RMS of seeded roll waves at 0.5-3 Hz (rate)
  double bump_pitch_rate_rad_s = 0.0;       ///< peak pitch rate of bumps (0: none)
  double bump_interval_s = 4.0;             ///< mean time between bumps (Poisson)
  double roll_gradient_rad_per_m_s2 = 0.0;  ///< body roll per lateral acceleration, outward
  double yaw_rate_transition_s = 0.0;  ///< yaw rate ramps over this at segment starts (0: steps)
  double road_vertical_curvature_1_m = 0.0;  ///< peak curvature of the road's height (0: plane)
  bool road_follows_path = false;  ///< lane lines and walls follow the driven path (curved road)
  bool tree_shadows = false;       ///< soft dark shadows fixed on the road in the world
  double lever_arm_x_m = 0.0;      ///< camera ahead of the rear axle (CAN speed: the axle's)
  double can_time_offset_s = 0.0;  ///< CAN timestamps = true time + offset (t_can = t_frame + o)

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
  // Pose in the world (the world's z is up; the road is z = height(x), see DriveSimulator).
  Eigen::Matrix3d R_WtoC = Eigen::Matrix3d::Identity();  ///< world -> camera (what is rendered)
  Eigen::Vector3d C_W = Eigen::Vector3d::Zero();         ///< camera centre in the world, m
  Eigen::Matrix3d R_VtoW = Eigen::Matrix3d::Identity();  ///< body (VCS axes) -> world
  double body_pitch_rad = 0.0;  ///< body vs the road below it, ISO 8855 (positive nose down)
  double body_roll_rad = 0.0;   ///< body vs the road below it, about VCS x
  double road_pitch_rad = 0.0;  ///< the road's grade along the heading (positive: downhill)
  /// Camera centre velocity in camera coordinates, m/s (with the lever arm it is not along the
  /// body's x axis in curves: its direction is x rotated by atan(yaw_rate * lever_arm / speed)).
  Eigen::Vector3d velocity_C_m_s = Eigen::Vector3d::Zero();
  double lever_arm_x_m = 0.0;      ///< the scenario's lever arm (truth of the lever-arm estimate)
  double can_time_offset_s = 0.0;  ///< the scenario's CAN time offset
};

/// Truth of a frame pair (a, b), in camera coordinates: what a rotation-aware per-pair estimator
/// should find. Points map as M_b = R_AtoB M_a + t_B (camera a to camera b coordinates).
struct PairTruth {
  int64_t t0_ns = 0, t1_ns = 0;
  Eigen::Matrix3d R_AtoB = Eigen::Matrix3d::Identity();  ///< rotation camera a -> camera b
  Eigen::Vector3d t_B = Eigen::Vector3d::Zero();         ///< -R_WtoC_b (C_b - C_a), m
  double baseline_m = 0.0;                               ///< |C_b - C_a|
  /// Unit camera velocity at the pair's mid time, in the mid-time camera's coordinates, with
  /// the t_c sign of Miksch et al. 2010 eq. 15 (t_c = -velocity direction: R_e [-1,0,0] going
  /// straight).
  Eigen::Vector3d t_c_mid = Eigen::Vector3d::Zero();
  /// Body rotation rate over the pair (roll, pitch, yaw about VCS x, y, z; rad/s), from
  /// log(R_VtoW_a^T R_VtoW_b) / dt.
  Eigen::Vector3d rate_V_rad_s = Eigen::Vector3d::Zero();
};

/// Renders a scenario frame by frame. Same scenario and seed: same frames, bit for bit.
/// World: road plane z = 0, the vehicle starts at the origin heading +x; lane lines along world x
/// at y = +-1.75 m (dashed) and +-5.25 m (solid), walls at y = 8 m and -9 m. Body pitch/roll
/// rotate the body about the camera centre (the camera stays height_m above the road).
/// With road_vertical_curvature_1_m the road is the surface z = roadHeightM(x); with
/// road_follows_path the lane lines and walls are at y = c(x) + offset, c the camera's path.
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
  /// Truth at any time of the drive (t_s clamped to [0, durationS()]); t_ns is rounded.
  FrameTruth truthAt(double t_s) const;
  /// Truth of the pair of frames a and b (usually b = a + 1).
  PairTruth pairTruth(int64_t a, int64_t b) const;
  /// Height of the road surface at world x (0 unless road_vertical_curvature_1_m is set).
  double roadHeightM(double x_m) const;
  /// Renders frame `index` (grey 8-bit, t_ns = index / fps, sequence = index).
  Frame render(int64_t index) const;
  /// True road homography (pixels, undistorted) mapping frame a to frame b, for tests.
  Eigen::Matrix3d roadHomography(int64_t a, int64_t b) const;
  /// Vehicle-sensor samples (with noise and odometer scale) in [t0_ns, t1_ns), at can_rate_hz.
  /// Timestamps are on the CAN clock (true time + can_time_offset_s); the speed is the rear
  /// axle's.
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
/// Real-car motion (docs/simulator.md): the front camera on a 30 s drive at 12-15 m/s with
/// curves of 1-3 deg/s, body pitch/roll like a real car's, bumps, a roll gradient, road grade
/// changes, tree shadows, a 1.7 m lever arm and a 20 ms CAN time offset.
Scenario realFrontScenario(int width = 640, int height = 480);
/// The real-car motion of realFrontScenario on another camera: its 30 s of curves repeated
/// (mirrored every other time) over `seconds`, speeds times speed_scale, and its body motion,
/// road, shadows, lever arm and CAN offset.
Scenario withRealCarMotion(Scenario base, double seconds, double speed_scale = 1.0);
/// The preset named "side", "rear", "real" or "front_real" (the same); any other name gives the
/// front camera (callers check names with isScenarioName: the configuration's sim:<scenario> and
/// `vcalib sim-export --scenario`).
Scenario scenarioByName(const std::string& name, int width = 640, int height = 480);
/// True for the names scenarioByName knows: front, side, rear, real, front_real.
bool isScenarioName(const std::string& name);

}  // namespace vcalib::sim
