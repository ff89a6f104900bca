// TimeOffsetEstimator: the camera-to-CAN time offset that best aligns visual and CAN yaw rates.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "vcalib/estimator/calibration.h"

namespace vcalib {

/// One CAN yaw-rate sample, on the CAN's stamps as they arrive.
struct YawRateSample {
  int64_t t_ns = 0;             ///< CAN sample time, ns
  double yaw_rate_rad_s = 0.0;  ///< rad/s, positive counter-clockwise seen from above
};

/// The mean yaw rate over one frame pair, as vision measured it.
struct VisualYawRate {
  int64_t t0_ns = 0;            ///< the pair's previous frame, ns (frame clock)
  int64_t t1_ns = 0;            ///< the pair's current frame, ns
  double yaw_rate_rad_s = 0.0;  ///< mean rate over [t0, t1], rad/s, about VCS z
};

/// Tunables of TimeOffsetEstimator.
struct TimeOffsetOptions {
  int64_t max_lag_ns = 300'000'000;  ///< offsets searched: [-max_lag, +max_lag], on a 1 ms grid
  /// Time constant of the exponential forgetting of old visual samples, ns (60 s: about the
  /// information of the last 2 minutes).
  int64_t memory_ns = 60'000'000'000;
  /// A longer CAN gap makes the pairs around it unusable (the daemon sets it from
  /// gating.max_vehicle_gap_ms: 10 Hz OXTS, 100-110 ms apart, is then usable)
  int64_t max_can_gap_ns = 200'000'000;
  /// A pair may arrive this long after the CAN samples of its time (processing latency); the CAN
  /// buffer spans this plus max_lag.
  int64_t max_pair_latency_ns = 2'000'000'000;
  int max_can_samples = 4'000;           ///< hard bound of the CAN buffer (1000 Hz over its span)
  int max_pending_pairs = 200;           ///< bound of the pairs waiting for their CAN samples
  double min_effective_pairs = 50.0;     ///< effective pairs before an estimate is made
  double min_excitation_rad_s = 0.0087;  ///< std of the visual yaw rate needed (0.5 deg/s)
  double min_correlation = 0.5;          ///< correlation at the best lag needed to report it
  double known_max_std_ms = 2.0;         ///< std_ms at most this: kKnown (else kObserving)
  double max_abs_rate_rad_s = 1.0;       ///< a visual or CAN rate beyond this is refused

  bool isValid(std::string* why) const;
};

/// The newest estimate. Sign (docs/architecture.md): t_can = t_frame + offset for the same instant.
struct TimeOffsetEstimate {
  ObservedStatus status = ObservedStatus::kUnknown;
  double offset_ms = 0.0;         ///< meaningful unless status is kUnknown
  double std_ms = 0.0;            ///< 1-sigma, from the curvature of the cost at its minimum
  double excitation_rad_s = 0.0;  ///< weighted std of the visual yaw rate
  double correlation = 0.0;       ///< visual vs CAN yaw rate at the best lag (-1..1)
  double effective_pairs = 0.0;   ///< (sum w)^2 / sum w^2 of the forgetting weights
  int64_t pairs = 0;              ///< visual samples compared since the last reset
};

/// Cross-correlates visual yaw rates (one per frame pair) with the CAN yaw rate. For each lag L
/// of a 1 ms grid over [-max_lag, +max_lag], a visual sample over [t0, t1] is compared with the
/// mean CAN rate over [t0 + L, t1 + L] (the integral of the linearly interpolated CAN signal, not
/// a point sample). Each lag keeps exponentially forgotten sums of both rates, their squares and
/// products, so every pair is compared once (when the CAN samples up to t1 + max_lag are there)
/// and memory does not grow with the window. The cost of L is 1 - max(r, 0)^2, r the Pearson
/// correlation (the residual of the best affine fit: a CAN bias or scale error does not move the
/// minimum); the best grid lag is refined by a parabola through its neighbours, and std_ms comes
/// from the parabola's curvature (Gauss-Newton variance of the residual sum of squares).
class TimeOffsetEstimator {
 public:
  explicit TimeOffsetEstimator(const TimeOffsetOptions& options);

  /// Adds a CAN sample; an out-of-order, non-finite or implausible one is ignored (false).
  bool addCanSample(const YawRateSample& sample);
  /// Adds a visual sample (t1 > t0, t1 newer than the last one's, finite, plausible; else ignored,
  /// false). It is compared once the CAN samples cover [t0 - max_lag, t1 + max_lag].
  bool addVisualSample(const VisualYawRate& sample);
  /// Forgets everything.
  void reset();

  const TimeOffsetEstimate& estimate() const { return estimate_; }
  /// Pairs dropped because the CAN did not cover them (a gap, or CAN data missing).
  int64_t droppedPairs() const { return dropped_pairs_; }
  size_t canBufferSize() const { return can_.size(); }
  size_t pendingPairs() const { return pending_.size(); }
  const TimeOffsetOptions& options() const { return options_; }

 private:
  struct CanPoint {
    int64_t t_ns;
    double rate;
    double integral;  ///< integral of the rate from the first sample ever kept, rad
    int64_t gaps;     ///< segments longer than max_can_gap_ns up to this sample
  };
  /// Forgotten sums of one lag.
  struct LagSums {
    double c = 0, cc = 0, vc = 0;
  };
  void processPending();
  void accumulate(const VisualYawRate& v);
  void solve();
  /// Integral of the CAN rate from the buffer origin to t (inside the buffer). *hint: an index
  /// near the answer's segment (updated), so that increasing t costs O(1) each.
  double integralAt(int64_t t_ns, size_t* hint) const;
  /// Whether the CAN buffer covers [a, b] without a gap longer than max_can_gap_ns.
  bool covered(int64_t a_ns, int64_t b_ns) const;
  /// Cost (1 - max(r, 0)^2) of lag index i; *correlation = r.
  double cost(size_t i, double* correlation) const;

  TimeOffsetOptions options_;
  std::deque<CanPoint> can_;
  std::deque<VisualYawRate> pending_;
  int64_t newest_visual_t1_ns_ = 0;
  bool have_visual_ = false;
  int64_t last_accumulated_t1_ns_ = 0;
  std::vector<LagSums> lags_;  ///< one per grid lag, from -max_lag
  double w_ = 0, w2_ = 0;      ///< sum of weights, of squared weights
  double v_ = 0, vv_ = 0;      ///< weighted sums of the visual rate and its square
  int64_t pairs_ = 0;
  int64_t dropped_pairs_ = 0;
  TimeOffsetEstimate estimate_;
};

}  // namespace vcalib
