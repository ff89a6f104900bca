// Replay: the daemon's pipeline on a recorded or simulated drive, deterministically, fast.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include <opencv2/imgcodecs.hpp>

#include "daemon/replay.h"
#include "daemon/replay_inputs.h"
#include "daemon/result_json.h"
#include "daemon/session.h"
#include "daemon/viz.h"
#include "vcalib/drivers/log.h"
#include "vcalib/drivers/output/lcm_messages.h"
#include "vcalib/drivers/output/lcm_publisher.h"
#include "vcalib/drivers/recorded/image_folder_source.h"
#include "vcalib/drivers/recorded/video_file_source.h"

namespace vcalib {
namespace {

constexpr char kLog[] = "replay";

// Records the first error of the run.
struct Failure {
  int code = 0;
  std::string message;
};
#define FAIL_WITH(code_, msg_) \
  do {                         \
    failure->code = (code_);   \
    failure->message = (msg_); \
    return false;              \
  } while (0)

// Shows "frames done / total, rate" on a terminal; silent otherwise.
class Progress {
 public:
  Progress(std::optional<int64_t> total, bool enabled)
      : total_(total), tty_(enabled && isatty(STDERR_FILENO)) {}
  void update(int64_t done, double rate, const char* status, bool final = false) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!final && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    if (total_ && *total_ > 0) {
      const int width = 30;
      const int filled = static_cast<int>(width * static_cast<double>(done) / *total_);
      std::fprintf(stderr, "\r[%-*s] %lld/%lld frames  %.1f fps  %s   ", width,
                   std::string(std::min(filled, width), '#').c_str(), static_cast<long long>(done),
                   static_cast<long long>(*total_), rate, status);
    } else {
      std::fprintf(stderr, "\r%lld frames  %.1f fps  %s   ", static_cast<long long>(done), rate,
                   status);
    }
    if (final) std::fprintf(stderr, "\n");
  }

 private:
  std::optional<int64_t> total_;
  bool tty_;
  std::chrono::steady_clock::time_point last_{};
};

// SIGINT and SIGTERM during a replay: the loop stops at the next frame and writes the result
// so far. The handlers are installed for the replay only (SA_RESETHAND: a second signal of the
// same kind acts as without them).
std::atomic<int> g_stop_signal{0};

void onReplayStopSignal(int signo) {
  g_stop_signal.store(signo);
}

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = onReplayStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The signal received (0: none).
  static int received() { return g_stop_signal.load(); }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

// A recorded source's read error that loses one frame and goes on with the next (a missing or
// undecodable image; a video frame of another size), as opposed to one that ends the input.
bool isDroppedFrame(int rc) {
  return rc == -ENOENT || rc == -EIO;
}

// The source's description of its last error, when it has one.
std::string sourceError(const FrameSource* source) {
  if (const auto* s = dynamic_cast<const recorded::ImageFolderSource*>(source))
    return s->lastError();
  if (const auto* s = dynamic_cast<const recorded::VideoFileSource*>(source)) return s->lastError();
  return "";
}

bool replayImpl(const ReplayOptions& a, Failure* failure) {
  const StopSignals signals;
  ReplayInputs inputs;
  std::string why;
  if (const int rc = openReplayInputs(a, &inputs, &why)) FAIL_WITH(rc, why);
  const DaemonConfig& config = inputs.config;
  const std::unique_ptr<FrameSource>& source = inputs.source;
  const std::unique_ptr<SimDrive>& sim = inputs.sim;
  const std::vector<VehicleSample>& vehicle = inputs.vehicle;
  const CameraModel& camera = inputs.camera;
  std::unique_ptr<Pipeline> pipeline = makePipeline(config, camera, &why);
  if (!pipeline) FAIL_WITH(kExitConfig, why);

  std::unique_ptr<LcmPublisher> lcm;
  if (!a.lcm_log.empty()) {
    lcm = std::make_unique<LcmPublisher>("file://" + a.lcm_log + "?mode=w", config.output.channels);
    if (!lcm->open(&why)) FAIL_WITH(73, why);
  }
  if (!a.viz_dir.empty()) std::filesystem::create_directories(a.viz_dir);

  const std::optional<int64_t> total =
      sim ? std::optional<int64_t>(sim->frameCount()) : source->frameCount();
  Progress progress(total, a.progress);
  std::vector<TimelineEntry> timeline;
  const int64_t publish_period_ns = static_cast<int64_t>(1e9 / config.output.publish_rate_hz);
  int64_t next_publish_ns = -1;
  size_t next_sample = 0;
  int64_t judged = 0;  // results so far: one per frame, in order, so the frame's index
  int viz_count = 0;
  // Pictures show seconds from the recording's first frame (KITTI's clock is epoch time).
  std::optional<int64_t> t_first_ns;
  PairVizOptions pair_viz;
  const auto wall0 = std::chrono::steady_clock::now();
  // Publishes what the pipeline judged, on the recording's clock (the time of each judged frame).
  auto drain = [&] {
    while (const FrameResult* r = pipeline->nextResult()) {
      const Frame& frame = r->frame;
      const Calibration& cal = pipeline->calibration();
      if (next_publish_ns < 0) next_publish_ns = frame.t_ns;
      if (r->status_changed || r->drift_level_changed || frame.t_ns >= next_publish_ns) {
        timeline.push_back(timelineEntry(cal, static_cast<double>(frame.t_ns) * 1e-9));
        if (lcm) {
          const ExtrinsicsExtras extras = pipeline->extras();
          lcm->publishCalibration(cal, extras);
        }
        if (frame.t_ns >= next_publish_ns) next_publish_ns += publish_period_ns;
        if (next_publish_ns <= frame.t_ns) next_publish_ns = frame.t_ns + publish_period_ns;
      }
      if (!a.viz_dir.empty() && r->fed && (r->status_changed || viz_count % 30 == 0)) {
        char name[64];
        std::snprintf(name, sizeof name, "/pair_%06lld.png", static_cast<long long>(judged));
        cv::imwrite(a.viz_dir + name, drawPairViz(frame, r->diag, cal, camera, pair_viz));
      }
      if (r->fed) ++viz_count;
      ++judged;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      progress.update(judged, wall > 0 ? static_cast<double>(judged) / wall : 0.0,
                      toString(cal.status));
    }
  };
  // Each event in time order, then whatever it made ready: a frame waits for the vehicle sample
  // after it (gating.max_vehicle_wait_ms on this clock).
  auto addSample = [&](const VehicleSample& s) {
    pipeline->addVehicleSample(s);
    drain();
  };
  int64_t prev_frame_t = 0;
  RunOutcome outcome;
  int stop_code = 0;
  auto stop = [&](int code, const std::string& reason) {
    stop_code = code;
    outcome.complete = false;
    outcome.stopped_reason = reason;
  };
  int64_t failed_in_a_row = 0;
  constexpr int64_t kMaxFailedInARow = 1000;  // a source that only fails ends the replay
  for (int64_t i = 0;; ++i) {
    if (const int signo = StopSignals::received()) {
      stop(128 + signo, std::string("stopped by signal ") +
                            (signo == SIGINT ? "SIGINT" : "SIGTERM") + " after " +
                            std::to_string(i) + " frames");
      break;
    }
    Frame frame;
    if (sim) {
      if (i >= sim->frameCount()) break;
      frame = sim->render(i);
      if (inputs.sim_vehicle) {
        // Vehicle data up to this frame (and 1 s before the first, as a car on the move has).
        const int64_t t0 = i == 0 ? frame.t_ns - 1'000'000'000 : prev_frame_t;
        for (const VehicleSample& s : sim->vehicleSamples(t0, frame.t_ns + 1)) addSample(s);
      }
    } else {
      const int rc = source->read(&frame, 1000);
      if (rc == -ENODATA) break;
      if (rc == -EAGAIN) continue;
      if (rc != 0) {
        const std::string err = sourceError(source.get());
        const std::string what =
            "frame " + std::to_string(i) + ": " + (err.empty() ? "read failed" : err);
        if (a.strict || !isDroppedFrame(rc) || ++failed_in_a_row > kMaxFailedInARow) {
          stop(74, what + (a.strict && isDroppedFrame(rc) ? " (--strict)" : ""));
          VCALIB_LOG_ERROR(kLog, "%s: stopping; the result so far is marked incomplete",
                           what.c_str());
          break;
        }
        ++outcome.frames_dropped;
        VCALIB_LOG_WARN(kLog, "%s: dropped (its pairs are frames_not_consecutive)", what.c_str());
        continue;
      }
      failed_in_a_row = 0;
    }
    if (!t_first_ns) {
      t_first_ns = frame.t_ns;
      pair_viz.t_origin_ns = frame.t_ns;
    }
    for (; next_sample < vehicle.size() &&
           pipeline->frameClockNs(vehicle[next_sample].t_ns) <= frame.t_ns;
         ++next_sample)
      addSample(vehicle[next_sample]);
    prev_frame_t = frame.t_ns;
    pipeline->addFrame(frame);
    drain();
  }
  // The samples after the last frame, then the end: no frame is left unjudged.
  for (; next_sample < vehicle.size(); ++next_sample) addSample(vehicle[next_sample]);
  pipeline->endOfStream();
  drain();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const Calibration& cal = pipeline->calibration();
  timeline.push_back(timelineEntry(cal, static_cast<double>(prev_frame_t) * 1e-9));
  // The final state, as vcalibd publishes it when it stops: the log ends with the result.
  if (lcm) {
    const ExtrinsicsExtras extras = pipeline->extras();
    lcm->publishCalibration(cal, extras);
  }
  RunTiming timing;
  timing.wall_s = wall_s;
  timing.frames_per_s = wall_s > 0 ? static_cast<double>(pipeline->counters().frames) / wall_s : 0;
  progress.update(pipeline->counters().frames, timing.frames_per_s, toString(cal.status), true);
  if (!a.viz_dir.empty()) {
    ConvergencePlotOptions plot;
    if (t_first_ns) plot.t_origin_s = static_cast<double>(*t_first_ns) * 1e-9;
    cv::imwrite(a.viz_dir + "/convergence.png", drawConvergencePlot(timeline, plot));
  }
  if (lcm) lcm->close();
  if (outcome.frames_dropped > 0)
    VCALIB_LOG_WARN(kLog, "%lld frames dropped (missing or unreadable)",
                    static_cast<long long>(outcome.frames_dropped));

  const std::string text = resultJson(*pipeline, timeline, timing, outcome).dump(2) + "\n";
  std::ofstream out(a.output, std::ios::binary);
  if (!(out << text) || !out.flush()) FAIL_WITH(73, "cannot write " + a.output);
  if (stop_code != 0) FAIL_WITH(stop_code, outcome.stopped_reason);
  return true;
}

#undef FAIL_WITH

}  // namespace

int runReplay(const ReplayOptions& options, std::string* why) {
  Failure failure;
  if (replayImpl(options, &failure)) return 0;
  if (why) *why = failure.message;
  return failure.code != 0 ? failure.code : 1;
}

}  // namespace vcalib
