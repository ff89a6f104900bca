// Runtime queues: the hand-overs between vcalibd's threads (frames and vehicle samples to the
// processing thread, the pipeline's outputs from it to the main thread).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "daemon/frame_queue.h"
#include "daemon/run_clock.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/core/state_store.h"

namespace vcalib {

/// Vehicle samples handed from the CAN (or simulator) thread to the processing thread.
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

/// What the capture and CAN threads hand to the processing thread, and the vehicle input's
/// counters (the status message reports them).
struct InputQueues {
  FrameQueue frames{4};
  SampleInbox samples;
  std::atomic<int64_t> can_frames{0};              ///< CAN frames received (or simulated)
  std::atomic<int64_t> can_errors{0};              ///< CAN frames that did not decode
  std::atomic<int64_t> newest_sample_mono_ns{-1};  ///< arrival of the newest sample; -1: none yet

  /// A decoded vehicle sample: into the inbox, and a frame waiting for it is woken.
  void addVehicleSample(const VehicleSample& s) {
    samples.push(s);
    frames.wake();
    newest_sample_mono_ns = monotonicNs();
  }
};

/// The pipeline's outputs after the newest processed frame. The main thread publishes and saves
/// from it, so it never waits for an estimator step (which holds the pipeline's mutex and can
/// take longer than the one second a stop has on a slow CPU).
struct PipelineSnapshot {
  Calibration calibration;
  ExtrinsicsExtras extras;
  PipelineCounters counters;
  DriftLevel drift_level = DriftLevel::kOk;
  std::optional<PersistedState> state;  ///< when a state directory is configured
};

/// The newest PipelineSnapshot and the frames fed since the last publish, under one lock.
class SnapshotExchange {
 public:
  /// The snapshot of `pipeline` now (with its persisted state when `with_state`). The caller
  /// holds the pipeline's mutex (or no other thread runs).
  void take(const Pipeline& pipeline, bool with_state) {
    PipelineSnapshot s;
    s.calibration = pipeline.calibration();
    s.extras = pipeline.extras();
    s.counters = pipeline.counters();
    s.drift_level = pipeline.drift().level();
    if (with_state) s.state = pipeline.persistedState();
    std::lock_guard<std::mutex> lock(mutex_);
    snapshot_ = std::move(s);
  }
  /// A frame fed to the estimator, due at `frame_mono_ns` (for the publish latency).
  void addFedFrame(int64_t frame_mono_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    fed_frame_mono_ns_.push_back(frame_mono_ns);
  }
  PipelineSnapshot snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return snapshot_;
  }
  /// The snapshot, and the frames fed since the previous call into *fed_frame_mono_ns.
  PipelineSnapshot takeForPublish(std::vector<int64_t>* fed_frame_mono_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    fed_frame_mono_ns->clear();
    fed_frame_mono_ns->swap(fed_frame_mono_ns_);
    return snapshot_;
  }

 private:
  mutable std::mutex mutex_;
  PipelineSnapshot snapshot_;
  std::vector<int64_t> fed_frame_mono_ns_;  ///< fed since the last publish
};

}  // namespace vcalib
