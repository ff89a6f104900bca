// Integration of the motion segments into a trajectory with wander and body motion.
#include "drivers/sim/motion_profile.h"

#include <algorithm>
#include <cmath>

#include "drivers/sim/random.h"

namespace vcalib::sim {
namespace {
constexpr double kBrakePitchTimeConstantS = 0.3;  // suspension response to acceleration
}

MotionProfile::MotionProfile(const Scenario& scenario) : scenario_(scenario) {
  for (const MotionSegment& s : scenario_.motion) duration_s_ += s.duration_s;
  Rng rng(streamSeed(scenario_.seed, 1, 0));
  auto wave = [&](double amplitude, double freq_hz) {
    return Wave{amplitude, freq_hz, rng.uniform(0.0, 2.0 * M_PI)};
  };
  wander_ = {wave(0.6 * scenario_.yaw_wander_rad_s, 0.07),
             wave(0.4 * scenario_.yaw_wander_rad_s, 0.19)};
  pitch_ = {wave(0.7 * scenario_.body_pitch_amplitude_rad, 1.3),
            wave(0.3 * scenario_.body_pitch_amplitude_rad, 2.9)};
  roll_ = {wave(0.7 * scenario_.body_roll_amplitude_rad, 0.9),
           wave(0.3 * scenario_.body_roll_amplitude_rad, 2.1)};

  const size_t n = static_cast<size_t>(std::ceil(duration_s_ / dt_s_)) + 2;
  distance_.resize(n);
  x_.resize(n);
  y_.resize(n);
  heading_.resize(n);
  brake_pitch_.resize(n);
  const double decay = std::exp(-dt_s_ / kBrakePitchTimeConstantS);
  double v0, a0, w0;
  segmentAt(0.0, &v0, &a0, &w0);
  w0 += waves(wander_, 0.0);
  distance_[0] = x_[0] = y_[0] = heading_[0] = 0.0;
  brake_pitch_[0] = -scenario_.braking_pitch_rad_per_m_s2 * a0;
  for (size_t i = 1; i < n; ++i) {
    const double t = static_cast<double>(i) * dt_s_;
    double v1, a1, w1;
    segmentAt(t, &v1, &a1, &w1);
    w1 += waves(wander_, t);
    distance_[i] = distance_[i - 1] + 0.5 * (v0 + v1) * dt_s_;
    heading_[i] = heading_[i - 1] + 0.5 * (w0 + w1) * dt_s_;
    x_[i] = x_[i - 1] + 0.5 * (v0 * std::cos(heading_[i - 1]) + v1 * std::cos(heading_[i])) * dt_s_;
    y_[i] = y_[i - 1] + 0.5 * (v0 * std::sin(heading_[i - 1]) + v1 * std::sin(heading_[i])) * dt_s_;
    const double target = -scenario_.braking_pitch_rad_per_m_s2 * a1;
    brake_pitch_[i] = target + (brake_pitch_[i - 1] - target) * decay;
    v0 = v1;
    w0 = w1;
  }
}

void MotionProfile::segmentAt(double t_s, double* speed_m_s, double* accel_m_s2,
                              double* yaw_rate_rad_s) const {
  double t0 = 0.0;
  const MotionSegment* seg = &scenario_.motion.back();
  double tau = seg->duration_s;  // time into the segment
  for (const MotionSegment& s : scenario_.motion) {
    if (t_s < t0 + s.duration_s) {
      seg = &s;
      tau = std::max(0.0, t_s - t0);
      break;
    }
    t0 += s.duration_s;
  }
  *accel_m_s2 = (seg->speed_end_m_s - seg->speed_start_m_s) / seg->duration_s;
  *speed_m_s = seg->speed_start_m_s + *accel_m_s2 * tau;
  *yaw_rate_rad_s = seg->yaw_rate_rad_s;
}

double MotionProfile::waves(const std::vector<Wave>& w, double t_s) {
  double sum = 0.0;
  for (const Wave& wv : w)
    sum += wv.amplitude * std::sin(2.0 * M_PI * wv.freq_hz * t_s + wv.phase_rad);
  return sum;
}

VehicleState MotionProfile::at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  VehicleState s;
  double w;
  segmentAt(t, &s.speed_m_s, &s.accel_m_s2, &w);
  s.yaw_rate_rad_s = w + waves(wander_, t);
  const double fi = t / dt_s_;
  const size_t i = std::min(static_cast<size_t>(fi), x_.size() - 2);
  const double f = fi - static_cast<double>(i);
  auto lerp = [&](const std::vector<double>& v) { return v[i] + f * (v[i + 1] - v[i]); };
  s.distance_m = lerp(distance_);
  s.x_m = lerp(x_);
  s.y_m = lerp(y_);
  s.heading_rad = lerp(heading_);
  s.body_pitch_rad = lerp(brake_pitch_) + waves(pitch_, t);
  s.body_roll_rad = waves(roll_, t);
  return s;
}

}  // namespace vcalib::sim
