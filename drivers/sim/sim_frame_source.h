// SimFrameSource: a FrameSource serving the rendered frames of a DriveSimulator.
#pragma once

#include <chrono>
#include <memory>

#include "drivers/sim/simulator.h"
#include "vcalib/drivers/camera/frame_source.h"

namespace vcalib::sim {

/// Serves frames 0..frameCount()-1 of a simulated drive, then -ENODATA. With `realtime`, read()
/// paces the frames: frame k is delivered no earlier than its time t_ns after open(). Frame
/// timestamps are the drive's clock (t_ns = k / fps), shared with DriveSimulator::vehicleSamples.
class SimFrameSource : public FrameSource {
 public:
  SimFrameSource(std::shared_ptr<const DriveSimulator> simulator, bool realtime = false);
  ~SimFrameSource() override;
  SimFrameSource(const SimFrameSource&) = delete;
  SimFrameSource& operator=(const SimFrameSource&) = delete;

  /// 0, or -EINVAL when the simulator's scenario is invalid.
  int open() override;
  void close() override;
  /// 0 with the next frame; -EAGAIN while a realtime frame is not due within timeout_ms (< 0:
  /// wait as long as needed);
  /// -ENODATA after the last frame; -EBADF when not open.
  int read(Frame* frame, int timeout_ms) override;
  SourceState state() const override { return state_; }
  FrameSourceStats stats() const override { return stats_; }
  std::optional<int64_t> frameCount() const override { return simulator_->frameCount(); }
  int64_t framePeriodNs() const override;

 private:
  std::shared_ptr<const DriveSimulator> simulator_;
  bool realtime_;
  SourceState state_ = SourceState::kClosed;
  FrameSourceStats stats_;
  int64_t next_ = 0;
  std::chrono::steady_clock::time_point opened_at_;
};

}  // namespace vcalib::sim
