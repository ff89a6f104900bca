// StateStore: the persisted calibration state (JSON), written atomically, restored at start.
#include "vcalib/core/state_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace vcalib {
namespace {

using nlohmann::json;

json vec3(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json mat3(const Eigen::Matrix3d& m) {
  json a = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(m(r, c));
  return a;
}

// Reads typed values from a JSON object; the first failure records the key path.
class Reader {
 public:
  explicit Reader(std::string* why) : why_(why) {}
  bool ok() const { return ok_; }

  const json* field(const json& obj, const std::string& key, const std::string& path) {
    if (!ok_) return nullptr;
    if (!obj.is_object() || !obj.contains(key)) return fail(path + key + ": missing");
    return &obj.at(key);
  }
  double number(const json& obj, const std::string& key, const std::string& path = "") {
    const json* v = field(obj, key, path);
    if (!v) return 0.0;
    if (!v->is_number() || !std::isfinite(v->get<double>()))
      return fail(path + key + ": not a finite number"), 0.0;
    return v->get<double>();
  }
  int64_t integer(const json& obj, const std::string& key, const std::string& path = "") {
    const json* v = field(obj, key, path);
    if (!v) return 0;
    if (!v->is_number_integer()) return fail(path + key + ": not an integer"), 0;
    return v->get<int64_t>();
  }
  std::string string(const json& obj, const std::string& key, const std::string& path = "") {
    const json* v = field(obj, key, path);
    if (!v) return {};
    if (!v->is_string()) return fail(path + key + ": not a string"), std::string();
    return v->get<std::string>();
  }
  bool boolean(const json& obj, const std::string& key, const std::string& path = "") {
    const json* v = field(obj, key, path);
    if (!v) return false;
    if (!v->is_boolean()) return fail(path + key + ": not a boolean"), false;
    return v->get<bool>();
  }
  void numbers(const json& obj, const std::string& key, const std::string& path, double* out,
               size_t n) {
    const json* v = field(obj, key, path);
    if (!v) return;
    if (!v->is_array() || v->size() != n) {
      fail(path + key + ": not an array of " + std::to_string(n) + " numbers");
      return;
    }
    for (size_t i = 0; i < n; ++i) {
      if (!(*v)[i].is_number() || !std::isfinite((*v)[i].get<double>())) {
        fail(path + key + "[" + std::to_string(i) + "]: not a finite number");
        return;
      }
      out[i] = (*v)[i].get<double>();
    }
  }
  Eigen::Vector3d vector3(const json& obj, const std::string& key, const std::string& path) {
    double d[3] = {0, 0, 0};
    numbers(obj, key, path, d, 3);
    return {d[0], d[1], d[2]};
  }
  Eigen::Matrix3d matrix3(const json& obj, const std::string& key, const std::string& path) {
    double d[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    numbers(obj, key, path, d, 9);
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = d[i];
    return m;
  }
  std::nullptr_t fail(const std::string& msg) {
    if (ok_ && why_) *why_ = msg;
    ok_ = false;
    return nullptr;
  }

 private:
  std::string* why_;
  bool ok_ = true;
};

int failErrno(std::string* why, const std::string& what, const std::string& path) {
  const int err = errno;
  if (why) *why = what + " " + path + ": " + std::strerror(err);
  return -err;
}

}  // namespace

std::string encodeState(const PersistedState& s) {
  json j;
  j["version"] = s.version;
  j["camera"] = s.camera;
  j["method"] = s.method;
  j["nominal"] = {{"yaw_deg", s.nominal.angles.yaw_deg},
                  {"pitch_deg", s.nominal.angles.pitch_deg},
                  {"roll_deg", s.nominal.angles.roll_deg},
                  {"height_m", s.nominal.height_m}};
  const CalibratorState& c = s.calibrator;
  j["calibrator"] = {{"version", c.version},
                     {"status", toString(c.status)},
                     {"rotvec_est", vec3(c.rotvec_est)},
                     {"rotvec_window", vec3(c.rotvec_window)},
                     {"height_est_m", c.height_est_m},
                     {"height_window_m", c.height_window_m},
                     {"height_known", c.height_known},
                     {"measurements", c.measurements},
                     {"spread_deg", vec3(c.spread_deg)},
                     {"height_spread_m", c.height_spread_m}};
  if (c.version >= 2) {  // the IEKF's: its name and covariance (row-major 4x4)
    j["calibrator"]["filter"] = c.filter;
    json cov = json::array();
    for (int i = 0; i < 16; ++i) cov.push_back(c.covariance(i / 4, i % 4));
    j["calibrator"]["covariance"] = cov;
  }
  j["reference_R_VtoC"] = s.reference_R_VtoC ? mat3(*s.reference_R_VtoC) : json(nullptr);
  j["frames"] = s.frames;
  j["frame_pairs_used"] = s.frame_pairs_used;
  j["rejections"] = s.rejections;
  j["saved_unix_s"] = s.saved_unix_s;
  return j.dump(2) + "\n";
}

bool decodeState(const std::string& text, PersistedState* out, std::string* why) {
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    if (why) *why = "not valid JSON (corrupt or truncated)";
    return false;
  }
  if (!j.is_object()) {
    if (why) *why = "not a JSON object";
    return false;
  }
  Reader r(why);
  PersistedState s;
  s.version = static_cast<int>(r.integer(j, "version"));
  if (r.ok() && s.version != kStateFileVersion) {
    r.fail("version: " + std::to_string(s.version) + " is not the supported version " +
           std::to_string(kStateFileVersion));
  }
  s.camera = r.string(j, "camera");
  s.method = r.string(j, "method");
  if (const json* n = r.field(j, "nominal", "")) {
    s.nominal.angles.yaw_deg = r.number(*n, "yaw_deg", "nominal.");
    s.nominal.angles.pitch_deg = r.number(*n, "pitch_deg", "nominal.");
    s.nominal.angles.roll_deg = r.number(*n, "roll_deg", "nominal.");
    s.nominal.height_m = r.number(*n, "height_m", "nominal.");
  }
  if (const json* c = r.field(j, "calibrator", "")) {
    const std::string p = "calibrator.";
    CalibratorState& cs = s.calibrator;
    cs.version = static_cast<int>(r.integer(*c, "version", p));
    const std::string status = r.string(*c, "status", p);
    if (r.ok() && !parseCalibrationStatus(status, &cs.status))
      r.fail(p + "status: unknown status \"" + status + "\"");
    cs.rotvec_est = r.vector3(*c, "rotvec_est", p);
    cs.rotvec_window = r.vector3(*c, "rotvec_window", p);
    cs.height_est_m = r.number(*c, "height_est_m", p);
    cs.height_window_m = r.number(*c, "height_window_m", p);
    cs.height_known = r.boolean(*c, "height_known", p);
    cs.measurements = r.integer(*c, "measurements", p);
    cs.spread_deg = r.vector3(*c, "spread_deg", p);
    cs.height_spread_m = r.number(*c, "height_spread_m", p);
    // Version 1 (no "filter") is the Miksch et al. 2010 filter's; version 2 names its filter and
    // carries the covariance. The calibrator sets aside a state of a filter other than its own.
    if (r.ok() && cs.version >= 2) {
      cs.filter = r.string(*c, "filter", p);
      double d[16] = {};
      r.numbers(*c, "covariance", p, d, 16);
      for (int i = 0; i < 16; ++i) cs.covariance(i / 4, i % 4) = d[i];
    }
  }
  if (const json* ref = r.field(j, "reference_R_VtoC", "")) {
    if (!ref->is_null()) s.reference_R_VtoC = r.matrix3(j, "reference_R_VtoC", "");
  }
  s.frames = r.integer(j, "frames");
  s.frame_pairs_used = r.integer(j, "frame_pairs_used");
  if (const json* rej = r.field(j, "rejections", "")) {
    if (!rej->is_object()) {
      r.fail("rejections: not an object");
    } else {
      for (const auto& [k, v] : rej->items()) s.rejections[k] = r.integer(*rej, k, "rejections.");
    }
  }
  s.saved_unix_s = r.integer(j, "saved_unix_s");
  if (!r.ok()) return false;
  *out = std::move(s);
  return true;
}

int writeFileAtomically(const std::string& path, const std::string& data, std::string* why,
                        const std::function<void(AtomicWriteStep)>& hook) {
  auto step = [&hook](AtomicWriteStep s) {
    if (hook) hook(s);
  };
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return failErrno(why, "cannot create", tmp);
  step(AtomicWriteStep::kOpenedTemp);
  size_t done = 0;
  const size_t half = data.size() / 2;
  bool half_reported = false;
  while (done < data.size()) {
    const size_t chunk_end = (!half_reported && done < half) ? half : data.size();
    const ssize_t n = ::write(fd, data.data() + done, chunk_end - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int rc = failErrno(why, "cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return rc;
    }
    done += static_cast<size_t>(n);
    if (!half_reported && done >= half) {
      half_reported = true;
      step(AtomicWriteStep::kWroteHalf);
    }
  }
  step(AtomicWriteStep::kWroteAll);
  if (::fsync(fd) != 0) {
    const int rc = failErrno(why, "cannot fsync", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return rc;
  }
  step(AtomicWriteStep::kSynced);
  if (::close(fd) != 0) {
    const int rc = failErrno(why, "cannot close", tmp);
    ::unlink(tmp.c_str());
    return rc;
  }
  step(AtomicWriteStep::kClosed);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int rc = failErrno(why, "cannot rename onto", path);
    ::unlink(tmp.c_str());
    return rc;
  }
  step(AtomicWriteStep::kRenamed);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return failErrno(why, "cannot open directory", dir);
  const int rc = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (rc != 0) {
    errno = err;
    return failErrno(why, "cannot fsync directory", dir);
  }
  step(AtomicWriteStep::kDirSynced);
  return 0;
}

StateStore::StateStore(std::string directory, const std::string& camera)
    : directory_(std::move(directory)),
      path_((std::filesystem::path(directory_) / (camera + ".state.json")).string()) {}

std::string StateStore::setAside() {
  const std::string aside = path_ + ".corrupt-" + std::to_string(std::time(nullptr));
  if (::rename(path_.c_str(), aside.c_str()) != 0) return "";
  return aside;
}

StateStore::LoadResult StateStore::load(PersistedState* state, std::string* why) {
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0 && errno == ENOENT) return LoadResult::kMissing;
  std::ifstream in(path_, std::ios::binary);
  if (!in) {
    if (why) *why = path_ + ": cannot read";
    const std::string aside = setAside();
    if (why && !aside.empty()) *why += " (renamed to " + aside + ")";
    return LoadResult::kSetAside;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string reason;
  if (decodeState(text.str(), state, &reason)) return LoadResult::kLoaded;
  const std::string aside = setAside();
  if (why) {
    *why = path_ + ": " + reason;
    *why += aside.empty() ? " (could not rename it aside)" : " (renamed to " + aside + ")";
  }
  return LoadResult::kSetAside;
}

int StateStore::save(const PersistedState& state, std::string* why) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) {
    if (why) *why = "cannot create state directory " + directory_ + ": " + ec.message();
    return -ec.value();
  }
  return writeFileAtomically(path_, encodeState(state), why);
}

}  // namespace vcalib
