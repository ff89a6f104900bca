// Integration of the motion segments into a trajectory with wander, body motion and bumps.
#include "drivers/sim/motion_profile.h"

#include <algorithm>
#include <cmath>

#include "drivers/sim/random.h"

namespace vcalib::sim {
namespace {
constexpr double kBrakePitchTimeConstantS = 0.3;  // suspension response to acceleration
// Real-car body motion: wave frequencies (suspension and road), bump oscillation.
constexpr int kBodyWaves = 6;
constexpr double kBodyWaveMinHz = 0.5, kBodyWaveMaxHz = 3.0;
constexpr double kBumpHz = 1.5, kBumpDecayS = 0.35, kBumpRollShare = 0.4;

// Smooth 0 -> 1 ramp over x in [0, 1] (zero slope at both ends).
double cosineRamp(double x) {
  return 0.5 * (1.0 - std::cos(M_PI * std::clamp(x, 0.0, 1.0)));
}
}  // namespace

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
  // Real-car body motion: kBodyWaves waves of equal rate amplitude at random frequencies, whose
  // rate RMS is the scenario's (own random stream: the waves above do not change).
  Rng body_rng(streamSeed(scenario_.seed, 4, 0));
  auto rateWaves = [&](double rate_rms_rad_s, std::vector<Wave>* out) {
    if (rate_rms_rad_s == 0.0) return;
    const double rate_amplitude = rate_rms_rad_s * std::sqrt(2.0 / kBodyWaves);
    for (int k = 0; k < kBodyWaves; ++k) {
      const double f = body_rng.uniform(kBodyWaveMinHz, kBodyWaveMaxHz);
      out->push_back(Wave{rate_amplitude / (2.0 * M_PI * f), f, body_rng.uniform(0.0, 2.0 * M_PI)});
    }
  };
  rateWaves(scenario_.body_pitch_rate_rms_rad_s, &pitch_);
  rateWaves(scenario_.body_roll_rate_rms_rad_s, &roll_);
  if (scenario_.bump_pitch_rate_rad_s > 0.0) {
    Rng bump_rng(streamSeed(scenario_.seed, 5, 0));
    const double peak_rad = scenario_.bump_pitch_rate_rad_s / (2.0 * M_PI * kBumpHz);
    for (double t = 0.0;;) {
      t += -scenario_.bump_interval_s * std::log(1.0 - bump_rng.uniform());
      if (t >= duration_s_) break;
      const double pitch =
          peak_rad * bump_rng.uniform(0.5, 1.0) * (bump_rng.uniform() < 0.5 ? -1.0 : 1.0);
      const double roll = kBumpRollShare * std::abs(pitch) * (bump_rng.uniform() < 0.5 ? -1 : 1);
      bumps_.push_back(Bump{t, pitch, roll});
    }
  }

  const size_t n = static_cast<size_t>(std::ceil(duration_s_ / dt_s_)) + 2;
  distance_.resize(n);
  x_.resize(n);
  y_.resize(n);
  heading_.resize(n);
  brake_pitch_.resize(n);
  turn_roll_.resize(n);
  const double decay = std::exp(-dt_s_ / kBrakePitchTimeConstantS);
  const double roll_gradient = scenario_.roll_gradient_rad_per_m_s2;
  double v0, a0, w0;
  segmentAt(0.0, &v0, &a0, &w0);
  w0 += waves(wander_, 0.0);
  distance_[0] = x_[0] = y_[0] = heading_[0] = 0.0;
  brake_pitch_[0] = -scenario_.braking_pitch_rad_per_m_s2 * a0;
  turn_roll_[0] = roll_gradient * v0 * w0;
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
    // Lateral acceleration v * omega (positive to the left) rolls the body outward (right side
    // down: positive roll about VCS x), with the suspension's lag.
    const double roll_target = roll_gradient * v1 * w1;
    turn_roll_[i] = roll_target + (turn_roll_[i - 1] - roll_target) * decay;
    v0 = v1;
    w0 = w1;
  }
}

void MotionProfile::segmentAt(double t_s, double* speed_m_s, double* accel_m_s2,
                              double* yaw_rate_rad_s) const {
  double t0 = 0.0;
  size_t index = scenario_.motion.size() - 1;
  double tau = scenario_.motion.back().duration_s;  // time into the segment
  for (size_t i = 0; i < scenario_.motion.size(); ++i) {
    const MotionSegment& s = scenario_.motion[i];
    if (t_s < t0 + s.duration_s) {
      index = i;
      tau = std::max(0.0, t_s - t0);
      break;
    }
    t0 += s.duration_s;
  }
  const MotionSegment& seg = scenario_.motion[index];
  *accel_m_s2 = (seg.speed_end_m_s - seg.speed_start_m_s) / seg.duration_s;
  *speed_m_s = seg.speed_start_m_s + *accel_m_s2 * tau;
  *yaw_rate_rad_s = seg.yaw_rate_rad_s;
  const double ramp_s = std::min(scenario_.yaw_rate_transition_s, seg.duration_s);
  if (ramp_s > 0.0 && index > 0 && tau < ramp_s) {
    const double before = scenario_.motion[index - 1].yaw_rate_rad_s;
    *yaw_rate_rad_s = before + (seg.yaw_rate_rad_s - before) * cosineRamp(tau / ramp_s);
  }
}

double MotionProfile::waves(const std::vector<Wave>& w, double t_s) {
  double sum = 0.0;
  for (const Wave& wv : w)
    sum += wv.amplitude * std::sin(2.0 * M_PI * wv.freq_hz * t_s + wv.phase_rad);
  return sum;
}

void MotionProfile::bumpsAt(double t_s, double* pitch_rad, double* roll_rad) const {
  for (const Bump& b : bumps_) {
    const double tau = t_s - b.t_s;
    if (tau < 0.0 || tau > 10.0 * kBumpDecayS) continue;
    const double shape = std::sin(2.0 * M_PI * kBumpHz * tau) * std::exp(-tau / kBumpDecayS);
    *pitch_rad += b.pitch_rad * shape;
    *roll_rad += b.roll_rad * shape;
  }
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
  s.heading_rad = lerp(heading_);
  // The VCS origin is lever_arm_x_m ahead of the rear axle; it turns about the rear-axle line.
  const double lever = scenario_.lever_arm_x_m;
  const double c = std::cos(s.heading_rad), sn = std::sin(s.heading_rad);
  s.x_m = lerp(x_) + lever * c;
  s.y_m = lerp(y_) + lever * sn;
  s.vx_m_s = s.speed_m_s * c - s.yaw_rate_rad_s * lever * sn;
  s.vy_m_s = s.speed_m_s * sn + s.yaw_rate_rad_s * lever * c;
  s.body_pitch_rad = lerp(brake_pitch_) + waves(pitch_, t);
  s.body_roll_rad = waves(roll_, t) + lerp(turn_roll_);
  bumpsAt(t, &s.body_pitch_rad, &s.body_roll_rad);
  return s;
}

}  // namespace vcalib::sim
