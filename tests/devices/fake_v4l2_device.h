// FakeV4L2Device: a scripted V4L2 capture node in simulated time, for V4L2Camera tests.
#pragma once

#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "vcalib/drivers/camera/v4l2_device.h"

namespace vcalib::test {

/// One frame the fake "sensor" produces at arrive_ns (fake clock).
struct FakeFrame {
  int64_t arrive_ns = 0;
  uint32_t sequence = 0;
  std::vector<uint8_t> data;
  uint32_t timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  int64_t timestamp_ns = -1;  ///< buffer timestamp; -1: arrive_ns
  bool error = false;         ///< V4L2_BUF_FLAG_ERROR
};

/// What the fake driver supports and does; tests change it between calls. Shared with the test
/// through a pointer because V4L2Camera owns the device.
struct FakeV4L2Device final : V4L2Device {
  // Driver behaviour.
  uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<uint32_t> formats = {V4L2_PIX_FMT_GREY};
  int force_width = 0, force_height = 0;  ///< size the driver imposes (0: as requested)
  int stride_padding = 0;                 ///< bytes added to each line
  bool supports_parm = true;
  double driver_fps = 0;  ///< frame rate the driver imposes (0: as requested)
  uint32_t max_buffers = 8;
  int open_error = 0;   ///< errno open() fails with (0: succeeds)
  int dqbuf_error = 0;  ///< errno DQBUF fails with (unplugged)
  bool pending_source_change = false;

  // Scripted frames and observations.
  std::deque<FakeFrame> frames;
  std::vector<int64_t> open_attempts_ns;
  int streamons = 0;
  int mapped = 0;
  bool is_open = false;
  int64_t now_ns = 1'000'000'000;
  uint32_t width = 0, height = 0, bytesperline = 0, pixelformat = 0;

  int open(const std::string&) override {
    open_attempts_ns.push_back(now_ns);
    if (open_error) return -open_error;
    is_open = true;
    return 0;
  }
  void close() override {
    is_open = false;
    streaming_ = false;
    queued_.clear();
    buffers_.clear();
  }
  void* map(size_t length, int64_t offset) override {
    const auto i = static_cast<size_t>(offset / kPage);
    if (i >= buffers_.size() || length != buffers_[i].size()) return nullptr;
    ++mapped;
    return buffers_[i].data();
  }
  void unmap(void*, size_t) override { --mapped; }
  int64_t nowNs() override { return now_ns; }
  void sleepNs(int64_t ns) override { now_ns += ns > 0 ? ns : 0; }

  int poll(int timeout_ms, short* revents) override {
    if (!is_open) return -EBADF;
    *revents = 0;
    if (dqbuf_error) *revents |= POLLERR;
    if (pending_source_change && subscribed_) *revents |= POLLPRI;
    if (!*revents && streaming_ && !queued_.empty() && !frames.empty() &&
        frames.front().arrive_ns <= now_ns + int64_t{timeout_ms} * 1'000'000) {
      now_ns = std::max(now_ns, frames.front().arrive_ns);
      *revents |= POLLIN;
    }
    if (*revents) return 1;
    now_ns += int64_t{timeout_ms} * 1'000'000;
    return 0;
  }

  int ioctl(unsigned long request, void* arg) override {
    if (!is_open) return -EBADF;
    if (dqbuf_error && request != VIDIOC_STREAMOFF && request != VIDIOC_REQBUFS)
      return -dqbuf_error;
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* c = static_cast<v4l2_capability*>(arg);
        std::strcpy(reinterpret_cast<char*>(c->card), "fake camera");
        c->capabilities = capabilities | V4L2_CAP_DEVICE_CAPS;
        c->device_caps = capabilities;
        return 0;
      }
      case VIDIOC_ENUM_FMT: {
        auto* d = static_cast<v4l2_fmtdesc*>(arg);
        if (d->index >= formats.size()) return -EINVAL;
        d->pixelformat = formats[d->index];
        return 0;
      }
      case VIDIOC_S_FMT: {
        auto& pix = static_cast<v4l2_format*>(arg)->fmt.pix;
        bool known = false;
        for (uint32_t f : formats) known |= f == pix.pixelformat;
        if (!known) pix.pixelformat = formats.front();  // drivers substitute, as the spec says
        if (force_width) pix.width = static_cast<uint32_t>(force_width);
        if (force_height) pix.height = static_cast<uint32_t>(force_height);
        const uint32_t bpp =
            (pix.pixelformat == V4L2_PIX_FMT_YUYV || pix.pixelformat == V4L2_PIX_FMT_UYVY) ? 2 : 1;
        pix.bytesperline = pix.pixelformat == V4L2_PIX_FMT_MJPEG
                               ? 0
                               : pix.width * bpp + static_cast<uint32_t>(stride_padding);
        pix.sizeimage = pix.pixelformat == V4L2_PIX_FMT_MJPEG ? pix.width * pix.height * 2 + 4096
                        : pix.pixelformat == V4L2_PIX_FMT_NV12
                            ? pix.bytesperline * pix.height * 3 / 2
                            : pix.bytesperline * pix.height;
        pix.field = V4L2_FIELD_NONE;
        width = pix.width;
        height = pix.height;
        bytesperline = pix.bytesperline;
        pixelformat = pix.pixelformat;
        sizeimage_ = pix.sizeimage;
        return 0;
      }
      case VIDIOC_S_PARM: {
        if (!supports_parm) return -ENOTTY;
        auto& cap = static_cast<v4l2_streamparm*>(arg)->parm.capture;
        cap.capability = V4L2_CAP_TIMEPERFRAME;
        if (driver_fps > 0) cap.timeperframe = {1000, static_cast<uint32_t>(driver_fps * 1000)};
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* r = static_cast<v4l2_requestbuffers*>(arg);
        if (streaming_) return -EBUSY;
        r->count = std::min(r->count, max_buffers);
        buffers_.assign(r->count, std::vector<uint8_t>(sizeimage_));
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= buffers_.size()) return -EINVAL;
        b->length = static_cast<uint32_t>(buffers_[b->index].size());
        b->m.offset = b->index * kPage;
        return 0;
      }
      case VIDIOC_QBUF:
        queued_.push_back(static_cast<v4l2_buffer*>(arg)->index);
        return 0;
      case VIDIOC_DQBUF: {
        if (!streaming_ || queued_.empty() || frames.empty() || frames.front().arrive_ns > now_ns)
          return -EAGAIN;
        auto* b = static_cast<v4l2_buffer*>(arg);
        const FakeFrame f = frames.front();
        frames.pop_front();
        b->index = queued_.front();
        queued_.pop_front();
        auto& mem = buffers_[b->index];
        const size_t n = std::min(mem.size(), f.data.size());
        std::memcpy(mem.data(), f.data.data(), n);
        b->bytesused = static_cast<uint32_t>(n);
        b->sequence = f.sequence;
        b->flags = f.timestamp_flags | (f.error ? V4L2_BUF_FLAG_ERROR : 0);
        const int64_t ts = f.timestamp_ns >= 0 ? f.timestamp_ns : f.arrive_ns;
        b->timestamp.tv_sec = ts / 1'000'000'000;
        b->timestamp.tv_usec = (ts % 1'000'000'000) / 1000;
        return 0;
      }
      case VIDIOC_SUBSCRIBE_EVENT:
        subscribed_ = true;
        return 0;
      case VIDIOC_DQEVENT: {
        if (!pending_source_change) return -ENOENT;
        pending_source_change = false;
        static_cast<v4l2_event*>(arg)->type = V4L2_EVENT_SOURCE_CHANGE;
        return 0;
      }
      case VIDIOC_STREAMON:
        streaming_ = true;
        ++streamons;
        return 0;
      case VIDIOC_STREAMOFF:
        streaming_ = false;
        queued_.clear();
        return 0;
      default:
        return -ENOTTY;
    }
  }

 private:
  static constexpr int64_t kPage = 1 << 24;
  std::vector<std::vector<uint8_t>> buffers_;
  std::deque<uint32_t> queued_;
  uint32_t sizeimage_ = 0;
  bool streaming_ = false;
  bool subscribed_ = false;
};

}  // namespace vcalib::test
