// DaemonConfig: the vcalibd YAML configuration, every key validated, errors naming the key path.
#include "daemon/config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "daemon/config_yaml.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/drivers/output/lcm_publisher.h"

namespace vcalib {
namespace {

using namespace config_yaml;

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
    double& gs = c->estimator.roll_gradient_std_deg_per_m_s2;
    m.number("roll_gradient_std_deg_per_m_s2", &gs);
    check(ctx, m, "roll_gradient_std_deg_per_m_s2", gs >= 0.0 && gs <= 5.0,
          "must be in [0, 5] deg per m/s^2");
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
    PairMotionOptions& pm = e.measurer.motion;
    std::string rotation_source = pm.refine_rotation ? "images" : "vehicle";
    m.string("pair_rotation_source", &rotation_source);
    check(ctx, m, "pair_rotation_source",
          rotation_source == "images" || rotation_source == "vehicle",
          "unknown source \"" + rotation_source + "\" (images, vehicle)");
    pm.refine_rotation = rotation_source != "vehicle";
    double tilt_deg_s = pm.prior_tilt_rate_sigma_rad_s * (180.0 / M_PI);
    m.number("pair_tilt_rate_sigma_deg_s", &tilt_deg_s);
    if (check(ctx, m, "pair_tilt_rate_sigma_deg_s", tilt_deg_s > 0.0 && tilt_deg_s <= 30.0,
              "must be in (0, 30]"))
      pm.prior_tilt_rate_sigma_rad_s = tilt_deg_s * (M_PI / 180.0);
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
      im.number("speed_scale_std_frac", &k.speed_scale_std_frac);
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
      check(ctx, im, "speed_scale_std_frac",
            k.speed_scale_std_frac >= 0.0 && k.speed_scale_std_frac <= 0.2, "must be in [0, 0.2]");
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
