// VideoFileSource: a FrameSource over a video file (OpenCV VideoCapture), grey frames.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "vcalib/drivers/camera/frame_source.h"

namespace cv {
class VideoCapture;
}

namespace vcalib::recorded {

struct VideoFileOptions {
  /// Frame rate for t_ns = index / fps; 0: the container's timestamps (CAP_PROP_POS_MSEC).
  double fixed_fps = 0.0;
  int64_t start_index = 0;  ///< frames before this index are decoded and dropped
  int64_t max_frames = 0;   ///< deliver at most this many frames (0: all)
  int expected_width = 0;   ///< required frame size, px (0: any, the file's own)
  int expected_height = 0;

  bool isValid(std::string* why) const;
};

/// Decodes a video file frame by frame and converts to 8-bit grey. Timestamps come from the
/// container (ms resolution of CAP_PROP_POS_MSEC, rounded to ns) and must increase strictly;
/// a file whose timestamps do not (some codecs and backends report 0) fails with a message
/// asking for a fixed frame rate, rather than delivering invented times.
class VideoFileSource : public FrameSource {
 public:
  VideoFileSource(std::string path, VideoFileOptions options = {});
  ~VideoFileSource() override;
  VideoFileSource(const VideoFileSource&) = delete;
  VideoFileSource& operator=(const VideoFileSource&) = delete;

  /// 0, or -ENOENT (no such file), -EINVAL (not a decodable video, bad options or size).
  int open() override;
  void close() override;
  /// 0 with the next frame; -ENODATA at the end; -EIO on a frame of another size (passed over:
  /// read() again for the next, whose sequence number shows the gap); -EINVAL on a non-increasing
  /// timestamp (the file needs a fixed frame rate); -EBADF when not open.
  int read(Frame* frame, int timeout_ms) override;
  SourceState state() const override { return state_; }
  FrameSourceStats stats() const override { return stats_; }
  /// The container's frame count (after start/max), when it states one.
  std::optional<int64_t> frameCount() const override;
  int64_t framePeriodNs() const override { return period_ns_; }

  /// The last error, naming the file (and frame) and the problem; "" when none.
  const std::string& lastError() const { return error_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int fail(int err, const std::string& msg);
  /// Decodes the next frame as grey with its timestamp; false at the end of the file.
  bool decode(cv::Mat* gray, int64_t* t_ns);

  std::string path_;
  VideoFileOptions options_;
  std::string log_prefix_;  ///< "recorded"; messages name the file
  std::unique_ptr<cv::VideoCapture> cap_;
  SourceState state_ = SourceState::kClosed;
  FrameSourceStats stats_;
  std::string error_;
  int width_ = 0, height_ = 0;
  int64_t container_count_ = 0;  ///< frames the container states (0: unknown)
  int64_t period_ns_ = 0;
  int64_t index_ = 0;  ///< index of the next frame in the file
  int64_t last_t_ns_ = 0;
  bool have_last_t_ = false;
};

}  // namespace vcalib::recorded
