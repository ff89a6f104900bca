// VehicleBuffer: time-indexed vehicle samples with interpolation and integration over an interval.
#include "vcalib/core/vehicle_buffer.h"

#include <algorithm>

namespace vcalib {

bool VehicleBufferOptions::isValid(std::string* why) const {
  if (retention_ns <= 0 || max_extrapolation_ns < 0 || accel_window_ns <= 0 ||
      accel_window_ns > retention_ns) {
    if (why)
      *why =
          "vehicle buffer: retention and acceleration window must be > 0 (window <= retention), "
          "extrapolation >= 0";
    return false;
  }
  return true;
}

VehicleBuffer::VehicleBuffer(const VehicleBufferOptions& options) : options_(options) {}

void VehicleBuffer::pushPoint(Series* series, int64_t t_ns, double value, int64_t retention_ns,
                              int64_t* out_of_order) {
  if (!series->empty() && t_ns <= series->back().t_ns) {
    ++*out_of_order;
    return;
  }
  series->push_back({t_ns, value});
  while (series->size() > 2 && series->front().t_ns < t_ns - retention_ns) series->pop_front();
}

void VehicleBuffer::push(const VehicleSample& sample) {
  if (sample.has_speed)
    pushPoint(&speed_, sample.t_ns, sample.speed_m_s, options_.retention_ns, &out_of_order_);
  if (sample.has_yaw_rate)
    pushPoint(&yaw_rate_, sample.t_ns, sample.yaw_rate_rad_s, options_.retention_ns,
              &out_of_order_);
}

int64_t VehicleBuffer::newestNs() const {
  int64_t t = -1;
  if (!speed_.empty()) t = std::max(t, speed_.back().t_ns);
  if (!yaw_rate_.empty()) t = std::max(t, yaw_rate_.back().t_ns);
  return t;
}

bool VehicleBuffer::covers(int64_t t_ns) const {
  return !speed_.empty() && speed_.back().t_ns >= t_ns && !yaw_rate_.empty() &&
         yaw_rate_.back().t_ns >= t_ns;
}

bool VehicleBuffer::valueAt(const Series& s, int64_t t_ns, double* value) const {
  if (s.empty()) return false;
  if (t_ns < s.front().t_ns) {
    if (s.front().t_ns - t_ns > options_.max_extrapolation_ns) return false;
    *value = s.front().value;
    return true;
  }
  if (t_ns >= s.back().t_ns) {
    if (t_ns - s.back().t_ns > options_.max_extrapolation_ns) return false;
    *value = s.back().value;
    return true;
  }
  auto hi = std::upper_bound(s.begin(), s.end(), t_ns,
                             [](int64_t t, const Point& p) { return t < p.t_ns; });
  auto lo = hi - 1;
  const double a = static_cast<double>(t_ns - lo->t_ns) / static_cast<double>(hi->t_ns - lo->t_ns);
  *value = lo->value + a * (hi->value - lo->value);
  return true;
}

bool VehicleBuffer::integrate(const Series& s, int64_t t0_ns, int64_t t1_ns, double* integral,
                              int64_t* gap_ns) const {
  *gap_ns = -1;
  double v0 = 0, v1 = 0;
  if (!valueAt(s, t0_ns, &v0) || !valueAt(s, t1_ns, &v1)) return false;
  // Knots: t0, every sample strictly inside (t0, t1), t1; piecewise linear between them.
  auto first_inside = std::upper_bound(s.begin(), s.end(), t0_ns,
                                       [](int64_t t, const Point& p) { return t < p.t_ns; });
  // The gap: from the last sample at or before t0 (t0 when the oldest value is held before it) to
  // the first sample after t1 (or to t1 when the newest value is held).
  int64_t prev_t = first_inside == s.begin() ? t0_ns : (first_inside - 1)->t_ns;
  int64_t gap = 0;
  double sum = 0.0;
  int64_t knot_t = t0_ns;
  double knot_v = v0;
  for (auto it = first_inside; it != s.end(); ++it) {
    gap = std::max(gap, it->t_ns - prev_t);
    prev_t = it->t_ns;
    if (it->t_ns >= t1_ns) break;
    sum += 0.5 * (knot_v + it->value) * static_cast<double>(it->t_ns - knot_t);
    knot_t = it->t_ns;
    knot_v = it->value;
  }
  if (prev_t < t1_ns) gap = std::max(gap, t1_ns - prev_t);  // held past the newest sample
  sum += 0.5 * (knot_v + v1) * static_cast<double>(t1_ns - knot_t);
  *integral = sum * 1e-9;
  *gap_ns = gap;
  return true;
}

IntervalMotion VehicleBuffer::motion(int64_t t0_ns, int64_t t1_ns) const {
  IntervalMotion m;
  if (t1_ns <= t0_ns) return m;
  const double dt_s = static_cast<double>(t1_ns - t0_ns) * 1e-9;
  double integral = 0;
  if (integrate(speed_, t0_ns, t1_ns, &integral, &m.speed_gap_ns)) {
    m.speed_known = true;
    m.distance_m = integral;
    m.speed_m_s = integral / dt_s;
  }
  if (integrate(yaw_rate_, t0_ns, t1_ns, &integral, &m.yaw_rate_gap_ns)) {
    m.yaw_rate_known = true;
    m.yaw_rate_rad_s = integral / dt_s;
  }
  double va = 0, vb = 0;
  if (valueAt(speed_, t1_ns - options_.accel_window_ns, &va) && valueAt(speed_, t1_ns, &vb)) {
    m.accel_known = true;
    m.accel_m_s2 = (vb - va) / (static_cast<double>(options_.accel_window_ns) * 1e-9);
  }
  return m;
}

}  // namespace vcalib
