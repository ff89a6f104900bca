// The result JSON of vcalib replay (ARCHITECTURE.md contract) and the timeline entry builder.
#include "daemon/result_json.h"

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

}  // namespace

TimelineEntry timelineEntry(const Calibration& c, double t_s) {
  TimelineEntry e;
  e.t_s = t_s;
  e.status = c.status;
  e.R_VtoC = c.R_VtoC;
  e.mount = c.mount;
  e.height_m = c.height_m;
  e.spread_deg = c.spread_deg;
  return e;
}

json resultJson(const Pipeline& p, const std::vector<TimelineEntry>& timeline,
                const RunTiming& timing) {
  const Calibration& c = p.calibration();
  const PipelineCounters& n = p.counters();
  json j;
  j["status"] = toString(c.status);
  j["progress_pct"] = c.progress_pct;
  j["R_e"] = rowMajor(c.R_VtoC);
  j["mount_ypr_deg"] = {c.mount.yaw_deg, c.mount.pitch_deg, c.mount.roll_deg};
  j["height_m"] = optionalNumber(c.height_m);
  j["t_c"] = {c.t_c.x(), c.t_c.y(), c.t_c.z()};
  j["frames"] = n.frames;
  j["frame_pairs"] = n.frame_pairs;
  j["frame_pairs_used"] = n.frame_pairs_used;
  j["measurements"] = c.measurements;
  j["spread_deg"] = {c.spread_deg.x(), c.spread_deg.y(), c.spread_deg.z()};
  j["height_spread_m"] = c.height_spread_m;
  j["gate_rejections"] = p.gateRejections();
  j["estimator_rejections"] = c.rejections;
  j["drift_deg"] = optionalNumber(p.drift().driftDeg());
  j["drift_level"] = toString(p.drift().level());
  json tl = json::array();
  for (const TimelineEntry& e : timeline) {
    tl.push_back({{"t", e.t_s},
                  {"status", toString(e.status)},
                  {"R_e", rowMajor(e.R_VtoC)},
                  {"mount_ypr_deg", {e.mount.yaw_deg, e.mount.pitch_deg, e.mount.roll_deg}},
                  {"height_m", optionalNumber(e.height_m)},
                  {"spread_deg", {e.spread_deg.x(), e.spread_deg.y(), e.spread_deg.z()}}});
  }
  j["timeline"] = tl;
  const double fed = n.frame_pairs_used > 0 ? static_cast<double>(n.frame_pairs_used) : 1.0;
  j["timing"] = {{"wall_s", timing.wall_s},
                 {"frames_per_s", timing.frames_per_s},
                 {"estimator_ms_per_pair", n.process_ms_sum / fed},
                 {"stage_ms_per_pair",
                  {{"features_tracking", n.stage_ms_sum[0] / fed},
                   {"epipolar", n.stage_ms_sum[1] / fed},
                   {"rectify_disparity", n.stage_ms_sum[2] / fed},
                   {"rotation", n.stage_ms_sum[3] / fed}}}};
  return j;
}

}  // namespace vcalib
