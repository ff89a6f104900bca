// The configuration's sections camera, mounting angles and rotations, vehicle and GPIO lines.
#include <cmath>
#include <string>

#include "daemon/config_yaml.h"
#include "drivers/sim/sim_can.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib::config_yaml {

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
  m.boolean("apply_estimated_time_offset", &v->apply_estimated_time_offset);
  m.number("apply_time_offset_max_std_ms", &v->apply_time_offset_max_std_ms);
  check(ctx, m, "apply_time_offset_max_std_ms",
        v->apply_time_offset_max_std_ms > 0 && v->apply_time_offset_max_std_ms <= 1000,
        "must be in (0, 1000]");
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

}  // namespace vcalib::config_yaml
