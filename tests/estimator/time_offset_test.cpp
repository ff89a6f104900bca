// Tests of the camera-to-CAN time offset estimator on synthetic yaw-rate signals.
#include "vcalib/estimator/time_offset.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int64_t kMs = 1'000'000;
constexpr int64_t kS = 1'000'000'000;

// The true yaw rate of a winding road: holds of 0.5-3 s at 0 or +-1..3 deg/s, joined by cosine
// ramps of 0.3-1 s. Zero everywhere when straight.
class YawRateSignal {
 public:
  YawRateSignal(uint64_t seed, double duration_s, bool straight) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double t = 0.0, rate = 0.0;
    while (t < duration_s + 10.0) {
      const double ramp = 0.3 + 0.7 * u(rng), hold = 0.5 + 2.5 * u(rng);
      const double sign = u(rng) < 0.5 ? -1.0 : 1.0;
      const double target = straight || u(rng) < 0.25 ? 0.0 : sign * (1.0 + 2.0 * u(rng)) * kDeg;
      knots_.push_back({t, t + ramp, rate, target});
      rate = target;
      t += ramp + hold;
    }
  }
  double at(double t_s) const {
    for (auto it = knots_.rbegin(); it != knots_.rend(); ++it) {
      if (t_s < it->t0) continue;
      if (t_s >= it->t1) return it->to;
      const double a = 0.5 - 0.5 * std::cos(M_PI * (t_s - it->t0) / (it->t1 - it->t0));
      return it->from + (it->to - it->from) * a;
    }
    return 0.0;
  }
  /// Mean over [t0, t1] (numerically, 0.5 ms steps).
  double mean(double t0_s, double t1_s) const {
    const int n = std::max(1, static_cast<int>((t1_s - t0_s) / 0.0005));
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += at(t0_s + (i + 0.5) * (t1_s - t0_s) / n);
    return sum / n;
  }

 private:
  struct Knot {
    double t0, t1, from, to;
  };
  std::vector<Knot> knots_;
};

// Feeds duration_s of driving in time order: CAN at can_hz with 0.2 deg/s noise and +-2 ms
// sampling jitter, stamped t_can = t_true + offset, none in [gap_from_s, gap_to_s); visual pairs
// at 10 Hz with visual_noise deg/s noise, each delivered 150 ms after its frame (processing
// latency), the CAN samples up to then first.
void feedDrive(TimeOffsetEstimator* est, const YawRateSignal& signal, double duration_s,
               int64_t offset_ns, double can_hz, double visual_noise_deg_s, uint64_t seed,
               double gap_from_s = -1.0, double gap_to_s = -1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> can_noise(0.0, 0.2 * kDeg),
      vis_noise(0.0, visual_noise_deg_s * kDeg);
  std::uniform_int_distribution<int64_t> jitter(-2 * kMs, 2 * kMs);
  const int64_t can_period = static_cast<int64_t>(1e9 / can_hz);
  const int64_t frame_period = 100 * kMs, latency = 150 * kMs;
  int64_t next_can = 0;  // true time of the next CAN sample
  for (int64_t t1 = frame_period; t1 <= static_cast<int64_t>(duration_s * 1e9);
       t1 += frame_period) {
    // The frame pair [t1 - period, t1] is delivered at t1 + latency on the CAN's clock.
    for (; next_can + offset_ns <= t1 + latency; next_can += can_period) {
      const int64_t t_true = next_can + jitter(rng);
      if (t_true * 1e-9 >= gap_from_s && t_true * 1e-9 < gap_to_s) continue;
      est->addCanSample({t_true + offset_ns, signal.at(t_true * 1e-9) + can_noise(rng)});
    }
    const int64_t t0 = t1 - frame_period;
    est->addVisualSample({t0, t1, signal.mean(t0 * 1e-9, t1 * 1e-9) + vis_noise(rng)});
  }
}

TEST(TimeOffsetOptions, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(TimeOffsetOptions{}.isValid(&why)) << why;
  TimeOffsetOptions o;
  o.max_lag_ns = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("max_lag_ns"), std::string::npos);
  o = {};
  o.memory_ns = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("memory_ns"), std::string::npos);
  o = {};
  o.min_excitation_rad_s = 0.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("min_excitation_rad_s"), std::string::npos);
}

struct OffsetCase {
  int64_t offset_ns;
  double can_hz;
  uint64_t seed;
};

class TimeOffsetRecovery : public ::testing::TestWithParam<OffsetCase> {};

// GIVEN 3 min of a winding road (1-3 deg/s curves), 10 Hz visual rates with 0.1 deg/s noise and
// 50-100 Hz CAN with 0.2 deg/s noise, the CAN stamped `offset` later than the frames
// WHEN estimated THEN the offset is known within +-5 ms, with a std consistent with the error,
// and the buffers stay small (the CAN spans the latency margin plus the lag range).
TEST_P(TimeOffsetRecovery, FindsTheOffsetWithin5Ms) {
  const OffsetCase c = GetParam();
  TimeOffsetEstimator est(TimeOffsetOptions{});
  const YawRateSignal signal(c.seed, 180.0, false);
  feedDrive(&est, signal, 180.0, c.offset_ns, c.can_hz, 0.1, c.seed + 1);
  const TimeOffsetEstimate& e = est.estimate();
  const double truth_ms = static_cast<double>(c.offset_ns) / kMs;
  EXPECT_EQ(e.status, ObservedStatus::kKnown);
  EXPECT_NEAR(e.offset_ms, truth_ms, 5.0);
  EXPECT_LT(std::abs(e.offset_ms - truth_ms), 4.0 * e.std_ms);
  EXPECT_GT(e.std_ms, 0.2);
  EXPECT_GT(e.excitation_rad_s, 0.5 * kDeg);
  EXPECT_GT(e.correlation, 0.9);
  // 60 s forgetting at 10 Hz: (sum w)^2 / sum w^2 tends to 2 x 600.
  EXPECT_GT(e.effective_pairs, 900.0);
  EXPECT_LT(e.effective_pairs, 1200.0);
  EXPECT_LE(est.canBufferSize(), static_cast<size_t>(2.6 * c.can_hz));
  EXPECT_LE(est.pendingPairs(), 5u);
  EXPECT_EQ(e.pairs + est.droppedPairs() + static_cast<int64_t>(est.pendingPairs()), 1800);
}

INSTANTIATE_TEST_SUITE_P(Offsets, TimeOffsetRecovery,
                         ::testing::Values(OffsetCase{50 * kMs, 100.0, 21},
                                           OffsetCase{-30 * kMs, 50.0, 22}, OffsetCase{0, 80.0, 23},
                                           OffsetCase{-210 * kMs, 100.0, 24}));

// GIVEN straight driving (no yaw excitation) WHEN estimated THEN the offset is unknown.
TEST(TimeOffsetEstimator, StraightDrivingLeavesItUnknown) {
  TimeOffsetEstimator est(TimeOffsetOptions{});
  const YawRateSignal signal(31, 120.0, true);
  feedDrive(&est, signal, 120.0, 50 * kMs, 100.0, 0.1, 32);
  EXPECT_GT(est.estimate().pairs, 1000);
  EXPECT_EQ(est.estimate().status, ObservedStatus::kUnknown);
  EXPECT_LT(est.estimate().excitation_rad_s, 0.5 * kDeg);
}

// GIVEN an offset beyond the searched range (400 ms > 300 ms) WHEN estimated THEN it is not
// reported as known (the best lag is at the edge of the range).
TEST(TimeOffsetEstimator, AnOffsetOutsideTheRangeIsNotReported) {
  TimeOffsetEstimator est(TimeOffsetOptions{});
  const YawRateSignal signal(41, 90.0, false);
  feedDrive(&est, signal, 90.0, 400 * kMs, 100.0, 0.1, 42);
  EXPECT_EQ(est.estimate().status, ObservedStatus::kUnknown);
}

// GIVEN 2 min with a CAN outage from 30 to 35 s WHEN estimated THEN the pairs whose
// [t0 - max_lag, t1 + max_lag] touches the gap (t1 from 29.8 to 35.4 s: 57) and the first four
// (no CAN 300 ms before them) are dropped, not compared with an interpolation across the gap,
// and the offset is still found.
TEST(TimeOffsetEstimator, ACanGapIsNotInterpolatedAcross) {
  TimeOffsetEstimator est(TimeOffsetOptions{});
  const YawRateSignal signal(51, 120.0, false);
  feedDrive(&est, signal, 120.0, 40 * kMs, 100.0, 0.1, 52, 30.0, 35.0);
  EXPECT_NEAR(static_cast<double>(est.droppedPairs()), 61.0, 1.0);
  const TimeOffsetEstimate& e = est.estimate();
  EXPECT_EQ(e.status, ObservedStatus::kKnown);
  EXPECT_NEAR(e.offset_ms, 40.0, 5.0);
}

// GIVEN visual pairs but no CAN sample at all WHEN added THEN they wait in a bounded queue (the
// oldest dropped) and nothing is estimated.
TEST(TimeOffsetEstimator, PairsWithoutCanAreBoundedAndDropped) {
  TimeOffsetOptions o;
  o.max_pending_pairs = 50;
  TimeOffsetEstimator est(o);
  for (int64_t t1 = 100 * kMs; t1 <= 60 * kS; t1 += 100 * kMs)
    ASSERT_TRUE(est.addVisualSample({t1 - 100 * kMs, t1, 0.02}));
  EXPECT_EQ(est.pendingPairs(), 50u);
  EXPECT_EQ(est.droppedPairs(), 550);
  EXPECT_EQ(est.estimate().status, ObservedStatus::kUnknown);
  EXPECT_EQ(est.estimate().pairs, 0);
}

// GIVEN out-of-order, non-finite and implausible samples WHEN added THEN they are refused.
TEST(TimeOffsetEstimator, RefusesBadSamples) {
  TimeOffsetEstimator est(TimeOffsetOptions{});
  EXPECT_TRUE(est.addCanSample({1000, 0.01}));
  EXPECT_FALSE(est.addCanSample({1000, 0.01}));
  EXPECT_FALSE(est.addCanSample({2000, std::nan("")}));
  EXPECT_FALSE(est.addCanSample({3000, 5.0}));
  EXPECT_FALSE(est.addVisualSample({10, 10, 0.0}));
  EXPECT_FALSE(est.addVisualSample({10, 20, INFINITY}));
  EXPECT_TRUE(est.addVisualSample({10, 20, 0.0}));
  EXPECT_FALSE(est.addVisualSample({0, 15, 0.0}));
  EXPECT_FALSE(est.addVisualSample({15, 20, 0.0}));  // same t1: the same pair again
  EXPECT_EQ(est.canBufferSize(), 1u);
  EXPECT_EQ(est.pendingPairs(), 1u);
}

}  // namespace
}  // namespace vcalib
