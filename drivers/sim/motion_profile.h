// Vehicle trajectory of a simulated drive: speed, yaw rate, pose and body motion over time.
#pragma once

#include <cstdint>
#include <vector>

#include "drivers/sim/simulator.h"

namespace vcalib::sim {

/// The vehicle state at one instant (world: road plane z = 0, start at the origin heading +x).
struct VehicleState {
  double speed_m_s = 0.0;
  double yaw_rate_rad_s = 0.0;
  double accel_m_s2 = 0.0;
  double distance_m = 0.0;  ///< path length of the rear axle since t = 0
  double x_m = 0.0;         ///< world position of the VCS origin (below the camera)
  double y_m = 0.0;
  double vx_m_s = 0.0;          ///< world velocity of the VCS origin (with the lever arm: not along
  double vy_m_s = 0.0;          ///< the heading in curves)
  double heading_rad = 0.0;     ///< yaw of the vehicle in the world, counter-clockwise from +x
  double body_pitch_rad = 0.0;  ///< body vs road, ISO 8855 sign (positive: nose down)
  double body_roll_rad = 0.0;   ///< body vs road, rotation about the VCS x axis
};

/// Integrates the scenario's motion segments (the rear axle's speed and the yaw rate) on a fine
/// time grid; states in between are interpolated. Seeded wander, suspension oscillations and
/// bumps are functions of time; the VCS origin is lever_arm_x_m ahead of the rear axle.
class MotionProfile {
 public:
  /// Builds the profile; the scenario must be valid.
  explicit MotionProfile(const Scenario& scenario);

  double durationS() const { return duration_s_; }
  /// State at time t_s (clamped to [0, durationS()]).
  VehicleState at(double t_s) const;

 private:
  struct Wave {
    double amplitude, freq_hz, phase_rad;
  };
  /// A bump: a decaying oscillation of the body pitch (and roll) from t_s on.
  struct Bump {
    double t_s, pitch_rad, roll_rad;
  };
  /// Speed, acceleration and segment yaw rate at t_s (no wander).
  void segmentAt(double t_s, double* speed_m_s, double* accel_m_s2, double* yaw_rate_rad_s) const;
  static double waves(const std::vector<Wave>& w, double t_s);
  /// Body pitch and roll of the bumps at t_s.
  void bumpsAt(double t_s, double* pitch_rad, double* roll_rad) const;

  Scenario scenario_;
  double duration_s_ = 0.0;
  double dt_s_ = 1e-3;
  std::vector<Wave> wander_, pitch_, roll_;
  std::vector<Bump> bumps_;
  // Grid samples (index i at t = i * dt_s_): rear-axle path, heading, suspension responses.
  std::vector<double> distance_, x_, y_, heading_, brake_pitch_, turn_roll_;
};

}  // namespace vcalib::sim
