// VideoFileSource: a FrameSource over a video file (OpenCV VideoCapture), grey frames.
#include "vcalib/drivers/recorded/video_file_source.h"

#include <cerrno>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vcalib/drivers/log.h"
#include "vcalib/drivers/recorded/timestamps.h"

namespace vcalib::recorded {

bool VideoFileOptions::isValid(std::string* why) const {
  auto bad = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(fixed_fps >= 0) || !std::isfinite(fixed_fps)) return bad("fixed_fps must be >= 0");
  if (fixed_fps != 0 && fixed_fps < 1e-3) return bad("fixed_fps must be 0 or >= 0.001");
  if (start_index < 0) return bad("start_index must be >= 0");
  if (max_frames < 0) return bad("max_frames must be >= 0");
  if (expected_width < 0 || expected_height < 0 || (expected_width == 0) != (expected_height == 0))
    return bad("expected_width and expected_height must both be 0 or both be positive");
  return true;
}

VideoFileSource::VideoFileSource(std::string path, VideoFileOptions options)
    : path_(std::move(path)), options_(options), log_prefix_("recorded") {}

VideoFileSource::~VideoFileSource() {
  close();
}

int VideoFileSource::fail(int err, const std::string& msg) {
  error_ = msg;
  VCALIB_LOG_ERROR(log_prefix_, "%s", msg.c_str());
  return err;
}

int VideoFileSource::open() {
  close();
  error_.clear();
  std::string why;
  if (!options_.isValid(&why)) return fail(-EINVAL, path_ + ": invalid options: " + why);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path_, ec)) return fail(-ENOENT, path_ + ": no such file");
  try {
    cap_ = std::make_unique<cv::VideoCapture>(path_, cv::CAP_FFMPEG);
    if (!cap_->isOpened()) {
      cap_.reset();
      return fail(-EINVAL, path_ + ": not a video file OpenCV can decode");
    }
    width_ = static_cast<int>(cap_->get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(cap_->get(cv::CAP_PROP_FRAME_HEIGHT));
    const double count = cap_->get(cv::CAP_PROP_FRAME_COUNT);
    container_count_ = count > 0 && std::isfinite(count) ? std::llround(count) : 0;
    const double fps = options_.fixed_fps > 0 ? options_.fixed_fps : cap_->get(cv::CAP_PROP_FPS);
    period_ns_ = fps > 0 && std::isfinite(fps) ? std::llround(1e9 / fps) : 0;
  } catch (const cv::Exception& e) {
    cap_.reset();
    return fail(-EINVAL, path_ + ": OpenCV: " + e.what());
  }
  if (options_.expected_width > 0 &&
      (width_ != options_.expected_width || height_ != options_.expected_height)) {
    cap_.reset();
    return fail(-EINVAL, path_ + ": frames are " + std::to_string(width_) + "x" +
                             std::to_string(height_) + ", expected " +
                             std::to_string(options_.expected_width) + "x" +
                             std::to_string(options_.expected_height));
  }
  index_ = 0;
  have_last_t_ = false;
  stats_ = {};
  state_ = SourceState::kStreaming;
  cv::Mat skip;
  int64_t t = 0;
  while (index_ < options_.start_index) {
    if (!decode(&skip, &t)) {
      close();
      return fail(-EINVAL, path_ + ": start index " + std::to_string(options_.start_index) +
                               " but the video ends after " + std::to_string(index_) + " frames");
    }
  }
  VCALIB_LOG_INFO(log_prefix_, "video %dx%d, %lld frames stated", width_, height_,
                  static_cast<long long>(container_count_));
  return 0;
}

void VideoFileSource::close() {
  cap_.reset();
  state_ = SourceState::kClosed;
}

bool VideoFileSource::decode(cv::Mat* gray, int64_t* t_ns) {
  cv::Mat img;
  try {
    if (!cap_->read(img) || img.empty()) return false;
    if (options_.fixed_fps > 0) {
      *t_ns = std::llround(static_cast<double>(index_) * 1e9 / options_.fixed_fps);
    } else {
      *t_ns = std::llround(cap_->get(cv::CAP_PROP_POS_MSEC) * 1e6);
    }
    if (img.channels() == 3)
      cv::cvtColor(img, *gray, cv::COLOR_BGR2GRAY);
    else if (img.channels() == 4)
      cv::cvtColor(img, *gray, cv::COLOR_BGRA2GRAY);
    else
      *gray = img;
    if (gray->depth() != CV_8U) gray->convertTo(*gray, CV_8U);
  } catch (const cv::Exception& e) {
    VCALIB_LOG_ERROR(log_prefix_, "frame %lld: OpenCV: %s", static_cast<long long>(index_),
                     e.what());
    return false;
  }
  ++index_;
  return true;
}

int VideoFileSource::read(Frame* frame, int /*timeout_ms*/) {
  if (state_ == SourceState::kClosed || !cap_) return -EBADF;
  if (state_ == SourceState::kEndOfStream) return -ENODATA;
  if (options_.max_frames > 0 && index_ >= options_.start_index + options_.max_frames) {
    state_ = SourceState::kEndOfStream;
    return -ENODATA;
  }
  cv::Mat gray;
  int64_t t_ns = 0;
  if (!decode(&gray, &t_ns)) {
    state_ = SourceState::kEndOfStream;
    if (container_count_ > 0 && index_ < container_count_ - 1)
      VCALIB_LOG_WARN(log_prefix_, "video ended after %lld of %lld stated frames",
                      static_cast<long long>(index_), static_cast<long long>(container_count_));
    return -ENODATA;
  }
  const int64_t index = index_ - 1;
  const std::string where = path_ + ": frame " + std::to_string(index) + ": ";
  if (gray.cols != width_ || gray.rows != height_)
    return fail(-EIO, where + "frame is " + std::to_string(gray.cols) + "x" +
                          std::to_string(gray.rows) + ", the video is " + std::to_string(width_) +
                          "x" + std::to_string(height_));
  if (have_last_t_ && t_ns <= last_t_ns_)
    return fail(-EINVAL, where + "timestamp " + formatSeconds(t_ns) + " s is not after " +
                             formatSeconds(last_t_ns_) +
                             " s of the previous frame; set a fixed frame rate");
  last_t_ns_ = t_ns;
  have_last_t_ = true;
  frame->t_ns = t_ns;
  frame->sequence = static_cast<uint64_t>(index);
  frame->gray = std::move(gray);
  ++stats_.frames;
  return 0;
}

std::optional<int64_t> VideoFileSource::frameCount() const {
  if (container_count_ <= 0) return std::nullopt;
  int64_t n = std::max<int64_t>(0, container_count_ - options_.start_index);
  if (options_.max_frames > 0) n = std::min(n, options_.max_frames);
  return n;
}

}  // namespace vcalib::recorded
