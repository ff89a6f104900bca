// vcalib monitor's JSON lines: the LCM messages as JSON objects, one line each (--json).
#include <cmath>
#include <string>

#include "daemon/monitor_view.h"

namespace vcalib::monitor {

namespace {

nlohmann::json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

template <size_t N>
nlohmann::json numbers(const double (&v)[N]) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}

std::string dumpLine(const nlohmann::json& j) {
  // Replace invalid UTF-8 (e.g. a garbled camera name) instead of throwing.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// The fields every extrinsics version has (extrinsics_t's).
template <typename Message>
nlohmann::json extrinsicsJson(const Message& m) {
  nlohmann::json j;
  j["utime"] = m.utime;
  j["camera"] = m.camera;
  j["status"] = m.status;
  j["status_name"] = statusName(m.status);
  j["progress_pct"] = number(m.progress_pct);
  j["q_VtoC"] = numbers(m.q_VtoC);
  j["R_VtoC"] = numbers(m.R_VtoC);
  j["yaw_deg"] = number(m.yaw_deg);
  j["pitch_deg"] = number(m.pitch_deg);
  j["roll_deg"] = number(m.roll_deg);
  j["height_valid"] = m.height_valid != 0;
  j["height_m"] = m.height_valid ? number(m.height_m) : nlohmann::json(nullptr);
  j["t_c"] = numbers(m.t_c);
  j["spread_deg"] = numbers(m.spread_deg);
  j["height_spread_m"] = number(m.height_spread_m);
  j["measurements"] = m.measurements;
  j["frame_pairs_used"] = m.frame_pairs_used;
  j["frames"] = m.frames;
  j["drift_deg"] = number(m.drift_deg);
  j["drift_level"] = m.drift_level;
  j["drift_level_name"] = driftLevelName(m.drift_level);
  nlohmann::json rej = nlohmann::json::object();
  const size_t n = std::min(m.rejection_reason.size(), m.rejection_count.size());
  for (size_t i = 0; i < n; ++i) rej[m.rejection_reason[i]] = m.rejection_count[i];
  j["rejections"] = rej;
  return j;
}

nlohmann::json observedJson(int8_t status) {
  switch (status) {
    case extrinsics_v3_t::OBSERVED_UNKNOWN:
      return "unknown";
    case extrinsics_v3_t::OBSERVED_OBSERVING:
      return "observing";
    case extrinsics_v3_t::OBSERVED_KNOWN:
      return "known";
  }
  return "unknown(" + std::to_string(status) + ")";
}

}  // namespace

nlohmann::json toJson(const extrinsics_t& m) {
  return extrinsicsJson(m);
}

nlohmann::json toJson(const extrinsics_v3_t& m) {
  nlohmann::json j = extrinsicsJson(m);
  j["lever_arm_x_m"] = number(m.lever_arm_x_m);
  j["lever_arm_std_m"] = number(m.lever_arm_std_m);
  j["lever_arm_status"] = observedJson(m.lever_arm_status);
  j["time_offset_ms"] = number(m.time_offset_ms);
  j["time_offset_std_ms"] = number(m.time_offset_std_ms);
  j["time_offset_status"] = observedJson(m.time_offset_status);
  j["time_offset_configured_ms"] = number(m.time_offset_configured_ms);
  j["pair_rate_deg_s"] = m.pair_rate_valid ? numbers(m.pair_rate_deg_s) : nlohmann::json(nullptr);
  j["filter"] = m.filter;
  j["std_valid"] = m.std_valid != 0;
  j["std_deg"] = numbers(m.std_deg);
  j["height_std_m"] = number(m.height_std_m);
  j["covariance"] = numbers(m.covariance);
  return j;
}

nlohmann::json toJson(const status_t& m) {
  nlohmann::json j;
  j["utime"] = m.utime;
  j["camera"] = m.camera;
  j["camera_state"] = m.camera_state;
  j["vehicle_state"] = m.vehicle_state;
  j["frame_rate_hz"] = number(m.frame_rate_hz);
  j["frames_received"] = m.frames_received;
  j["frames_dropped"] = m.frames_dropped;
  j["frames_queue_dropped"] = m.frames_queue_dropped;
  j["can_age_ms"] = m.can_age_ms < 0 ? nlohmann::json(nullptr) : number(m.can_age_ms);
  j["can_frames"] = m.can_frames;
  j["can_errors"] = m.can_errors;
  j["gated_fraction"] = number(m.gated_fraction);
  j["cpu_time_pct"] = number(m.cpu_time_pct);
  j["cpu_time_s"] = number(m.cpu_time_s);
  j["processing_ms"] = number(m.processing_ms);
  j["summary"] = m.summary;
  return j;
}

std::string jsonLine(const std::string& channel, const extrinsics_t& msg) {
  return dumpLine({{"channel", channel}, {"type", "vcalib.extrinsics_t"}, {"msg", toJson(msg)}});
}

std::string jsonLine(const std::string& channel, const extrinsics_v3_t& msg) {
  return dumpLine({{"channel", channel}, {"type", "vcalib.extrinsics_v3_t"}, {"msg", toJson(msg)}});
}

std::string jsonLine(const std::string& channel, const status_t& msg) {
  return dumpLine({{"channel", channel}, {"type", "vcalib.status_t"}, {"msg", toJson(msg)}});
}

}  // namespace vcalib::monitor
