// RuntimeThreads: vcalibd's capture, CAN and processing threads around the Pipeline.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "daemon/run_clock.h"
#include "daemon/runtime_queues.h"
#include "daemon/runtime_sources.h"
#include "vcalib/core/pipeline.h"

namespace vcalib {

/// The capture thread reads the camera into the frame queue; the CAN thread decodes the bus into
/// the sample inbox; the processing thread feeds both to the Pipeline (under pipelineMutex())
/// and leaves a snapshot of its outputs after every result. Every pointer must outlive this.
/// start() once, then requestStop(), and join() once finished() (or exit the process).
class RuntimeThreads {
 public:
  /// `with_state`: the snapshots carry the persisted state (a state directory is configured).
  RuntimeThreads(Pipeline* pipeline, RuntimeSources* sources, InputQueues* queues,
                 SnapshotExchange* snapshots, bool with_state);
  RuntimeThreads(const RuntimeThreads&) = delete;
  RuntimeThreads& operator=(const RuntimeThreads&) = delete;

  void start();
  /// Every thread ends within ~100 ms (read timeouts), the processing thread after the frame in
  /// progress; frames still queued are dropped.
  void requestStop();
  /// Every thread has ended (join() will not wait).
  bool finished() const;
  void join();

  /// The processing thread has ended: the end of a simulated drive (or a stop).
  bool processingDone() const { return processing_done_; }
  bool captureDone() const { return capture_done_; }
  /// Non-zero: the exit code of a fatal input error (74: the camera failed).
  int fatalExitCode() const { return fatal_exit_; }
  /// A result changed the status or the drift level since the previous call.
  bool takeStatusChanged() { return status_changed_.exchange(false); }
  /// Every running thread went round its loop within the last `limit_ns` (the watchdog).
  bool alive(int64_t now_ns, int64_t limit_ns) const;

  /// A snapshot of the pipeline now; only when the threads have not started or are joined.
  void takeSnapshot();
  /// Held by the processing thread while it uses the pipeline.
  std::mutex& pipelineMutex() { return pipeline_mutex_; }
  /// Per frame pair judged: frame into the pipeline -> pair judged, ms (read after join()).
  const std::vector<double>& judgeLatencyMs() const { return judge_latency_ms_; }

 private:
  struct Heartbeat {
    std::atomic<int64_t> t_ns{0};
    void beat() { t_ns = monotonicNs(); }
  };

  void captureThread();
  void canThread();
  void processingThread();

  Pipeline* pipeline_;
  RuntimeSources* sources_;
  InputQueues* queues_;
  SnapshotExchange* snapshots_;
  const bool with_state_;
  std::mutex pipeline_mutex_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> capture_done_{false};
  std::atomic<bool> processing_done_{false};
  std::atomic<bool> can_done_{false};
  std::atomic<bool> status_changed_{false};
  std::atomic<int> fatal_exit_{0};
  Heartbeat hb_capture_, hb_can_, hb_processing_;
  std::vector<double> judge_latency_ms_;  ///< frame into the pipeline -> its pair judged
};

}  // namespace vcalib
