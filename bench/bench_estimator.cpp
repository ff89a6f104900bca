// Speed of the whole estimator per frame pair (vcalib vs the OpenCV baseline), one thread, on
// simulator frames rendered once up front.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "drivers/sim/simulator.h"
#include "vcalib/estimator/calibrator.h"

namespace {

constexpr int kFrames = 24;  // rendered once per resolution, fed as consecutive pairs in a loop

struct Drive {
  vcalib::sim::Scenario scenario;
  std::vector<vcalib::Frame> frames;
  std::vector<vcalib::PairMotion> motion;  ///< motion[i]: frames[i] -> frames[i + 1]
};

const Drive& drive(int width, int height) {
  static std::map<std::pair<int, int>, Drive> cache;
  auto it = cache.find({width, height});
  if (it != cache.end()) return it->second;
  Drive d;
  d.scenario = vcalib::sim::frontCameraScenario(width, height);
  if (width > 640) d.scenario.camera.k1 = -0.25;
  d.scenario.motion = {vcalib::sim::MotionSegment{(kFrames + 2) / d.scenario.fps, 15, 15, 0}};
  vcalib::sim::DriveSimulator sim(d.scenario);
  for (int i = 0; i < kFrames && i < sim.frameCount(); ++i) d.frames.push_back(sim.render(i));
  for (size_t i = 0; i + 1 < d.frames.size(); ++i) {
    vcalib::PairMotion m;
    m.speed_known = m.yaw_rate_known = true;  // a straight road: the yaw rate is 0
    m.speed_m_s = 15.0;
    m.distance_m = 15.0 * static_cast<double>(d.frames[i + 1].t_ns - d.frames[i].t_ns) * 1e-9;
    d.motion.push_back(m);
  }
  return cache.emplace(std::make_pair(width, height), std::move(d)).first->second;
}

template <bool kBaseline, bool kBlockMatching = false, bool kPairRotation = true,
          bool kIekf = false, bool kImagesRotation = false>
void BM_FramePair(benchmark::State& state) {
  cv::setNumThreads(1);
  const Drive& d = drive(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (d.frames.size() < 2) {
    state.SkipWithError("simulator rendered no frames");
    return;
  }
  vcalib::Mounting nominal = d.scenario.mounting;
  nominal.angles.pitch_deg += 2.0;
  vcalib::CalibratorOptions options;
  if (kBlockMatching)  // the epipolar stage's tracker: Shi-Tomasi + SAD instead of KLT
    options.measurer.tracker.method = vcalib::TrackerOptions::Method::kBlockMatching;
  options.measurer.motion.estimate_rotation = kPairRotation;
  if (kIekf) options.filter = vcalib::CalibratorOptions::Filter::kIekf;
  options.measurer.motion.refine_rotation = kImagesRotation;
  std::unique_ptr<vcalib::PairCalibrator> cal =
      kBaseline ? vcalib::makeOpenCvBaseline(d.scenario.camera, nominal, options)
                : vcalib::makeCalibrator(d.scenario.camera, nominal, options);
  if (!cal) {
    state.SkipWithError("estimator refused the scenario");
    return;
  }
  size_t i = 0;
  int64_t ok = 0;
  vcalib::PairDiagnostics diag;
  double stage_ms[4] = {0, 0, 0, 0};
  for (auto _ : state) {
    const vcalib::Calibration& c =
        cal->feed(d.frames[i], d.frames[i + 1], d.motion[i], kBaseline ? nullptr : &diag);
    for (int k = 0; k < 4; ++k) stage_ms[k] += diag.stage_ms[k];
    benchmark::DoNotOptimize(c.R_VtoC.data());
    i = (i + 1) % d.motion.size();
    ok = c.measurements;
  }
  state.counters["accepted"] = static_cast<double>(ok);
  if (!kBaseline) {  // wall-clock shares of the stages (the diagnostics' timers)
    const char* names[4] = {"track_ms", "epipolar_ms", "rectify_disp_ms", "rotation_ms"};
    for (int k = 0; k < 4; ++k)
      state.counters[names[k]] =
          benchmark::Counter(stage_ms[k], benchmark::Counter::kAvgIterations);
  }
  std::string label;
  for (const auto& [reason, count] : cal->calibration().rejections)
    label += reason + "=" + std::to_string(count) + " ";
  state.SetLabel(label);
}

void resolutions(benchmark::internal::Benchmark* b) {
  b->Args({640, 480})->Args({1280, 720});
  b->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true)->MinTime(1.0);
}

BENCHMARK_TEMPLATE(BM_FramePair, false)->Name("vcalib_pair")->Apply(resolutions);
// The same pairs through the IEKF filter instead of the Miksch et al. 2010 filter: the filter's
// cost is the difference.
BENCHMARK_TEMPLATE(BM_FramePair, false, false, true, true)
    ->Name("vcalib_pair_iekf")
    ->Apply(resolutions);
// The pair rotation refined by the images (estimator.pair_rotation_source: images) instead of
// the default's vehicle yaw rate.
BENCHMARK_TEMPLATE(BM_FramePair, false, false, true, false, true)
    ->Name("vcalib_pair_images_rotation")
    ->Apply(resolutions);
// The pure-translation pair model of Miksch et al. 2010 (no pair rotation): the cost of the
// rotation.
BENCHMARK_TEMPLATE(BM_FramePair, false, false, false)
    ->Name("vcalib_pair_translation_only")
    ->Apply(resolutions);
// The same with Shi-Tomasi + SAD block matching instead of KLT (tracker comparison).
BENCHMARK_TEMPLATE(BM_FramePair, false, true)->Name("vcalib_pair_bm")->Apply(resolutions);
BENCHMARK_TEMPLATE(BM_FramePair, true)->Name("opencv_baseline_pair")->Apply(resolutions);

}  // namespace

BENCHMARK_MAIN();
