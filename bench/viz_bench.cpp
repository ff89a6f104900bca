// Cost of the --viz drawings and of the monitor's rendering (per picture / per snapshot).
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "daemon/monitor_view.h"
#include "daemon/viz.h"
#include "vcalib/estimator/mounting.h"

namespace {

using vcalib::CalibrationStatus;

void BM_DrawPairViz(benchmark::State& state) {
  vcalib::CameraModel cam;
  cam.width = 1280;
  cam.height = 720;
  cam.fx = cam.fy = 1000;
  cam.cx = 640;
  cam.cy = 360;
  cam.k1 = -0.05;
  vcalib::Calibration cal;
  cal.mount = {1.0, 5.0, 0.5};
  cal.R_VtoC = vcalib::rotationFromMounting(cal.mount);
  cal.height_m = 1.4;
  vcalib::Frame frame;
  frame.gray = cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(90));
  vcalib::PairDiagnostics diag;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(0, cam.width), uy(0, cam.height);
  for (int i = 0; i < static_cast<int>(state.range(0)); ++i) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    diag.flow_prev_px.push_back(p);
    diag.flow_cur_px.push_back(p + Eigen::Vector2d(3, 4));
    diag.flow_inlier.push_back(i % 5 != 0);
  }
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d p(ux(rng), 400 + uy(rng) / 3);
    diag.road_prev_px.push_back(p);
    diag.road_cur_px.push_back(p + Eigen::Vector2d(0, 6));
    diag.road_inlier.push_back(i % 4 != 0);
  }
  diag.road_roi_px = {{300, 420}, {980, 420}, {1200, 700}, {80, 700}};
  for (auto _ : state) benchmark::DoNotOptimize(vcalib::drawPairViz(frame, diag, cal, cam));
}
BENCHMARK(BM_DrawPairViz)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_DrawConvergencePlot(benchmark::State& state) {
  std::vector<vcalib::TimelineEntry> timeline;
  for (int i = 0; i < static_cast<int>(state.range(0)); ++i) {
    vcalib::TimelineEntry e;
    e.t_s = 0.25 * i;
    e.status = i < 100 ? CalibrationStatus::kCalibrating : CalibrationStatus::kCalibrated;
    e.mount = {std::sin(i * 0.1), 5 + std::cos(i * 0.07), 0.1};
    e.height_m = 1.4;
    e.spread_deg = Eigen::Vector3d::Constant(0.3);
    timeline.push_back(e);
  }
  for (auto _ : state) benchmark::DoNotOptimize(vcalib::drawConvergencePlot(timeline));
}
BENCHMARK(BM_DrawConvergencePlot)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_MonitorSnapshot(benchmark::State& state) {
  vcalib::monitor::MonitorModel model;
  for (const char* cam : {"front", "side", "rear", "left"}) {
    vcalib::extrinsics_t e{};
    e.camera = cam;
    e.num_rejections = 2;
    e.rejection_reason = {"yaw_rate_too_high", "too_slow"};
    e.rejection_count = {10, 20};
    vcalib::status_t s{};
    s.camera = cam;
    s.camera_state = "streaming";
    s.vehicle_state = "ok";
    model.onExtrinsics("VCALIB_EXTRINSICS_X", e, 1);
    model.onStatus("VCALIB_STATUS_X", s, 1);
  }
  vcalib::monitor::RenderOptions opts;
  opts.ansi = opts.redraw = true;
  for (auto _ : state) benchmark::DoNotOptimize(vcalib::monitor::renderSnapshot(model, 2, opts));
}
BENCHMARK(BM_MonitorSnapshot)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
