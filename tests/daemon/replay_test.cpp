// Replay on a simulator drive written to disk: result vs the truth, and determinism.
#include "daemon/replay.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/config.h"
#include "daemon/sim_drive.h"
#include "replay_result.h"
#include "test_paths.h"
#include "vcalib/drivers/recorded/intrinsics.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/extrinsics_t.hpp"
#include "vcalib/extrinsics_v2_t.hpp"

namespace vcalib {
namespace {

const char kConfig[] = R"(
camera: {name: t, source: "sim:front", width: 320, height: 240, fps: 30, sim: {duration_s: 4}}
mounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, height_m: 1.3}
vehicle: {source: none}
output: {lcm_url: "memq://", publish_rate_hz: 4}
)";

using test::readJson;
using test::resultRotation;

// The extrinsics_t, extrinsics_v2_t and extrinsics_v3_t messages of an LCM log, each from its
// own channel.
struct ExtrinsicsLog {
  std::vector<extrinsics_t> v1;
  std::vector<extrinsics_v2_t> v2;
  std::vector<extrinsics_v3_t> v3;
};
void readExtrinsicsLog(const std::string& path, const LcmChannels& channels, ExtrinsicsLog* out) {
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good()) << path;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == channels.extrinsics) {
      ASSERT_EQ(out->v1.emplace_back().decode(ev->data, 0, ev->datalen), ev->datalen);
    } else if (ev->channel == channels.extrinsics_v2) {
      ASSERT_EQ(out->v2.emplace_back().decode(ev->data, 0, ev->datalen), ev->datalen);
    } else if (ev->channel == channels.extrinsics_v3) {
      ASSERT_EQ(out->v3.emplace_back().decode(ev->data, 0, ev->datalen), ev->datalen);
    }
  }
}

// A configuration without camera.source and intrinsics, otherwise kConfig's.
const char kMinimalConfig[] = R"(
camera: {name: t}
mounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, height_m: 1.3}
vehicle: {source: none}
output: {lcm_url: "memq://", publish_rate_hz: 4}
)";

// GIVEN a 4 s simulated drive written to disk as PNG frames, a motion CSV and the scenario's
//   intrinsics file
// WHEN it is replayed twice: with the sim: configuration (the scenario's camera), and with a
//   configuration without camera.source and intrinsics plus --intrinsics
// THEN the result matches the simulator's truth and both results are identical (except timing)
TEST(Replay, SimDriveOnDiskMatchesTruthAndIsDeterministic) {
  const std::string dir = test::scratchDir();
  const std::string config_path = dir + "/cam.yaml";
  std::ofstream(config_path) << kConfig;
  DaemonConfig config;
  std::string why;
  ASSERT_TRUE(loadConfigFile(config_path, &config, &why)) << why;
  SimDrive drive(config.camera);
  std::filesystem::create_directories(dir + "/frames");
  for (int64_t i = 0; i < drive.frameCount(); ++i) {
    char name[40];  // "/frames/" + up to 20 digits of an int64 + ".png" + NUL
    std::snprintf(name, sizeof name, "/frames/%06lld.png", static_cast<long long>(i));
    ASSERT_TRUE(cv::imwrite(dir + name, drive.render(i).gray));
  }
  {
    std::ofstream csv(dir + "/motion.csv");
    csv << "t_ns,speed_m_s,yaw_rate_rad_s\n";
    for (const VehicleSample& s : drive.simulator().vehicleSamples(-1'000'000'000, 5'000'000'000))
      csv << s.t_ns << "," << s.speed_m_s << "," << s.yaw_rate_rad_s << "\n";
  }
  std::ofstream(dir + "/minimal.yaml") << kMinimalConfig;
  ASSERT_TRUE(recorded::saveIntrinsicsOpenCv(dir + "/intrinsics.yaml", drive.camera(), &why))
      << why;
  nlohmann::json results[2];
  for (int run = 0; run < 2; ++run) {
    ReplayOptions o;
    o.config = run == 0 ? config_path : dir + "/minimal.yaml";
    if (run == 1) o.intrinsics = dir + "/intrinsics.yaml";
    o.frames_dir = dir + "/frames";
    o.motion_csv = dir + "/motion.csv";
    o.output = dir + "/result" + std::to_string(run) + ".json";
    o.lcm_log = dir + "/run" + std::to_string(run) + ".lcm";
    o.progress = false;
    ASSERT_EQ(runReplay(o, &why), 0) << why;
    results[run] = readJson(o.output);
    EXPECT_GT(std::filesystem::file_size(o.lcm_log), 0u);
  }
  const nlohmann::json& r = results[0];
  EXPECT_EQ(r["frames"].get<int64_t>(), drive.frameCount());
  EXPECT_GT(r["frame_pairs_used"].get<int64_t>(), drive.frameCount() / 2);
  EXPECT_GT(r["measurements"].get<int64_t>(), 20);
  const Eigen::Matrix3d R = resultRotation(r);
  const sim::FrameTruth truth = drive.simulator().truth(drive.frameCount() - 1);
  EXPECT_LT(rotationAngleDeg(R, truth.R_VtoC), 0.3);  // nominal was ~1.9 deg off
  ASSERT_TRUE(r["height_m"].is_number());
  EXPECT_NEAR(r["height_m"].get<double>(), truth.height_m, 0.03 * truth.height_m);
  EXPECT_FALSE(r["timeline"].empty());
  EXPECT_TRUE(r["timeline"][0].contains("t"));
  EXPECT_TRUE(r["timeline"][0].contains("lever_arm_status"));
  EXPECT_TRUE(r["timeline"][0].contains("pair_rate_deg_s"));
  EXPECT_TRUE(r.contains("lever_arm_x_m"));
  EXPECT_TRUE(r.contains("time_offset_ms"));
  // The LCM log has both extrinsics types, one v2 message with each v1 message, same values.
  ExtrinsicsLog lcm_log;
  readExtrinsicsLog(dir + "/run0.lcm", config.output.channels, &lcm_log);
  const std::vector<extrinsics_t>& v1 = lcm_log.v1;
  ASSERT_FALSE(v1.empty());
  ASSERT_EQ(v1.size(), lcm_log.v2.size());
  ASSERT_EQ(v1.size(), lcm_log.v3.size());
  for (size_t i = 0; i < v1.size(); ++i) {
    EXPECT_EQ(lcm_log.v2[i].utime, v1[i].utime);
    EXPECT_EQ(lcm_log.v2[i].status, v1[i].status);
    EXPECT_EQ(lcm_log.v2[i].yaw_deg, v1[i].yaw_deg);
    EXPECT_EQ(lcm_log.v3[i].utime, v1[i].utime);
    EXPECT_EQ(lcm_log.v3[i].yaw_deg, v1[i].yaw_deg);
    EXPECT_EQ(lcm_log.v3[i].filter, "paper003");
    EXPECT_FALSE(lcm_log.v3[i].std_valid);  // the paper003 filter has no uncertainty
  }
  // Determinism: everything but the wall-clock timing is identical.
  nlohmann::json a = results[0], b = results[1];
  a.erase("timing");
  b.erase("timing");
  EXPECT_EQ(a.dump(), b.dump());
}

// GIVEN a 4 s simulated drive (30 fps) whose motion CSV ends at 2 s (the vehicle data stops)
// WHEN it is replayed
// THEN the replay ends, and every pair has exactly one verdict: those ending more than the
//   extrapolation limit (100 ms) after the last sample, and only those, are vehicle_data_stale
TEST(Replay, VehicleDataThatStopsHalfwayLeavesNoPairUnjudged) {
  const std::string dir = test::scratchDir();
  const std::string config_path = dir + "/cam.yaml";
  std::ofstream(config_path) << kConfig;
  DaemonConfig config;
  std::string why;
  ASSERT_TRUE(loadConfigFile(config_path, &config, &why)) << why;
  SimDrive drive(config.camera);
  int64_t last_sample_ns = 0;
  {
    std::ofstream csv(dir + "/motion.csv");
    csv << "t_ns,speed_m_s,yaw_rate_rad_s\n";
    for (const VehicleSample& s : drive.simulator().vehicleSamples(0, 2'000'000'001)) {
      csv << s.t_ns << "," << s.speed_m_s << "," << s.yaw_rate_rad_s << "\n";
      last_sample_ns = s.t_ns;
    }
  }
  ASSERT_EQ(last_sample_ns, 2'000'000'000);
  const int64_t extrapolation_ns = VehicleBufferOptions{}.max_extrapolation_ns;
  int64_t expected_stale = 0;
  for (int64_t i = 1; i < drive.frameCount(); ++i)
    expected_stale += drive.render(i).t_ns > last_sample_ns + extrapolation_ns;
  ASSERT_GT(expected_stale, drive.frameCount() / 3);

  ReplayOptions o;
  o.config = config_path;  // camera sim: renders the frames; the CSV replaces its vehicle data
  o.motion_csv = dir + "/motion.csv";
  o.output = dir + "/result.json";
  o.progress = false;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  const nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["frames"].get<int64_t>(), drive.frameCount());
  EXPECT_EQ(r["frame_pairs"].get<int64_t>(), drive.frameCount() - 1);
  int64_t rejected = 0;
  for (const auto& [reason, n] : r["gate_rejections"].items()) rejected += n.get<int64_t>();
  EXPECT_EQ(r["frame_pairs_used"].get<int64_t>() + rejected, drive.frameCount() - 1);
  ASSERT_TRUE(r["gate_rejections"].contains("vehicle_data_stale"));
  EXPECT_EQ(r["gate_rejections"]["vehicle_data_stale"].get<int64_t>(), expected_stale);
  EXPECT_GT(r["frame_pairs_used"].get<int64_t>(), 0);
}

// GIVEN a 4 s simulated drive without vehicle data replayed with the IEKF filter and an LCM log
// WHEN the log is read THEN every extrinsics_v3_t names the filter, the final one carries the
//   result JSON's 1-sigmas and covariance (the published uncertainty is the filter's own), and
//   without a height none of the height's
TEST(Replay, IekfPublishesItsUncertaintyInExtrinsicsV3) {
  const std::string dir = test::scratchDir();
  const std::string config_path = dir + "/cam.yaml";
  std::ofstream(config_path) << kConfig << "estimator: {filter: iekf}\n";
  DaemonConfig config;
  std::string why;
  ASSERT_TRUE(loadConfigFile(config_path, &config, &why)) << why;
  ReplayOptions o;
  o.config = config_path;
  o.output = dir + "/result.json";
  o.lcm_log = dir + "/run.lcm";
  o.progress = false;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  const nlohmann::json r = readJson(o.output);
  ExtrinsicsLog lcm_log;
  readExtrinsicsLog(o.lcm_log, config.output.channels, &lcm_log);
  ASSERT_FALSE(lcm_log.v3.empty());
  EXPECT_EQ(lcm_log.v3.size(), lcm_log.v1.size());
  for (const extrinsics_v3_t& m : lcm_log.v3) EXPECT_EQ(m.filter, "iekf");
  const extrinsics_v3_t& last = lcm_log.v3.back();
  ASSERT_TRUE(last.std_valid);
  ASSERT_TRUE(r["std_deg"].is_array());
  for (int i = 0; i < 3; ++i) {
    const double sigma = r["std_deg"][i].get<double>();
    EXPECT_GT(sigma, 0.0);
    EXPECT_LT(sigma, 0.5);  // 4 s of a simulated drive: well below the 2 deg start
    EXPECT_NEAR(last.std_deg[i], sigma, 1e-9);
    EXPECT_NEAR(last.covariance[5 * i], sigma * sigma, 1e-12);
  }
  // No vehicle data (vehicle.source none): no height, so no height uncertainty either.
  ASSERT_FALSE(last.height_valid);
  EXPECT_TRUE(std::isnan(last.height_std_m));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isnan(last.covariance[4 * i + 3]));
}

// GIVEN a configuration with an unknown camera scheme, and one without camera.source and
//   intrinsics for --frames
// WHEN replayed THEN exit code 78 naming camera.source, then intrinsics
TEST(Replay, ConfigurationErrorIsExitCode78) {
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/bad.yaml") << "camera: {name: t, source: \"usb:0\"}\n";
  ReplayOptions o;
  o.config = dir + "/bad.yaml";
  o.output = dir + "/r.json";
  std::string why;
  EXPECT_EQ(runReplay(o, &why), kExitConfig);
  EXPECT_NE(why.find("camera.source"), std::string::npos) << why;
  // Frames without camera.source and without intrinsics: the key is named.
  std::ofstream(dir + "/minimal.yaml") << kMinimalConfig;
  o.config = dir + "/minimal.yaml";
  o.frames_dir = dir;
  EXPECT_EQ(runReplay(o, &why), kExitConfig);
  EXPECT_NE(why.find("intrinsics: required"), std::string::npos) << why;
}

// A 4 s simulated drive (120 frames, 30 fps) written as the simulator's drive layout: DIR/frames/
// %06d.png (no timestamps: the configuration's 30 fps), DIR/motion.csv, DIR/intrinsics.yaml.
struct DiskDrive {
  std::string dir;
  int64_t frames = 0;
};
DiskDrive writeDiskDrive() {
  DiskDrive d;
  d.dir = test::scratchDir();
  std::ofstream(d.dir + "/cam.yaml") << kConfig;
  DaemonConfig config;
  std::string why;
  EXPECT_TRUE(loadConfigFile(d.dir + "/cam.yaml", &config, &why)) << why;
  SimDrive drive(config.camera);
  std::filesystem::create_directories(d.dir + "/frames");
  for (int64_t i = 0; i < drive.frameCount(); ++i) {
    char name[40];
    std::snprintf(name, sizeof name, "/frames/%06lld.png", static_cast<long long>(i));
    EXPECT_TRUE(cv::imwrite(d.dir + name, drive.render(i).gray));
  }
  std::ofstream csv(d.dir + "/motion.csv");
  csv << "t_ns,speed_m_s,yaw_rate_rad_s\n";
  for (const VehicleSample& s : drive.simulator().vehicleSamples(-1'000'000'000, 5'000'000'000))
    csv << s.t_ns << "," << s.speed_m_s << "," << s.yaw_rate_rad_s << "\n";
  EXPECT_TRUE(recorded::saveIntrinsicsOpenCv(d.dir + "/intrinsics.yaml", drive.camera(), &why))
      << why;
  std::ofstream(d.dir + "/minimal.yaml") << kMinimalConfig;
  d.frames = drive.frameCount();
  return d;
}

void truncateFile(const std::string& path) {
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
}

int64_t gateCount(const nlohmann::json& r, const char* reason) {
  const auto& g = r["gate_rejections"];
  return g.contains(reason) ? g[reason].get<int64_t>() : 0;
}

// GIVEN a 120-frame --frames folder whose frame 30 is missing and frame 50 a truncated PNG
// WHEN replayed with the minimal configuration (camera name and mounting; the folder's
//   intrinsics.yaml)
// THEN the replay completes (exit 0): both are dropped frames, counted in frames_dropped, the
//   two pairs across them are frames_not_consecutive, and the result is marked complete
TEST(Replay, MissingAndTruncatedFramesAreDroppedFrames) {
  const DiskDrive d = writeDiskDrive();
  std::filesystem::remove(d.dir + "/frames/000030.png");
  truncateFile(d.dir + "/frames/000050.png");
  ReplayOptions o;
  o.config = d.dir + "/minimal.yaml";
  o.frames_dir = d.dir;
  o.motion_csv = d.dir + "/motion.csv";
  o.output = d.dir + "/result.json";
  o.progress = false;
  std::string why;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  const nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["frames"].get<int64_t>(), d.frames - 2);
  EXPECT_EQ(r["frames_dropped"].get<int64_t>(), 2);
  EXPECT_EQ(r["complete"], true);
  EXPECT_TRUE(r["stopped_reason"].is_null());
  EXPECT_EQ(gateCount(r, "frames_not_consecutive"), 2) << r["gate_rejections"].dump();
  EXPECT_GT(r["frame_pairs_used"].get<int64_t>(), d.frames / 2);
}

// GIVEN the same folder with only frame 50 truncated
// WHEN replayed with --strict, and without it into a result path that cannot be written
// THEN --strict stops at frame 50 with exit 74 and still writes the result so far: frames 0..49,
//   "complete": false and the stopped_reason naming the file
TEST(Replay, StrictStopsAtTheFirstBadFrameAndWritesTheResultSoFar) {
  const DiskDrive d = writeDiskDrive();
  truncateFile(d.dir + "/frames/000050.png");
  ReplayOptions o;
  o.config = d.dir + "/minimal.yaml";
  o.frames_dir = d.dir;
  o.motion_csv = d.dir + "/motion.csv";
  o.output = d.dir + "/result.json";
  o.progress = false;
  o.strict = true;
  std::string why;
  ASSERT_EQ(runReplay(o, &why), 74) << why;
  EXPECT_NE(why.find("000050.png: cannot decode image"), std::string::npos) << why;
  ASSERT_TRUE(std::filesystem::exists(o.output));
  const nlohmann::json r = readJson(o.output);
  EXPECT_EQ(r["complete"], false);
  ASSERT_TRUE(r["stopped_reason"].is_string());
  EXPECT_NE(r["stopped_reason"].get<std::string>().find("frame 50: "), std::string::npos);
  EXPECT_NE(r["stopped_reason"].get<std::string>().find("000050.png"), std::string::npos);
  EXPECT_EQ(r["frames"].get<int64_t>(), 50);
  EXPECT_EQ(r["frames_dropped"].get<int64_t>(), 0);
  EXPECT_GT(r["frame_pairs_used"].get<int64_t>(), 0);
}

// GIVEN a long simulated replay run by the vcalib executable
// WHEN it receives SIGTERM
// THEN it exits 143 (128 + SIGTERM) and writes the result so far, marked incomplete by the signal
TEST(Replay, SignalStopsTheReplayAndWritesTheResultSoFar) {
  const std::string vcalib = std::string(VCALIB_BINARY_DIR) + "/bin/vcalib";
  ASSERT_TRUE(std::filesystem::exists(vcalib)) << vcalib;
  const std::string dir = test::scratchDir();
  std::ofstream(dir + "/long.yaml") << R"(
camera: {name: t, source: "sim:front", width: 160, height: 120, fps: 30, sim: {duration_s: 3000}}
mounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, height_m: 1.3}
vehicle: {source: none}
)";
  const std::string config = dir + "/long.yaml", output = dir + "/r.json", viz = dir + "/viz";
  std::vector<std::string> args = {vcalib,     "replay", "--config", config,
                                   "--output", output,   "--viz",    viz};
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, vcalib.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  // The viz folder is made once the handlers are in place, before the first frame.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(viz) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "the replay did not stop on SIGTERM";
  }
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  ASSERT_TRUE(std::filesystem::exists(output));
  const nlohmann::json r = readJson(output);
  EXPECT_EQ(r["complete"], false);
  EXPECT_NE(r["stopped_reason"].get<std::string>().find("SIGTERM"), std::string::npos);
  EXPECT_GT(r["frames"].get<int64_t>(), 0);
  EXPECT_LT(r["frames"].get<int64_t>(), 3000 * 30);
}

// GIVEN the simulator's drive folder and the minimal configuration
// WHEN replayed with --frames: with the folder's intrinsics.yaml, with --intrinsics naming a
//   missing file, with intrinsics of another image size, and with no intrinsics anywhere
// THEN the first works; the others fail naming the file (78), the size (66), the key (78)
TEST(Replay, FramesWithTheMinimalConfigurationAndItsIntrinsics) {
  const DiskDrive d = writeDiskDrive();
  ReplayOptions o;
  o.config = d.dir + "/minimal.yaml";
  o.frames_dir = d.dir;
  o.motion_csv = d.dir + "/motion.csv";
  o.output = d.dir + "/result.json";
  o.progress = false;
  std::string why;
  ASSERT_EQ(runReplay(o, &why), 0) << why;
  EXPECT_GT(readJson(o.output)["measurements"].get<int64_t>(), 20);
  o.intrinsics = d.dir + "/no-such-file.yaml";
  EXPECT_EQ(runReplay(o, &why), kExitConfig);
  EXPECT_NE(why.find("intrinsics: " + o.intrinsics), std::string::npos) << why;
  CameraModel other;
  ASSERT_TRUE(recorded::loadIntrinsics(d.dir + "/intrinsics.yaml", &other, &why)) << why;
  other.width *= 2;
  other.height *= 2;
  o.intrinsics = d.dir + "/other.yaml";
  ASSERT_TRUE(recorded::saveIntrinsicsOpenCv(o.intrinsics, other, &why)) << why;
  EXPECT_EQ(runReplay(o, &why), 66);
  EXPECT_NE(why.find("image is 320x240, expected 640x480"), std::string::npos) << why;
  EXPECT_NE(why.find(o.intrinsics), std::string::npos) << why;
  std::filesystem::remove(d.dir + "/intrinsics.yaml");
  o.intrinsics.clear();
  EXPECT_EQ(runReplay(o, &why), kExitConfig);
  EXPECT_NE(why.find("intrinsics: required"), std::string::npos) << why;
}

// GIVEN a live configuration: a v4l2: camera without a vehicle: section
// WHEN replayed THEN exit 78 naming vehicle.source (the simulator's bus is no default for it)
TEST(Replay, V4l2CameraWithoutVehicleSourceIsAConfigurationError) {
  const DiskDrive d = writeDiskDrive();
  std::ofstream(d.dir + "/live.yaml")
      << "camera: {name: t, source: \"v4l2:/dev/video0\"}\nintrinsics: intrinsics.yaml\n"
      << "mounting: {height_m: 1.3}\n";
  ReplayOptions o;
  o.config = d.dir + "/live.yaml";
  o.frames_dir = d.dir;
  o.output = d.dir + "/result.json";
  o.progress = false;
  std::string why;
  EXPECT_EQ(runReplay(o, &why), kExitConfig);
  EXPECT_NE(why.find("vehicle.source: required for a v4l2: camera"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib
