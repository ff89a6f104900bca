// V4L2Camera: a /dev/videoN capture device as a FrameSource (mmap streaming, grey frames, reopen).
#include "vcalib/drivers/camera/v4l2_camera.h"

#include <linux/videodev2.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "vcalib/drivers/log.h"

namespace vcalib {

namespace {
constexpr int64_t kMsToNs = 1'000'000;

std::string errnoText(int err) {
  return std::string(std::strerror(err < 0 ? -err : err));
}
}  // namespace

bool V4L2CameraOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = "camera: " + msg;
    return false;
  };
  if (device.empty()) return fail("'device' must name a /dev/videoN node");
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    return fail("'width' and 'height' must be in 1..16384, got " + std::to_string(width) + "x" +
                std::to_string(height));
  if (!(fps > 0.0 && fps <= 1000.0)) return fail("'fps' must be in (0, 1000]");
  if (formats.empty()) return fail("'formats' must list at least one pixel format");
  for (const auto& f : formats) {
    PixelFormat pf;
    if (!parsePixelFormat(f, &pf))
      return fail("'formats': unknown pixel format '" + f + "' (use GREY, YUYV, UYVY, NV12, MJPG)");
  }
  if (buffers < 2 || buffers > 32) return fail("'buffers' must be in 2..32");
  if (poll_timeout_ms < 0) return fail("'poll_timeout_ms' must be >= 0");
  if (stall_periods < 2) return fail("'stall_periods' must be >= 2");
  if (reopen_backoff_min_ms <= 0 || reopen_backoff_max_ms < reopen_backoff_min_ms)
    return fail("'reopen_backoff_min_ms' must be > 0 and <= 'reopen_backoff_max_ms'");
  return true;
}

V4L2Camera::V4L2Camera(V4L2CameraOptions options)
    : V4L2Camera(std::move(options), makeKernelV4L2Device()) {}

V4L2Camera::V4L2Camera(V4L2CameraOptions options, std::unique_ptr<V4L2Device> device)
    : options_(std::move(options)),
      dev_(std::move(device)),
      log_prefix_("v4l2 " + options_.device),
      backoff_(options_.reopen_backoff_min_ms * kMsToNs, options_.reopen_backoff_max_ms * kMsToNs) {
  if (options_.fps > 0) frame_period_ns_ = std::llround(1e9 / options_.fps);
  for (const auto& f : options_.formats) {
    PixelFormat pf;
    if (parsePixelFormat(f, &pf)) preference_.push_back(pf);
  }
}

V4L2Camera::~V4L2Camera() {
  close();
}

FrameSourceStats V4L2Camera::stats() const {
  FrameSourceStats s;
  s.frames = frames_.load();
  s.dropped = dropped_.load();
  s.reopens = reopens_.load();
  return s;
}

int V4L2Camera::fail(int err, const std::string& msg) {
  last_error_ = log_prefix_ + ": " + msg;
  return -err;
}

int V4L2Camera::open() {
  close();
  std::string why;
  if (!options_.isValid(&why)) {
    last_error_ = why;
    VCALIB_LOG_ERROR(log_prefix_, "%s", why.c_str());
    return -EINVAL;
  }
  backoff_.reset();
  const int rc = openDevice();
  if (rc < 0) {
    const bool may_appear =
        rc == -ENOENT || rc == -ENODEV || rc == -ENXIO || rc == -EIO || rc == -EBUSY;
    VCALIB_LOG_ERROR(log_prefix_, "%s%s", last_error_.c_str() + log_prefix_.size() + 2,
                     may_appear ? "; retrying with back-off" : "");
    if (may_appear) {
      active_ = true;
      state_ = SourceState::kDisconnected;
      next_reopen_ns_ = dev_->nowNs() + backoff_.next();
    }
    return rc;
  }
  active_ = true;
  state_ = SourceState::kStreaming;
  return 0;
}

void V4L2Camera::close() {
  closeDevice();
  active_ = false;
  state_ = SourceState::kClosed;
}

int V4L2Camera::openDevice() {
  closeDevice();
  int rc = dev_->open(options_.device);
  if (rc < 0) return fail(-rc, "cannot open: " + errnoText(rc));
  device_open_ = true;

  v4l2_capability cap{};
  rc = dev_->ioctl(VIDIOC_QUERYCAP, &cap);
  if (rc < 0) {
    closeDevice();
    return fail(rc == -ENOTTY ? EINVAL : -rc,
                "VIDIOC_QUERYCAP failed (not a V4L2 device?): " + errnoText(rc));
  }
  const uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    closeDevice();
    return fail(EINVAL, std::string("'") + reinterpret_cast<const char*>(cap.card) +
                            "' is not a single-planar video capture device with streaming I/O" +
                            ((caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) ? " (multi-planar only)" : ""));
  }
  if ((rc = negotiateFormat()) < 0 || (rc = startStreaming()) < 0) {
    closeDevice();
    return rc;
  }
  have_sequence_ = false;
  sequence_base_ = have_output_ ? last_output_sequence_ + 2 : 0;
  last_frame_ns_ = dev_->nowNs();
  return 0;
}

int V4L2Camera::negotiateFormat() {
  V4L2Negotiated chosen;
  bool found = false;
  for (const PixelFormat pf : preference_) {
    v4l2_format f{};
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    f.fmt.pix.width = static_cast<uint32_t>(options_.width);
    f.fmt.pix.height = static_cast<uint32_t>(options_.height);
    f.fmt.pix.pixelformat = toFourcc(pf);
    f.fmt.pix.field = V4L2_FIELD_NONE;
    const int rc = dev_->ioctl(VIDIOC_S_FMT, &f);
    if (rc == -EBUSY) return fail(EBUSY, "VIDIOC_S_FMT: device busy (used by another process?)");
    if (rc < 0 && rc != -EINVAL) return fail(-rc, "VIDIOC_S_FMT failed: " + errnoText(rc));
    if (rc < 0 || f.fmt.pix.pixelformat != toFourcc(pf)) continue;
    if (f.fmt.pix.width == 0 || f.fmt.pix.height == 0) continue;
    chosen.format = pf;
    chosen.layout.width = static_cast<int>(f.fmt.pix.width);
    chosen.layout.height = static_cast<int>(f.fmt.pix.height);
    const int packed = packedBytesPerLine(pf, chosen.layout.width);
    chosen.layout.bytes_per_line = std::max(static_cast<int>(f.fmt.pix.bytesperline), packed);
    chosen.size_image = f.fmt.pix.sizeimage;
    if (f.fmt.pix.field != V4L2_FIELD_NONE && f.fmt.pix.field != V4L2_FIELD_ANY)
      VCALIB_LOG_WARN(log_prefix_,
                      "driver delivers interlaced frames (field %u); treated as "
                      "progressive",
                      f.fmt.pix.field);
    found = true;
    break;
  }
  if (!found) {
    std::string offered;
    for (uint32_t i = 0; i < 64; ++i) {
      v4l2_fmtdesc d{};
      d.index = i;
      d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      if (dev_->ioctl(VIDIOC_ENUM_FMT, &d) < 0) break;
      offered += (offered.empty() ? "" : " ") + fourccToString(d.pixelformat);
    }
    std::string wanted;
    for (const auto& f : options_.formats) wanted += (wanted.empty() ? "" : " ") + f;
    return fail(EINVAL, "offers none of the configured formats (" + wanted +
                            "); it offers: " + (offered.empty() ? "nothing listed" : offered));
  }
  if (chosen.layout.width != options_.width || chosen.layout.height != options_.height)
    VCALIB_LOG_NOTICE(log_prefix_, "driver chose %dx%d instead of the requested %dx%d",
                      chosen.layout.width, chosen.layout.height, options_.width, options_.height);
  if (has_negotiated_ &&
      (chosen.format != negotiated_.format || chosen.layout.width != negotiated_.layout.width ||
       chosen.layout.height != negotiated_.layout.height))
    VCALIB_LOG_WARN(log_prefix_, "format changed from %s %dx%d to %s %dx%d",
                    toString(negotiated_.format), negotiated_.layout.width,
                    negotiated_.layout.height, toString(chosen.format), chosen.layout.width,
                    chosen.layout.height);
  negotiated_ = chosen;
  has_negotiated_ = true;
  setFrameRate();
  VCALIB_LOG_INFO(log_prefix_, "%s %dx%d (stride %d) at %.3g fps", toString(negotiated_.format),
                  negotiated_.layout.width, negotiated_.layout.height,
                  negotiated_.layout.bytes_per_line, negotiated_.fps);
  return 0;
}

void V4L2Camera::setFrameRate() {
  v4l2_streamparm p{};
  p.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  p.parm.capture.timeperframe.numerator = 1000;
  p.parm.capture.timeperframe.denominator =
      static_cast<uint32_t>(std::lround(options_.fps * 1000.0));
  const int rc = dev_->ioctl(VIDIOC_S_PARM, &p);
  const v4l2_fract tpf = p.parm.capture.timeperframe;
  if (rc == 0 && (p.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) && tpf.numerator > 0 &&
      tpf.denominator > 0) {
    negotiated_.fps = static_cast<double>(tpf.denominator) / tpf.numerator;
    if (std::fabs(negotiated_.fps - options_.fps) > 0.01 * options_.fps)
      VCALIB_LOG_NOTICE(log_prefix_, "driver chose %.3g fps instead of the requested %.3g",
                        negotiated_.fps, options_.fps);
  } else {
    negotiated_.fps = options_.fps;
    VCALIB_LOG_NOTICE(log_prefix_, "driver does not set the frame rate (%s); assuming %.3g fps",
                      rc < 0 ? errnoText(rc).c_str() : "no timeperframe", options_.fps);
  }
  frame_period_ns_ = std::llround(1e9 / negotiated_.fps);
}

int V4L2Camera::startStreaming() {
  v4l2_requestbuffers req{};
  req.count = static_cast<uint32_t>(options_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  int rc = dev_->ioctl(VIDIOC_REQBUFS, &req);
  if (rc < 0) return fail(-rc, "VIDIOC_REQBUFS (mmap) failed: " + errnoText(rc));
  if (req.count < 2)
    return fail(ENOMEM, "driver granted " + std::to_string(req.count) + " buffers, 2 needed");
  buffers_.resize(req.count);
  negotiated_.buffers = static_cast<int>(req.count);
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if ((rc = dev_->ioctl(VIDIOC_QUERYBUF, &b)) < 0)
      return fail(-rc, "VIDIOC_QUERYBUF " + std::to_string(i) + " failed: " + errnoText(rc));
    void* p = dev_->map(b.length, b.m.offset);
    if (!p) return fail(ENOMEM, "mmap of buffer " + std::to_string(i) + " failed");
    buffers_[i] = {p, b.length};
  }
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if ((rc = dev_->ioctl(VIDIOC_QBUF, &b)) < 0)
      return fail(-rc, "VIDIOC_QBUF failed: " + errnoText(rc));
  }
  v4l2_event_subscription sub{};
  sub.type = V4L2_EVENT_SOURCE_CHANGE;
  if (dev_->ioctl(VIDIOC_SUBSCRIBE_EVENT, &sub) < 0)
    VCALIB_LOG_DEBUG(log_prefix_, "no source-change events; format changes seen in buffers only");
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if ((rc = dev_->ioctl(VIDIOC_STREAMON, &type)) < 0)
    return fail(-rc, "VIDIOC_STREAMON failed: " + errnoText(rc));
  streaming_ = true;
  return 0;
}

void V4L2Camera::closeDevice() {
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    dev_->ioctl(VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Buffer& b : buffers_)
    if (b.data) dev_->unmap(b.data, b.length);
  buffers_.clear();
  if (device_open_) {
    // Freeing the buffers is implied by close(); asking explicitly keeps a shared node clean.
    v4l2_requestbuffers req{};
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    dev_->ioctl(VIDIOC_REQBUFS, &req);
    dev_->close();
  }
  device_open_ = false;
}

void V4L2Camera::fault(SourceState next, int64_t now_ns, const std::string& reason) {
  closeDevice();
  state_ = next;
  last_error_ = log_prefix_ + ": " + reason;
  next_reopen_ns_ = now_ns + backoff_.next();
  reopen_failures_ = 0;
  VCALIB_LOG_WARN(log_prefix_, "%s; %s, reopening", reason.c_str(), toString(next));
}

void V4L2Camera::tryReopen(int64_t now_ns) {
  if (openDevice() == 0) {
    ++reopens_;
    if (reopen_failures_ > 0)
      VCALIB_LOG_NOTICE(log_prefix_, "reopened after %d failed attempt(s)", reopen_failures_);
    else
      VCALIB_LOG_NOTICE(log_prefix_, "reopened");
    return;
  }
  if (reopen_failures_++ == 0)
    VCALIB_LOG_WARN(log_prefix_, "reopen failed: %s (retrying with back-off up to %d ms)",
                    last_error_.c_str() + log_prefix_.size() + 2, options_.reopen_backoff_max_ms);
  state_ = SourceState::kDisconnected;
  next_reopen_ns_ = now_ns + backoff_.next();
}

bool V4L2Camera::sourceChanged() {
  bool changed = false;
  for (int i = 0; i < 16; ++i) {
    v4l2_event ev{};
    if (dev_->ioctl(VIDIOC_DQEVENT, &ev) < 0) break;
    if (ev.type == V4L2_EVENT_SOURCE_CHANGE) changed = true;
  }
  return changed;
}

int64_t V4L2Camera::bufferTimeNs(uint32_t flags, int64_t sec, int64_t usec, int64_t now_ns) {
  const bool monotonic =
      (flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC &&
      (sec != 0 || usec != 0);
  if (timestamp_source_logged_ != (monotonic ? 1 : 0)) {
    timestamp_source_logged_ = monotonic ? 1 : 0;
    if (monotonic)
      VCALIB_LOG_INFO(log_prefix_, "timestamps: from the buffers (CLOCK_MONOTONIC)");
    else
      VCALIB_LOG_NOTICE(log_prefix_,
                        "timestamps: buffers are not CLOCK_MONOTONIC (flags 0x%x); using the "
                        "dequeue time",
                        flags & V4L2_BUF_FLAG_TIMESTAMP_MASK);
  }
  return monotonic ? sec * 1'000'000'000 + usec * 1000 : now_ns;
}

int V4L2Camera::dequeue(Frame* frame, int64_t now_ns) {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  int rc = dev_->ioctl(VIDIOC_DQBUF, &b);
  if (rc < 0) return rc;
  if (b.index >= buffers_.size()) {
    last_error_ = log_prefix_ + ": VIDIOC_DQBUF returned buffer " + std::to_string(b.index);
    return -EIO;
  }
  const Buffer& buf = buffers_[b.index];
  const bool corrupt = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
  const size_t used = std::min<size_t>(b.bytesused, buf.length);
  std::string why;
  const ConvertResult converted =
      corrupt ? ConvertResult::kCorrupt
              : convertToGray(negotiated_.format, static_cast<const uint8_t*>(buf.data), used,
                              negotiated_.layout, &frame->gray, &why);
  const int64_t t_ns = bufferTimeNs(b.flags, b.timestamp.tv_sec, b.timestamp.tv_usec, now_ns);
  // Frames advanced since the previous buffer: from the driver's sequence numbers, or, when a
  // driver does not advance them (seen with vivid's HDMI loop and some UVC cameras), from the
  // buffer timestamps and the frame period.
  uint64_t advance = 1;
  if (have_sequence_ && b.sequence > last_sequence_) {
    advance = b.sequence - last_sequence_;
  } else if (have_sequence_) {
    if (!logged_sequence_fallback_) {
      VCALIB_LOG_WARN(log_prefix_,
                      "driver sequence numbers do not advance (%u after %u): "
                      "counting frames and inferring drops from timestamps",
                      b.sequence, last_sequence_);
      logged_sequence_fallback_ = true;
    }
    const int64_t period = frame_period_ns_.load();
    if (period > 0 && t_ns > last_buffer_t_ns_)
      advance = std::max<int64_t>(
          1, std::llround(static_cast<double>(t_ns - last_buffer_t_ns_) / period));
  }
  if (have_sequence_) dropped_ += static_cast<int64_t>(advance - 1);
  have_sequence_ = true;
  last_sequence_ = b.sequence;
  last_buffer_t_ns_ = t_ns;
  // Output sequence: consecutive exactly when no frame was lost (a corrupt one counts as lost).
  const uint64_t sequence = have_output_ && last_output_sequence_ >= sequence_base_
                                ? last_output_sequence_ + advance
                                : sequence_base_ + b.sequence;
  have_output_ = true;
  last_output_sequence_ = sequence;

  if ((rc = dev_->ioctl(VIDIOC_QBUF, &b)) < 0) return rc;
  if (converted == ConvertResult::kCorrupt) {
    ++dropped_;
    VCALIB_LOG_DEBUG(log_prefix_, "frame %u dropped: %s", b.sequence,
                     corrupt ? "flagged V4L2_BUF_FLAG_ERROR" : why.c_str());
    return -EAGAIN;
  }
  if (converted == ConvertResult::kFormatMismatch) {
    last_error_ = why;  // read() turns this into a fault naming the device
    return -EPROTO;
  }
  frame->t_ns = t_ns;
  frame->sequence = sequence;
  ++frames_;
  last_frame_ns_ = now_ns;
  backoff_.reset();
  if (state_.load() != SourceState::kStreaming) {
    state_ = SourceState::kStreaming;
    VCALIB_LOG_NOTICE(log_prefix_, "streaming again");
  }
  return 0;
}

int V4L2Camera::read(Frame* frame, int timeout_ms) {
  if (!frame) return -EINVAL;
  if (!active_) return -EBADF;
  if (timeout_ms < 0) timeout_ms = options_.poll_timeout_ms;
  const int64_t deadline = dev_->nowNs() + timeout_ms * kMsToNs;
  for (;;) {
    int64_t now = dev_->nowNs();
    if (!device_open_) {
      if (now >= next_reopen_ns_) {
        tryReopen(now);
        now = dev_->nowNs();
      }
      if (!device_open_) {
        if (now >= deadline) return -EAGAIN;
        dev_->sleepNs(std::min(deadline, next_reopen_ns_) - now);
        continue;
      }
    }
    // Wake up in time to see a stall even when the caller's timeout is longer.
    const int64_t stall_ns = options_.stall_periods * frame_period_ns_;
    const int64_t until = std::min(deadline, last_frame_ns_ + stall_ns);
    const int wait_ms =
        static_cast<int>(std::max<int64_t>(0, (until - now + kMsToNs - 1) / kMsToNs));
    short revents = 0;
    int rc = dev_->poll(wait_ms, &revents);
    now = dev_->nowNs();
    if (rc < 0 && rc != -EINTR) {
      fault(SourceState::kDisconnected, now, "poll failed: " + errnoText(rc));
      continue;
    }
    if (rc > 0) {
      if ((revents & POLLPRI) && sourceChanged()) {
        fault(SourceState::kDisconnected, now, "source changed (V4L2_EVENT_SOURCE_CHANGE)");
        continue;
      }
      if (revents & (POLLIN | POLLERR | POLLHUP)) {
        const int d = dequeue(frame, now);
        if (d == 0) return 0;
        if (d == -EPROTO) {
          fault(SourceState::kDisconnected, now, "format changed (" + last_error_ + ")");
          continue;
        }
        if (d != -EAGAIN) {
          fault(SourceState::kDisconnected, now, "VIDIOC_DQBUF failed: " + errnoText(d));
          continue;
        }
        if (revents & (POLLERR | POLLHUP)) {
          fault(SourceState::kDisconnected, now, "poll reported an error on the device");
          continue;
        }
      }
    }
    if (now - last_frame_ns_ >= stall_ns) {
      fault(SourceState::kStalled, now,
            "no frame for " + std::to_string((now - last_frame_ns_) / kMsToNs) + " ms (" +
                std::to_string(options_.stall_periods) + " frame periods)");
      continue;
    }
    if (now >= deadline) return -EAGAIN;
  }
}

}  // namespace vcalib
