// The configuration's YAML reader (keys consumed one by one, errors naming file:line:col and the
// key path) and its section parsers: shared by config.cpp and config_sections.cpp only.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "daemon/config.h"

namespace vcalib::config_yaml {

inline constexpr double kDegToRad = M_PI / 180.0;

// Holds the first error, formatted "<file>:<line>:<column>: <key>: <problem>".
struct Ctx {
  std::string file;
  std::string base_dir;
  RecordingSupplies supplies;
  std::string error;
  bool ok() const { return error.empty(); }
  bool fail(const YAML::Node& at, const std::string& key, const std::string& problem) {
    if (!ok()) return false;
    std::ostringstream s;
    s << file;
    if (at.IsDefined() && at.Mark().line >= 0)
      s << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
    s << ": " << key << ": " << problem;
    error = s.str();
    return false;
  }
  std::string resolve(const std::string& path) const {
    if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
    return (std::filesystem::path(base_dir) / path).lexically_normal().string();
  }
};

// A YAML mapping whose keys are consumed one by one; finish() reports the first unknown key.
class Map {
 public:
  Map(Ctx* ctx, const YAML::Node& node, std::string path) : ctx_(ctx), node_(node), path_(path) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
      ctx_->fail(node_, path_.empty() ? "(top level)" : path_, "must be a mapping of keys");
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return node_.IsMap() && node_[k].IsDefined(); }
  YAML::Node get(const std::string& k) {
    used_.insert(k);
    if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    return node_[k];
  }
  Map sub(const std::string& k) { return Map(ctx_, get(k), key(k)); }

  void number(const std::string& k, double* out) {
    YAML::Node n = get(k);
    if (!n.IsDefined() || n.IsNull()) return;
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      ctx_->fail(n, key(k), "not a finite number");
      return;
    }
    *out = v;
  }
  /// A number, or the word "derived" (the default): *out stays empty.
  void numberOrDerived(const std::string& k, std::optional<double>* out) {
    YAML::Node n = get(k);
    if (!n.IsDefined() || n.IsNull() || (n.IsScalar() && n.Scalar() == "derived")) return;
    double v = NAN;
    number(k, &v);
    if (std::isfinite(v)) *out = v;
  }
  void integer(const std::string& k, int64_t* out) {
    YAML::Node n = get(k);
    if (!n.IsDefined() || n.IsNull()) return;
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
      ctx_->fail(n, key(k), "not an integer");
      return;
    }
    *out = v;
  }
  void integer(const std::string& k, int* out) {
    int64_t v = *out;
    integer(k, &v);
    if (v < INT32_MIN || v > INT32_MAX) {
      ctx_->fail(node_[k], key(k), "out of range");
      return;
    }
    *out = static_cast<int>(v);
  }
  void boolean(const std::string& k, bool* out) {
    YAML::Node n = get(k);
    if (!n.IsDefined() || n.IsNull()) return;
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      ctx_->fail(n, key(k), "not a boolean (true/false)");
      return;
    }
    *out = v;
  }
  void string(const std::string& k, std::string* out) {
    YAML::Node n = get(k);
    if (!n.IsDefined() || n.IsNull()) return;
    if (!n.IsScalar()) {
      ctx_->fail(n, key(k), "not a string");
      return;
    }
    *out = n.Scalar();
  }
  /// Fails on a key that was never asked for.
  void finish() {
    if (!node_.IsMap() || !ctx_->ok()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!used_.count(k)) {
        ctx_->fail(kv.first, key(k), "unknown key");
        return;
      }
    }
  }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

 private:
  Ctx* ctx_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

inline bool check(Ctx* ctx, Map& m, const std::string& k, bool ok, const std::string& problem) {
  if (ok) return true;
  return ctx->fail(m.get(k), m.key(k), problem);
}

void parseCamera(Ctx* ctx, Map m, CameraConfig* c);
/// A rotation given as a 3x3 matrix (row-major list of 9) into *R.
void parseRotation(Ctx* ctx, Map& m, const std::string& k, Eigen::Matrix3d* R);
/// R_e or yaw_deg, pitch_deg, roll_deg (not both) into *angles; returns the rotation.
Eigen::Matrix3d parseAngles(Ctx* ctx, Map& m, MountingAngles* angles);
void parseVehicle(Ctx* ctx, Map m, VehicleConfig* v);
void parseGpioLine(Ctx* ctx, Map m, GpioLineConfig* g);

}  // namespace vcalib::config_yaml
