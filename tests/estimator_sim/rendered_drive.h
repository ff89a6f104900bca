// Test fixture: a rendered simulator drive with each pair's vehicle motion (from CAN) and truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drivers/sim/simulator.h"
#include "vcalib/estimator/types.h"

namespace vcalib::test {

/// Frames first .. first + count - 1 of a scenario, rendered once; pair i is (frames[i],
/// frames[i + 1]). For estimator tests against the per-pair truth (sim::PairTruth: the camera's
/// rotation between the two frames and its motion direction at the pair's mid time).
class RenderedDrive {
 public:
  /// count < 0: to the end of the drive.
  explicit RenderedDrive(const sim::Scenario& scenario, int64_t first = 0, int64_t count = -1)
      : sim_(scenario), first_(first) {
    const int64_t end = count < 0 ? sim_.frameCount() : std::min(sim_.frameCount(), first + count);
    for (int64_t i = first; i < end; ++i) frames_.push_back(sim_.render(i));
  }

  const sim::DriveSimulator& simulator() const { return sim_; }
  const std::vector<Frame>& frames() const { return frames_; }
  size_t pairs() const { return frames_.empty() ? 0 : frames_.size() - 1; }

  /// The vehicle motion over pair i from the simulated CAN samples (mean speed and yaw rate of
  /// the samples stamped in the pair's interval on the CAN clock: t_can = t_frame + offset, the
  /// offset assumed known as offset_s; pass 0 to ignore it as today's daemon does).
  PairMotion motion(size_t i, double offset_s) const {
    const int64_t t0 = frames_[i].t_ns, t1 = frames_[i + 1].t_ns;
    const int64_t off = static_cast<int64_t>(std::llround(offset_s * 1e9));
    PairMotion m;
    double v = 0.0, w = 0.0;
    int n = 0;
    for (const VehicleSample& s : sim_.vehicleSamples(t0 + off, t1 + off))
      if (s.has_speed && s.has_yaw_rate) {
        v += s.speed_m_s;
        w += s.yaw_rate_rad_s;
        ++n;
      }
    m.speed_known = m.yaw_rate_known = n > 0;
    m.speed_m_s = n > 0 ? v / n : 0.0;
    m.yaw_rate_rad_s = n > 0 ? w / n : 0.0;
    m.distance_m = m.speed_m_s * static_cast<double>(t1 - t0) * 1e-9;
    return m;
  }

  /// The truth of pair i.
  sim::PairTruth truth(size_t i) const {
    return sim_.pairTruth(first_ + static_cast<int64_t>(i), first_ + static_cast<int64_t>(i) + 1);
  }
  /// The truth at the pair's first frame.
  sim::FrameTruth frameTruth(size_t i) const {
    return sim_.truth(first_ + static_cast<int64_t>(i));
  }

 private:
  sim::DriveSimulator sim_;
  int64_t first_;
  std::vector<Frame> frames_;
};

}  // namespace vcalib::test
