// Render speed of the drive simulator: one frame of the front scenario, supersampling 2, one
// thread.
#include <map>
#include <memory>
#include <utility>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "drivers/sim/simulator.h"

namespace {

const vcalib::sim::DriveSimulator& simulator(int width, int height) {
  static std::map<std::pair<int, int>, std::unique_ptr<vcalib::sim::DriveSimulator>> sims;
  auto& sim = sims[{width, height}];
  if (!sim) {
    vcalib::sim::Scenario s = vcalib::sim::frontCameraScenario(width, height);
    s.supersampling = 2;
    sim = std::make_unique<vcalib::sim::DriveSimulator>(s);
  }
  return *sim;
}

void BM_RenderFront(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& sim = simulator(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  int64_t index = 0;
  for (auto _ : state) {
    vcalib::Frame f = sim.render(index);
    benchmark::DoNotOptimize(f.gray.data);
    index = (index + 7) % sim.frameCount();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFront)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
