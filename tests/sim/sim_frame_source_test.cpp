// Tests of SimFrameSource: frames in order, end of stream, real-time pacing.
#include "drivers/sim/sim_frame_source.h"

#include <cerrno>
#include <chrono>

#include <gtest/gtest.h>

namespace vcalib::sim {
namespace {

std::shared_ptr<const DriveSimulator> tinyDrive(double fps) {
  Scenario s = frontCameraScenario(64, 48);
  s.fps = fps;
  s.motion = {MotionSegment{3.0 / fps, 10.0, 10.0, 0.0}};
  return std::make_shared<const DriveSimulator>(s);
}

TEST(SimFrameSource, ServesTheSimulatorsFramesThenEndOfStream) {
  auto sim = tinyDrive(30.0);
  SimFrameSource src(sim);
  Frame f;
  EXPECT_EQ(src.read(&f, 0), -EBADF);
  ASSERT_EQ(src.open(), 0);
  EXPECT_EQ(src.state(), SourceState::kStreaming);
  EXPECT_EQ(src.frameCount(), 3);
  EXPECT_EQ(src.framePeriodNs(), 33'333'333);
  for (int64_t i = 0; i < 3; ++i) {
    ASSERT_EQ(src.read(&f, 0), 0);
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
    EXPECT_EQ(f.t_ns, sim->render(i).t_ns);
    EXPECT_EQ(cv::norm(f.gray, sim->render(i).gray, cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(src.read(&f, 0), -ENODATA);
  EXPECT_EQ(src.state(), SourceState::kEndOfStream);
  EXPECT_EQ(src.stats().frames, 3);
  src.close();
  EXPECT_EQ(src.state(), SourceState::kClosed);
}

TEST(SimFrameSource, RealtimePacingWaitsForTheFrameTime) {
  SimFrameSource src(tinyDrive(20.0), true);  // frame 1 is due 50 ms after open()
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(src.open(), 0);
  Frame f;
  ASSERT_EQ(src.read(&f, 0), 0);        // frame 0 is due at once
  EXPECT_EQ(src.read(&f, 0), -EAGAIN);  // frame 1 not yet
  ASSERT_EQ(src.read(&f, 1000), 0);
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(50));
}

TEST(SimFrameSource, InvalidScenarioFailsToOpen) {
  Scenario s = frontCameraScenario(64, 48);
  s.fps = 0;
  SimFrameSource src(std::make_shared<const DriveSimulator>(s));
  EXPECT_EQ(src.open(), -EINVAL);
}

}  // namespace
}  // namespace vcalib::sim
