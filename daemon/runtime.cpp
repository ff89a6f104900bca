// Runtime: vcalibd's set-up, its main loop (signals, publish and save periods, watchdog) and its
// stop, around the sources, threads, reporter and persistence of the runtime_* files.
#include "daemon/runtime.h"

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon/health_reporter.h"
#include "daemon/persistence.h"
#include "daemon/run_clock.h"
#include "daemon/run_report.h"
#include "daemon/runtime_queues.h"
#include "daemon/runtime_sources.h"
#include "daemon/runtime_threads.h"
#include "daemon/session.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {

constexpr char kLog[] = "vcalibd";

class Daemon {
 public:
  Daemon(const DaemonConfig& c, const RuntimeOptions& o) : config_(c), options_(o) {}
  int run();

 private:
  int setUp();
  /// From t_start, publishes and saves until a signal, a fatal input error or the end of a
  /// simulated drive. Returns the exit code.
  int loop(const sigset_t& signals, int64_t t_start);
  void publish(int64_t now_ns);
  void save();
  /// The threads did not end within stop_wait_ms: saves the newest processed state and ends the
  /// process without waiting for them.
  [[noreturn]] void exitWithoutWaiting(int exit_code, int64_t stop_ns, int64_t stop_wait_ns);

  DaemonConfig config_;
  RuntimeOptions options_;
  CameraModel camera_;
  std::unique_ptr<Pipeline> pipeline_;
  StatePersistence persistence_;
  HealthReporter reporter_{config_};
  InputQueues queues_;
  RuntimeSources sources_;
  SnapshotExchange snapshots_;
  std::unique_ptr<RuntimeThreads> threads_;
  std::vector<int64_t> fed_frame_mono_ns_;  ///< of the current publish (reused)
};

int Daemon::setUp() {
  std::string why;
  std::unique_ptr<SimulatedCamera> simulated;
  if (config_.camera.source == CameraConfig::Source::kSim) {
    if (!options_.simulated_camera) {
      VCALIB_LOG_ERROR(kLog, "%s: camera.source: sim: but no simulator (RuntimeOptions)",
                       config_.source_file.c_str());
      return kExitConfig;
    }
    if (const int rc = options_.simulated_camera(config_, &queues_, &simulated)) return rc;
  }
  if (!loadCameraModel(config_, simulated ? &simulated->cameraModel() : nullptr, &camera_, &why)) {
    VCALIB_LOG_ERROR(kLog, "%s: %s", config_.source_file.c_str(), why.c_str());
    return kExitConfig;
  }
  pipeline_ = makePipeline(config_, camera_, &why);
  if (!pipeline_) {
    VCALIB_LOG_ERROR(kLog, "%s: %s", config_.source_file.c_str(), why.c_str());
    return kExitConfig;
  }
  persistence_.open(config_, pipeline_.get());
  if (const int rc = reporter_.open()) return rc;
  if (const int rc = sources_.open(config_, std::move(simulated))) return rc;
  threads_ = std::make_unique<RuntimeThreads>(pipeline_.get(), &sources_, &queues_, &snapshots_,
                                              persistence_.enabled());
  threads_->takeSnapshot();  // what the first publish shows: nominal, or the restored state
  return 0;
}

void Daemon::publish(int64_t now_ns) {
  const PipelineSnapshot snap = snapshots_.takeForPublish(&fed_frame_mono_ns_);
  const FrameSource& camera = sources_.camera();
  InputHealth input;
  // A recording (the simulated drive) whose capture has ended, by its end or by a stop.
  input.camera_state =
      camera.frameCount() && threads_->captureDone() ? SourceState::kEndOfStream : camera.state();
  input.frames_dropped = camera.stats().dropped;
  input.frames_queue_dropped = queues_.frames.dropped();
  input.newest_sample_mono_ns = queues_.newest_sample_mono_ns;
  input.can_frames = queues_.can_frames;
  input.can_errors = queues_.can_errors;
  reporter_.publish(now_ns, snap, fed_frame_mono_ns_, input);
}

void Daemon::save() {
  if (persistence_.enabled()) persistence_.save(snapshots_.snapshot());
}

int Daemon::loop(const sigset_t& signals, int64_t t_start) {
  const int64_t publish_period = static_cast<int64_t>(1e9 / config_.output.publish_rate_hz);
  const int64_t save_period = static_cast<int64_t>(config_.state.save_interval_s * 1e9);
  int64_t next_publish = t_start + publish_period, next_save = t_start + save_period;
  int64_t next_progress = t_start + 1'000'000'000;
  reporter_.startPeriod(t_start);
  while (true) {
    timespec timeout{0, 20'000'000};
    const int sig = sigtimedwait(&signals, nullptr, &timeout);
    if (sig == SIGTERM || sig == SIGINT) {
      VCALIB_LOG_NOTICE(kLog, "%s: shutting down", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      reporter_.notify("STOPPING=1");
      return 0;
    }
    const int64_t now = monotonicNs();
    if (const int fatal = threads_->fatalExitCode()) return fatal;
    if (now >= next_publish || threads_->takeStatusChanged()) {
      publish(now);
      if (now >= next_publish) next_publish += publish_period;
      if (next_publish <= now) next_publish = now + publish_period;
    }
    if (persistence_.enabled() && now >= next_save) {
      save();
      next_save = now + save_period;
    }
    if (const int64_t limit = reporter_.watchdogLimitNs(); limit > 0 && threads_->alive(now, limit))
      reporter_.feedWatchdog(now);
    if (options_.print_progress && now >= next_progress) {
      next_progress += 1'000'000'000;
      printProgress(snapshots_.snapshot(), sources_.camera());
    }
    if (threads_->processingDone()) return 0;  // end of a simulated drive
  }
}

void Daemon::exitWithoutWaiting(int exit_code, int64_t stop_ns, int64_t stop_wait_ns) {
  save();  // the snapshot of the newest processed frame
  reporter_.closeGpio();
  VCALIB_LOG_WARN(kLog,
                  "processing still busy %lld ms after the stop request: saved the state of the "
                  "newest processed frame, exiting without waiting (%.0f ms)",
                  static_cast<long long>(stop_wait_ns / 1'000'000),
                  static_cast<double>(monotonicNs() - stop_ns) * 1e-6);
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(exit_code);  // the threads still use the pipeline: no destructors
}

int Daemon::run() {
  // Signals are taken synchronously by the main thread; every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  if (const int rc = setUp()) return rc;
  reporter_.openNotifications();
  threads_->start();
  reporter_.notify("READY=1");
  VCALIB_LOG_NOTICE(kLog, "camera %s running: %s, publishing on %s at %.1f Hz",
                    config_.camera.name.c_str(), reporter_.lcmUrl().c_str(),
                    config_.output.channels.extrinsics.c_str(), config_.output.publish_rate_hz);
  const int64_t t_start = monotonicNs();
  const double cpu_start_s = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);  // after set-up (pre-render)
  const int exit_code = loop(signals, t_start);

  const int64_t stop_ns = monotonicNs();
  threads_->requestStop();
  // Stop within one second (RuntimeOptions::stop_wait_ms): every thread ends within ~100 ms
  // (read timeouts), the processing thread after the frame in progress, but on a slow CPU one
  // estimator step can take longer. Past the deadline, the state of the newest processed frame
  // is saved and the process ends without waiting for the threads.
  const int64_t stop_wait_ns = static_cast<int64_t>(std::max(0, options_.stop_wait_ms)) * 1'000'000;
  while (!threads_->finished() && monotonicNs() - stop_ns < stop_wait_ns)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  if (!threads_->finished()) exitWithoutWaiting(exit_code, stop_ns, stop_wait_ns);
  threads_->join();
  threads_->takeSnapshot();  // the threads are joined: the pipeline is ours
  publish(monotonicNs());
  save();
  reporter_.close();
  // The camera last (the capture thread has ended): its stream-off can take a driver a while,
  // and the state is on disk and published by now.
  const int64_t close_ns = monotonicNs();
  sources_.closeCamera();
  RunFigures figures;
  figures.camera_close_ms = static_cast<double>(monotonicNs() - close_ns) * 1e-6;
  figures.wall_s = static_cast<double>(monotonicNs() - t_start) * 1e-9;
  figures.cpu_s = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - cpu_start_s;
  figures.render_cpu_s = sources_.sim() ? sources_.sim()->renderCpuS() : 0.0;
  figures.latency_ms = reporter_.latencyMs();
  figures.latency_newest_ms = reporter_.latencyNewestMs();
  figures.judge_latency_ms = threads_->judgeLatencyMs();
  figures.queue_dropped = queues_.frames.dropped();
  figures.stop_ms = static_cast<double>(monotonicNs() - stop_ns) * 1e-6;
  logRunFigures(figures);
  if (options_.print_progress) {
    std::lock_guard<std::mutex> lock(threads_->pipelineMutex());
    printFinalExtrinsics(config_, *pipeline_, sources_.sim());
  }
  if (options_.exit_at_once) {
    // Under a slow or loaded CPU the teardown (tens of MB freed piecewise, each unmap a TLB
    // shootdown across the cores) took 0.4-1.1 s of a 0.6-1.5 s exit in the VM test, against a
    // one-second stop budget; nothing in it has an effect outside the process.
    std::fflush(nullptr);
    std::_Exit(exit_code);
  }
  return exit_code;
}

}  // namespace

int runDaemon(const DaemonConfig& config, const RuntimeOptions& options) {
  Daemon d(config, options);
  return d.run();
}

}  // namespace vcalib
