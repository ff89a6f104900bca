// Opens a recorded drive of any supported layout (video, KITTI raw/odometry, image folder).
#include "vcalib/drivers/recorded/recorded_drive.h"

#include <cmath>
#include <filesystem>

#include "vcalib/drivers/recorded/image_folder_source.h"
#include "vcalib/drivers/recorded/intrinsics.h"
#include "vcalib/drivers/recorded/kitti_odometry.h"
#include "vcalib/drivers/recorded/kitti_raw.h"
#include "vcalib/drivers/recorded/motion_csv.h"
#include "vcalib/drivers/recorded/video_file_source.h"

namespace vcalib::recorded {
namespace fs = std::filesystem;
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool isDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool isKittiRaw(const fs::path& root) {
  if (isDir(root / "oxts")) return true;
  for (int c = 0; c < 4; ++c)
    if (isDir(root / ("image_0" + std::to_string(c)) / "data")) return true;
  return false;
}

bool isKittiOdometry(const fs::path& root) {
  if (!isFile(root / "calib.txt")) return false;
  for (const char* d : {"image_0", "image_1", "image_2", "image_3", "image_l", "image_r"})
    if (isDir(root / d)) return true;
  return false;
}

}  // namespace

bool RecordedDriveOptions::isValid(std::string* why) const {
  if (!(fixed_fps >= 0) || !std::isfinite(fixed_fps)) return fail(why, "fixed_fps must be >= 0");
  if (start_index < 0) return fail(why, "start_index must be >= 0");
  if (max_frames < 0) return fail(why, "max_frames must be >= 0");
  if (kitti_camera < 0 || kitti_camera > 3) return fail(why, "kitti_camera must be 0..3");
  return true;
}

bool openRecordedDrive(const std::string& path, const RecordedDriveOptions& options,
                       RecordedDrive* drive, std::string* why) {
  std::string problem;
  if (!options.isValid(&problem)) return fail(why, path + ": invalid options: " + problem);
  const fs::path root(path);
  if (!isFile(root) && !isDir(root)) return fail(why, path + ": no such file or folder");

  std::optional<CameraModel> camera;
  if (!options.intrinsics_path.empty()) {
    CameraModel c;
    if (!loadIntrinsics(options.intrinsics_path, &c, why)) return false;
    camera = c;
  }
  RecordedDrive d;
  if (isFile(root)) {
    VideoFileOptions vopt;
    vopt.fixed_fps = options.fixed_fps;
    vopt.start_index = options.start_index;
    vopt.max_frames = options.max_frames;
    if (camera) {
      vopt.expected_width = camera->width;
      vopt.expected_height = camera->height;
    }
    auto source = std::make_unique<VideoFileSource>(path, vopt);
    if (source->open() != 0) return fail(why, source->lastError());
    d.frames = std::move(source);
    d.description = "video " + path;
  } else if (isKittiRaw(root) || isKittiOdometry(root)) {
    const bool raw = isKittiRaw(root);
    if (raw) {
      KittiRawOptions kopt;
      kopt.camera = options.kitti_camera;
      kopt.start_index = options.start_index;
      kopt.max_frames = options.max_frames;
      if (!loadKittiRaw(path, kopt, &d, why)) return false;
    } else {
      KittiOdometryOptions kopt;
      kopt.camera = options.kitti_camera;
      kopt.start_index = options.start_index;
      kopt.max_frames = options.max_frames;
      if (options.fixed_fps > 0) kopt.default_fps = options.fixed_fps;
      if (!loadKittiOdometry(path, kopt, &d, why)) return false;
    }
    const auto* images = dynamic_cast<const ImageFolderSource*>(d.frames.get());
    if (camera && images &&
        !checkImageSize(*camera, images->width(), images->height(), images->firstImagePath(), why))
      return false;
  } else {
    if (!camera && isFile(root / "intrinsics.yaml")) {
      CameraModel c;
      if (!loadIntrinsics((root / "intrinsics.yaml").string(), &c, why)) return false;
      camera = c;
    }
    ImageFolderOptions fopt;
    fopt.fixed_fps = options.fixed_fps;
    fopt.start_index = options.start_index;
    fopt.max_frames = options.max_frames;
    if (camera) {
      fopt.expected_width = camera->width;
      fopt.expected_height = camera->height;
    }
    auto source = std::make_unique<ImageFolderSource>(path, fopt);
    if (source->open() != 0) return fail(why, source->lastError());
    d.frames = std::move(source);
    if (options.motion_csv_path.empty() && isFile(root / "motion.csv") &&
        !readMotionCsv((root / "motion.csv").string(), &d.vehicle, why))
      return false;
    if (isFile(root / "truth.csv") &&
        !readTruthCsv((root / "truth.csv").string(), &d.mount_truth, why))
      return false;
    if (isFile(root / "can.log")) d.can_log_path = (root / "can.log").string();
    if (isFile(root / "vehicle.dbc")) d.dbc_path = (root / "vehicle.dbc").string();
    d.description = "image folder " + path;
  }
  if (camera) d.camera = camera;
  if (!options.motion_csv_path.empty() && !readMotionCsv(options.motion_csv_path, &d.vehicle, why))
    return false;
  *drive = std::move(d);
  return true;
}

}  // namespace vcalib::recorded
