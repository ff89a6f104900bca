// Plain timestamped inputs of the estimator: frames and vehicle motion (no I/O, no clocks).
#pragma once

#include <cstdint>

#include <opencv2/core/mat.hpp>

namespace vcalib {

/// One camera frame, converted to the run's single clock at the driver boundary.
struct Frame {
  int64_t t_ns = 0;  ///< exposure timestamp, ns (CLOCK_MONOTONIC live, recording clock in replay)
  uint64_t sequence = 0;  ///< driver sequence number; a gap means dropped frames
  cv::Mat gray;           ///< 8-bit single-channel image (CV_8UC1)
};

/// One decoded vehicle-signal sample.
struct VehicleSample {
  int64_t t_ns = 0;             ///< sample time, ns, same clock as Frame::t_ns
  double speed_m_s = 0.0;       ///< longitudinal speed, m/s, positive forward
  double yaw_rate_rad_s = 0.0;  ///< yaw rate, rad/s, positive counter-clockwise seen from above
  bool has_speed = false;       ///< speed_m_s holds a value
  bool has_yaw_rate = false;    ///< yaw_rate_rad_s holds a value
};

/// Vehicle motion over the interval between two frames, as the daemon measured it.
struct PairMotion {
  bool speed_known = false;  ///< distance_m / speed_m_s are measured (else only images are used)
  double distance_m = 0.0;   ///< integral of speed over the frame interval, m
  double speed_m_s = 0.0;    ///< mean speed over the interval, m/s
  /// yaw_rate_rad_s is measured. With it, speed_known and the default
  /// PairMotionOptions::refine_rotation (false) the yaw rate is taken as measured: each pair is
  /// derotated by it and the curve corrections use it. Without it the pair's rotation comes from
  /// the images and no curve correction is made (the daemon never measures such a pair:
  /// vehicle_data_stale).
  bool yaw_rate_known = false;
  double yaw_rate_rad_s = 0.0;  ///< mean yaw rate over the interval, rad/s (when yaw_rate_known)
  double accel_m_s2 = 0.0;      ///< longitudinal acceleration, m/s^2 (0 when unknown)
};

}  // namespace vcalib
