// The result JSON of vcalib replay (docs/architecture.md contract) and the timeline entry builder.
#include "daemon/result_json.h"

#include <cmath>

namespace vcalib {
namespace {

using nlohmann::json;

json rowMajor(const Eigen::Matrix3d& R) {
  json a = json::array();
  for (int r = 0; r < 3; ++r) a.push_back({R(r, 0), R(r, 1), R(r, 2)});
  return a;
}

json optionalNumber(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

json vector3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

json finiteOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

/// std_deg (yaw, pitch, roll), height_std_m and covariance (row-major 4x4 over yaw, pitch, roll
/// in deg and height in m); null where the filter has no uncertainty.
void addUncertainty(const Eigen::Vector3d& std_deg, double height_std_m,
                    const Eigen::Matrix4d& covariance, json* j) {
  (*j)["std_deg"] = std_deg.allFinite() ? vector3(std_deg) : json(nullptr);
  (*j)["height_std_m"] = finiteOrNull(height_std_m);
  if (!covariance.topLeftCorner<3, 3>().allFinite()) {
    (*j)["covariance"] = nullptr;
    return;
  }
  json rows = json::array();
  for (int r = 0; r < 4; ++r)
    rows.push_back({finiteOrNull(covariance(r, 0)), finiteOrNull(covariance(r, 1)),
                    finiteOrNull(covariance(r, 2)), finiteOrNull(covariance(r, 3))});
  (*j)["covariance"] = rows;
}

/// lever_arm_x_m and lever_arm_std_m (null while unknown), lever_arm_status.
void addLeverArm(const LeverArmEstimate& a, json* j) {
  const bool known = a.status != ObservedStatus::kUnknown;
  (*j)["lever_arm_x_m"] = known ? json(a.x_m) : json(nullptr);
  (*j)["lever_arm_std_m"] = known ? json(a.std_m) : json(nullptr);
  (*j)["lever_arm_status"] = toString(a.status);
}

}  // namespace

TimelineEntry timelineEntry(const Calibration& c, double t_s) {
  TimelineEntry e;
  e.t_s = t_s;
  e.status = c.status;
  e.R_VtoC = c.R_VtoC;
  e.mount = c.mount;
  e.height_m = c.height_m;
  e.spread_deg = c.spread_deg;
  e.std_deg = c.std_deg;
  e.height_std_m = c.height_std_m;
  e.covariance = c.covariance;
  e.lever_arm = c.lever_arm;
  if (c.pair_rotation.valid) e.pair_rate_deg_s = c.pair_rotation.rate_v_rad_s * (180.0 / M_PI);
  return e;
}

json resultJson(const Pipeline& p, const std::vector<TimelineEntry>& timeline,
                const RunTiming& timing, const RunOutcome& outcome) {
  const Calibration& c = p.calibration();
  const PipelineCounters& n = p.counters();
  json j;
  j["status"] = toString(c.status);
  j["progress_pct"] = c.progress_pct;
  j["R_e"] = rowMajor(c.R_VtoC);
  j["mount_ypr_deg"] = {c.mount.yaw_deg, c.mount.pitch_deg, c.mount.roll_deg};
  j["height_m"] = optionalNumber(c.height_m);
  j["t_c"] = vector3(c.t_c);
  j["frames"] = n.frames;
  j["frame_pairs"] = n.frame_pairs;
  j["frame_pairs_used"] = n.frame_pairs_used;
  j["curve_pairs_observed"] = n.curve_pairs_observed;
  j["measurements"] = c.measurements;
  j["frames_dropped"] = outcome.frames_dropped;
  j["complete"] = outcome.complete;
  j["stopped_reason"] = outcome.complete ? json(nullptr) : json(outcome.stopped_reason);
  j["spread_deg"] = vector3(c.spread_deg);
  j["height_spread_m"] = c.height_spread_m;
  j["filter"] = p.extras().filter;
  addUncertainty(c.std_deg, c.height_std_m, c.covariance, &j);
  j["gate_rejections"] = p.gateRejections();
  j["estimator_rejections"] = c.rejections;
  j["drift_deg"] = optionalNumber(p.drift().driftDeg());
  j["drift_level"] = toString(p.drift().level());
  addLeverArm(c.lever_arm, &j);
  j["lever_arm_samples"] = c.lever_arm.samples;
  const TimeOffsetEstimate& t = p.timeOffset();
  const bool offset_known = t.status != ObservedStatus::kUnknown;
  j["time_offset_ms"] = offset_known ? json(t.offset_ms) : json(nullptr);
  j["time_offset_std_ms"] = offset_known ? json(t.std_ms) : json(nullptr);
  j["time_offset_status"] = toString(t.status);
  j["time_offset_sign"] = "t_can = t_frame + time_offset_ms";
  j["time_offset_configured_ms"] = p.extras().time_offset_configured_ms;
  j["time_offset_applied_ms"] = p.extras().time_offset_applied_ms;
  j["time_offset_excitation_deg_s"] = t.excitation_rad_s * (180.0 / M_PI);
  json tl = json::array();
  for (const TimelineEntry& e : timeline) {
    json entry = {{"t", e.t_s},
                  {"status", toString(e.status)},
                  {"R_e", rowMajor(e.R_VtoC)},
                  {"mount_ypr_deg", {e.mount.yaw_deg, e.mount.pitch_deg, e.mount.roll_deg}},
                  {"height_m", optionalNumber(e.height_m)},
                  {"spread_deg", vector3(e.spread_deg)}};
    addUncertainty(e.std_deg, e.height_std_m, e.covariance, &entry);
    addLeverArm(e.lever_arm, &entry);
    entry["pair_rate_deg_s"] = e.pair_rate_deg_s ? vector3(*e.pair_rate_deg_s) : json(nullptr);
    tl.push_back(entry);
  }
  j["timeline"] = tl;
  const double measured = n.measuredPairs() > 0 ? static_cast<double>(n.measuredPairs()) : 1.0;
  j["timing"] = {{"wall_s", timing.wall_s},
                 {"frames_per_s", timing.frames_per_s},
                 {"estimator_ms_per_pair", n.process_ms_sum / measured},
                 {"stage_ms_per_pair",
                  {{"features_tracking", n.stage_ms_sum[0] / measured},
                   {"epipolar", n.stage_ms_sum[1] / measured},
                   {"rectify_disparity", n.stage_ms_sum[2] / measured},
                   {"rotation", n.stage_ms_sum[3] / measured}}}};
  return j;
}

}  // namespace vcalib
