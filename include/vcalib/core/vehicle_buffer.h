// VehicleBuffer: time-indexed vehicle samples with interpolation and integration over an interval.
#pragma once

#include <cstdint>
#include <deque>
#include <string>

#include "vcalib/estimator/types.h"

namespace vcalib {

/// How the buffer interpolates and how long it keeps samples.
struct VehicleBufferOptions {
  int64_t retention_ns = 10'000'000'000;       ///< samples older than newest - this are dropped
  int64_t max_extrapolation_ns = 100'000'000;  ///< hold the newest (oldest) value this long past
                                               ///< (before) it
  int64_t accel_window_ns = 500'000'000;       ///< speed difference window for acceleration

  bool isValid(std::string* why) const;
};

/// Vehicle motion over [t0_ns, t1_ns] as measured from the buffered samples.
struct IntervalMotion {
  bool speed_known = false;      ///< speed covers the whole interval
  bool yaw_rate_known = false;   ///< yaw rate covers the whole interval
  bool accel_known = false;      ///< speed covers [t1 - accel window, t1]
  double distance_m = 0.0;       ///< integral of speed over the interval, m
  double speed_m_s = 0.0;        ///< mean speed over the interval, m/s
  double yaw_rate_rad_s = 0.0;   ///< mean yaw rate over the interval, rad/s
  double accel_m_s2 = 0.0;       ///< (v(t1) - v(t1 - window)) / window, m/s^2
  int64_t speed_gap_ns = -1;     ///< largest sample gap touching the interval (-1: no data)
  int64_t yaw_rate_gap_ns = -1;  ///< same for the yaw rate
};

/// Time-indexed buffer of speed and yaw-rate samples (single-threaded; callers lock).
class VehicleBuffer {
 public:
  explicit VehicleBuffer(const VehicleBufferOptions& options = {});

  /// Adds a sample. Samples older than the newest of their signal are dropped and counted.
  void push(const VehicleSample& sample);
  /// Motion over [t0_ns, t1_ns] (t0 < t1): linear interpolation between samples, trapezoid
  /// integration, the newest value held for at most max_extrapolation_ns past it (the oldest as
  /// long before it: a drive's first frame may precede its first sample by a few ms).
  IntervalMotion motion(int64_t t0_ns, int64_t t1_ns) const;
  /// Time of the newest sample of any signal; -1 when empty.
  int64_t newestNs() const;
  /// Speed and yaw rate both have a sample at or after t_ns (an interval ending there is covered
  /// without holding a value).
  bool covers(int64_t t_ns) const;
  /// Samples dropped because they arrived out of order.
  int64_t outOfOrder() const { return out_of_order_; }

 private:
  struct Point {
    int64_t t_ns;
    double value;
  };
  using Series = std::deque<Point>;
  static void pushPoint(Series* series, int64_t t_ns, double value, int64_t retention_ns,
                        int64_t* out_of_order);
  /// Integral of `series` over [t0, t1] and the largest gap touching it; false if not covered.
  bool integrate(const Series& series, int64_t t0_ns, int64_t t1_ns, double* integral,
                 int64_t* gap_ns) const;
  /// Interpolated value at t; false if t is not covered.
  bool valueAt(const Series& series, int64_t t_ns, double* value) const;

  VehicleBufferOptions options_;
  Series speed_;
  Series yaw_rate_;
  int64_t out_of_order_ = 0;
};

}  // namespace vcalib
