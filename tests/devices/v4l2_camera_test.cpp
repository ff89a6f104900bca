// Tests of V4L2Camera's logic on a fake device in simulated time: negotiation, frames, faults.
#include "vcalib/drivers/camera/v4l2_camera.h"

#include <cerrno>
#include <memory>

#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fake_v4l2_device.h"

namespace vcalib {
namespace {

using test::FakeFrame;
using test::FakeV4L2Device;

constexpr int64_t kMs = 1'000'000;

V4L2CameraOptions smallOptions() {
  V4L2CameraOptions o;
  o.device = "/dev/video-fake";
  o.width = 8;
  o.height = 4;
  o.fps = 25.0;  // 40 ms period
  o.stall_periods = 5;
  o.reopen_backoff_min_ms = 100;
  o.reopen_backoff_max_ms = 400;
  return o;
}

struct Rig {
  FakeV4L2Device* dev;  // owned by cam
  std::unique_ptr<V4L2Camera> cam;
  explicit Rig(V4L2CameraOptions o = smallOptions()) {
    auto d = std::make_unique<FakeV4L2Device>();
    dev = d.get();
    cam = std::make_unique<V4L2Camera>(std::move(o), std::move(d));
  }
  // Schedules a GREY frame (every pixel = value) at arrive_ns with a buffer sequence number.
  void grey(int64_t arrive_ns, uint32_t sequence, uint8_t value) {
    FakeFrame f;
    f.arrive_ns = arrive_ns;
    f.sequence = sequence;
    f.data.assign(static_cast<size_t>(dev->bytesperline) * dev->height, value);
    dev->frames.push_back(f);
  }
};

TEST(V4L2CameraOptions, ValidationNamesTheKey) {
  std::string why;
  EXPECT_TRUE(V4L2CameraOptions{}.isValid(&why)) << why;
  auto bad = [&](auto mutate, const char* key) {
    V4L2CameraOptions o;
    mutate(o);
    EXPECT_FALSE(o.isValid(&why)) << key;
    EXPECT_NE(why.find(key), std::string::npos) << why;
  };
  bad([](V4L2CameraOptions& o) { o.device.clear(); }, "device");
  bad([](V4L2CameraOptions& o) { o.width = 0; }, "width");
  bad([](V4L2CameraOptions& o) { o.fps = -1; }, "fps");
  bad([](V4L2CameraOptions& o) { o.formats = {"YUYV", "RGB3"}; }, "RGB3");
  bad([](V4L2CameraOptions& o) { o.formats.clear(); }, "formats");
  bad([](V4L2CameraOptions& o) { o.buffers = 1; }, "buffers");
  bad([](V4L2CameraOptions& o) { o.stall_periods = 0; }, "stall_periods");
  bad([](V4L2CameraOptions& o) { o.reopen_backoff_max_ms = 10; }, "reopen_backoff");
}

TEST(V4L2Camera, ReadBeforeOpenIsAnError) {
  Rig r;
  Frame f;
  EXPECT_EQ(r.cam->read(&f, 10), -EBADF);
  EXPECT_EQ(r.cam->state(), SourceState::kClosed);
}

// GIVEN a driver without GREY and with another size WHEN opened THEN the next preferred format is
// used and what the driver chose is reported.
TEST(V4L2Camera, NegotiationFallsBackAndReportsTheDriversChoice) {
  auto o = smallOptions();
  o.formats = {"GREY", "UYVY", "YUYV"};
  Rig r(o);
  r.dev->formats = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV};
  r.dev->force_width = 16;
  r.dev->force_height = 2;
  r.dev->stride_padding = 8;
  r.dev->driver_fps = 20;
  ASSERT_EQ(r.cam->open(), 0) << r.cam->lastError();
  EXPECT_EQ(r.cam->state(), SourceState::kStreaming);
  const V4L2Negotiated& n = r.cam->negotiated();
  EXPECT_EQ(n.format, PixelFormat::kYuyv);
  EXPECT_EQ(n.layout.width, 16);
  EXPECT_EQ(n.layout.height, 2);
  EXPECT_EQ(n.layout.bytes_per_line, 2 * 16 + 8);
  EXPECT_DOUBLE_EQ(n.fps, 20.0);
  EXPECT_EQ(r.cam->framePeriodNs(), 50 * kMs);
  EXPECT_EQ(n.buffers, 4);
  EXPECT_EQ(r.dev->mapped, 4);
  EXPECT_EQ(r.dev->streamons, 1);
  r.cam->close();
  EXPECT_EQ(r.dev->mapped, 0);
  EXPECT_FALSE(r.dev->is_open);
  EXPECT_EQ(r.cam->state(), SourceState::kClosed);
}

TEST(V4L2Camera, NoConfiguredFormatIsAClearError) {
  auto o = smallOptions();
  o.formats = {"GREY", "NV12"};
  Rig r(o);
  r.dev->formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  EXPECT_EQ(r.cam->open(), -EINVAL);
  const std::string& why = r.cam->lastError();
  EXPECT_NE(why.find("/dev/video-fake"), std::string::npos) << why;
  EXPECT_NE(why.find("GREY NV12"), std::string::npos) << why;
  EXPECT_NE(why.find("YUYV MJPG"), std::string::npos) << why;
  EXPECT_EQ(r.cam->state(), SourceState::kClosed);
  EXPECT_FALSE(r.dev->is_open);
}

TEST(V4L2Camera, NonCaptureDeviceAndMissingNodeAreRefused) {
  Rig r;
  r.dev->capabilities = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  EXPECT_EQ(r.cam->open(), -EINVAL);
  EXPECT_NE(r.cam->lastError().find("not a single-planar video capture"), std::string::npos);
  EXPECT_EQ(r.cam->state(), SourceState::kClosed);
  Frame f;
  EXPECT_EQ(r.cam->read(&f, 10), -EBADF) << "a wrong device is not retried";
}

// GIVEN a camera that is not there yet WHEN opened THEN open() reports it, and read() keeps
// trying with back-off until it appears.
TEST(V4L2Camera, MissingDeviceAtOpenIsRetriedByRead) {
  Rig r;
  r.dev->open_error = ENOENT;
  EXPECT_EQ(r.cam->open(), -ENOENT);
  EXPECT_NE(r.cam->lastError().find("cannot open"), std::string::npos);
  EXPECT_EQ(r.cam->state(), SourceState::kDisconnected);
  Frame f;
  EXPECT_EQ(r.cam->read(&f, 150), -EAGAIN);
  ASSERT_EQ(r.dev->open_attempts_ns.size(), 2u);
  EXPECT_EQ(r.dev->open_attempts_ns[1] - r.dev->open_attempts_ns[0], 100 * kMs);
  r.dev->open_error = 0;
  EXPECT_EQ(r.cam->read(&f, 250), -EAGAIN);  // reopened at +300 ms, no frame yet
  EXPECT_TRUE(r.dev->is_open);
  r.grey(r.dev->now_ns + 10 * kMs, 0, 1);
  ASSERT_EQ(r.cam->read(&f, 50), 0);
  EXPECT_EQ(r.cam->state(), SourceState::kStreaming);
  r.cam->close();
  EXPECT_EQ(r.cam->read(&f, 10), -EBADF);
}

TEST(V4L2Camera, DriverWithoutFrameRateControlUsesTheRequestedRate) {
  Rig r;
  r.dev->supports_parm = false;
  ASSERT_EQ(r.cam->open(), 0);
  EXPECT_DOUBLE_EQ(r.cam->negotiated().fps, 25.0);
  EXPECT_EQ(r.cam->framePeriodNs(), 40 * kMs);
}

// GIVEN frames with monotonic timestamps and a sequence gap WHEN read THEN images, times,
// sequence numbers and the drop count match.
TEST(V4L2Camera, DeliversGreyFramesWithBufferTimestampsAndCountsDrops) {
  Rig r;
  r.dev->stride_padding = 4;
  ASSERT_EQ(r.cam->open(), 0);
  const int64_t t0 = r.dev->now_ns;
  r.grey(t0 + 40 * kMs, 10, 11);
  r.grey(t0 + 80 * kMs, 11, 22);
  r.grey(t0 + 200 * kMs, 14, 33);                 // 12 and 13 lost
  r.dev->frames[1].timestamp_ns = t0 + 75 * kMs;  // exposure before arrival
  Frame f;
  ASSERT_EQ(r.cam->read(&f, 100), 0);
  EXPECT_EQ(f.t_ns, t0 + 40 * kMs);
  EXPECT_EQ(f.sequence, 10u);
  ASSERT_EQ(f.gray.size(), cv::Size(8, 4));
  EXPECT_EQ(f.gray.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(f.gray != 11), 0);
  const cv::Mat first = f.gray;
  ASSERT_EQ(r.cam->read(&f, 100), 0);
  EXPECT_EQ(f.t_ns, t0 + 75 * kMs);
  EXPECT_EQ(cv::countNonZero(f.gray != 22), 0);
  EXPECT_EQ(cv::countNonZero(first != 11), 0) << "a delivered image must not be overwritten";
  ASSERT_EQ(r.cam->read(&f, 200), 0);
  EXPECT_EQ(f.sequence, 14u);
  EXPECT_EQ(r.cam->stats().frames, 3);
  EXPECT_EQ(r.cam->stats().dropped, 2);
}

// GIVEN a driver whose sequence numbers do not advance (vivid's HDMI loop does this) WHEN read
// THEN frames are numbered by the camera, consecutive at one frame period, with a gap (and a
// counted drop) where the timestamps skip a period.
TEST(V4L2Camera, SequenceThatDoesNotAdvanceFallsBackToTimestamps) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);  // 25 fps: 40 ms period
  const int64_t t0 = r.dev->now_ns;
  r.grey(t0 + 40 * kMs, 0, 1);
  r.grey(t0 + 81 * kMs, 0, 2);   // next period (jitter rounds away)
  r.grey(t0 + 160 * kMs, 0, 3);  // one period skipped
  r.grey(t0 + 199 * kMs, 0, 4);
  Frame f;
  std::vector<uint64_t> seq;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(r.cam->read(&f, 200), 0);
    seq.push_back(f.sequence);
  }
  EXPECT_EQ(seq[1], seq[0] + 1);
  EXPECT_EQ(seq[2], seq[1] + 2);
  EXPECT_EQ(seq[3], seq[2] + 1);
  EXPECT_EQ(r.cam->stats().dropped, 1);
}

TEST(V4L2Camera, NonMonotonicTimestampsUseTheDequeueTime) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);
  r.grey(r.dev->now_ns + 30 * kMs, 0, 5);
  r.dev->frames[0].timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_COPY;
  r.dev->frames[0].timestamp_ns = 123;  // e.g. a copied wall-clock stamp: not our clock
  Frame f;
  ASSERT_EQ(r.cam->read(&f, 100), 0);
  EXPECT_EQ(f.t_ns, r.dev->now_ns);
}

TEST(V4L2Camera, TimeoutReturnsAgainWithinTheTimeout) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);
  const int64_t t0 = r.dev->now_ns;
  Frame f;
  EXPECT_EQ(r.cam->read(&f, 30), -EAGAIN);
  EXPECT_GE(r.dev->now_ns - t0, 30 * kMs);
  EXPECT_LE(r.dev->now_ns - t0, 31 * kMs);
  EXPECT_EQ(r.cam->state(), SourceState::kStreaming);
  EXPECT_EQ(r.cam->read(&f, 0), -EAGAIN);
}

TEST(V4L2Camera, CorruptBuffersAreDroppedNotDelivered) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);
  r.grey(r.dev->now_ns + 10 * kMs, 0, 1);
  r.grey(r.dev->now_ns + 20 * kMs, 1, 2);
  r.dev->frames[0].error = true;
  Frame f;
  ASSERT_EQ(r.cam->read(&f, 100), 0);
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_EQ(cv::countNonZero(f.gray != 2), 0);
  EXPECT_EQ(r.cam->stats().dropped, 1);
  EXPECT_EQ(r.cam->stats().frames, 1);
}

// GIVEN a stream that stops WHEN stall_periods pass THEN the state is stalled, the device is
// restarted with back-off, and the first new frame brings it back to streaming.
TEST(V4L2Camera, StallIsReportedAndTheDeviceRestarted) {
  Rig r;  // 40 ms period, 5 periods = 200 ms
  ASSERT_EQ(r.cam->open(), 0);
  const int64_t t0 = r.dev->now_ns;
  Frame f;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);  // 200 ms
  EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);
  EXPECT_EQ(r.cam->state(), SourceState::kStalled);
  EXPECT_FALSE(r.dev->is_open);
  EXPECT_LE(r.dev->now_ns - t0, 250 * kMs);
  // The reopen happens 100 ms after the stall; still no frame: stays stalled.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);
  EXPECT_TRUE(r.dev->is_open);
  EXPECT_EQ(r.dev->open_attempts_ns.size(), 2u);
  EXPECT_EQ(r.cam->state(), SourceState::kStalled);
  EXPECT_EQ(r.cam->stats().reopens, 1);
  r.grey(r.dev->now_ns + 10 * kMs, 0, 9);
  ASSERT_EQ(r.cam->read(&f, 50), 0);
  EXPECT_EQ(r.cam->state(), SourceState::kStreaming);
}

// GIVEN a streaming camera WHEN it is unplugged (ENODEV) and comes back after a while THEN it is
// disconnected, reopened with doubling back-off, and streams again with continuing sequence.
TEST(V4L2Camera, UnplugReopensWithBackoffAndKeepsSequenceIncreasing) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);
  r.grey(r.dev->now_ns + 10 * kMs, 7, 1);
  Frame f;
  ASSERT_EQ(r.cam->read(&f, 100), 0);
  EXPECT_EQ(f.sequence, 7u);

  r.dev->dqbuf_error = ENODEV;
  r.dev->open_error = ENOENT;  // the node is gone
  const int64_t t_unplug = r.dev->now_ns;
  for (int i = 0; i < 40; ++i) {  // 2 s of reads, each must respect its timeout
    const int64_t before = r.dev->now_ns;
    EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);
    EXPECT_LE(r.dev->now_ns - before, 51 * kMs);
    EXPECT_EQ(r.cam->state(), SourceState::kDisconnected);
  }
  // Attempts at +100, +300 (+200), +700 (+400), then every 400 ms (max).
  const auto& at = r.dev->open_attempts_ns;
  ASSERT_GE(at.size(), 5u);
  EXPECT_EQ(at[1] - t_unplug, 100 * kMs);
  EXPECT_EQ(at[2] - at[1], 200 * kMs);
  EXPECT_EQ(at[3] - at[2], 400 * kMs);
  EXPECT_EQ(at[4] - at[3], 400 * kMs);

  r.dev->dqbuf_error = 0;
  r.dev->open_error = 0;  // plugged back
  while (!r.dev->is_open) EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);
  r.grey(r.dev->now_ns + 10 * kMs, 0, 3);  // the driver restarts at 0
  ASSERT_EQ(r.cam->read(&f, 100), 0);
  EXPECT_GT(f.sequence, 8u) << "a reopen leaves a gap";
  EXPECT_EQ(r.cam->state(), SourceState::kStreaming);
  EXPECT_EQ(r.cam->stats().reopens, 1);
  EXPECT_EQ(r.cam->stats().frames, 2);
  EXPECT_EQ(r.dev->mapped, 4);
}

TEST(V4L2Camera, SourceChangeEventReopensWithTheNewFormat) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);
  EXPECT_EQ(r.cam->negotiated().layout.width, 8);
  r.dev->force_width = 12;
  r.dev->pending_source_change = true;
  Frame f;
  EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);
  EXPECT_EQ(r.cam->state(), SourceState::kDisconnected);
  for (int i = 0; i < 3 && !r.dev->is_open; ++i) r.cam->read(&f, 50);
  ASSERT_TRUE(r.dev->is_open);
  EXPECT_EQ(r.cam->negotiated().layout.width, 12);
  r.grey(r.dev->now_ns + 5 * kMs, 0, 4);
  ASSERT_EQ(r.cam->read(&f, 50), 0);
  EXPECT_EQ(f.gray.cols, 12);
}

TEST(V4L2Camera, BufferThatNoLongerFitsTheFormatTriggersAReopen) {
  Rig r;
  ASSERT_EQ(r.cam->open(), 0);
  FakeFrame shortFrame;
  shortFrame.arrive_ns = r.dev->now_ns + 10 * kMs;
  shortFrame.data.assign(5, 0);  // 8x4 GREY needs 32 bytes
  r.dev->frames.push_back(shortFrame);
  Frame f;
  EXPECT_EQ(r.cam->read(&f, 50), -EAGAIN);
  EXPECT_EQ(r.cam->state(), SourceState::kDisconnected);
  EXPECT_NE(r.cam->lastError().find("format changed"), std::string::npos) << r.cam->lastError();
  EXPECT_EQ(r.cam->stats().frames, 0);
}

TEST(V4L2Camera, MjpegFramesAreDecoded) {
  auto o = smallOptions();
  o.formats = {"MJPG"};
  Rig r(o);
  r.dev->formats = {V4L2_PIX_FMT_MJPEG};
  ASSERT_EQ(r.cam->open(), 0);
  cv::Mat g(4, 8, CV_8UC1, cv::Scalar(120));
  FakeFrame jf;
  jf.arrive_ns = r.dev->now_ns + 10 * kMs;
  ASSERT_TRUE(cv::imencode(".jpg", g, jf.data));
  r.dev->frames.push_back(jf);
  Frame f;
  ASSERT_EQ(r.cam->read(&f, 50), 0);
  ASSERT_EQ(f.gray.size(), g.size());
  EXPECT_NEAR(cv::mean(f.gray)[0], 120.0, 2.0);
}

}  // namespace
}  // namespace vcalib
