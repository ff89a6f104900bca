// Runtime: vcalibd's threads (capture, CAN, processing) around the Pipeline, publishing,
// persistence, GPIO, signals and sd_notify.
#include "daemon/runtime.h"

#include <signal.h>
#include <sys/resource.h>
#include <systemd/sd-daemon.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "daemon/frame_queue.h"
#include "daemon/notifier.h"
#include "daemon/pipeline.h"
#include "daemon/session.h"
#include "daemon/sim_drive.h"
#include "daemon/state_store.h"
#include "drivers/camera/v4l2_camera.h"
#include "drivers/can/dbc.h"
#include "drivers/can/socketcan.h"
#include "drivers/log.h"
#include "drivers/output/gpio_lines.h"
#include "drivers/output/lcm_messages.h"
#include "drivers/output/lcm_publisher.h"

namespace vcalib {
namespace {

constexpr char kLog[] = "vcalibd";

int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double cpuSeconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Vehicle samples handed from the CAN (or simulator) thread to the processing thread.
class SampleInbox {
 public:
  void push(const VehicleSample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.push_back(s);
  }
  std::vector<VehicleSample> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<VehicleSample> out;
    out.swap(samples_);
    return out;
  }

 private:
  std::mutex mutex_;
  std::vector<VehicleSample> samples_;
};

struct Heartbeat {
  std::atomic<int64_t> t_ns{0};
  void beat() { t_ns = monotonicNs(); }
};

class Daemon {
 public:
  Daemon(const DaemonConfig& c, const RuntimeOptions& o) : config_(c), options_(o) {}
  int run();

 private:
  int setUp();
  void captureThread();
  void canThread();
  void processingThread();
  void publish(int64_t now_ns);
  void save();
  static std::string summary(const Calibration& c, int64_t pairs_used, DriftLevel drift);
  void printFinal();

  DaemonConfig config_;
  RuntimeOptions options_;
  CameraModel camera_;
  std::unique_ptr<Pipeline> pipeline_;
  std::mutex pipeline_mutex_;
  std::unique_ptr<StateStore> store_;
  std::unique_ptr<LcmPublisher> lcm_;
  Notifier notifier_;  ///< sd_notify without blocking when nobody reads
  std::unique_ptr<GpioOutputLine> gpio_calibrated_, gpio_alarm_;
  std::unique_ptr<SimDrive> sim_;
  std::unique_ptr<FrameSource> camera_source_;
  std::unique_ptr<SocketCanBus> can_;
  Dbc dbc_;
  VehicleSignalDecoder decoder_;
  FrameQueue queue_{4};
  SampleInbox inbox_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> capture_done_{false};
  std::atomic<bool> processing_done_{false};
  std::atomic<bool> can_done_{false};
  std::atomic<bool> status_changed_{false};
  std::atomic<int> fatal_exit_{0};
  Heartbeat hb_capture_, hb_can_, hb_processing_;
  std::vector<Frame> prerendered_;               ///< camera.sim.prerender: the whole drive
  std::atomic<int64_t> sim_clock_offset_ns_{0};  ///< realtime sim: monotonic = frame t_ns + this
  std::vector<int64_t> fed_frame_mono_ns_;       ///< fed since the last publish (snapshot lock)
  std::atomic<int64_t> sim_frame_index_{0};
  std::atomic<double> render_cpu_s_{0.0};
  std::atomic<int64_t> can_frames_{0}, can_errors_{0}, newest_sample_mono_ns_{-1};
  std::vector<double> latency_ms_;         ///< frame timestamp -> publish, every fed frame
  std::vector<double> latency_newest_ms_;  ///< same for the newest fed frame of each publish
  std::vector<double> judge_latency_ms_;   ///< frame into the pipeline -> its pair judged
  // The pipeline's outputs after the newest processed frame. The main thread publishes and saves
  // from it, so it never waits for an estimator step (which holds pipeline_mutex_ and can take
  // longer than the one second a stop has on a slow CPU).
  struct Snapshot {
    Calibration calibration;
    ExtrinsicsExtras extras;
    PipelineCounters counters;
    DriftLevel drift_level = DriftLevel::kOk;
    std::optional<PersistedState> state;  ///< when a state directory is configured
  };
  void takeSnapshot();  ///< caller holds pipeline_mutex_ (or no other thread runs)
  Snapshot snapshot() const;
  mutable std::mutex snapshot_mutex_;
  Snapshot snapshot_;
  // Publishing period state.
  int64_t last_publish_ns_ = 0;
  int64_t last_frames_ = 0;
  double last_cpu_s_ = 0.0;
  double last_process_ms_sum_ = 0.0;
  int64_t last_pairs_used_ = 0;
};

int Daemon::setUp() {
  std::string why;
  if (!loadCameraModel(config_, &camera_, &why)) {
    VCALIB_LOG_ERROR(kLog, "%s: %s", config_.source_file.c_str(), why.c_str());
    return kExitConfig;
  }
  pipeline_ = makePipeline(config_, camera_, &why);
  if (!pipeline_) {
    VCALIB_LOG_ERROR(kLog, "%s: %s", config_.source_file.c_str(), why.c_str());
    return kExitConfig;
  }
  const std::string state_dir =
      effectiveStateDirectory(config_.state, std::getenv("STATE_DIRECTORY"));
  if (config_.state.directory.empty() && !state_dir.empty())
    VCALIB_LOG_NOTICE(kLog, "state.directory not configured: using $STATE_DIRECTORY %s",
                      state_dir.c_str());
  if (!state_dir.empty()) {
    store_ = std::make_unique<StateStore>(state_dir, config_.camera.name);
    PersistedState s;
    switch (store_->load(&s, &why)) {
      case StateStore::LoadResult::kMissing:
        VCALIB_LOG_NOTICE(kLog, "no state file %s: starting from the nominal mounting",
                          store_->path().c_str());
        break;
      case StateStore::LoadResult::kSetAside:
        VCALIB_LOG_WARN(kLog, "state file set aside: %s; starting from the nominal mounting",
                        why.c_str());
        break;
      case StateStore::LoadResult::kLoaded:
        if (pipeline_->restore(s, &why)) {
          VCALIB_LOG_NOTICE(kLog, "restored %s: status %s, %lld measurements",
                            store_->path().c_str(), toString(s.calibrator.status),
                            static_cast<long long>(s.calibrator.measurements));
        } else {
          const std::string aside = store_->setAside();
          VCALIB_LOG_WARN(kLog,
                          "state file %s is incompatible (%s), renamed to %s; starting from "
                          "the nominal mounting",
                          store_->path().c_str(), why.c_str(), aside.c_str());
        }
        break;
    }
  }
  lcm_ = std::make_unique<LcmPublisher>(config_.output.lcm_url, config_.output.channels);
  if (!lcm_->open(&why)) {
    VCALIB_LOG_ERROR(kLog, "%s", why.c_str());
    return 69;
  }
  auto openLine = [&](const GpioLineConfig& cfg, const char* role,
                      std::unique_ptr<GpioOutputLine>* line) {
    if (!cfg.enabled()) return 0;
    *line = std::make_unique<GpioOutputLine>(cfg, role);
    const int rc = (*line)->open(false, &why);
    if (rc != 0) {
      VCALIB_LOG_ERROR(kLog, "gpio.%s: %s", role, why.c_str());
      return rc == -ENOENT ? kExitConfig : 69;
    }
    return 0;
  };
  if (int rc = openLine(config_.gpio.calibrated, "calibrated", &gpio_calibrated_)) return rc;
  if (int rc = openLine(config_.gpio.drift_alarm, "drift_alarm", &gpio_alarm_)) return rc;

  if (config_.camera.source == CameraConfig::Source::kSim) {
    sim_ = std::make_unique<SimDrive>(config_.camera);
    if (config_.vehicle.source == VehicleConfig::Source::kSim &&
        !sim_->configureVehicle(config_.vehicle.signals, &why)) {
      VCALIB_LOG_ERROR(kLog, "vehicle: %s", why.c_str());
      return kExitConfig;
    }
    if (config_.camera.sim_prerender) {
      const double cpu0 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
      size_t bytes = 0;
      prerendered_.reserve(static_cast<size_t>(sim_->frameCount()));
      for (int64_t i = 0; i < sim_->frameCount(); ++i) {
        prerendered_.push_back(sim_->render(i));
        bytes += prerendered_.back().gray.total() * prerendered_.back().gray.elemSize();
      }
      VCALIB_LOG_NOTICE(kLog, "pre-rendered %zu frames (%zu MiB) in %.1f s CPU",
                        prerendered_.size(), bytes >> 20,
                        cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - cpu0);
    }
  } else {
    V4L2CameraOptions o;
    o.device = config_.camera.device;
    o.width = config_.camera.width;
    o.height = config_.camera.height;
    o.fps = config_.camera.fps;
    o.formats = {config_.camera.format};
    auto cam = std::make_unique<V4L2Camera>(o);
    const int rc = cam->open();
    if (rc != 0 && cam->state() != SourceState::kDisconnected) {
      VCALIB_LOG_ERROR(kLog, "camera %s: %s", o.device.c_str(), cam->lastError().c_str());
      return rc == -EINVAL ? kExitConfig : 74;
    }
    camera_source_ = std::move(cam);
  }
  if (config_.vehicle.source == VehicleConfig::Source::kCan) {
    std::vector<DbcDiagnostic> diags;
    if (!loadDbcFile(config_.vehicle.dbc_path, &dbc_, &diags)) {
      VCALIB_LOG_ERROR(
          kLog, "vehicle.dbc: %s",
          diags.empty() ? config_.vehicle.dbc_path.c_str() : diags.front().toString().c_str());
      return kExitConfig;
    }
    if (!decoder_.configure(dbc_, config_.vehicle.signals, &why)) {
      VCALIB_LOG_ERROR(kLog, "vehicle: %s", why.c_str());
      return kExitConfig;
    }
    SocketCanOptions o;
    o.filter_ids = decoder_.kernelFilterIds();
    can_ = std::make_unique<SocketCanBus>(config_.vehicle.interface, o);
    if (can_->open() != 0)  // keeps reopening in read(); not fatal
      VCALIB_LOG_WARN(kLog, "CAN %s: %s (retrying)", config_.vehicle.interface.c_str(),
                      can_->lastError().c_str());
  }
  takeSnapshot();  // what the first publish shows: nominal, or the restored state
  return 0;
}

void Daemon::captureThread() {
  if (sim_) {
    const int64_t period = sim_->framePeriodNs();
    const int64_t start = monotonicNs();
    int64_t prev_t = 0;
    const auto sleepUntil = [](int64_t due_mono_ns) {
      const int64_t wait = due_mono_ns - monotonicNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    };
    for (int64_t i = 0; i < sim_->frameCount() && !stop_; ++i) {
      hb_capture_.beat();
      const double cpu0 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
      Frame f = prerendered_.empty() ? sim_->render(i) : std::move(prerendered_[i]);
      render_cpu_s_ = render_cpu_s_ + (cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - cpu0);
      if (i == 0) sim_clock_offset_ns_ = start - f.t_ns;  // frame i is due at start + i period
      if (config_.vehicle.source == VehicleConfig::Source::kSim) {
        const int64_t t0 = i == 0 ? f.t_ns - 1'000'000'000 : prev_t;
        for (const VehicleSample& s : sim_->vehicleSamples(t0, f.t_ns + 1)) {
          if (config_.camera.sim_realtime) sleepUntil(s.t_ns + sim_clock_offset_ns_);  // as CAN
          inbox_.push(s);
          queue_.wake();
          newest_sample_mono_ns_ = monotonicNs();
        }
        can_frames_ = static_cast<int64_t>(sim_->decoderStats().frames);
        can_errors_ = static_cast<int64_t>(sim_->decoderStats().decode_errors);
      }
      prev_t = f.t_ns;
      if (config_.camera.sim_realtime) {
        sleepUntil(start + i * period);
      } else {
        // As fast as possible, but never drop: wait while processing is behind.
        while (queue_.size() >= 2 && !stop_)
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      sim_frame_index_ = i + 1;
      queue_.push(std::move(f));
    }
  } else {
    while (!stop_) {
      hb_capture_.beat();
      Frame f;
      const int rc = camera_source_->read(&f, 100);
      if (rc == 0) {
        queue_.push(std::move(f));
      } else if (rc != -EAGAIN) {
        VCALIB_LOG_ERROR(kLog, "camera read failed: %d", rc);
        fatal_exit_ = 74;
        break;
      }
    }
  }
  capture_done_ = true;
  queue_.close();
}

void Daemon::canThread() {
  while (!stop_) {
    hb_can_.beat();
    CanFrame f;
    const int rc = can_->read(&f, 100);
    if (rc == 1) {
      ++can_frames_;
      if (auto s = decoder_.decode(f)) {
        inbox_.push(*s);
        queue_.wake();  // a frame may be waiting for it
        newest_sample_mono_ns_ = monotonicNs();
      }
      can_errors_ = static_cast<int64_t>(decoder_.stats().decode_errors);
    } else if (rc < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  can_done_ = true;
}

void Daemon::processingThread() {
  // Per frame in the pipeline, oldest first (its results come one per frame, in order): when it
  // was due on CLOCK_MONOTONIC and when it entered the pipeline.
  struct Arrival {
    int64_t frame_mono_ns;
    int64_t added_mono_ns;
  };
  std::deque<Arrival> arrivals;
  auto drain = [&] {
    while (const FrameResult* r = pipeline_->nextResult()) {
      const Arrival a = arrivals.front();
      arrivals.pop_front();
      if (r->paired)
        judge_latency_ms_.push_back(static_cast<double>(monotonicNs() - a.added_mono_ns) * 1e-6);
      if (r->fed) {
        std::lock_guard<std::mutex> snap(snapshot_mutex_);
        fed_frame_mono_ns_.push_back(a.frame_mono_ns);
      }
      if (r->status_changed || r->drift_level_changed) status_changed_ = true;
      takeSnapshot();
    }
  };
  Frame f;
  while (!stop_) {  // on a signal, queued frames are dropped: shutdown within one second
    hb_processing_.beat();
    const bool got = queue_.pop(&f, std::chrono::milliseconds(100));  // false: also a sample came
    if (!got && queue_.closed() && queue_.size() == 0) break;
    std::lock_guard<std::mutex> lock(pipeline_mutex_);
    for (const VehicleSample& s : inbox_.take()) pipeline_->addVehicleSample(s);
    const int64_t now = monotonicNs();
    if (got) {
      // The frame's timestamp on CLOCK_MONOTONIC: V4L2 timestamps are; a paced simulator frame
      // is due at its drive time plus the start offset; an unpaced one counts from its arrival.
      const int64_t frame_mono_ns = camera_source_                ? f.t_ns
                                    : config_.camera.sim_realtime ? f.t_ns + sim_clock_offset_ns_
                                                                  : now;
      arrivals.push_back({frame_mono_ns, now});
      pipeline_->addFrame(f);
    }
    // The frame clock advances with the monotonic one (an unpaced simulator has only its events).
    if (camera_source_)
      pipeline_->advanceClock(now);
    else if (config_.camera.sim_realtime)
      pipeline_->advanceClock(now - sim_clock_offset_ns_);
    drain();
  }
  // End of the stream: the frames still waiting for vehicle data are judged, not lost.
  std::lock_guard<std::mutex> lock(pipeline_mutex_);
  for (const VehicleSample& s : inbox_.take()) pipeline_->addVehicleSample(s);
  pipeline_->endOfStream();
  drain();
  processing_done_ = true;
}

void Daemon::takeSnapshot() {
  Snapshot s;
  s.calibration = pipeline_->calibration();
  s.extras = pipeline_->extras();
  s.counters = pipeline_->counters();
  s.drift_level = pipeline_->drift().level();
  if (store_) s.state = pipeline_->persistedState();
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_ = std::move(s);
}

Daemon::Snapshot Daemon::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

std::string Daemon::summary(const Calibration& c, int64_t pairs_used, DriftLevel drift) {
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

void Daemon::publish(int64_t now_ns) {
  Snapshot snap;
  std::vector<int64_t> fed_frames_mono_ns;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    fed_frames_mono_ns.swap(fed_frame_mono_ns_);
    snap = snapshot_;
  }
  const Calibration& cal = snap.calibration;
  const ExtrinsicsExtras& extras = snap.extras;
  HealthReport h;
  {
    const PipelineCounters& n = snap.counters;
    const double dt_s = static_cast<double>(now_ns - last_publish_ns_) * 1e-9;
    const double cpu = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
    h.frame_rate_hz = dt_s > 0 ? static_cast<double>(n.frames - last_frames_) / dt_s : 0.0;
    h.cpu_time_s = cpu;
    h.cpu_time_pct = dt_s > 0 ? 100.0 * (cpu - last_cpu_s_) / dt_s : 0.0;
    const int64_t fed = n.frame_pairs_used - last_pairs_used_;
    h.processing_ms = fed > 0 ? (n.process_ms_sum - last_process_ms_sum_) / fed : 0.0;
    h.frames_received = n.frames;
    int64_t rejected = 0;
    for (int i = 1; i < kGateReasonCount; ++i) rejected += n.gate[i];
    h.gated_fraction = n.frame_pairs > 0 ? static_cast<double>(rejected) / n.frame_pairs : 0.0;
    last_frames_ = n.frames;
    last_cpu_s_ = cpu;
    last_process_ms_sum_ = n.process_ms_sum;
    last_pairs_used_ = n.frame_pairs_used;
    h.summary = summary(cal, n.frame_pairs_used, snap.drift_level);
  }
  last_publish_ns_ = now_ns;
  lcm_->publishCalibration(cal, extras);
  h.t_ns = now_ns;
  h.camera = config_.camera.name;
  h.camera_state = sim_ ? (capture_done_ ? SourceState::kEndOfStream : SourceState::kStreaming)
                        : camera_source_->state();
  if (camera_source_) h.frames_dropped = camera_source_->stats().dropped;
  h.frames_queue_dropped = queue_.dropped();
  const int64_t newest = newest_sample_mono_ns_;
  if (newest >= 0) h.can_age_ns = now_ns - newest;
  h.vehicle_state = config_.vehicle.source == VehicleConfig::Source::kNone ? "none"
                    : newest < 0                                           ? "down"
                    : now_ns - newest > config_.gating.max_vehicle_gap_ns  ? "stale"
                                                                           : "ok";
  h.can_frames = can_frames_;
  h.can_errors = can_errors_;
  lcm_->publishStatus(toStatusMessage(h));
  const int64_t published_ns = monotonicNs();
  for (const int64_t t : fed_frames_mono_ns)
    latency_ms_.push_back(static_cast<double>(published_ns - t) * 1e-6);
  if (!fed_frames_mono_ns.empty())
    latency_newest_ms_.push_back(static_cast<double>(published_ns - fed_frames_mono_ns.back()) *
                                 1e-6);
  if (gpio_calibrated_) gpio_calibrated_->set(cal.status == CalibrationStatus::kCalibrated);
  if (gpio_alarm_) gpio_alarm_->set(extras.drift_level == DriftLevel::kAlarm);
  notifier_.notify("STATUS=" + h.summary);
}

void Daemon::save() {
  if (!store_) return;
  const Snapshot snap = snapshot();
  if (!snap.state) return;
  std::string why;
  if (store_->save(*snap.state, &why) != 0)
    VCALIB_LOG_WARN(kLog, "state not saved: %s", why.c_str());
}

void Daemon::printFinal() {
  std::lock_guard<std::mutex> lock(pipeline_mutex_);
  const Calibration& c = pipeline_->calibration();
  std::printf("\n=== vcalibd: final extrinsics of camera \"%s\" ===\n",
              config_.camera.name.c_str());
  std::printf("status            %s (%lld measurements, %lld of %lld frame pairs used)\n",
              toString(c.status), static_cast<long long>(c.measurements),
              static_cast<long long>(pipeline_->counters().frame_pairs_used),
              static_cast<long long>(pipeline_->counters().frame_pairs));
  std::printf("estimate          yaw %7.3f  pitch %7.3f  roll %7.3f deg   height %s m\n",
              c.mount.yaw_deg, c.mount.pitch_deg, c.mount.roll_deg,
              c.height_m ? std::to_string(*c.height_m).substr(0, 6).c_str() : "unknown");
  std::printf("nominal (config)  yaw %7.3f  pitch %7.3f  roll %7.3f deg   height %.4f m\n",
              config_.nominal.angles.yaw_deg, config_.nominal.angles.pitch_deg,
              config_.nominal.angles.roll_deg, config_.nominal.height_m);
  if (sim_) {
    const sim::FrameTruth t = sim_->simulator().truth(std::max<int64_t>(0, sim_frame_index_ - 1));
    std::printf("truth (simulator) yaw %7.3f  pitch %7.3f  roll %7.3f deg   height %.4f m\n",
                t.mount.yaw_deg, t.mount.pitch_deg, t.mount.roll_deg, t.height_m);
    std::printf("error             rotation %.3f deg (nominal was %.3f deg)",
                rotationAngleDeg(c.R_VtoC, t.R_VtoC),
                rotationAngleDeg(rotationFromMounting(config_.nominal.angles), t.R_VtoC));
    if (c.height_m)
      std::printf(", height %+.2f %%", 100.0 * (*c.height_m - t.height_m) / t.height_m);
    std::printf("\n");
  }
  for (const auto& [reason, n] : pipeline_->gateRejections())
    std::printf("gate rejections   %-24s %lld\n", reason.c_str(), static_cast<long long>(n));
  std::fflush(stdout);
}

int Daemon::run() {
  // Signals are taken synchronously by the main thread; every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  if (const int rc = setUp()) return rc;
  std::string notify_why;
  if (notifier_.open(std::getenv("NOTIFY_SOCKET"), &notify_why) != 0)
    VCALIB_LOG_WARN(kLog, "%s: no service notifications", notify_why.c_str());
  std::vector<std::thread> threads;
  threads.emplace_back([this] { captureThread(); });
  threads.emplace_back([this] { processingThread(); });
  if (can_) threads.emplace_back([this] { canThread(); });
  notifier_.notify("READY=1");
  VCALIB_LOG_NOTICE(kLog, "camera %s running: %s, publishing on %s at %.1f Hz",
                    config_.camera.name.c_str(), lcm_->url().c_str(),
                    config_.output.channels.extrinsics.c_str(), config_.output.publish_rate_hz);

  uint64_t watchdog_usec = 0;
  const bool watchdog = sd_watchdog_enabled(0, &watchdog_usec) > 0;
  const int64_t publish_period = static_cast<int64_t>(1e9 / config_.output.publish_rate_hz);
  const int64_t save_period = static_cast<int64_t>(config_.state.save_interval_s * 1e9);
  const int64_t t_start = monotonicNs();
  const double cpu_start_s = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);  // after set-up (pre-render)
  last_publish_ns_ = t_start;
  int64_t next_publish = t_start + publish_period, next_save = t_start + save_period;
  int64_t next_progress = t_start + 1'000'000'000;
  int64_t last_watchdog_ns = 0;
  int exit_code = 0;
  while (true) {
    timespec timeout{0, 20'000'000};
    const int sig = sigtimedwait(&signals, nullptr, &timeout);
    if (sig == SIGTERM || sig == SIGINT) {
      VCALIB_LOG_NOTICE(kLog, "%s: shutting down", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      notifier_.notify("STOPPING=1");
      break;
    }
    const int64_t now = monotonicNs();
    if (fatal_exit_) {
      exit_code = fatal_exit_;
      break;
    }
    if (now >= next_publish || status_changed_.exchange(false)) {
      publish(now);
      if (now >= next_publish) next_publish += publish_period;
      if (next_publish <= now) next_publish = now + publish_period;
    }
    if (store_ && now >= next_save) {
      save();
      next_save = now + save_period;
    }
    if (watchdog) {
      const int64_t limit = static_cast<int64_t>(watchdog_usec) * 1000 / 2;
      bool alive = now - hb_processing_.t_ns < limit &&
                   (capture_done_ || now - hb_capture_.t_ns < limit) &&
                   (!can_ || now - hb_can_.t_ns < limit);
      if (alive && now - last_watchdog_ns >= limit / 2) {  // every WatchdogSec / 4
        notifier_.notify("WATCHDOG=1");
        last_watchdog_ns = now;
      }
    }
    if (options_.print_progress && now >= next_progress) {
      next_progress += 1'000'000'000;
      const Snapshot snap = snapshot();
      const std::string line =
          summary(snap.calibration, snap.counters.frame_pairs_used, snap.drift_level);
      const int64_t done = sim_frame_index_;
      if (sim_)
        std::printf("[%5.1f%%] t=%6.2fs  %s\n", 100.0 * done / sim_->frameCount(),
                    static_cast<double>(snap.calibration.t_ns) * 1e-9, line.c_str());
      else
        std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
    if (processing_done_) break;  // end of a simulated drive
  }
  const int64_t stop_ns = monotonicNs();
  stop_ = true;
  queue_.close();
  // Stop within one second (RuntimeOptions::stop_wait_ms): every thread ends within ~100 ms
  // (read timeouts), the processing thread after the frame in progress, but on a slow CPU one
  // estimator step can take longer. Past the deadline, the state of the newest processed frame
  // is saved and the process ends without waiting for the threads.
  const int64_t stop_wait_ns = static_cast<int64_t>(std::max(0, options_.stop_wait_ms)) * 1'000'000;
  auto threadsDone = [&] { return processing_done_ && capture_done_ && (!can_ || can_done_); };
  while (!threadsDone() && monotonicNs() - stop_ns < stop_wait_ns)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  if (!threadsDone()) {
    save();  // the snapshot of the newest processed frame
    if (gpio_calibrated_) gpio_calibrated_->close();
    if (gpio_alarm_) gpio_alarm_->close();
    VCALIB_LOG_WARN(kLog,
                    "processing still busy %lld ms after the stop request: saved the state of the "
                    "newest processed frame, exiting without waiting (%.0f ms)",
                    static_cast<long long>(stop_wait_ns / 1'000'000),
                    static_cast<double>(monotonicNs() - stop_ns) * 1e-6);
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(exit_code);  // the threads still use the pipeline: no destructors
  }
  for (auto& t : threads) t.join();
  takeSnapshot();  // the threads are joined: the pipeline is ours
  publish(monotonicNs());
  save();
  if (gpio_calibrated_) gpio_calibrated_->close();
  if (gpio_alarm_) gpio_alarm_->close();
  lcm_->close();
  // The camera last (the capture thread has ended): its stream-off can take a driver a while,
  // and the state is on disk and published by now.
  const int64_t close_ns = monotonicNs();
  if (camera_source_) camera_source_->close();
  const double camera_close_ms = static_cast<double>(monotonicNs() - close_ns) * 1e-6;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  auto quantile = [](std::vector<double> v, double q) {
    if (v.empty()) return -1.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
  };
  const double wall_s = static_cast<double>(monotonicNs() - t_start) * 1e-9;
  const double cpu_s = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - cpu_start_s;
  VCALIB_LOG_NOTICE(
      kLog,
      "run: %.1f s wall, CPU %.1f s (%.0f%% of one core; simulator rendering %.1f s "
      "of it), peak RSS %ld MiB, frame timestamp -> LCM publish latency: every fed "
      "frame median %.0f p95 %.0f ms (%zu), newest per publish median %.0f p95 "
      "%.0f ms, frame into the pipeline -> pair judged median %.1f p95 %.1f ms (%zu), "
      "queue drops %lld; stopped in %.0f ms (camera close %.0f ms)",
      wall_s, cpu_s, 100.0 * cpu_s / std::max(wall_s, 1e-9), render_cpu_s_.load(),
      ru.ru_maxrss / 1024, quantile(latency_ms_, 0.5), quantile(latency_ms_, 0.95),
      latency_ms_.size(), quantile(latency_newest_ms_, 0.5), quantile(latency_newest_ms_, 0.95),
      quantile(judge_latency_ms_, 0.5), quantile(judge_latency_ms_, 0.95), judge_latency_ms_.size(),
      static_cast<long long>(queue_.dropped()), static_cast<double>(monotonicNs() - stop_ns) * 1e-6,
      camera_close_ms);
  if (options_.print_progress) printFinal();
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
