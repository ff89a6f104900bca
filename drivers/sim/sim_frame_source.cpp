// SimFrameSource: renders the next simulated frame on read(), optionally paced in real time.
#include "drivers/sim/sim_frame_source.h"

#include <cerrno>
#include <cmath>
#include <thread>

#include "vcalib/drivers/log.h"

namespace vcalib::sim {
namespace {
constexpr char kLog[] = "sim-camera";
}

SimFrameSource::SimFrameSource(std::shared_ptr<const DriveSimulator> simulator, bool realtime)
    : simulator_(std::move(simulator)), realtime_(realtime) {}

SimFrameSource::~SimFrameSource() {
  close();
}

int SimFrameSource::open() {
  if (!simulator_ || !simulator_->valid()) {
    VCALIB_LOG_ERROR(kLog, "cannot open: the simulated drive's scenario is invalid");
    return -EINVAL;
  }
  next_ = 0;
  stats_ = FrameSourceStats{};
  opened_at_ = std::chrono::steady_clock::now();
  state_ = SourceState::kStreaming;
  VCALIB_LOG_INFO(kLog, "opened: %lld frames of %dx%d at %.1f fps%s",
                  static_cast<long long>(simulator_->frameCount()),
                  simulator_->scenario().camera.width, simulator_->scenario().camera.height,
                  simulator_->scenario().fps, realtime_ ? ", real time" : "");
  return 0;
}

void SimFrameSource::close() {
  state_ = SourceState::kClosed;
}

int SimFrameSource::read(Frame* frame, int timeout_ms) {
  if (state_ == SourceState::kClosed) return -EBADF;
  if (next_ >= simulator_->frameCount()) {
    state_ = SourceState::kEndOfStream;
    return -ENODATA;
  }
  if (realtime_) {
    const auto due = opened_at_ + std::chrono::nanoseconds(
                                      std::llround(next_ * 1e9 / simulator_->scenario().fps));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    if (timeout_ms >= 0 && due > deadline) {
      std::this_thread::sleep_until(deadline);
      return -EAGAIN;
    }
    std::this_thread::sleep_until(due);
  }
  *frame = simulator_->render(next_++);
  ++stats_.frames;
  return 0;
}

int64_t SimFrameSource::framePeriodNs() const {
  return simulator_->valid() ? std::llround(1e9 / simulator_->scenario().fps) : 0;
}

}  // namespace vcalib::sim
