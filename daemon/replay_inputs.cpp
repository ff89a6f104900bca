// Replay's inputs: configuration, frames (recording or simulator), camera model, vehicle samples.
#include "daemon/replay_inputs.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "daemon/session.h"
#include "vcalib/drivers/can/candump_log.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/vehicle_signals.h"
#include "vcalib/drivers/log.h"
#include "vcalib/drivers/recorded/image_folder_source.h"
#include "vcalib/drivers/recorded/motion_csv.h"
#include "vcalib/drivers/recorded/recorded_drive.h"
#include "vcalib/drivers/recorded/video_file_source.h"

namespace vcalib {
namespace {

constexpr char kLog[] = "replay";

#define FAIL_WITH(code_, msg_) \
  do {                         \
    *why = (msg_);             \
    return (code_);            \
  } while (0)

// Vehicle samples of the recording, sorted by time; empty when the drive has none.
int loadVehicle(const ReplayOptions& a, const DaemonConfig& c, std::vector<VehicleSample>* out,
                std::string* why) {
  std::vector<VehicleSample> samples;
  if (!a.motion_csv.empty()) {
    if (!recorded::readMotionCsv(a.motion_csv, &samples, why)) FAIL_WITH(65, *why);
  } else if (!a.can_log.empty()) {
    if (c.vehicle.dbc_path.empty()) FAIL_WITH(kExitConfig, "--can-log needs vehicle.dbc");
    Dbc dbc;
    std::vector<DbcDiagnostic> diags;
    if (!loadDbcFile(c.vehicle.dbc_path, &dbc, &diags))
      FAIL_WITH(kExitConfig, diags.empty() ? c.vehicle.dbc_path : diags.front().toString());
    VehicleSignalDecoder decoder;
    if (!decoder.configure(dbc, c.vehicle.signals, why)) FAIL_WITH(kExitConfig, "vehicle: " + *why);
    CandumpReader reader(a.can_log);
    if (!reader.open(why)) FAIL_WITH(66, *why);
    CanFrame f;
    std::string iface;
    for (;;) {
      const auto r = reader.next(&f, &iface, why);
      if (r == CandumpReader::Result::kEnd) break;
      if (r == CandumpReader::Result::kError) {
        VCALIB_LOG_WARN(kLog, "%s (skipped)", why->c_str());
        continue;
      }
      if (auto s = decoder.decode(f)) samples.push_back(*s);
    }
  }
  std::stable_sort(samples.begin(), samples.end(),
                   [](const VehicleSample& x, const VehicleSample& y) { return x.t_ns < y.t_ns; });
  *out = std::move(samples);
  return 0;
}

// A KITTI odometry sequence or raw drive folder (the layouts openRecordedDrive detects).
bool isKittiDrive(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root(dir);
  if (!fs::is_directory(root, ec)) return false;
  if (fs::is_directory(root / "oxts", ec)) return true;
  for (const char* d : {"image_00", "image_01", "image_02", "image_03"})
    if (fs::is_directory(root / d / "data", ec)) return true;
  if (!fs::is_regular_file(root / "calib.txt", ec)) return false;
  for (const char* d : {"image_0", "image_1", "image_2", "image_3", "image_l", "image_r"})
    if (fs::is_directory(root / d, ec)) return true;
  return false;
}

}  // namespace

int openReplayInputs(const ReplayOptions& a, ReplayInputs* in, std::string* why) {
  const int inputs = !a.frames_dir.empty() + !a.video.empty() + !a.kitti.empty();
  if (inputs > 1) FAIL_WITH(64, "give at most one of --frames, --video, --kitti");
  // A recording replaces camera.source; a KITTI drive or --intrinsics the intrinsics: key.
  // An image folder in the simulator's drive layout brings its intrinsics.yaml.
  std::string folder_intrinsics;
  std::error_code ec;
  if (!a.frames_dir.empty() &&
      std::filesystem::is_regular_file(a.frames_dir + "/intrinsics.yaml", ec))
    folder_intrinsics = a.frames_dir + "/intrinsics.yaml";
  RecordingSupplies supplies;
  supplies.frames = inputs == 1;
  supplies.intrinsics = !a.kitti.empty() || !a.intrinsics.empty() || !folder_intrinsics.empty();
  DaemonConfig& config = in->config;
  if (!loadConfigFile(a.config, &config, why, supplies)) FAIL_WITH(kExitConfig, *why);
  if (!a.method.empty()) config.method = a.method;
  if (!a.intrinsics.empty()) config.intrinsics_path = a.intrinsics;
  if (config.intrinsics_path.empty() && !folder_intrinsics.empty()) {
    VCALIB_LOG_INFO(kLog, "intrinsics from %s", folder_intrinsics.c_str());
    config.intrinsics_path = folder_intrinsics;
  }
  // A file's intrinsics, loaded before the frames so that their size is checked against them.
  std::optional<CameraModel> file_camera;
  if ((!a.frames_dir.empty() || !a.video.empty()) && !config.intrinsics_path.empty()) {
    CameraModel c;
    if (!loadCameraModel(config, nullptr, &c, why)) FAIL_WITH(kExitConfig, *why);
    file_camera = c;
  }

  // Frames: a recording, or the configured simulator.
  std::unique_ptr<FrameSource>& source = in->source;
  std::unique_ptr<SimDrive>& sim = in->sim;
  // A KITTI drive brings its own intrinsics and vehicle motion (poses.txt or oxts/).
  std::optional<CameraModel> kitti_camera;
  std::vector<VehicleSample> kitti_vehicle;
  if (!a.kitti.empty()) {
    if (!isKittiDrive(a.kitti))
      FAIL_WITH(66, a.kitti +
                        ": not a KITTI drive: expected an odometry sequence (calib.txt and "
                        "image_0/ or image_l/) or a raw drive (image_0X/data/ or oxts/)");
    recorded::RecordedDriveOptions o;
    o.intrinsics_path = config.intrinsics_path;  // --intrinsics or the configuration's win
    recorded::RecordedDrive drive;
    if (!recorded::openRecordedDrive(a.kitti, o, &drive, why)) FAIL_WITH(66, *why);
    if (!drive.camera)
      FAIL_WITH(66, a.kitti +
                        ": no intrinsics (no calib file found, no intrinsics: key and no "
                        "--intrinsics)");
    VCALIB_LOG_INFO(
        kLog, "%s: %lld frames, intrinsics from %s, %zu vehicle samples", drive.description.c_str(),
        static_cast<long long>(drive.frames->frameCount().value_or(-1)),
        config.intrinsics_path.empty() ? "the calib file" : config.intrinsics_path.c_str(),
        drive.vehicle.size());
    kitti_camera = drive.camera;
    kitti_vehicle = std::move(drive.vehicle);
    source = std::move(drive.frames);
  } else if (!a.frames_dir.empty()) {
    recorded::ImageFolderOptions o;
    o.fixed_fps = config.camera.fps;
    if (file_camera) {
      o.expected_width = file_camera->width;
      o.expected_height = file_camera->height;
    }
    auto s = std::make_unique<recorded::ImageFolderSource>(a.frames_dir, o);
    if (s->open() != 0)
      FAIL_WITH(66, s->lastError() + (file_camera ? " (intrinsics " + config.intrinsics_path + ")"
                                                  : std::string()));
    source = std::move(s);
  } else if (!a.video.empty()) {
    recorded::VideoFileOptions o;
    if (file_camera) {
      o.expected_width = file_camera->width;
      o.expected_height = file_camera->height;
    }
    auto s = std::make_unique<recorded::VideoFileSource>(a.video, o);
    if (s->open() != 0) FAIL_WITH(66, "cannot open video " + a.video + ": " + s->lastError());
    source = std::move(s);
  } else if (config.camera.source == CameraConfig::Source::kSim) {
    sim = std::make_unique<SimDrive>(config.camera);
  } else {
    FAIL_WITH(64, "no recording given (--frames, --video, --kitti) and camera.source is not sim:");
  }

  std::vector<VehicleSample>& vehicle = in->vehicle;
  if (sim && a.motion_csv.empty() && a.can_log.empty()) {
    if (config.vehicle.source == VehicleConfig::Source::kSim &&
        !sim->configureVehicle(config.vehicle.signals, why))
      FAIL_WITH(kExitConfig, "vehicle: " + *why);
  } else {
    if (const int rc = loadVehicle(a, config, &vehicle, why)) return rc;
    if (kitti_camera && a.motion_csv.empty() && a.can_log.empty())
      vehicle = std::move(kitti_vehicle);
  }
  in->sim_vehicle = sim && vehicle.empty() && config.vehicle.source == VehicleConfig::Source::kSim;
  config.gating.require_vehicle = !vehicle.empty() || in->sim_vehicle;
  if (!config.gating.require_vehicle) {
    VCALIB_LOG_NOTICE(kLog, "no vehicle data: image-only calibration, height unknown");
  }

  // A sim: camera's intrinsics are its scenario's, also for a recording of it (--frames).
  std::optional<CameraModel> sim_camera;
  if (config.camera.source == CameraConfig::Source::kSim)
    sim_camera = sim ? sim->camera() : scenarioFor(config.camera).camera;
  if (kitti_camera)
    in->camera = *kitti_camera;
  else if (file_camera)
    in->camera = *file_camera;
  else if (!loadCameraModel(config, sim_camera ? &*sim_camera : nullptr, &in->camera, why))
    FAIL_WITH(kExitConfig, *why);
  return 0;
}

#undef FAIL_WITH

}  // namespace vcalib
