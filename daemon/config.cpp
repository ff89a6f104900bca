// DaemonConfig: the vcalibd YAML configuration, every key validated, errors naming the key path.
#include "daemon/config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "drivers/sim/sim_can.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/drivers/output/lcm_publisher.h"

namespace vcalib {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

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

bool check(Ctx* ctx, Map& m, const std::string& k, bool ok, const std::string& problem) {
  if (ok) return true;
  return ctx->fail(m.get(k), m.key(k), problem);
}

void parseCamera(Ctx* ctx, Map m, CameraConfig* c) {
  m.string("name", &c->name);
  check(ctx, m, "name", !c->name.empty(), "required (e.g. \"front\")");
  for (char ch : c->name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) {
      check(ctx, m, "name", false, "only letters, digits, '-' and '_' are allowed");
      break;
    }
  }
  std::string source;
  m.string("source", &source);
  if (ctx->ok()) {
    if (source.rfind("v4l2:", 0) == 0) {
      c->source = CameraConfig::Source::kV4l2;
      c->device = source.substr(5);
      check(ctx, m, "source", !c->device.empty(), "v4l2: needs a device, e.g. v4l2:/dev/video0");
    } else if (source.rfind("sim:", 0) == 0) {
      c->source = CameraConfig::Source::kSim;
      c->sim_scenario = source.size() > 4 ? source.substr(4) : "front";
      check(ctx, m, "source",
            c->sim_scenario == "front" || c->sim_scenario == "side" || c->sim_scenario == "rear" ||
                c->sim_scenario == "real",
            "unknown simulator scenario \"" + c->sim_scenario + "\" (front, side, rear, real)");
    } else if (source.empty() && ctx->supplies.frames) {
      c->source = CameraConfig::Source::kRecording;
    } else if (source.empty()) {
      check(ctx, m, "source", false,
            "required: v4l2:<device> or sim:<scenario> (optional only for vcalib replay of a "
            "recording)");
    } else {
      const auto colon = source.find(':');
      check(ctx, m, "source", false,
            "unknown scheme \"" +
                (colon == std::string::npos ? source : source.substr(0, colon + 1)) +
                "\" (v4l2: or sim:)");
    }
  }
  m.integer("width", &c->width);
  check(ctx, m, "width", c->width >= 16 && c->width <= 8192, "must be in 16..8192");
  m.integer("height", &c->height);
  check(ctx, m, "height", c->height >= 16 && c->height <= 8192, "must be in 16..8192");
  m.number("fps", &c->fps);
  check(ctx, m, "fps", c->fps > 0.0 && c->fps <= 1000.0, "must be in (0, 1000]");
  m.string("format", &c->format);
  check(ctx, m, "format", c->format == "GREY" || c->format == "YUYV" || c->format == "MJPG",
        "unknown pixel format \"" + c->format + "\" (GREY, YUYV, MJPG)");
  Map sim = m.sub("sim");
  sim.number("duration_s", &c->sim_duration_s);
  check(ctx, sim, "duration_s", c->sim_duration_s > 0.0 && c->sim_duration_s <= 86400.0,
        "must be in (0, 86400]");
  int64_t seed = static_cast<int64_t>(c->sim_seed);
  sim.integer("seed", &seed);
  check(ctx, sim, "seed", seed >= 0, "must be >= 0");
  c->sim_seed = static_cast<uint64_t>(seed);
  sim.boolean("realtime", &c->sim_realtime);
  sim.boolean("prerender", &c->sim_prerender);
  sim.finish();
  m.finish();
}

void parseRotation(Ctx* ctx, Map& m, const std::string& k, Eigen::Matrix3d* R) {
  YAML::Node n = m.get(k);
  if (!n.IsSequence() || n.size() != 9) {
    ctx->fail(n, m.key(k), "must be a list of 9 numbers (row-major 3x3)");
    return;
  }
  for (int i = 0; i < 9; ++i) {
    double v = 0;
    if (!YAML::convert<double>::decode(n[i], v) || !std::isfinite(v)) {
      ctx->fail(n[i], m.key(k) + "[" + std::to_string(i) + "]", "not a finite number");
      return;
    }
    (*R)(i / 3, i % 3) = v;
  }
  const double orth = (R->transpose() * *R - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-6 || std::abs(R->determinant() - 1.0) > 1e-6)
    ctx->fail(n, m.key(k), "not a rotation matrix (R^T R = I, det R = +1 within 1e-6)");
}

// yaw_deg/pitch_deg/roll_deg, or R_e; returns R_e.
Eigen::Matrix3d parseAngles(Ctx* ctx, Map& m, MountingAngles* angles) {
  const bool any_angle = m.has("yaw_deg") || m.has("pitch_deg") || m.has("roll_deg");
  if (m.has("R_e")) {
    if (any_angle) {
      ctx->fail(m.get("R_e"), m.key("R_e"), "give either R_e or yaw_deg/pitch_deg/roll_deg");
      return Eigen::Matrix3d::Identity();
    }
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    parseRotation(ctx, m, "R_e", &R);
    *angles = mountingFromRotation(R);
    return R;
  }
  m.number("yaw_deg", &angles->yaw_deg);
  m.number("pitch_deg", &angles->pitch_deg);
  m.number("roll_deg", &angles->roll_deg);
  check(ctx, m, "yaw_deg", std::abs(angles->yaw_deg) <= 360.0, "must be in [-360, 360]");
  check(ctx, m, "pitch_deg", std::abs(angles->pitch_deg) <= 90.0, "must be in [-90, 90]");
  check(ctx, m, "roll_deg", std::abs(angles->roll_deg) <= 180.0, "must be in [-180, 180]");
  return rotationFromMounting(*angles);
}

void parseVehicle(Ctx* ctx, Map m, VehicleConfig* v) {
  std::string source = "sim:";
  m.string("source", &source);
  if (ctx->ok()) {
    if (source == "none") {
      v->source = VehicleConfig::Source::kNone;
    } else if (source == "sim:" || source == "sim") {
      v->source = VehicleConfig::Source::kSim;
    } else if (source.rfind("can:", 0) == 0) {
      v->source = VehicleConfig::Source::kCan;
      v->interface = source.substr(4);
      check(ctx, m, "source", !v->interface.empty(), "can: needs an interface, e.g. can:can0");
    } else {
      const auto colon = source.find(':');
      check(ctx, m, "source", false,
            "unknown scheme \"" +
                (colon == std::string::npos ? source : source.substr(0, colon + 1)) +
                "\" (can:<interface>, sim: or none)");
    }
  }
  m.string("dbc", &v->dbc_path);
  v->dbc_path = ctx->resolve(v->dbc_path);
  if (v->source == VehicleConfig::Source::kSim && ctx->ok()) {
    // Defaults: the simulated car's mapping (overridable key by key below).
    const YAML::Node sim = YAML::Load(sim::simVehicleSignalMappingYaml());
    for (const auto& s : sim["speed_signals"]) v->signals.speed_signals.push_back(s.Scalar());
    v->signals.yaw_rate_signal = sim["yaw_rate_signal"].Scalar();
    v->signals.yaw_rate_sign = sim["yaw_rate_sign"].as<int>();
    parseSpeedUnit(sim["speed_unit"].Scalar(), &v->signals.speed_unit);
    parseYawRateUnit(sim["yaw_rate_unit"].Scalar(), &v->signals.yaw_rate_unit);
  }
  YAML::Node sig = m.get("speed_signals");
  if (sig.IsDefined() && !sig.IsNull()) {
    v->signals.speed_signals.clear();
    if (sig.IsScalar()) {
      v->signals.speed_signals.push_back(sig.Scalar());
    } else if (sig.IsSequence()) {
      for (const auto& s : sig) {
        if (!s.IsScalar()) {
          ctx->fail(s, m.key("speed_signals"), "entries must be MESSAGE.SIGNAL strings");
          break;
        }
        v->signals.speed_signals.push_back(s.Scalar());
      }
    } else {
      ctx->fail(sig, m.key("speed_signals"), "must be MESSAGE.SIGNAL or a list of them");
    }
  }
  std::string unit;
  m.string("speed_unit", &unit);
  if (!unit.empty())
    check(ctx, m, "speed_unit", parseSpeedUnit(unit, &v->signals.speed_unit),
          "unknown unit \"" + unit + "\" (km/h, m/s, mph)");
  m.number("speed_scale", &v->signals.speed_scale);
  m.string("yaw_rate_signal", &v->signals.yaw_rate_signal);
  unit.clear();
  m.string("yaw_rate_unit", &unit);
  if (!unit.empty())
    check(ctx, m, "yaw_rate_unit", parseYawRateUnit(unit, &v->signals.yaw_rate_unit),
          "unknown unit \"" + unit + "\" (deg/s, rad/s)");
  m.integer("yaw_rate_sign", &v->signals.yaw_rate_sign);
  check(ctx, m, "yaw_rate_sign", v->signals.yaw_rate_sign == 1 || v->signals.yaw_rate_sign == -1,
        "must be 1 or -1");
  m.number("yaw_rate_scale", &v->signals.yaw_rate_scale);
  m.integer("stale_timeout_ms", &v->signals.stale_timeout_ms);
  double offset_ms = static_cast<double>(v->time_offset_ns) * 1e-6;
  m.number("time_offset_ms", &offset_ms);
  if (check(ctx, m, "time_offset_ms", std::abs(offset_ms) * 1e6 <= kMaxVehicleTimeOffsetNs,
            "must be in [-1000, 1000]"))
    v->time_offset_ns = std::llround(offset_ms * 1e6);
  if (v->source == VehicleConfig::Source::kCan && ctx->ok()) {
    check(ctx, m, "dbc", !v->dbc_path.empty(), "required for a can: source");
    check(ctx, m, "speed_signals", !v->signals.speed_signals.empty(),
          "required for a can: source (MESSAGE.SIGNAL)");
  }
  std::string why;
  if (ctx->ok() && v->source != VehicleConfig::Source::kNone && !v->signals.isValid(&why))
    ctx->fail(m.node(), m.path(), why);
  for (const std::string& s : v->signals.speed_signals)
    check(ctx, m, "speed_signals", s.find('.') != std::string::npos,
          "\"" + s + "\" is not MESSAGE.SIGNAL");
  m.finish();
}

void parseGpioLine(Ctx* ctx, Map m, GpioLineConfig* g) {
  m.string("chip", &g->chip);
  YAML::Node line = m.get("line");
  if (line.IsDefined() && !line.IsNull()) {
    long long offset = 0;
    if (!line.IsScalar()) {
      ctx->fail(line, m.key("line"), "must be a line name or an offset");
    } else if (YAML::convert<long long>::decode(line, offset)) {
      if (offset < 0 || offset > 4096) ctx->fail(line, m.key("line"), "offset out of range");
      g->line_offset = static_cast<int>(offset);
    } else {
      g->line_name = line.Scalar();
    }
  }
  m.boolean("active_low", &g->active_low);
  const bool configured = m.node().IsDefined() && !m.node().IsNull();
  if (ctx->ok() && configured) {
    check(ctx, m, "chip", g->enabled(), "required when the line is configured");
    check(ctx, m, "line", g->line_offset >= 0 || !g->line_name.empty(),
          "required when the line is configured (name or offset)");
  }
  m.finish();
}

void parseAll(Ctx* ctx, const YAML::Node& root, DaemonConfig* c) {
  Map top(ctx, root, "");
  parseCamera(ctx, top.sub("camera"), &c->camera);
  top.string("intrinsics", &c->intrinsics_path);
  c->intrinsics_path = ctx->resolve(c->intrinsics_path);
  if (ctx->ok() && c->camera.source == CameraConfig::Source::kV4l2)
    check(ctx, top, "intrinsics", !c->intrinsics_path.empty(),
          "required for a v4l2: camera (an intrinsics file)");
  if (ctx->ok() && c->camera.source == CameraConfig::Source::kRecording &&
      !ctx->supplies.intrinsics)
    check(ctx, top, "intrinsics", !c->intrinsics_path.empty(),
          "required: the recording brings no intrinsics (an intrinsics file here, vcalib "
          "replay --intrinsics FILE, or intrinsics.yaml in the --frames folder; or "
          "camera.source sim:<scenario> for its camera)");

  {
    Map m = top.sub("mounting");
    if (ctx->ok() && !top.has("mounting"))
      ctx->fail(root, "mounting", "required (nominal mounting)");
    parseAngles(ctx, m, &c->nominal.angles);
    m.number("height_m", &c->nominal.height_m);
    check(ctx, m, "height_m", c->nominal.height_m > 0.05 && c->nominal.height_m < 10.0,
          "must be in (0.05, 10) m");
    if (m.has("lever_arm_x_m")) {
      double& x = c->estimator.nominal_lever_arm_x_m;
      x = 0.0;
      m.number("lever_arm_x_m", &x);
      check(ctx, m, "lever_arm_x_m", std::abs(x) <= 10.0, "must be in [-10, 10] m");
    }
    double& g = c->estimator.roll_gradient_deg_per_m_s2;
    m.number("roll_gradient_deg_per_m_s2", &g);
    check(ctx, m, "roll_gradient_deg_per_m_s2", std::abs(g) <= 5.0,
          "must be in [-5, 5] deg per m/s^2");
    m.finish();
  }
  parseVehicle(ctx, top.sub("vehicle"), &c->vehicle);
  if (ctx->ok() && c->camera.source == CameraConfig::Source::kV4l2 &&
      c->vehicle.source == VehicleConfig::Source::kSim) {
    // The simulator's CAN bus has no samples for a real camera: every pair would be stale.
    const YAML::Node vehicle = top.has("vehicle") ? top.node()["vehicle"] : YAML::Node();
    const bool given = vehicle.IsMap() && vehicle["source"].IsDefined();
    if (given)
      ctx->fail(vehicle["source"], "vehicle.source",
                "sim: (the simulator's CAN bus) cannot serve a v4l2: camera: give "
                "can:<interface> (with vehicle.dbc and the signals) or none (images only, "
                "height unknown)");
    else
      ctx->fail(vehicle.IsDefined() ? vehicle : root, "vehicle.source",
                "required for a v4l2: camera: can:<interface> (with vehicle.dbc and the "
                "signals) or none (images only, height unknown); the default sim: is only for "
                "a sim: camera");
  }
  c->gating.require_vehicle = c->vehicle.source != VehicleConfig::Source::kNone;
  {
    Map m = top.sub("gating");
    m.number("min_speed_m_s", &c->gating.min_speed_m_s);
    check(ctx, m, "min_speed_m_s", c->gating.min_speed_m_s >= 0.0, "must be >= 0");
    double yaw_deg_s = c->gating.max_yaw_rate_rad_s / kDegToRad;
    m.number("max_yaw_rate_deg_s", &yaw_deg_s);
    check(ctx, m, "max_yaw_rate_deg_s", yaw_deg_s > 0.0, "must be > 0");
    c->gating.max_yaw_rate_rad_s = yaw_deg_s * kDegToRad;
    m.number("max_accel_m_s2", &c->gating.max_accel_m_s2);
    check(ctx, m, "max_accel_m_s2", c->gating.max_accel_m_s2 > 0.0, "must be > 0");
    m.number("max_lateral_accel_m_s2", &c->gating.max_lateral_accel_m_s2);
    check(ctx, m, "max_lateral_accel_m_s2", c->gating.max_lateral_accel_m_s2 > 0.0, "must be > 0");
    double gap_ms = static_cast<double>(c->gating.max_vehicle_gap_ns) * 1e-6;
    m.number("max_vehicle_gap_ms", &gap_ms);
    check(ctx, m, "max_vehicle_gap_ms", gap_ms > 0.0 && gap_ms <= 10000.0, "must be in (0, 10000]");
    c->gating.max_vehicle_gap_ns = static_cast<int64_t>(gap_ms * 1e6);
    double wait_ms = static_cast<double>(c->gating.max_vehicle_wait_ns) * 1e-6;
    m.number("max_vehicle_wait_ms", &wait_ms);
    if (check(ctx, m, "max_vehicle_wait_ms", wait_ms >= 0.0 && wait_ms <= 1000.0,
              "must be in [0, 1000]"))
      c->gating.max_vehicle_wait_ns = std::llround(wait_ms * 1e6);
    m.finish();
  }
  {
    Map m = top.sub("estimator");
    m.string("method", &c->method);
    check(ctx, m, "method", c->method == "vcalib" || c->method == "opencv-baseline",
          "unknown method \"" + c->method + "\" (vcalib, opencv-baseline)");
    CalibratorOptions& e = c->estimator;
    std::string tracker = "klt";
    m.string("tracker", &tracker);
    check(ctx, m, "tracker", tracker == "klt" || tracker == "block_matching",
          "unknown tracker \"" + tracker + "\" (klt, block_matching)");
    e.measurer.tracker.method = tracker == "block_matching" ? TrackerOptions::Method::kBlockMatching
                                                            : TrackerOptions::Method::kKlt;
    m.boolean("pair_rotation", &e.measurer.motion.estimate_rotation);
    RectifyOptions& roi = e.measurer.rectify;
    m.numberOrDerived("road_roi_min_m", &roi.roi_min_range_m);
    m.numberOrDerived("road_roi_max_m", &roi.roi_max_range_m);
    m.numberOrDerived("road_roi_lateral_m", &roi.roi_max_lateral_m);
    check(ctx, m, "road_roi_min_m", roi.roi_min_range_m.value_or(0.0) >= 0.0,
          "must be >= 0 (or \"derived\")");
    check(ctx, m, "road_roi_max_m",
          roi.roi_max_range_m.value_or(INFINITY) > roi.roi_min_range_m.value_or(0.0),
          "must be > road_roi_min_m and > 0 (or \"derived\")");
    check(ctx, m, "road_roi_lateral_m", roi.roi_max_lateral_m.value_or(1.0) > 0.0,
          "must be > 0 (or \"derived\")");
    m.number("max_rotation_from_nominal_deg", &e.max_rotation_from_nominal_deg);
    m.number("max_height_error_frac", &e.max_height_error_frac);
    m.number("invalid_hysteresis_deg", &e.invalid_hysteresis_deg);
    m.integer("min_measurements", &e.min_measurements);
    m.number("max_spread_deg", &e.max_spread_deg);
    m.number("drift_threshold_deg", &e.drift_threshold_deg);
    m.number("drift_min_duration_s", &e.drift_min_duration_s);
    m.number("drift_window_s", &e.drift_window_s);
    m.integer("drift_min_samples", &e.drift_min_samples);
    m.number("drift_height_threshold_frac", &e.drift_height_threshold_frac);
    check(ctx, m, "max_rotation_from_nominal_deg", e.max_rotation_from_nominal_deg > 0.0,
          "must be > 0");
    check(ctx, m, "max_height_error_frac", e.max_height_error_frac > 0.0, "must be > 0");
    check(ctx, m, "invalid_hysteresis_deg", e.invalid_hysteresis_deg >= 0.0, "must be >= 0");
    check(ctx, m, "min_measurements", e.min_measurements >= 1, "must be >= 1");
    check(ctx, m, "max_spread_deg", e.max_spread_deg > 0.0, "must be > 0");
    check(ctx, m, "drift_threshold_deg", e.drift_threshold_deg > 0.0, "must be > 0");
    check(ctx, m, "drift_min_duration_s", e.drift_min_duration_s >= 0.0, "must be >= 0");
    check(ctx, m, "drift_window_s", e.drift_window_s > 0.0 && e.drift_window_s <= 600.0,
          "must be in (0, 600]");
    check(ctx, m, "drift_min_samples", e.drift_min_samples >= 1, "must be >= 1");
    check(ctx, m, "drift_height_threshold_frac", e.drift_height_threshold_frac > 0.0,
          "must be > 0");
    std::string filter = toString(e.filter);
    m.string("filter", &filter);
    check(ctx, m, "filter", parseFilter(filter, &e.filter),
          "unknown filter \"" + filter + "\" (iekf, paper003)");
    m.number("calibrated_bound_deg", &e.calibrated_bound_deg);
    m.number("calibrated_height_bound_frac", &e.calibrated_height_bound_frac);
    m.number("drift_cusum_threshold", &e.drift_cusum_threshold);
    check(ctx, m, "calibrated_bound_deg", e.calibrated_bound_deg > 0.0, "must be > 0");
    check(ctx, m, "calibrated_height_bound_frac", e.calibrated_height_bound_frac > 0.0,
          "must be > 0");
    check(ctx, m, "drift_cusum_threshold", e.drift_cusum_threshold > 0.0, "must be > 0");
    {
      Map im = m.sub("iekf");
      IekfOptions& k = e.iekf;
      im.number("track_sigma_px", &k.track_sigma_px);
      im.number("road_sigma_px", &k.road_sigma_px);
      im.number("rotation_random_walk_deg_per_sqrt_s", &k.rotation_random_walk_deg_per_sqrt_s);
      im.number("height_random_walk_frac_per_sqrt_s", &k.height_random_walk_frac_per_sqrt_s);
      im.number("body_min_sigma_deg", &k.body_min_sigma_deg);
      im.number("body_min_height_sigma_frac", &k.body_min_height_sigma_frac);
      im.number("body_time_constant_s", &k.body_time_constant_s);
      im.number("initial_sigma_deg", &k.initial_sigma_deg);
      im.number("initial_height_sigma_frac", &k.initial_height_sigma_frac);
      im.number("feature_gate_sigma", &k.feature_gate_sigma);
      im.number("pair_gate_probability", &k.pair_gate_probability);
      check(ctx, im, "track_sigma_px", k.track_sigma_px >= 0.0, "must be >= 0 (0: measured)");
      check(ctx, im, "road_sigma_px", k.road_sigma_px >= 0.0, "must be >= 0 (0: measured)");
      check(ctx, im, "rotation_random_walk_deg_per_sqrt_s",
            k.rotation_random_walk_deg_per_sqrt_s >= 0.0, "must be >= 0");
      check(ctx, im, "height_random_walk_frac_per_sqrt_s",
            k.height_random_walk_frac_per_sqrt_s >= 0.0, "must be >= 0");
      check(ctx, im, "body_min_sigma_deg", k.body_min_sigma_deg > 0.0, "must be > 0");
      check(ctx, im, "body_min_height_sigma_frac", k.body_min_height_sigma_frac > 0.0,
            "must be > 0");
      check(ctx, im, "body_time_constant_s", k.body_time_constant_s >= 0.0, "must be >= 0");
      check(ctx, im, "initial_sigma_deg", k.initial_sigma_deg > 0.0 && k.initial_sigma_deg <= 30.0,
            "must be in (0, 30]");
      check(ctx, im, "initial_height_sigma_frac",
            k.initial_height_sigma_frac > 0.0 && k.initial_height_sigma_frac <= 1.0,
            "must be in (0, 1]");
      check(ctx, im, "feature_gate_sigma", k.feature_gate_sigma > 0.0, "must be > 0");
      check(ctx, im, "pair_gate_probability",
            k.pair_gate_probability > 0.5 && k.pair_gate_probability < 1.0, "must be in (0.5, 1)");
      std::string why;
      if (ctx->ok() && !k.isValid(&why)) ctx->fail(YAML::Node(), "estimator.iekf", why);
      im.finish();
    }
    m.finish();
  }
  {
    Map m = top.sub("drift");
    m.number("warning_deg", &c->drift.warning_deg);
    m.number("alarm_deg", &c->drift.alarm_deg);
    m.number("hysteresis_deg", &c->drift.hysteresis_deg);
    std::string why;
    if (ctx->ok() && !c->drift.isValid(&why)) {
      const std::string k = why.substr(0, why.find(':'));
      ctx->fail(m.get(k.substr(k.find('.') + 1)), k, why.substr(why.find(':') + 2));
    }
    Map ref = m.sub("reference");
    if (m.has("reference") && !m.get("reference").IsNull()) {
      MountingAngles a;
      c->drift_reference = parseAngles(ctx, ref, &a);
    }
    ref.finish();
    m.finish();
  }
  {
    Map m = top.sub("output");
    m.string("lcm_url", &c->output.lcm_url);
    const std::string& url = c->output.lcm_url;
    check(ctx, m, "lcm_url",
          url.empty() || url.rfind("udpm://", 0) == 0 || url.rfind("memq://", 0) == 0 ||
              url.rfind("file://", 0) == 0,
          "unknown LCM provider in \"" + url + "\" (udpm://, memq://, file://)");
    LcmChannels& ch = c->output.channels;
    m.string("extrinsics_channel", &ch.extrinsics);
    m.string("status_channel", &ch.status);
    m.string("extrinsics_v2_channel", &ch.extrinsics_v2);
    m.string("extrinsics_v3_channel", &ch.extrinsics_v3);
    ch = ch.withDefaults(c->camera.name);
    std::string channel_key;
    const std::string channel_problem = ch.problem(&channel_key);
    check(ctx, m, channel_key, channel_problem.empty(), channel_problem);
    m.number("publish_rate_hz", &c->output.publish_rate_hz);
    check(ctx, m, "publish_rate_hz",
          c->output.publish_rate_hz > 0.0 && c->output.publish_rate_hz <= 100.0,
          "must be in (0, 100]");
    m.finish();
  }
  {
    Map m = top.sub("state");
    m.string("directory", &c->state.directory);
    c->state.directory = ctx->resolve(c->state.directory);
    m.number("save_interval_s", &c->state.save_interval_s);
    check(ctx, m, "save_interval_s", c->state.save_interval_s >= 1.0, "must be >= 1");
    m.finish();
  }
  {
    Map m = top.sub("gpio");
    parseGpioLine(ctx, m.sub("calibrated"), &c->gpio.calibrated);
    parseGpioLine(ctx, m.sub("drift_alarm"), &c->gpio.drift_alarm);
    m.finish();
  }
  std::string level = "info";
  top.string("log_level", &level);
  check(ctx, top, "log_level", parseLogLevel(level, &c->log_level),
        "unknown level \"" + level + "\" (error, warning, notice, info, debug)");
  top.finish();
}

}  // namespace

bool parseConfig(const std::string& yaml_text, const std::string& file_name,
                 const std::string& base_dir, DaemonConfig* config, std::string* why,
                 const RecordingSupplies& supplies) {
  Ctx ctx;
  ctx.file = file_name;
  ctx.base_dir = base_dir;
  ctx.supplies = supplies;
  DaemonConfig c;
  c.source_file = file_name;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    parseAll(&ctx, root, &c);
  } catch (const YAML::Exception& e) {
    std::ostringstream s;
    s << file_name;
    if (e.mark.line >= 0) s << ":" << e.mark.line + 1 << ":" << e.mark.column + 1;
    s << ": YAML: " << e.msg;
    ctx.error = s.str();
  }
  if (!ctx.ok()) {
    if (why) *why = ctx.error;
    return false;
  }
  *config = std::move(c);
  return true;
}

bool loadConfigFile(const std::string& path, DaemonConfig* config, std::string* why,
                    const RecordingSupplies& supplies) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (why) *why = path + ": cannot read the configuration file";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parseConfig(text.str(), path, dir.empty() ? "." : dir, config, why, supplies);
}

std::string effectiveStateDirectory(const StateConfig& state, const char* state_directory_env) {
  if (!state.directory.empty()) return state.directory;
  if (state_directory_env == nullptr) return "";
  const std::string env(state_directory_env);
  return env.substr(0, env.find(':'));
}

}  // namespace vcalib
