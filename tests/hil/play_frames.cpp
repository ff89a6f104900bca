// VM-test frame player: plays a drive's raw frames to a V4L2 output node (vivid) in real time.
//
// Each buffer gets the frame of the drive time elapsed since the start (frames are skipped when
// the driver runs slow, never sent ahead of the clock), so that what vivid loops back to its
// capture node follows the wall clock as canplayer's CAN log does, whatever pace vivid keeps
// under TCG. `v4l2-ctl --stream-from` sends one file frame per driver tick instead, so on a slow
// VM the drive played slower than its CAN log and the heights came out wrong. Loops the file.
// Usage: vcalib-hil-play-frames OUTPUT_DEV FRAMES_RAW FPS   (format set beforehand, v4l2-ctl)
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

namespace {

int fail(const char* what) {
  std::fprintf(stderr, "vcalib-hil-play-frames: %s: %s\n", what, std::strerror(errno));
  return 1;
}

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = ioctl(fd, request, arg);
  while (r < 0 && errno == EINTR);
  return r;
}

struct Mapped {
  void* data = nullptr;
  size_t length = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s OUTPUT_DEV FRAMES_RAW FPS\n", argv[0]);
    return 2;
  }
  const double fps = std::atof(argv[3]);
  if (!(fps > 0.0)) {
    std::fprintf(stderr, "vcalib-hil-play-frames: bad FPS %s\n", argv[3]);
    return 2;
  }
  const int src = open(argv[2], O_RDONLY);
  if (src < 0) return fail(argv[2]);
  const int out = open(argv[1], O_RDWR);
  if (out < 0) return fail(argv[1]);

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  if (xioctl(out, VIDIOC_G_FMT, &fmt) < 0) return fail("VIDIOC_G_FMT");
  const size_t frame_bytes = fmt.fmt.pix.sizeimage;
  struct stat st {};
  if (fstat(src, &st) < 0) return fail("fstat");
  const auto frames = static_cast<long>(static_cast<size_t>(st.st_size) / frame_bytes);
  if (frames < 1 || static_cast<size_t>(st.st_size) % frame_bytes != 0) {
    std::fprintf(stderr, "vcalib-hil-play-frames: %s is %lld bytes, not whole %zu-byte frames\n",
                 argv[2], static_cast<long long>(st.st_size), frame_bytes);
    return 1;
  }

  v4l2_requestbuffers req{};
  req.count = 3;  // few buffers: little latency between choosing a frame and showing it
  req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(out, VIDIOC_REQBUFS, &req) < 0 || req.count < 2) return fail("VIDIOC_REQBUFS");
  std::vector<Mapped> bufs(req.count);
  for (unsigned i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(out, VIDIOC_QUERYBUF, &b) < 0) return fail("VIDIOC_QUERYBUF");
    bufs[i].length = b.length;
    bufs[i].data = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, out, b.m.offset);
    if (bufs[i].data == MAP_FAILED) return fail("mmap");
    if (b.length < frame_bytes) {
      std::fprintf(stderr, "vcalib-hil-play-frames: buffer %u smaller than a frame\n", i);
      return 1;
    }
  }

  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  long last = -1, skipped = 0, written = 0;
  // Fills buffer i with the frame of the current drive time and queues it.
  auto queue = [&](unsigned i) {
    const double now_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const long k = std::max(static_cast<long>(now_s * fps), last + 1);
    std::this_thread::sleep_until(
        t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(k / fps)));
    skipped += k - last - 1;
    last = k;
    const off_t at = static_cast<off_t>(k % frames) * static_cast<off_t>(frame_bytes);
    if (pread(src, bufs[i].data, frame_bytes, at) != static_cast<ssize_t>(frame_bytes)) {
      fail("pread");
      return false;
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    b.bytesused = static_cast<__u32>(frame_bytes);
    b.field = V4L2_FIELD_NONE;
    if (xioctl(out, VIDIOC_QBUF, &b) < 0) {
      fail("VIDIOC_QBUF");
      return false;
    }
    if (++written % 300 == 0) {
      std::printf("vcalib-hil-play-frames: %ld buffers, %ld drive frames skipped, %.1f s\n",
                  written, skipped, std::chrono::duration<double>(Clock::now() - t0).count());
      std::fflush(stdout);
    }
    return true;
  };
  for (unsigned i = 0; i < req.count; ++i)
    if (!queue(i)) return 1;
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  if (xioctl(out, VIDIOC_STREAMON, &type) < 0) return fail("VIDIOC_STREAMON");
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(out, VIDIOC_DQBUF, &b) < 0) return fail("VIDIOC_DQBUF");
    if (!queue(b.index)) return 1;
  }
}
