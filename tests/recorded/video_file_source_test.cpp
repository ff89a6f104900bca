// Tests of VideoFileSource on the real highway video and on videos written here.
#include "vcalib/drivers/recorded/video_file_source.h"

#include <cerrno>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "test_paths.h"

namespace vcalib::recorded {
namespace {

std::string highwayVideo() {
  return test::sharedDataDir() + "/highway_video/solidWhiteRight.mp4";
}

TEST(VideoFileSource, HighwayVideoHas221GreyFramesAt25Fps) {
  VCALIB_REQUIRE_SHARED_DATA();
  VideoFileSource src(highwayVideo());
  ASSERT_EQ(src.open(), 0) << src.lastError();
  EXPECT_EQ(src.width(), 960);
  EXPECT_EQ(src.height(), 540);
  EXPECT_EQ(src.framePeriodNs(), 40000000);
  EXPECT_EQ(src.frameCount(), 221);
  Frame f;
  int64_t n = 0, first_t = 0, last_t = 0;
  while (src.read(&f, 0) == 0) {
    ASSERT_EQ(f.gray.type(), CV_8UC1);
    ASSERT_EQ(f.gray.cols, 960);
    ASSERT_EQ(f.gray.rows, 540);
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(n));
    if (n == 0) first_t = f.t_ns;
    // 25 fps: 40 ms per frame, to the ms resolution of the container time.
    EXPECT_NEAR(static_cast<double>(f.t_ns - first_t), n * 40e6, 1e6) << "frame " << n;
    last_t = f.t_ns;
    ++n;
  }
  EXPECT_EQ(src.lastError(), "");
  EXPECT_EQ(n, 221);
  EXPECT_EQ(src.state(), SourceState::kEndOfStream);
  EXPECT_NEAR(static_cast<double>(last_t - first_t), 220 * 40e6, 1e6);
}

TEST(VideoFileSource, FixedRateStartAndMaxOnHighwayVideo) {
  VCALIB_REQUIRE_SHARED_DATA();
  VideoFileOptions opt;
  opt.fixed_fps = 10;
  opt.start_index = 3;
  opt.max_frames = 5;
  VideoFileSource src(highwayVideo(), opt);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  EXPECT_EQ(src.frameCount(), 5);
  EXPECT_EQ(src.framePeriodNs(), 100000000);
  Frame f;
  for (int i = 3; i < 8; ++i) {
    ASSERT_EQ(src.read(&f, 0), 0) << src.lastError();
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
    EXPECT_EQ(f.t_ns, i * 100000000LL);
  }
  EXPECT_EQ(src.read(&f, 0), -ENODATA);
}

TEST(VideoFileSource, ErrorsNameTheFile) {
  const std::string dir = test::scratchDir();
  {
    VideoFileSource src(dir + "/none.mp4");
    EXPECT_EQ(src.open(), -ENOENT);
    EXPECT_EQ(src.lastError(), dir + "/none.mp4: no such file");
  }
  {
    std::ofstream(dir + "/junk.mp4") << "not a video at all";
    VideoFileSource src(dir + "/junk.mp4");
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + "/junk.mp4: not a video file OpenCV can decode");
    Frame f;
    EXPECT_EQ(src.read(&f, 0), -EBADF);
  }
  {
    VideoFileOptions opt;
    opt.max_frames = -1;
    VideoFileSource src(dir + "/junk.mp4", opt);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + "/junk.mp4: invalid options: max_frames must be >= 0");
  }
}

TEST(VideoFileSource, WrongSize) {
  VCALIB_REQUIRE_SHARED_DATA();

  VideoFileOptions opt;
  opt.expected_width = 1280;
  opt.expected_height = 720;
  VideoFileSource src(highwayVideo(), opt);
  EXPECT_EQ(src.open(), -EINVAL);
  EXPECT_EQ(src.lastError(), highwayVideo() + ": frames are 960x540, expected 1280x720");
}

TEST(VideoFileSource, ReadsAVideoWrittenByOpenCv) {
  const std::string path = test::scratchDir() + "/clip.avi";
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 8; ++i)
      w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 30, i * 30, i * 30)));
  }
  VideoFileSource src(path);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  Frame f;
  int n = 0;
  int64_t t0 = 0;
  while (src.read(&f, 0) == 0) {
    if (n == 0) t0 = f.t_ns;
    EXPECT_NEAR(f.gray.at<uint8_t>(24, 32), n * 30, 4) << n;
    EXPECT_NEAR(static_cast<double>(f.t_ns - t0), n * 50e6, 1e6);
    ++n;
  }
  EXPECT_EQ(src.lastError(), "");
  EXPECT_EQ(n, 8);
  VideoFileOptions opt;
  opt.start_index = 9;
  VideoFileSource late(path, opt);
  EXPECT_EQ(late.open(), -EINVAL);
  EXPECT_EQ(late.lastError(), path + ": start index 9 but the video ends after 8 frames");
}

}  // namespace
}  // namespace vcalib::recorded
