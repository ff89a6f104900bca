// HealthReporter: what vcalibd reports: extrinsics and status over LCM, the GPIO status lines,
// sd_notify (status, watchdog), and the latency from a frame to its publish.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "daemon/config.h"
#include "daemon/notifier.h"
#include "daemon/runtime_queues.h"
#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/drivers/output/gpio_lines.h"
#include "vcalib/drivers/output/lcm_messages.h"
#include "vcalib/drivers/output/lcm_publisher.h"

namespace vcalib {

/// The inputs' side of a status message, read by the main thread when it publishes.
struct InputHealth {
  SourceState camera_state = SourceState::kClosed;
  int64_t frames_dropped = 0;          ///< lost by the camera (sequence-number gaps)
  int64_t frames_queue_dropped = 0;    ///< dropped by the capture -> processing queue
  int64_t newest_sample_mono_ns = -1;  ///< arrival of the newest vehicle sample; -1: none yet
  int64_t can_frames = 0;
  int64_t can_errors = 0;
};

/// Publishes from the main thread only. open(), then openNotifications() and startPeriod(), then
/// publish() at the publish rate and on every status change, close() at the end.
class HealthReporter {
 public:
  explicit HealthReporter(const DaemonConfig& config) : config_(config) {}
  HealthReporter(const HealthReporter&) = delete;
  HealthReporter& operator=(const HealthReporter&) = delete;

  /// Opens LCM and the configured GPIO lines. 0, or the exit code: 69 (LCM or a GPIO line
  /// unavailable), 78 (no such GPIO chip or line).
  int open();
  /// sd_notify on $NOTIFY_SOCKET (without it: no notifications, logged) and the watchdog.
  void openNotifications();
  /// Sends a service notification ("READY=1", "STOPPING=1").
  void notify(const std::string& message) { notifier_.notify(message); }
  /// The first publish period starts at `now_ns`.
  void startPeriod(int64_t now_ns) { last_publish_ns_ = now_ns; }

  /// Publishes the snapshot: extrinsics, status (the rates over the period since the previous
  /// publish), the GPIO lines and the STATUS= notification. `fed_frame_mono_ns`: when each frame
  /// fed to the estimator since the previous publish was due (for the latency statistics).
  void publish(int64_t now_ns, const PipelineSnapshot& snapshot,
               const std::vector<int64_t>& fed_frame_mono_ns, const InputHealth& input);

  /// Half of WatchdogSec, ns: every thread must have gone round its loop within it; 0 when the
  /// service has no watchdog.
  int64_t watchdogLimitNs() const { return watchdog_limit_ns_; }
  /// WATCHDOG=1 when the previous one is older than WatchdogSec / 4 (the caller checked the
  /// threads are alive).
  void feedWatchdog(int64_t now_ns);

  /// Releases the GPIO lines (their consumers see the daemon gone).
  void closeGpio();
  /// The GPIO lines, then LCM.
  void close();

  const std::string& lcmUrl() const { return lcm_->url(); }
  /// Frame timestamp -> LCM publish, ms: every fed frame; the newest fed frame of each publish.
  const std::vector<double>& latencyMs() const { return latency_ms_; }
  const std::vector<double>& latencyNewestMs() const { return latency_newest_ms_; }

 private:
  int openGpioLine(const GpioLineConfig& cfg, const char* role,
                   std::unique_ptr<GpioOutputLine>* line);
  /// The status message's rates and counts of the period ending at now_ns (and starts the next).
  HealthReport healthReport(int64_t now_ns, const PipelineSnapshot& snapshot,
                            const InputHealth& input);
  /// Every LCM message of one publish.
  void publishMessages(const Calibration& calibration, const ExtrinsicsExtras& extras,
                       const HealthReport& health);

  const DaemonConfig& config_;
  std::unique_ptr<LcmPublisher> lcm_;
  Notifier notifier_;  ///< sd_notify without blocking when nobody reads
  std::unique_ptr<GpioOutputLine> gpio_calibrated_, gpio_alarm_;
  int64_t watchdog_limit_ns_ = 0;
  int64_t last_watchdog_ns_ = 0;
  std::vector<double> latency_ms_;         ///< frame timestamp -> publish, every fed frame
  std::vector<double> latency_newest_ms_;  ///< same for the newest fed frame of each publish
  // The publish period's start.
  int64_t last_publish_ns_ = 0;
  int64_t last_frames_ = 0;
  double last_cpu_s_ = 0.0;
  double last_process_ms_sum_ = 0.0;
  int64_t last_pairs_measured_ = 0;  ///< PipelineCounters::measuredPairs() at the last report
};

}  // namespace vcalib
