// vcalib monitor's view: latest messages per camera, health, text snapshots (JSON:
// monitor_json.cpp).
#include "daemon/monitor_view.h"
#include "vcalib/drivers/string_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vcalib::monitor {

namespace {

// ANSI SGR colour codes.
constexpr const char* kRed = "31";
constexpr const char* kGreen = "32";
constexpr const char* kYellow = "33";

std::string colour(const std::string& text, const char* code, bool ansi) {
  if (!ansi || code == nullptr) return text;
  return std::string("\x1b[") + code + "m" + text + "\x1b[0m";
}

const char* statusColour(int8_t status) {
  switch (status) {
    case extrinsics_t::STATUS_CALIBRATED:
      return kGreen;
    case extrinsics_t::STATUS_CALIBRATING:
    case extrinsics_t::STATUS_RECALIBRATING:
      return kYellow;
    case extrinsics_t::STATUS_INVALID:
      return kRed;
    default:
      return nullptr;
  }
}

const char* driftColour(int8_t level) {
  if (level == extrinsics_t::DRIFT_WARNING) return kYellow;
  if (level == extrinsics_t::DRIFT_ALARM) return kRed;
  return nullptr;
}

std::string heightText(const extrinsics_t& e, const extrinsics_v3_t* u) {
  if (!e.height_valid || !std::isfinite(e.height_m)) return "unknown (no speed)";
  if (u && std::isfinite(u->height_std_m))
    return stringPrintf("%.3f \u00b1 %.3f m", e.height_m, 1.96 * u->height_std_m);
  return stringPrintf("%.3f m", e.height_m);
}

/// " +1.25 deg", or " +1.25 ± 0.10 deg" with the 95% bound of sigma_deg.
std::string angleText(double value_deg, const double* sigma_deg) {
  if (sigma_deg && std::isfinite(*sigma_deg))
    return stringPrintf("%+7.2f \u00b1 %.2f deg", value_deg, 1.96 * *sigma_deg);
  return stringPrintf("%+7.2f deg", value_deg);
}

std::string canAgeText(float can_age_ms) {
  if (can_age_ms < 0) return "none yet";
  if (can_age_ms >= 10000) return stringPrintf("%.1f s", can_age_ms / 1000.0);
  return stringPrintf("%.0f ms", can_age_ms);
}

}  // namespace

int64_t CameraView::lastHeardNs() const {
  int64_t t = 0;
  if (extrinsics) t = std::max(t, extrinsics_rx_ns);
  if (status) t = std::max(t, status_rx_ns);
  if (extrinsics_v3) t = std::max(t, extrinsics_v3_rx_ns);
  return t;
}

bool MonitorModel::onExtrinsics(const std::string& channel, const extrinsics_t& msg,
                                int64_t rx_ns) {
  if (!filter_.empty() && msg.camera != filter_) return false;
  CameraView& v = cameras_[msg.camera];
  v.camera = msg.camera;
  v.extrinsics = msg;
  v.extrinsics_channel = channel;
  v.extrinsics_rx_ns = rx_ns;
  ++v.extrinsics_count;
  return true;
}

bool MonitorModel::onExtrinsicsV3(const std::string&, const extrinsics_v3_t& msg, int64_t rx_ns) {
  if (!filter_.empty() && msg.camera != filter_) return false;
  CameraView& v = cameras_[msg.camera];
  v.camera = msg.camera;
  v.extrinsics_v3 = msg;
  v.extrinsics_v3_rx_ns = rx_ns;
  return true;
}

const extrinsics_v3_t* uncertainty(const CameraView& view) {
  return view.extrinsics_v3 && view.extrinsics_v3->std_valid ? &*view.extrinsics_v3 : nullptr;
}

bool MonitorModel::onStatus(const std::string& channel, const status_t& msg, int64_t rx_ns) {
  if (!filter_.empty() && msg.camera != filter_) return false;
  CameraView& v = cameras_[msg.camera];
  v.camera = msg.camera;
  v.status = msg;
  v.status_channel = channel;
  v.status_rx_ns = rx_ns;
  ++v.status_count;
  return true;
}

void MonitorModel::onDecodeError(const std::string& channel) {
  ++decode_errors_;
  last_decode_error_channel_ = channel;
}

bool MonitorModel::everyCameraHasExtrinsics() const {
  return !cameras_.empty() && camerasWithoutExtrinsics().empty();
}

std::vector<std::string> MonitorModel::camerasWithoutExtrinsics() const {
  std::vector<std::string> out;
  for (const auto& [name, view] : cameras_)
    if (!view.extrinsics) out.push_back(name);
  return out;
}

bool RenderOptions::isValid(std::string* why) const {
  if (!(stale_after_s > 0) || !std::isfinite(stale_after_s)) {
    if (why) *why = "stale_after_s must be a positive number of seconds";
    return false;
  }
  if (progress_bar_width < 1 || progress_bar_width > 200) {
    if (why) *why = "progress_bar_width must be in 1..200";
    return false;
  }
  return true;
}

std::string statusName(int8_t status) {
  switch (status) {
    case extrinsics_t::STATUS_UNCALIBRATED:
      return "uncalibrated";
    case extrinsics_t::STATUS_CALIBRATING:
      return "calibrating";
    case extrinsics_t::STATUS_CALIBRATED:
      return "calibrated";
    case extrinsics_t::STATUS_RECALIBRATING:
      return "recalibrating";
    case extrinsics_t::STATUS_INVALID:
      return "invalid";
    default:
      return stringPrintf("unknown(%d)", status);
  }
}

std::string driftLevelName(int8_t level) {
  switch (level) {
    case extrinsics_t::DRIFT_OK:
      return "ok";
    case extrinsics_t::DRIFT_WARNING:
      return "warning";
    case extrinsics_t::DRIFT_ALARM:
      return "alarm";
    default:
      return stringPrintf("unknown(%d)", level);
  }
}

std::string progressBar(double pct, int width) {
  width = std::max(width, 0);
  if (!std::isfinite(pct)) pct = 0;
  pct = std::clamp(pct, 0.0, 100.0);
  const int filled = std::clamp(static_cast<int>(std::lround(pct / 100.0 * width)), 0, width);
  return "[" + std::string(filled, '#') + std::string(width - filled, '-') + "]";
}

double ageSeconds(const CameraView& view, int64_t now_ns) {
  const int64_t t = view.lastHeardNs();
  if (t == 0 && !view.extrinsics && !view.status) return -1.0;
  return std::max<int64_t>(0, now_ns - t) * 1e-9;
}

bool isStale(const CameraView& view, int64_t now_ns, double stale_after_s) {
  const double age = ageSeconds(view, now_ns);
  return age < 0 || age > stale_after_s;
}

std::vector<std::string> healthIssues(const CameraView& view, int64_t now_ns,
                                      double stale_after_s) {
  std::vector<std::string> issues;
  const double age = ageSeconds(view, now_ns);
  if (age < 0) {
    issues.push_back("nothing heard");
  } else if (age > stale_after_s) {
    issues.push_back(stringPrintf("stale: nothing heard for %.1f s", age));
  }
  if (view.status) {
    const status_t& s = *view.status;
    if (s.camera_state != "streaming") issues.push_back("camera " + s.camera_state);
    if (s.vehicle_state != "ok") issues.push_back("vehicle " + s.vehicle_state);
  } else {
    issues.push_back("no status message yet");
  }
  if (view.extrinsics) {
    const extrinsics_t& e = *view.extrinsics;
    if (e.status == extrinsics_t::STATUS_INVALID) issues.push_back("calibration invalid");
    if (e.drift_level == extrinsics_t::DRIFT_WARNING)
      issues.push_back(stringPrintf("drift warning (%.2f deg)", e.drift_deg));
    else if (e.drift_level == extrinsics_t::DRIFT_ALARM)
      issues.push_back(stringPrintf("drift ALARM (%.2f deg)", e.drift_deg));
  } else {
    issues.push_back("no extrinsics message yet");
  }
  return issues;
}

std::string renderCameraBlock(const CameraView& view, int64_t now_ns, const RenderOptions& opts) {
  const bool ansi = opts.ansi;
  const double age = ageSeconds(view, now_ns);
  const bool stale = isStale(view, now_ns, opts.stale_after_s);
  std::vector<std::string> lines;

  std::string head = colour(view.camera.empty() ? "(unnamed)" : view.camera, "1", ansi) + "  ";
  if (view.extrinsics) {
    const extrinsics_t& e = *view.extrinsics;
    head += colour(statusName(e.status), statusColour(e.status), ansi) + "  " +
            progressBar(e.progress_pct, opts.progress_bar_width) +
            stringPrintf(" %5.1f%%", std::isfinite(e.progress_pct) ? e.progress_pct : 0.0f);
  } else {
    head += "(no extrinsics yet)";
  }
  if (stale) head += "  " + colour("STALE", kRed, ansi);
  head += age < 0 ? "  never heard" : stringPrintf("  updated %.1f s ago", age);
  lines.push_back(head);

  if (view.extrinsics) {
    const extrinsics_t& e = *view.extrinsics;
    const extrinsics_v3_t* u = uncertainty(view);
    lines.push_back("  angles   yaw " + angleText(e.yaw_deg, u ? &u->std_deg[0] : nullptr) +
                    "  pitch " + angleText(e.pitch_deg, u ? &u->std_deg[1] : nullptr) + "  roll " +
                    angleText(e.roll_deg, u ? &u->std_deg[2] : nullptr) + "   height " +
                    heightText(e, u) +
                    (u ? "   (\u00b1: 95%, " + u->filter + " filter)" : std::string()));
    lines.push_back(
        stringPrintf("  spread   yaw %.2f  pitch %.2f  roll %.2f deg  height %.3f m"
                     "   (%d measurements, %d pairs, %lld frames)",
                     e.spread_deg[0], e.spread_deg[1], e.spread_deg[2], e.height_spread_m,
                     e.measurements, e.frame_pairs_used, static_cast<long long>(e.frames)));
    lines.push_back("  drift    " + stringPrintf("%.2f deg ", e.drift_deg) +
                    colour(driftLevelName(e.drift_level), driftColour(e.drift_level), ansi));
  }
  if (view.status) {
    const status_t& s = *view.status;
    lines.push_back(stringPrintf(
        "  camera   %s  %.1f fps  frames %lld  dropped %lld  queue-dropped %lld",
        s.camera_state.c_str(), s.frame_rate_hz, static_cast<long long>(s.frames_received),
        static_cast<long long>(s.frames_dropped), static_cast<long long>(s.frames_queue_dropped)));
    lines.push_back(stringPrintf("  vehicle  %s  CAN age %s  CAN errors %lld  gated %.1f%%",
                                 s.vehicle_state.c_str(), canAgeText(s.can_age_ms).c_str(),
                                 static_cast<long long>(s.can_errors), s.gated_fraction * 100.0) +
                    stringPrintf("  CPU %.1f%%  %.1f ms/pair", s.cpu_time_pct, s.processing_ms));
  } else {
    lines.push_back("  camera   (no status yet)");
  }
  const std::vector<std::string> issues = healthIssues(view, now_ns, opts.stale_after_s);
  std::string health = "  health   ";
  if (issues.empty()) {
    health += colour("OK", kGreen, ansi);
  } else {
    std::string joined;
    for (const std::string& i : issues) joined += (joined.empty() ? "" : "; ") + i;
    health += colour(joined, kRed, ansi);
  }
  lines.push_back(health);
  if (view.extrinsics && view.extrinsics->num_rejections > 0) {
    const extrinsics_t& e = *view.extrinsics;
    std::string rej = "  rejected";
    const size_t n = std::min(e.rejection_reason.size(), e.rejection_count.size());
    for (size_t i = 0; i < n; ++i)
      rej += stringPrintf(" %s %lld", e.rejection_reason[i].c_str(),
                          static_cast<long long>(e.rejection_count[i]));
    lines.push_back(rej);
  }

  std::string out;
  for (const std::string& l : lines) out += l + (opts.redraw ? "\x1b[K\n" : "\n");
  return out;
}

std::string renderSnapshot(const MonitorModel& model, int64_t now_ns, const RenderOptions& opts) {
  const std::string eol = opts.redraw ? "\x1b[K\n" : "\n";
  std::string out = opts.redraw ? "\x1b[H" : "";
  const std::string url = opts.url.empty() ? "LCM default URL" : opts.url;
  out += stringPrintf("vcalib monitor  %s  %zu camera(s)", url.c_str(), model.cameras().size());
  if (!model.cameraFilter().empty()) out += "  (camera " + model.cameraFilter() + ")";
  if (model.decodeErrors() > 0)
    out += colour(stringPrintf("  %lld undecodable message(s), last on %s",
                               static_cast<long long>(model.decodeErrors()),
                               model.lastDecodeErrorChannel().c_str()),
                  kYellow, opts.ansi);
  out += eol;
  if (model.cameras().empty()) {
    out += "waiting for VCALIB_EXTRINSICS_* and VCALIB_STATUS_* on " + url + eol;
    out +=
        "(nothing yet? is vcalibd running, and does this host have a multicast route, e.g. "
        "'ip route add 224.0.0.0/4 dev eth0'?)" +
        eol;
  }
  for (const auto& [name, view] : model.cameras()) {
    out += eol;
    out += renderCameraBlock(view, now_ns, opts);
  }
  if (opts.redraw) out += "\x1b[J";
  return out;
}

std::string renderCameraLine(const CameraView& view, int64_t now_ns, double stale_after_s) {
  std::string out = view.camera.empty() ? "(unnamed)" : view.camera;
  if (view.extrinsics) {
    const extrinsics_t& e = *view.extrinsics;
    out += stringPrintf(" status=%s progress=%.1f%% yaw=%.2f pitch=%.2f roll=%.2f",
                        statusName(e.status).c_str(), e.progress_pct, e.yaw_deg, e.pitch_deg,
                        e.roll_deg);
    out += e.height_valid && std::isfinite(e.height_m) ? stringPrintf(" height=%.3f", e.height_m)
                                                       : std::string(" height=unknown");
    if (const extrinsics_v3_t* u = uncertainty(view))
      out += stringPrintf(" std=%.3f/%.3f/%.3f", u->std_deg[0], u->std_deg[1], u->std_deg[2]);
    out += stringPrintf(" spread=%.2f/%.2f/%.2f drift=%.2f(%s)", e.spread_deg[0], e.spread_deg[1],
                        e.spread_deg[2], e.drift_deg, driftLevelName(e.drift_level).c_str());
  } else {
    out += " status=no-extrinsics";
  }
  if (view.status) {
    const status_t& s = *view.status;
    out += stringPrintf(" fps=%.1f dropped=%lld can_age_ms=%.0f gated=%.1f%% cpu=%.1f%%",
                        s.frame_rate_hz,
                        static_cast<long long>(s.frames_dropped + s.frames_queue_dropped),
                        s.can_age_ms, s.gated_fraction * 100.0, s.cpu_time_pct);
  }
  const double age = ageSeconds(view, now_ns);
  if (age >= 0) out += stringPrintf(" age=%.1fs", age);
  const std::vector<std::string> issues = healthIssues(view, now_ns, stale_after_s);
  if (issues.empty()) {
    out += " health=OK";
  } else {
    std::string joined;
    for (const std::string& i : issues) joined += (joined.empty() ? "" : "; ") + i;
    out += " health=\"" + joined + "\"";
  }
  return out;
}

}  // namespace vcalib::monitor
