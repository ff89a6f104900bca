// Speed of the lever-arm and time-offset estimators per frame pair, one thread, on synthetic
// streams (10 pairs/s; CAN yaw rate at 100 Hz).
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "vcalib/estimator/lever_arm.h"
#include "vcalib/estimator/time_offset.h"

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int64_t kMs = 1'000'000;

// A winding road's yaw rate, rad/s.
double yawRate(double t_s) {
  return 2.0 * kDeg * std::sin(2 * M_PI * t_s / 5.0) + 1.0 * kDeg * std::sin(2 * M_PI * t_s / 3.3);
}

// One pair: 10 CAN samples (100 Hz) and the pair's visual yaw rate. The estimator is warmed up
// with 60 s of pairs first, so that every lag's sums are in use.
void BM_TimeOffsetPerPair(benchmark::State& state) {
  vcalib::TimeOffsetEstimator est{vcalib::TimeOffsetOptions{}};
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.1 * kDeg);
  int64_t t_can = 0, t1 = 100 * kMs;
  auto pair = [&]() {
    for (; t_can <= t1 + 150 * kMs; t_can += 10 * kMs)
      est.addCanSample({t_can + 40 * kMs, yawRate(t_can * 1e-9) + noise(rng)});
    est.addVisualSample({t1 - 100 * kMs, t1, yawRate((t1 - 50 * kMs) * 1e-9) + noise(rng)});
    t1 += 100 * kMs;
  };
  for (int i = 0; i < 600; ++i) pair();
  for (auto _ : state) pair();
  benchmark::DoNotOptimize(est.estimate());
  state.SetLabel("offset_ms=" + std::to_string(est.estimate().offset_ms));
}

void BM_LeverArmPerPair(benchmark::State& state) {
  vcalib::LeverArmEstimator est{vcalib::LeverArmOptions{}};
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.3 * kDeg);
  double t = 0.0;
  for (auto _ : state) {
    const double k = yawRate(t) / 12.0;
    est.update({k, 0.01 + std::atan(1.5 * k) + noise(rng)});
    t += 0.1;
  }
  benchmark::DoNotOptimize(est.estimate());
}

BENCHMARK(BM_TimeOffsetPerPair)->Name("time_offset_per_pair")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LeverArmPerPair)->Name("lever_arm_per_pair")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
