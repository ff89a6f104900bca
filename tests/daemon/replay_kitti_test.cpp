// Replay of KITTI drives (--kitti): the real odometry turn (gating) and a synthetic raw layout.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/config.h"
#include "daemon/replay.h"
#include "daemon/sim_drive.h"
#include "replay_result.h"
#include "test_paths.h"
#include "vcalib/drivers/recorded/timestamps.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {
namespace {

using test::readJson;
using test::resultRotation;

int64_t counter(const nlohmann::json& r, const char* reason) {
  const auto& g = r["gate_rejections"];
  return g.contains(reason) ? g[reason].get<int64_t>() : 0;
}

// The result's pair identity: frames - 1 pairs, each either used or rejected for one reason.
void expectOneVerdictPerPair(const nlohmann::json& r) {
  int64_t rejected = 0;
  for (const auto& [reason, n] : r["gate_rejections"].items()) rejected += n.get<int64_t>();
  EXPECT_EQ(r["frame_pairs"].get<int64_t>(), r["frames"].get<int64_t>() - 1);
  EXPECT_EQ(r["frame_pairs_used"].get<int64_t>() + rejected, r["frame_pairs"].get<int64_t>());
  // The curve-observed pairs are among the lateral-acceleration rejections.
  EXPECT_LE(r["curve_pairs_observed"].get<int64_t>(), counter(r, "lateral_accel_too_high"));
}

// A camera pose of KITTI poses.txt: rotation (camera axes in the world) and position.
struct Pose {
  double R[3][3];
  double p[3];
};

std::vector<Pose> readPoses(const std::string& path) {
  std::vector<Pose> poses;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double v[12];
    int n = 0;
    while (n < 12 && s >> v[n]) ++n;
    if (n != 12) continue;
    Pose pose;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) pose.R[r][c] = v[4 * r + c];
      pose.p[r] = v[4 * r + 3];
    }
    poses.push_back(pose);
  }
  return poses;
}

// Heading change between two KITTI camera poses, rad: rotation about the camera's y axis (down),
// from the relative rotation Ra^T Rb as atan2 of its (0,2) and (2,2) elements.
double headingChangeRad(const Pose& a, const Pose& b) {
  double rel[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      rel[r][c] = 0;
      for (int k = 0; k < 3; ++k) rel[r][c] += a.R[k][r] * b.R[k][c];
    }
  return std::atan2(rel[0][2], rel[2][2]);
}

// GIVEN the real KITTI odometry excerpt (51 frames at 10 Hz, no times.txt, unlabelled calib.txt,
//   the car turning ~98 deg)
// WHEN it is replayed with --kitti and the straight-driving gate of the demo configuration
// THEN every pair whose interval the pose-derived motion covers is rejected as turning, as the
//   heading changes computed here from poses.txt predict, and none is fed to the estimator
TEST(ReplayKitti, OdometryTurnIsGatedAsTurning) {
  VCALIB_REQUIRE_SHARED_DATA();
  const std::string kitti = test::sharedDataDir() + "/kitti_odometry_turn";
  const std::string dir = test::scratchDir();
  // min speed 5 m/s, max yaw rate 0.6 deg/s = 0.01047 rad/s.
  std::ofstream(dir + "/kitti.yaml") << R"(
camera: {name: kitti, source: "sim:front", fps: 10}
mounting: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0, height_m: 1.65}
vehicle: {source: none}
gating: {min_speed_m_s: 5.0, max_yaw_rate_deg_s: 0.6}
output: {lcm_url: "memq://", publish_rate_hz: 4}
)";
  const double max_yaw_rate_rad_s = 0.6 * M_PI / 180.0;

  // Independent truth from poses.txt: per-interval heading rate and speed at 10 Hz.
  const std::vector<Pose> poses = readPoses(kitti + "/poses.txt");
  ASSERT_EQ(poses.size(), 51u);
  std::vector<double> yaw_rate, speed;
  double total_rad = 0;
  for (size_t i = 1; i < poses.size(); ++i) {
    const double d = headingChangeRad(poses[i - 1], poses[i]);
    total_rad += d;
    yaw_rate.push_back(d / 0.1);
    double dist2 = 0;
    for (int k = 0; k < 3; ++k) dist2 += std::pow(poses[i].p[k] - poses[i - 1].p[k], 2);
    speed.push_back(std::sqrt(dist2) / 0.1);
  }
  EXPECT_NEAR(std::abs(total_rad) * 180.0 / M_PI, 98.0, 2.0);
  // Pair k spans interval k; the reader's samples sit at interval midpoints, so pair k's mean
  // yaw rate mixes intervals k-1, k, k+1. Pair 0 starts 50 ms before the first sample, whose
  // value is held back over that (as the newest is held up to 100 ms past it).
  int64_t expected_turning = 0;
  for (size_t k = 0; k < yaw_rate.size(); ++k) {
    bool turning = true;
    for (size_t j = k == 0 ? 0 : k - 1; j <= std::min(k + 1, yaw_rate.size() - 1); ++j)
      turning = turning && std::abs(yaw_rate[j]) > max_yaw_rate_rad_s && speed[j] >= 5.0;
    expected_turning += turning;
  }
  EXPECT_GE(expected_turning, 45);  // "nearly all pairs": the data is what the README says

  ReplayOptions o;
  o.config = dir + "/kitti.yaml";
  o.kitti = kitti;
  o.output = dir + "/result.json";
  o.progress = false;
  std::string why;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  const nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["frames"].get<int64_t>(), 51);
  EXPECT_EQ(r["frame_pairs"].get<int64_t>(), 50);
  EXPECT_EQ(r["frame_pairs_used"].get<int64_t>(), 0);
  EXPECT_EQ(r["measurements"].get<int64_t>(), 0);
  EXPECT_GE(counter(r, "yaw_rate_too_high"), expected_turning);
  EXPECT_EQ(counter(r, "vehicle_data_stale"), 0);
  expectOneVerdictPerPair(r);
  EXPECT_EQ(r["status"].get<std::string>(), "uncalibrated");
  // No times.txt: 10 Hz, frame 50 at 5.0 s on the recording's clock.
  ASSERT_FALSE(r["timeline"].empty());
  EXPECT_NEAR(r["timeline"].back()["t"].get<double>(), 5.0, 1e-6);
}

// GIVEN the real KITTI raw drives 0013 and 0001, whose camera and OXTS timestamps (read here)
//   are within 5 ms of each other frame by frame, OXTS never more than 200 ms apart
// WHEN each is replayed with --kitti
// THEN no pair is rejected as vehicle_data_stale (each frame waits for the OXTS sample just after
//   it) and every pair has exactly one verdict
TEST(ReplayKitti, RawDrivesHaveNoStaleVehicleData) {
  VCALIB_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/kitti.yaml") << R"(
camera: {name: kitti, source: "sim:front", fps: 10}
mounting: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0, height_m: 1.65}
vehicle: {source: none}
output: {lcm_url: "memq://", publish_rate_hz: 4}
)";
  for (const char* drive : {"2011_09_26_drive_0013_sync", "2011_09_26_drive_0001_sync"}) {
    SCOPED_TRACE(drive);
    const std::string kitti = test::sharedDataDir() + "/kitti_raw/2011_09_26/" + drive;
    std::vector<int64_t> image_t, oxts_t;
    std::string why;
    ASSERT_TRUE(recorded::readTimestampFile(kitti + "/image_00/timestamps.txt", &image_t, &why));
    ASSERT_TRUE(recorded::readTimestampFile(kitti + "/oxts/timestamps.txt", &oxts_t, &why));
    ASSERT_EQ(image_t.size(), oxts_t.size());
    for (size_t i = 0; i < image_t.size(); ++i) {
      ASSERT_LE(std::abs(image_t[i] - oxts_t[i]), 5'000'000) << i;  // the premise
      if (i > 0) {
        ASSERT_LT(oxts_t[i] - oxts_t[i - 1], 200'000'000) << i;
      }
    }

    ReplayOptions o;
    o.config = dir + "/kitti.yaml";
    o.kitti = kitti;
    o.output = dir + "/result.json";
    o.progress = false;
    ASSERT_EQ(runReplay(o, &why), 0) << why;
    const nlohmann::json r = readJson(o.output);
    EXPECT_EQ(r["frames"].get<int64_t>(), static_cast<int64_t>(image_t.size()));
    EXPECT_EQ(counter(r, "vehicle_data_stale"), 0) << r["gate_rejections"].dump();
    expectOneVerdictPerPair(r);
  }
}

// GIVEN KITTI raw drive 0013 (144 frames, its own calib file and oxts) and a configuration of
//   only the camera name and the nominal mounting (no camera.source, no intrinsics)
// WHEN it is replayed with --kitti
// THEN the replay succeeds with the drive's camera and motion: every frame is read, and the road
//   ROI derived for KITTI's narrow camera (road from ~6 m) finds road: at most a quarter of the
//   pairs given to the estimator fail in the road stage (the fixed 1-8 m ROI failed 8 of 22)
TEST(ReplayKitti, MinimalConfigurationReplaysARawDrive) {
  VCALIB_REQUIRE_SHARED_DATA();
  const std::string kitti =
      test::sharedDataDir() + "/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync";
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/cam.yaml") << "camera: {name: front}\n"
                                   << "mounting: {yaw_deg: 2, pitch_deg: 2, roll_deg: 2, "
                                      "height_m: 1.815}\n";
  ReplayOptions o;
  o.config = dir + "/cam.yaml";
  o.kitti = kitti;
  o.output = dir + "/result.json";
  o.progress = false;
  std::string why;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  const nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["frames"].get<int64_t>(), 144);
  const int64_t used = r["frame_pairs_used"].get<int64_t>();
  EXPECT_GE(used, 10);
  const nlohmann::json& rejections = r.at("estimator_rejections");
  int64_t road_failures = 0;
  for (const char* reason : {"no_road_in_view", "too_few_road_features", "too_few_road_inliers"})
    road_failures += rejections.contains(reason) ? rejections.at(reason).get<int64_t>() : 0;
  EXPECT_LE(4 * road_failures, used) << rejections.dump();
  EXPECT_GT(r["measurements"].get<int64_t>(), 0);
  // Without a recording the same configuration names the missing key.
  o.kitti.clear();
  EXPECT_EQ(runReplay(o, &why), kExitConfig);
  EXPECT_NE(why.find("camera.source: required"), std::string::npos) << why;
}

TEST(ReplayKitti, NotAKittiFolderIsAnInputError) {
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/c.yaml")
      << "camera: {name: t, source: \"sim:front\"}\n"
      << "mounting: {yaw_deg: 0, pitch_deg: 0, roll_deg: 0, height_m: 1.5}\n";
  std::filesystem::create_directories(dir + "/frames");
  ReplayOptions o;
  o.config = dir + "/c.yaml";
  o.kitti = dir + "/frames";
  o.output = dir + "/r.json";
  o.progress = false;
  std::string why;
  EXPECT_EQ(runReplay(o, &why), 66);
  EXPECT_NE(why.find(dir + "/frames: not a KITTI drive"), std::string::npos) << why;
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

// A 4 s simulated drive written in the KITTI raw layout under root (see below); returns the drive
// folder. The simulator (for its truth) is constructed from root/cam.yaml.
const char kSyntheticConfig[] = R"(
camera: {name: t, source: "sim:front", width: 320, height: 240, fps: 30, sim: {duration_s: 4}}
mounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, height_m: 1.3}
vehicle: {source: none}
output: {lcm_url: "memq://", publish_rate_hz: 4}
)";

std::string writeSyntheticRawDrive(const std::string& root, const SimDrive& drive) {
  const CameraModel& cam = drive.camera();
  const std::string date = root + "/2011_09_26";
  const std::string dir = date + "/2011_09_26_drive_0001_sync";
  std::filesystem::create_directories(dir + "/image_00/data");
  std::filesystem::create_directories(dir + "/oxts/data");
  std::ofstream ts(dir + "/image_00/timestamps.txt"), ots(dir + "/oxts/timestamps.txt");
  for (int64_t i = 0; i < drive.frameCount(); ++i) {
    const Frame f = drive.render(i);
    char name[64];
    std::snprintf(name, sizeof name, "/image_00/data/%010lld.png", static_cast<long long>(i));
    EXPECT_TRUE(cv::imwrite(dir + name, f.gray));
    const double t_s = 25.0 + static_cast<double>(f.t_ns) * 1e-9;  // 13:02:25 + frame time
    const std::string stamp = "2011-09-26 13:02:" + fmt("%012.9f", t_s) + "\n";
    ts << stamp;
    ots << stamp;
    const sim::FrameTruth t = drive.simulator().truth(i);
    std::string line;
    for (int k = 0; k < 30; ++k) {
      const double v = k == 8 ? t.speed_m_s : k == 22 ? t.yaw_rate_rad_s : 0.5 * k;
      line += (k ? " " : "") + fmt("%.9f", v);
    }
    std::snprintf(name, sizeof name, "/oxts/data/%010lld.txt", static_cast<long long>(i));
    std::ofstream(dir + name) << line << "\n";
  }
  std::ofstream c(date + "/calib_cam_to_cam.txt");
  c << "calib_time: 09-Jan-2012 13:57:47\n";
  c << "S_00: " << cam.width << " " << cam.height << "\n";
  c << "K_00: " << fmt("%.9e", cam.fx) << " 0 " << fmt("%.9e", cam.cx) << " 0 "
    << fmt("%.9e", cam.fy) << " " << fmt("%.9e", cam.cy) << " 0 0 1\n";
  c << "D_00: " << fmt("%.9e", cam.k1) << " " << fmt("%.9e", cam.k2) << " " << fmt("%.9e", cam.p1)
    << " " << fmt("%.9e", cam.p2) << " " << fmt("%.9e", cam.k3) << "\n";
  c << "S_rect_00: 1.000000e+01 1.000000e+01\n";  // another size: must not be chosen
  c << "P_rect_00: 1 0 5 0 0 1 5 0 0 0 1 0\n";
  return dir;
}

// GIVEN a 4 s simulated drive written in the KITTI raw layout (image_00/data PNGs with
//   timestamps.txt in KITTI date-time, oxts/data with vf and wu from the simulator's true motion,
//   calib_cam_to_cam.txt in the date folder with the simulator's intrinsics as K_00/D_00)
// WHEN it is replayed with --kitti and a configuration without intrinsics or vehicle data
// THEN intrinsics and motion come from the drive and the result matches the simulator's truth
TEST(ReplayKitti, SyntheticRawDriveMatchesTruth) {
  const std::string root = test::scratchDir();
  std::ofstream(root + "/cam.yaml") << kSyntheticConfig;
  DaemonConfig config;
  std::string why;
  ASSERT_TRUE(loadConfigFile(root + "/cam.yaml", &config, &why)) << why;
  SimDrive drive(config.camera);
  const std::string dir = writeSyntheticRawDrive(root, drive);

  ReplayOptions o;
  o.config = root + "/cam.yaml";
  o.kitti = dir;
  o.output = root + "/result.json";
  o.progress = false;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  const nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["frames"].get<int64_t>(), drive.frameCount());
  EXPECT_GT(r["frame_pairs_used"].get<int64_t>(), drive.frameCount() / 2);
  const Eigen::Matrix3d R = resultRotation(r);
  const sim::FrameTruth truth = drive.simulator().truth(drive.frameCount() - 1);
  EXPECT_LT(rotationAngleDeg(R, truth.R_VtoC), 0.3);  // nominal was ~1.9 deg off
  // Height needs speed: it can only come from the oxts vf written above.
  ASSERT_TRUE(r["height_m"].is_number());
  EXPECT_NEAR(r["height_m"].get<double>(), truth.height_m, 0.03 * truth.height_m);
  // Recording clock: KITTI date-time (UTC) of the last frame.
  const double t_last =
      1317042145.0 + static_cast<double>(drive.render(drive.frameCount() - 1).t_ns) * 1e-9;
  EXPECT_NEAR(r["timeline"].back()["t"].get<double>(), t_last, 1e-5);
}

// GIVEN the synthetic KITTI raw drive (120 frames, 120 timestamps) with image 40 removed (a
//   dropped frame, as real recordings have) and image 80 truncated, and the minimal configuration
// WHEN it is replayed with --kitti
// THEN it completes: the two are dropped frames (frames_dropped 2, 118 frames), the two pairs
//   across them are frames_not_consecutive, and the calibration still matches the truth; with
//   --strict it stops at image 40 (exit 74) with the result so far marked incomplete
TEST(ReplayKitti, MissingAndTruncatedImagesOfARawDriveAreDroppedFrames) {
  const std::string root = test::scratchDir();
  std::ofstream(root + "/cam.yaml") << kSyntheticConfig;
  DaemonConfig config;
  std::string why;
  ASSERT_TRUE(loadConfigFile(root + "/cam.yaml", &config, &why)) << why;
  SimDrive drive(config.camera);
  const std::string dir = writeSyntheticRawDrive(root, drive);
  std::filesystem::remove(dir + "/image_00/data/0000000040.png");
  const std::string truncated = dir + "/image_00/data/0000000080.png";
  std::filesystem::resize_file(truncated, std::filesystem::file_size(truncated) / 2);
  std::ofstream(root + "/minimal.yaml")
      << "camera: {name: front}\nmounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, "
         "height_m: 1.3}\n";

  ReplayOptions o;
  o.config = root + "/minimal.yaml";
  o.kitti = dir;
  o.output = root + "/result.json";
  o.progress = false;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["frames"].get<int64_t>(), drive.frameCount() - 2);
  EXPECT_EQ(r["frames_dropped"].get<int64_t>(), 2);
  EXPECT_EQ(r["complete"], true);
  EXPECT_EQ(counter(r, "frames_not_consecutive"), 2) << r["gate_rejections"].dump();
  const sim::FrameTruth truth = drive.simulator().truth(drive.frameCount() - 1);
  EXPECT_LT(rotationAngleDeg(resultRotation(r), truth.R_VtoC), 0.3);

  o.strict = true;
  EXPECT_EQ(runReplay(o, &why), 74);
  EXPECT_NE(why.find("0000000040.png: missing"), std::string::npos) << why;
  r = readJson(o.output);
  EXPECT_EQ(r["complete"], false);
  EXPECT_EQ(r["frames"].get<int64_t>(), 40);
  EXPECT_NE(r["stopped_reason"].get<std::string>().find("0000000040.png"), std::string::npos);
}

// GIVEN the real KITTI raw drive 0001 and odometry excerpt, and the minimal configuration the
//   README gives (camera name and nominal mounting only)
// WHEN each is replayed with --kitti
// THEN each replays with the recording's camera and motion (no configuration error), every frame
//   read and none dropped
TEST(ReplayKitti, MinimalConfigurationReplaysEveryRealDrive) {
  VCALIB_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/cam.yaml") << "camera: {name: front}\nmounting: {yaw_deg: 0, pitch_deg: 1, "
                                      "roll_deg: 0, height_m: 1.65}\n";
  const std::string data = test::sharedDataDir();
  const std::pair<std::string, int64_t> drives[] = {
      {data + "/kitti_raw/2011_09_26/2011_09_26_drive_0001_sync", 108},
      {data + "/kitti_odometry_turn", 51}};
  for (const auto& [kitti, frames] : drives) {
    SCOPED_TRACE(kitti);
    ReplayOptions o;
    o.config = dir + "/cam.yaml";
    o.kitti = kitti;
    o.output = dir + "/result.json";
    o.progress = false;
    std::string why;
    ASSERT_EQ(runReplay(o, &why), 0) << why;
    const nlohmann::json r = readJson(o.output);
    EXPECT_EQ(r["frames"].get<int64_t>(), frames);
    EXPECT_EQ(r["frames_dropped"].get<int64_t>(), 0);
    EXPECT_EQ(r["complete"], true);
    expectOneVerdictPerPair(r);
  }
}

}  // namespace
}  // namespace vcalib
