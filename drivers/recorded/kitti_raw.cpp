// KITTI raw drives: image_0X/data + timestamps, oxts (vf, wu), calib_cam_to_cam.txt ->
// RecordedDrive.
#include "vcalib/drivers/recorded/kitti_raw.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "vcalib/drivers/log.h"
#include "vcalib/drivers/recorded/image_folder_source.h"
#include "vcalib/drivers/recorded/intrinsics.h"
#include "vcalib/drivers/recorded/text_file.h"
#include "vcalib/drivers/recorded/timestamps.h"

namespace vcalib::recorded {
namespace fs = std::filesystem;
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

constexpr size_t kOxtsVf = 8;   // forward velocity, m/s (devkit field 9)
constexpr size_t kOxtsWu = 22;  // angular rate about the upward axis, rad/s (devkit field 23)

}  // namespace

bool KittiRawOptions::isValid(std::string* why) const {
  if (camera < 0 || camera > 3) return fail(why, "camera must be 0..3");
  if (start_index < 0) return fail(why, "start_index must be >= 0");
  if (max_frames < 0) return fail(why, "max_frames must be >= 0");
  return true;
}

bool parseKittiRawCalib(std::string_view text, const std::string& name, int camera, int width,
                        int height, CameraModel* model, std::string* why) {
  struct Entry {
    size_t line;
    std::string_view value;
  };
  std::map<std::string, Entry, std::less<>> entries;
  const auto lines = splitLines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = trim(lines[i]);
    if (line.empty()) continue;
    const size_t colon = line.find(':');
    if (colon == std::string_view::npos)
      return fail(why, name + ":" + std::to_string(i + 1) + ": not a 'KEY: values' line");
    const std::string key(trim(line.substr(0, colon)));
    if (!entries.emplace(key, Entry{i + 1, line.substr(colon + 1)}).second)
      return fail(why, name + ":" + std::to_string(i + 1) + ": key " + key + " appears twice");
  }
  const std::string cam = (camera < 10 ? "0" : "") + std::to_string(camera);
  auto numbers = [&](const std::string& key, size_t n, std::vector<double>* v) {
    const auto it = entries.find(key);
    if (it == entries.end()) return fail(why, name + ": key " + key + " is missing");
    const std::string where = name + ":" + std::to_string(it->second.line) + ": key " + key + ": ";
    std::string problem;
    if (!parseNumbers(it->second.value, v, &problem)) return fail(why, where + problem);
    if (v->size() != n)
      return fail(why,
                  where + std::to_string(v->size()) + " values, expected " + std::to_string(n));
    return true;
  };
  std::vector<double> s_rect, s_raw, P, K, D;
  if (!numbers("S_rect_" + cam, 2, &s_rect) || !numbers("S_" + cam, 2, &s_raw)) return false;
  CameraModel c;
  c.width = width;
  c.height = height;
  if (s_rect[0] == width && s_rect[1] == height) {
    if (!numbers("P_rect_" + cam, 12, &P)) return false;
    c.fx = P[0];
    c.cx = P[2];
    c.fy = P[5];
    c.cy = P[6];
  } else if (s_raw[0] == width && s_raw[1] == height) {
    if (!numbers("K_" + cam, 9, &K) || !numbers("D_" + cam, 5, &D)) return false;
    c = cameraFromMatrices(width, height, K, D);
  } else {
    return fail(why, name + ": images are " + std::to_string(width) + "x" + std::to_string(height) +
                         ", neither S_rect_" + cam + " (" + std::to_string(std::lround(s_rect[0])) +
                         "x" + std::to_string(std::lround(s_rect[1])) + ") nor S_" + cam + " (" +
                         std::to_string(std::lround(s_raw[0])) + "x" +
                         std::to_string(std::lround(s_raw[1])) + ")");
  }
  std::string problem;
  if (!c.isValid(&problem)) return fail(why, name + ": camera " + cam + ": " + problem);
  *model = c;
  return true;
}

bool parseOxtsLine(std::string_view text, const std::string& name, VehicleSample* sample,
                   std::string* why) {
  const auto lines = splitLines(text);
  if (lines.empty() || trim(lines[0]).empty()) return fail(why, name + ": empty oxts file");
  std::vector<double> v;
  std::string problem;
  if (!parseNumbers(lines[0], &v, &problem)) return fail(why, name + ":1: " + problem);
  if (v.size() <= kOxtsWu)
    return fail(why, name + ":1: " + std::to_string(v.size()) +
                         " values, expected 30 (lat lon alt roll pitch yaw vn ve vf ... wu ...)");
  sample->speed_m_s = v[kOxtsVf];
  sample->yaw_rate_rad_s = v[kOxtsWu];
  sample->has_speed = true;
  sample->has_yaw_rate = true;
  return true;
}

bool loadKittiRaw(const std::string& dir, const KittiRawOptions& options, RecordedDrive* drive,
                  std::string* why) {
  std::string problem;
  if (!options.isValid(&problem)) return fail(why, dir + ": invalid KITTI options: " + problem);
  const fs::path root(dir);
  const std::string cam = "0" + std::to_string(options.camera);
  const fs::path image_root = root / ("image_" + cam);
  std::error_code ec;
  if (!fs::is_directory(image_root / "data", ec))
    return fail(why, dir + ": no image folder image_" + cam + "/data/");
  ImageFolderOptions fopt;
  fopt.timestamps_path = (image_root / "timestamps.txt").string();
  fopt.start_index = options.start_index;
  fopt.max_frames = options.max_frames;
  auto source = std::make_unique<ImageFolderSource>((image_root / "data").string(), fopt);
  if (source->open() != 0) return fail(why, source->lastError());

  std::optional<CameraModel> camera;
  std::string calib = options.calib_path;
  if (calib.empty()) {
    for (const fs::path& p :
         {root / "calib_cam_to_cam.txt", root.parent_path() / "calib_cam_to_cam.txt"})
      if (calib.empty() && fs::is_regular_file(p, ec)) calib = p.string();
  }
  if (!calib.empty()) {
    std::string text;
    CameraModel model;
    if (!readTextFile(calib, &text, why)) return false;
    if (!parseKittiRawCalib(text, calib, options.camera, source->width(), source->height(), &model,
                            why))
      return false;
    camera = model;
  } else {
    VCALIB_LOG_WARN("recorded", "%s: no calib_cam_to_cam.txt here or in the parent folder",
                    dir.c_str());
  }

  std::vector<VehicleSample> vehicle;
  const fs::path oxts = root / "oxts";
  if (fs::is_directory(oxts, ec)) {
    std::vector<int64_t> t_ns;
    if (!readTimestampFile((oxts / "timestamps.txt").string(), &t_ns, why)) return false;
    std::vector<std::string> names;
    for (fs::directory_iterator it(oxts / "data", ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".txt") names.push_back(it->path().filename().string());
    if (ec) return fail(why, (oxts / "data").string() + ": cannot list: " + ec.message());
    if (!sortImageNames(&names, &problem))
      return fail(why, (oxts / "data").string() + ": " + problem);
    // File k has timestamp line k + 1; a line without its file is a lost OXTS sample (as real
    // recordings have), which leaves a gap in the vehicle data, not a refused drive.
    std::vector<size_t> line(names.size());
    for (size_t i = 0; i < names.size(); ++i) line[i] = i;
    if (names.size() != t_ns.size()) {
      const std::string mismatch = (oxts / "timestamps.txt").string() + ": " +
                                   std::to_string(t_ns.size()) + " timestamps for " +
                                   std::to_string(names.size()) + " files in " +
                                   (oxts / "data").string();
      for (size_t i = 0; i < names.size(); ++i) {
        const std::string stem = fs::path(names[i]).stem().string();
        if (stem.empty() || stem.size() > 18 || stem.find_first_not_of("0123456789") != stem.npos)
          return fail(why, mismatch);
        line[i] = static_cast<size_t>(std::stoll(stem));
        if (line[i] >= t_ns.size()) return fail(why, mismatch);
      }
      VCALIB_LOG_WARN("recorded", "%s: %zu OXTS files missing (samples lost)", mismatch.c_str(),
                      t_ns.size() - names.size());
    }
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string path = (oxts / "data" / names[i]).string();
      std::string text;
      VehicleSample s;
      if (!readTextFile(path, &text, why) || !parseOxtsLine(text, path, &s, why)) return false;
      s.t_ns = t_ns[line[i]];
      vehicle.push_back(s);
    }
  }
  drive->frames = std::move(source);
  drive->camera = camera;
  drive->vehicle = std::move(vehicle);
  drive->poses.clear();
  drive->can_log_path.clear();
  drive->dbc_path.clear();
  drive->description = "KITTI raw drive " + dir + " camera " + cam;
  return true;
}

}  // namespace vcalib::recorded
