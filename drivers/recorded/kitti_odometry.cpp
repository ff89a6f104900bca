// KITTI odometry sequences: image_X/, calib.txt, times.txt (or 10 Hz), poses.txt -> RecordedDrive.
#include "vcalib/drivers/recorded/kitti_odometry.h"

#include <cmath>
#include <filesystem>

#include <Eigen/Geometry>

#include "vcalib/drivers/recorded/image_folder_source.h"
#include "vcalib/drivers/recorded/intrinsics.h"
#include "vcalib/drivers/recorded/text_file.h"

namespace vcalib::recorded {
namespace fs = std::filesystem;
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

}  // namespace

bool KittiOdometryOptions::isValid(std::string* why) const {
  if (camera < 0 || camera > 3) return fail(why, "camera must be 0..3");
  if (!(default_fps > 0) || !std::isfinite(default_fps))
    return fail(why, "default_fps must be > 0");
  if (start_index < 0) return fail(why, "start_index must be >= 0");
  if (max_frames < 0) return fail(why, "max_frames must be >= 0");
  return true;
}

bool parseKittiOdometryCalib(std::string_view text, const std::string& name, int camera,
                             std::vector<double>* P, std::string* why) {
  const auto lines = splitLines(text);
  const std::string label = "P" + std::to_string(camera) + ":";
  bool labelled = false;
  for (auto l : lines)
    if (trim(l).find(':') != std::string_view::npos) labelled = true;
  int unlabelled_index = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    std::string_view line = trim(lines[i]);
    if (line.empty()) continue;
    if (labelled) {
      if (line.rfind(label, 0) != 0) continue;
      line.remove_prefix(label.size());
    } else if (unlabelled_index++ != camera) {
      continue;
    }
    const std::string where = name + ":" + std::to_string(i + 1) + ": ";
    std::string problem;
    if (!parseNumbers(line, P, &problem)) return fail(why, where + problem);
    if (P->size() != 12)
      return fail(why, where + "P" + std::to_string(camera) + " has " + std::to_string(P->size()) +
                           " values, expected 12 (3x4 row-major)");
    const auto& p = *P;
    if (p[1] != 0 || p[4] != 0 || p[8] != 0 || p[9] != 0 || p[10] != 1)
      return fail(why, where + "P" + std::to_string(camera) +
                           " is not of the form [fx 0 cx tx; 0 fy cy ty; 0 0 1 tz]");
    return true;
  }
  return fail(why, name + ": no " +
                       (labelled ? "line " + label
                                 : "line " + std::to_string(camera + 1) + " (P" +
                                       std::to_string(camera) + ", unlabelled)"));
}

bool parseKittiPoses(std::string_view text, const std::string& name, std::vector<PoseSample>* poses,
                     std::string* why) {
  poses->clear();
  const auto lines = splitLines(text);
  size_t last = lines.size();
  while (last > 0 && trim(lines[last - 1]).empty()) --last;
  if (last == 0) return fail(why, name + ": no poses (empty file)");
  std::vector<double> v;
  for (size_t i = 0; i < last; ++i) {
    const std::string where = name + ":" + std::to_string(i + 1) + ": ";
    std::string problem;
    if (!parseNumbers(lines[i], &v, &problem)) return fail(why, where + problem);
    if (v.size() != 12)
      return fail(why, where + std::to_string(v.size()) + " values, expected 12 (3x4 row-major)");
    PoseSample p;
    p.R_CtoW << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    p.p_W << v[3], v[7], v[11];
    const double err = (p.R_CtoW.transpose() * p.R_CtoW - Eigen::Matrix3d::Identity()).norm();
    if (!(err < 1e-3) || !(p.R_CtoW.determinant() > 0))
      return fail(
          why, where + "rotation is not orthonormal (|R^T R - I| = " + std::to_string(err) + ")");
    poses->push_back(p);
  }
  return true;
}

std::vector<VehicleSample> vehicleSamplesFromPoses(const std::vector<PoseSample>& poses) {
  std::vector<VehicleSample> out;
  for (size_t i = 1; i < poses.size(); ++i) {
    const PoseSample& a = poses[i - 1];
    const PoseSample& b = poses[i];
    const int64_t dt_ns = b.t_ns - a.t_ns;
    if (dt_ns <= 0) continue;
    const double dt = static_cast<double>(dt_ns) * 1e-9;
    const Eigen::Vector3d d_C = a.R_CtoW.transpose() * (b.p_W - a.p_W);  // in camera a's axes
    const Eigen::AngleAxisd rel(a.R_CtoW.transpose() * b.R_CtoW);
    const double yaw = -(rel.angle() * rel.axis()).y();  // about -y (up): left turn positive
    VehicleSample s;
    s.t_ns = a.t_ns + dt_ns / 2;
    s.speed_m_s = (d_C.z() < 0 ? -1.0 : 1.0) * d_C.norm() / dt;
    s.yaw_rate_rad_s = yaw / dt;
    s.has_speed = true;
    s.has_yaw_rate = true;
    out.push_back(s);
  }
  return out;
}

bool loadKittiOdometry(const std::string& dir, const KittiOdometryOptions& options,
                       RecordedDrive* drive, std::string* why) {
  std::string problem;
  if (!options.isValid(&problem)) return fail(why, dir + ": invalid KITTI options: " + problem);
  const fs::path root(dir);
  std::error_code ec;
  std::vector<std::string> candidates{"image_" + std::to_string(options.camera)};
  if (options.camera == 0) candidates.push_back("image_l");
  if (options.camera == 1) candidates.push_back("image_r");
  std::string image_dir;
  for (const auto& c : candidates)
    if (image_dir.empty() && fs::is_directory(root / c, ec)) image_dir = (root / c).string();
  if (image_dir.empty())
    return fail(why, dir + ": no image folder " + candidates[0] + "/ for camera " +
                         std::to_string(options.camera));

  std::string text;
  std::vector<double> P;
  const std::string calib_path = (root / "calib.txt").string();
  if (!readTextFile(calib_path, &text, why)) return false;
  if (!parseKittiOdometryCalib(text, calib_path, options.camera, &P, why)) return false;

  ImageFolderOptions fopt;
  const fs::path times = root / "times.txt";
  if (fs::exists(times, ec))
    fopt.timestamps_path = times.string();
  else
    fopt.fixed_fps = options.default_fps;
  fopt.start_index = options.start_index;
  fopt.max_frames = options.max_frames;
  auto source = std::make_unique<ImageFolderSource>(image_dir, fopt);
  if (source->open() != 0) return fail(why, source->lastError());

  CameraModel camera;
  camera.width = source->width();
  camera.height = source->height();
  camera.fx = P[0];
  camera.cx = P[2];
  camera.fy = P[5];
  camera.cy = P[6];
  if (!camera.isValid(&problem))
    return fail(why, calib_path + ": P" + std::to_string(options.camera) + ": " + problem);

  std::vector<PoseSample> poses;
  const fs::path poses_path = root / "poses.txt";
  if (fs::exists(poses_path, ec)) {
    if (!readTextFile(poses_path.string(), &text, why)) return false;
    if (!parseKittiPoses(text, poses_path.string(), &poses, why)) return false;
    const auto& t = source->timestampsNs();
    if (poses.size() != t.size())
      return fail(why, poses_path.string() + ": " + std::to_string(poses.size()) + " poses for " +
                           std::to_string(t.size()) + " images in " + image_dir);
    for (size_t i = 0; i < poses.size(); ++i) poses[i].t_ns = t[i];
  }
  drive->vehicle = vehicleSamplesFromPoses(poses);
  drive->poses = std::move(poses);
  drive->camera = camera;
  drive->frames = std::move(source);
  drive->can_log_path.clear();
  drive->dbc_path.clear();
  drive->description = "KITTI odometry sequence " + dir;
  return true;
}

}  // namespace vcalib::recorded
