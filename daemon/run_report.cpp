// Run report: formats vcalibd's summary, progress and final lines and its closing figures.
#include "daemon/run_report.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>

#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {

constexpr char kLog[] = "vcalibd";

/// The q-quantile of v (-1 when empty).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

std::string calibrationSummary(const Calibration& c, int64_t pairs_used, DriftLevel drift) {
  char buf[256];
  const auto& m = c.mount;
  std::snprintf(buf, sizeof buf,
                "%s %.0f%% yaw %.2f pitch %.2f roll %.2f deg, height %s, pairs used %lld, "
                "drift %s",
                toString(c.status), c.progress_pct, m.yaw_deg, m.pitch_deg, m.roll_deg,
                c.height_m ? (std::to_string(*c.height_m).substr(0, 5) + " m").c_str() : "unknown",
                static_cast<long long>(pairs_used), toString(drift));
  return buf;
}

void printProgress(const PipelineSnapshot& snap, const FrameSource& camera) {
  const std::string line =
      calibrationSummary(snap.calibration, snap.counters.frame_pairs_used, snap.drift_level);
  const std::optional<int64_t> frame_count = camera.frameCount();
  if (frame_count)
    std::printf("[%5.1f%%] t=%6.2fs  %s\n",
                100.0 * static_cast<double>(camera.stats().frames) / *frame_count,
                static_cast<double>(snap.calibration.t_ns) * 1e-9, line.c_str());
  else
    std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

void printFinalExtrinsics(const DaemonConfig& config, const Pipeline& pipeline,
                          const SimulatedCamera* sim) {
  const Calibration& c = pipeline.calibration();
  std::printf("\n=== vcalibd: final extrinsics of camera \"%s\" ===\n", config.camera.name.c_str());
  std::printf("status            %s (%lld measurements, %lld of %lld frame pairs used)\n",
              toString(c.status), static_cast<long long>(c.measurements),
              static_cast<long long>(pipeline.counters().frame_pairs_used),
              static_cast<long long>(pipeline.counters().frame_pairs));
  std::printf("estimate          yaw %7.3f  pitch %7.3f  roll %7.3f deg   height %s m\n",
              c.mount.yaw_deg, c.mount.pitch_deg, c.mount.roll_deg,
              c.height_m ? std::to_string(*c.height_m).substr(0, 6).c_str() : "unknown");
  std::printf("nominal (config)  yaw %7.3f  pitch %7.3f  roll %7.3f deg   height %.4f m\n",
              config.nominal.angles.yaw_deg, config.nominal.angles.pitch_deg,
              config.nominal.angles.roll_deg, config.nominal.height_m);
  if (sim) {
    const SimulatedTruth t = sim->newestTruth();
    std::printf("truth (simulator) yaw %7.3f  pitch %7.3f  roll %7.3f deg   height %.4f m\n",
                t.mount.yaw_deg, t.mount.pitch_deg, t.mount.roll_deg, t.height_m);
    std::printf("error             rotation %.3f deg (nominal was %.3f deg)",
                rotationAngleDeg(c.R_VtoC, t.R_VtoC),
                rotationAngleDeg(rotationFromMounting(config.nominal.angles), t.R_VtoC));
    if (c.height_m)
      std::printf(", height %+.2f %%", 100.0 * (*c.height_m - t.height_m) / t.height_m);
    std::printf("\n");
  }
  for (const auto& [reason, n] : pipeline.gateRejections())
    std::printf("gate rejections   %-24s %lld\n", reason.c_str(), static_cast<long long>(n));
  std::fflush(stdout);
}

void logRunFigures(const RunFigures& f) {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const std::vector<double>& lat = f.latency_ms;
  const std::vector<double>& newest = f.latency_newest_ms;
  const std::vector<double>& judge = f.judge_latency_ms;
  VCALIB_LOG_NOTICE(
      kLog,
      "run: %.1f s wall, CPU %.1f s (%.0f%% of one core; simulator rendering %.1f s "
      "of it), peak RSS %ld MiB, frame timestamp -> LCM publish latency: every fed "
      "frame median %.0f p95 %.0f ms (%zu), newest per publish median %.0f p95 "
      "%.0f ms, frame into the pipeline -> pair judged median %.1f p95 %.1f ms (%zu), "
      "queue drops %lld; stopped in %.0f ms (camera close %.0f ms)",
      f.wall_s, f.cpu_s, 100.0 * f.cpu_s / std::max(f.wall_s, 1e-9), f.render_cpu_s,
      ru.ru_maxrss / 1024, quantile(lat, 0.5), quantile(lat, 0.95), lat.size(),
      quantile(newest, 0.5), quantile(newest, 0.95), quantile(judge, 0.5), quantile(judge, 0.95),
      judge.size(), static_cast<long long>(f.queue_dropped), f.stop_ms, f.camera_close_ms);
}

}  // namespace vcalib
