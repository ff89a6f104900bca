// HealthReporter: publishes vcalibd's extrinsics and status, sets its GPIO lines, notifies systemd.
#include "daemon/health_reporter.h"

#include <systemd/sd-daemon.h>

#include <cerrno>
#include <cstdlib>

#include "daemon/run_clock.h"
#include "daemon/run_report.h"
#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {
constexpr char kLog[] = "vcalibd";
}

int HealthReporter::open() {
  lcm_ = std::make_unique<LcmPublisher>(config_.output.lcm_url, config_.output.channels);
  std::string why;
  if (!lcm_->open(&why)) {
    VCALIB_LOG_ERROR(kLog, "%s", why.c_str());
    return 69;
  }
  if (int rc = openGpioLine(config_.gpio.calibrated, "calibrated", &gpio_calibrated_)) return rc;
  if (int rc = openGpioLine(config_.gpio.drift_alarm, "drift_alarm", &gpio_alarm_)) return rc;
  return 0;
}

int HealthReporter::openGpioLine(const GpioLineConfig& cfg, const char* role,
                                 std::unique_ptr<GpioOutputLine>* line) {
  if (!cfg.enabled()) return 0;
  *line = std::make_unique<GpioOutputLine>(cfg, role);
  std::string why;
  const int rc = (*line)->open(false, &why);
  if (rc != 0) {
    VCALIB_LOG_ERROR(kLog, "gpio.%s: %s", role, why.c_str());
    return rc == -ENOENT ? kExitConfig : 69;
  }
  return 0;
}

void HealthReporter::openNotifications() {
  std::string why;
  if (notifier_.open(std::getenv("NOTIFY_SOCKET"), &why) != 0)
    VCALIB_LOG_WARN(kLog, "%s: no service notifications", why.c_str());
  uint64_t watchdog_usec = 0;
  if (sd_watchdog_enabled(0, &watchdog_usec) > 0)
    watchdog_limit_ns_ = static_cast<int64_t>(watchdog_usec) * 1000 / 2;
}

void HealthReporter::feedWatchdog(int64_t now_ns) {
  if (now_ns - last_watchdog_ns_ < watchdog_limit_ns_ / 2) return;  // every WatchdogSec / 4
  notifier_.notify("WATCHDOG=1");
  last_watchdog_ns_ = now_ns;
}

HealthReport HealthReporter::healthReport(int64_t now_ns, const PipelineSnapshot& snap,
                                          const InputHealth& input) {
  HealthReport h;
  const PipelineCounters& n = snap.counters;
  const double dt_s = static_cast<double>(now_ns - last_publish_ns_) * 1e-9;
  const double cpu = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
  h.frame_rate_hz = dt_s > 0 ? static_cast<double>(n.frames - last_frames_) / dt_s : 0.0;
  h.cpu_time_s = cpu;
  h.cpu_time_pct = dt_s > 0 ? 100.0 * (cpu - last_cpu_s_) / dt_s : 0.0;
  const int64_t measured = n.measuredPairs() - last_pairs_measured_;
  h.processing_ms = measured > 0 ? (n.process_ms_sum - last_process_ms_sum_) / measured : 0.0;
  h.frames_received = n.frames;
  int64_t rejected = 0;
  for (int i = 1; i < kGateReasonCount; ++i) rejected += n.gate[i];
  h.gated_fraction = n.frame_pairs > 0 ? static_cast<double>(rejected) / n.frame_pairs : 0.0;
  last_frames_ = n.frames;
  last_cpu_s_ = cpu;
  last_process_ms_sum_ = n.process_ms_sum;
  last_pairs_measured_ = n.measuredPairs();
  last_publish_ns_ = now_ns;
  h.summary = calibrationSummary(snap.calibration, n.frame_pairs_used, snap.drift_level);
  h.t_ns = now_ns;
  h.camera = config_.camera.name;
  h.camera_state = input.camera_state;
  h.frames_dropped = input.frames_dropped;
  h.frames_queue_dropped = input.frames_queue_dropped;
  const int64_t newest = input.newest_sample_mono_ns;
  if (newest >= 0) h.can_age_ns = now_ns - newest;
  h.vehicle_state = config_.vehicle.source == VehicleConfig::Source::kNone ? "none"
                    : newest < 0                                           ? "down"
                    : now_ns - newest > config_.gating.max_vehicle_gap_ns  ? "stale"
                                                                           : "ok";
  h.can_frames = input.can_frames;
  h.can_errors = input.can_errors;
  return h;
}

void HealthReporter::publishMessages(const Calibration& cal, const ExtrinsicsExtras& extras,
                                     const HealthReport& health) {
  lcm_->publishCalibration(cal, extras);
  lcm_->publishStatus(toStatusMessage(health));
}

void HealthReporter::publish(int64_t now_ns, const PipelineSnapshot& snap,
                             const std::vector<int64_t>& fed_frame_mono_ns,
                             const InputHealth& input) {
  const Calibration& cal = snap.calibration;
  const HealthReport h = healthReport(now_ns, snap, input);
  publishMessages(cal, snap.extras, h);
  const int64_t published_ns = monotonicNs();
  for (const int64_t t : fed_frame_mono_ns)
    latency_ms_.push_back(static_cast<double>(published_ns - t) * 1e-6);
  if (!fed_frame_mono_ns.empty())
    latency_newest_ms_.push_back(static_cast<double>(published_ns - fed_frame_mono_ns.back()) *
                                 1e-6);
  if (gpio_calibrated_) gpio_calibrated_->set(cal.status == CalibrationStatus::kCalibrated);
  if (gpio_alarm_) gpio_alarm_->set(snap.extras.drift_level == DriftLevel::kAlarm);
  notifier_.notify("STATUS=" + h.summary);
}

void HealthReporter::closeGpio() {
  if (gpio_calibrated_) gpio_calibrated_->close();
  if (gpio_alarm_) gpio_alarm_->close();
}

void HealthReporter::close() {
  closeGpio();
  if (lcm_) lcm_->close();
}

}  // namespace vcalib
