// V4L2Camera: a /dev/videoN capture device as a FrameSource (mmap streaming, grey frames, reopen).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vcalib/drivers/camera/backoff.h"
#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/drivers/camera/pixel_format.h"
#include "vcalib/drivers/camera/v4l2_device.h"

namespace vcalib {

struct V4L2CameraOptions {
  std::string device = "/dev/video0";  ///< /dev/videoN or a /dev/v4l/by-id/... link
  int width = 1280;                    ///< requested size; the driver may choose another
  int height = 720;
  double fps = 30.0;  ///< requested frame rate (VIDIOC_S_PARM)
  /// Pixel formats in order of preference ("GREY", "YUYV", "UYVY", "NV12", "MJPG").
  std::vector<std::string> formats = {"GREY", "YUYV", "UYVY", "NV12", "MJPG"};
  int buffers = 4;                   ///< mmap buffers requested (the driver may grant more)
  int poll_timeout_ms = 100;         ///< read() wait when called with a negative timeout
  int stall_periods = 30;            ///< no frame for this many frame periods = stalled
  int reopen_backoff_min_ms = 100;   ///< first delay before reopening after a fault
  int reopen_backoff_max_ms = 5000;  ///< the delay doubles up to this
  /// Checks the fields; *why names the key.
  bool isValid(std::string* why) const;
};

/// What the driver chose during negotiation.
struct V4L2Negotiated {
  PixelFormat format = PixelFormat::kGrey;
  ImageLayout layout;       ///< width, height, bytes per line of the luma plane
  uint32_t size_image = 0;  ///< bytes per buffer the driver reported
  double fps = 0.0;         ///< frame rate the driver confirmed (requested one if it did not)
  int buffers = 0;          ///< buffers granted
};

/// A V4L2 capture device (single-planar, mmap streaming) delivering grey frames.
///
/// States: open() -> kStreaming. A device error (ENODEV, EIO, ...), a source-change event or a
/// buffer that no longer fits the negotiated format -> kDisconnected; no frame for
/// stall_periods frame periods -> kStalled. In both cases the device is closed and read()
/// reopens it with exponential back-off; the state returns to kStreaming with the first frame
/// after a reopen. read() never waits longer than its timeout. Frame::sequence keeps increasing
/// across reopens (with a gap of at least one at a reopen); stats().dropped counts gaps in the
/// driver's sequence numbers within a stream. Timestamps come from the buffers when the driver
/// marks them CLOCK_MONOTONIC, otherwise from CLOCK_MONOTONIC at dequeue (logged once).
/// read()/open()/close() belong to one thread; state() and stats() may be called from others.
class V4L2Camera final : public FrameSource {
 public:
  /// On the real kernel device.
  explicit V4L2Camera(V4L2CameraOptions options);
  /// On an injected system-call layer (tests).
  V4L2Camera(V4L2CameraOptions options, std::unique_ptr<V4L2Device> device);
  ~V4L2Camera() override;
  V4L2Camera(const V4L2Camera&) = delete;
  V4L2Camera& operator=(const V4L2Camera&) = delete;

  /// Opens, negotiates and starts streaming. 0, or -errno with lastError() set: -EINVAL for
  /// invalid options, a device that is no capture/streaming device or offers none of the
  /// formats (the camera stays closed); the device's errno otherwise. A device that may still
  /// appear (-ENOENT, -ENODEV, -ENXIO, -EIO, -EBUSY: e.g. a USB camera not enumerated yet) leaves
  /// the camera kDisconnected, and read() keeps reopening it with back-off; close() gives up.
  int open() override;
  void close() override;
  int read(Frame* frame, int timeout_ms) override;
  SourceState state() const override { return state_.load(); }
  FrameSourceStats stats() const override;
  int64_t framePeriodNs() const override { return frame_period_ns_.load(); }

  /// The format in use (valid after a successful open; the reading thread only).
  const V4L2Negotiated& negotiated() const { return negotiated_; }
  /// The last error or fault, human-readable, naming the device (the reading thread only).
  const std::string& lastError() const { return last_error_; }

 private:
  struct Buffer {
    void* data = nullptr;
    size_t length = 0;
  };

  int openDevice();
  void closeDevice();
  int negotiateFormat();
  void setFrameRate();
  int startStreaming();
  int dequeue(Frame* frame, int64_t now_ns);
  int64_t bufferTimeNs(uint32_t flags, int64_t sec, int64_t usec, int64_t now_ns);
  bool sourceChanged();
  void fault(SourceState next, int64_t now_ns, const std::string& reason);
  void tryReopen(int64_t now_ns);
  int fail(int err, const std::string& msg);

  V4L2CameraOptions options_;
  std::unique_ptr<V4L2Device> dev_;
  std::string log_prefix_;
  std::vector<PixelFormat> preference_;
  V4L2Negotiated negotiated_;
  bool has_negotiated_ = false;
  std::vector<Buffer> buffers_;
  bool device_open_ = false;  ///< the device node is open and streaming
  bool streaming_ = false;
  bool active_ = false;  ///< open() succeeded and close() was not called
  std::atomic<SourceState> state_{SourceState::kClosed};
  std::atomic<int64_t> frames_{0};
  std::atomic<int64_t> dropped_{0};
  std::atomic<int64_t> reopens_{0};
  std::atomic<int64_t> frame_period_ns_{0};
  int64_t last_frame_ns_ = 0;  ///< dequeue time of the last frame (or of the last open)
  int64_t next_reopen_ns_ = 0;
  Backoff backoff_;
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  int64_t last_buffer_t_ns_ = 0;  ///< timestamp of the previous buffer (sequence fallback)
  bool logged_sequence_fallback_ = false;
  uint64_t sequence_base_ = 0;
  bool have_output_ = false;
  uint64_t last_output_sequence_ = 0;
  int timestamp_source_logged_ = -1;  ///< 1 buffer, 0 dequeue time, -1 not logged yet
  int reopen_failures_ = 0;
  std::string last_error_;
};

}  // namespace vcalib
