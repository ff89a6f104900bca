// Reading a drive written by the simulator's drive writer: frames, clock, intrinsics, motion.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "drivers/sim/drive_writer.h"
#include "drivers/sim/simulator.h"
#include "test_paths.h"
#include "vcalib/drivers/recorded/recorded_drive.h"

namespace vcalib::recorded {
namespace {

sim::Scenario smallScenario() {
  sim::Scenario s = sim::frontCameraScenario(160, 120);
  s.camera.k1 = -0.12;  // distortion must survive the round trip too
  s.camera.p2 = 0.001;
  s.supersampling = 1;
  s.fps = 20;
  s.motion = {sim::MotionSegment{0.5, 10.0, 11.0, 0.05}};
  return s;
}

TEST(SimDrive, WrittenDriveReadsBackExactly) {
  // GIVEN a short drive written to disk by the simulator's writer
  const sim::DriveSimulator simulator(smallScenario());
  const std::string dir = test::scratchDir();
  std::string why;
  ASSERT_TRUE(sim::writeDrive(simulator, dir, &why)) << why;

  // WHEN it is opened as a recorded drive
  RecordedDrive drive;
  ASSERT_TRUE(openRecordedDrive(dir, {}, &drive, &why)) << why;

  // THEN the frames are the simulator's, bit for bit, on the file clock (epoch offset)
  const int64_t epoch_ns = sim::kDriveEpochS * 1000000000;
  ASSERT_TRUE(drive.frames);
  ASSERT_EQ(drive.frames->frameCount(), simulator.frameCount());
  EXPECT_EQ(drive.frames->framePeriodNs(), 50000000);
  for (int64_t i = 0; i < simulator.frameCount(); ++i) {
    Frame f;
    ASSERT_EQ(drive.frames->read(&f, 0), 0) << i;
    const Frame expected = simulator.render(i);
    EXPECT_EQ(f.t_ns, expected.t_ns + epoch_ns) << i;
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
    ASSERT_EQ(f.gray.size(), expected.gray.size());
    EXPECT_EQ(cv::norm(f.gray, expected.gray, cv::NORM_INF), 0) << "frame " << i;
  }
  Frame f;
  EXPECT_EQ(drive.frames->read(&f, 0), -ENODATA);

  // AND the intrinsics are the scenario's
  ASSERT_TRUE(drive.camera);
  const CameraModel& c = simulator.scenario().camera;
  EXPECT_EQ(drive.camera->width, c.width);
  EXPECT_EQ(drive.camera->height, c.height);
  for (auto m :
       {&CameraModel::fx, &CameraModel::fy, &CameraModel::cx, &CameraModel::cy, &CameraModel::k1,
        &CameraModel::k2, &CameraModel::p1, &CameraModel::p2, &CameraModel::k3})
    EXPECT_NEAR((*drive.camera).*m, c.*m, 1e-12 * (1 + std::abs(c.*m)));

  // AND the motion samples are the simulator's sensor samples on the same clock
  const auto samples =
      simulator.vehicleSamples(0, static_cast<int64_t>(simulator.durationS() * 1e9) + 1);
  ASSERT_EQ(drive.vehicle.size(), samples.size());
  ASSERT_FALSE(samples.empty());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(drive.vehicle[i].t_ns, samples[i].t_ns + epoch_ns) << i;
    EXPECT_NEAR(drive.vehicle[i].speed_m_s, samples[i].speed_m_s, 1e-6) << i;
    EXPECT_NEAR(drive.vehicle[i].yaw_rate_rad_s, samples[i].yaw_rate_rad_s, 1e-9) << i;
  }
  // AND the truth is the simulator's, per frame
  ASSERT_EQ(static_cast<int64_t>(drive.mount_truth.size()), simulator.frameCount());
  for (int64_t i = 0; i < simulator.frameCount(); ++i) {
    const sim::FrameTruth t = simulator.truth(i);
    const MountingTruthSample& r = drive.mount_truth[static_cast<size_t>(i)];
    EXPECT_EQ(r.t_ns, t.t_ns + epoch_ns);
    EXPECT_NEAR(r.mount.pitch_deg, t.mount.pitch_deg, 1e-9);
    EXPECT_NEAR(r.mount.yaw_deg, t.mount.yaw_deg, 1e-9);
    EXPECT_NEAR(r.height_m, t.height_m, 1e-6);
    EXPECT_NEAR(r.speed_m_s, t.speed_m_s, 1e-9);
  }
  EXPECT_EQ(drive.can_log_path, dir + "/can.log");
  EXPECT_EQ(drive.dbc_path, dir + "/vehicle.dbc");
}

}  // namespace
}  // namespace vcalib::recorded
