// RuntimeThreads: the capture, CAN and processing loops of vcalibd and their stop.
#include "daemon/runtime_threads.h"

#include <cerrno>
#include <chrono>
#include <deque>

#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {
constexpr char kLog[] = "vcalibd";
}

RuntimeThreads::RuntimeThreads(Pipeline* pipeline, RuntimeSources* sources, InputQueues* queues,
                               SnapshotExchange* snapshots, bool with_state)
    : pipeline_(pipeline),
      sources_(sources),
      queues_(queues),
      snapshots_(snapshots),
      with_state_(with_state) {}

void RuntimeThreads::start() {
  threads_.emplace_back([this] { captureThread(); });
  threads_.emplace_back([this] { processingThread(); });
  if (sources_->hasCan()) threads_.emplace_back([this] { canThread(); });
}

void RuntimeThreads::requestStop() {
  stop_ = true;
  queues_->frames.close();
}

bool RuntimeThreads::finished() const {
  return processing_done_ && capture_done_ && (!sources_->hasCan() || can_done_);
}

void RuntimeThreads::join() {
  for (auto& t : threads_) t.join();
  threads_.clear();
}

bool RuntimeThreads::alive(int64_t now_ns, int64_t limit_ns) const {
  return now_ns - hb_processing_.t_ns < limit_ns &&
         (capture_done_ || now_ns - hb_capture_.t_ns < limit_ns) &&
         (!sources_->hasCan() || now_ns - hb_can_.t_ns < limit_ns);
}

void RuntimeThreads::takeSnapshot() {
  snapshots_->take(*pipeline_, with_state_);
}

void RuntimeThreads::captureThread() {
  FrameSource& camera = sources_->camera();
  FrameQueue& queue = queues_->frames;
  while (!stop_) {
    hb_capture_.beat();
    Frame f;
    const int rc = camera.read(&f, 100);
    if (rc == 0) {
      // A source faster than real time (an unpaced simulated drive) never drops: wait while
      // processing is behind.
      if (!sources_->realtime()) {
        while (queue.size() >= 2 && !stop_)
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      queue.push(std::move(f));
    } else if (rc == -ENODATA) {
      break;  // the end of a simulated drive
    } else if (rc != -EAGAIN) {
      VCALIB_LOG_ERROR(kLog, "camera read failed: %d", rc);
      fatal_exit_ = 74;
      break;
    }
  }
  capture_done_ = true;
  queue.close();
}

void RuntimeThreads::canThread() {
  SocketCanBus& can = *sources_->can();
  VehicleSignalDecoder& decoder = sources_->decoder();
  while (!stop_) {
    hb_can_.beat();
    CanFrame f;
    const int rc = can.read(&f, 100);
    if (rc == 1) {
      ++queues_->can_frames;
      if (auto s = decoder.decode(f)) queues_->addVehicleSample(*s);  // a frame may wait for it
      queues_->can_errors = static_cast<int64_t>(decoder.stats().decode_errors);
    } else if (rc < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  can_done_ = true;
}

void RuntimeThreads::processingThread() {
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
      if (r->fed) snapshots_->addFedFrame(a.frame_mono_ns);
      if (r->status_changed || r->drift_level_changed) status_changed_ = true;
      takeSnapshot();
    }
  };
  FrameQueue& queue = queues_->frames;
  Frame f;
  while (!stop_) {  // on a signal, queued frames are dropped: shutdown within one second
    hb_processing_.beat();
    const bool got = queue.pop(&f, std::chrono::milliseconds(100));  // false: also a sample came
    if (!got && queue.closed() && queue.size() == 0) break;
    std::lock_guard<std::mutex> lock(pipeline_mutex_);
    for (const VehicleSample& s : queues_->samples.take()) pipeline_->addVehicleSample(s);
    const int64_t now = monotonicNs();
    // CLOCK_MONOTONIC minus the frame clock: none for an unpaced simulated drive.
    const std::optional<int64_t> offset_ns = sources_->monotonicOffsetNs();
    if (got) {
      // The frame's timestamp on CLOCK_MONOTONIC: V4L2 timestamps are; a paced simulator frame
      // is due at its drive time plus the start offset; an unpaced one counts from its arrival.
      const int64_t frame_mono_ns = offset_ns ? f.t_ns + *offset_ns : now;
      arrivals.push_back({frame_mono_ns, now});
      pipeline_->addFrame(f);
    }
    // The frame clock advances with the monotonic one (an unpaced simulator has only its events).
    if (offset_ns) pipeline_->advanceClock(now - *offset_ns);
    drain();
  }
  // End of the stream: the frames still waiting for vehicle data are judged, not lost.
  std::lock_guard<std::mutex> lock(pipeline_mutex_);
  for (const VehicleSample& s : queues_->samples.take()) pipeline_->addVehicleSample(s);
  pipeline_->endOfStream();
  drain();
  processing_done_ = true;
}

}  // namespace vcalib
