// vcalib monitor's view: latest messages per camera, health, text snapshots and JSON lines.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vcalib/extrinsics_t.hpp"
#include "vcalib/extrinsics_v3_t.hpp"
#include "vcalib/status_t.hpp"

namespace vcalib::monitor {

/// What the monitor last heard from one camera. Receive times are the monitor's own
/// CLOCK_MONOTONIC (the daemon's utime may be on another clock, e.g. in replay).
struct CameraView {
  std::string camera;                      ///< camera name from the messages
  std::optional<extrinsics_t> extrinsics;  ///< newest extrinsics message
  std::string extrinsics_channel;          ///< the channel it came on
  int64_t extrinsics_rx_ns = 0;            ///< when it arrived, monitor clock, ns
  int64_t extrinsics_count = 0;            ///< extrinsics messages received
  /// Newest extrinsics_v3_t (a daemon that publishes it): the estimate's uncertainty.
  std::optional<extrinsics_v3_t> extrinsics_v3;
  int64_t extrinsics_v3_rx_ns = 0;  ///< when it arrived, monitor clock, ns
  std::optional<status_t> status;   ///< newest status message
  std::string status_channel;       ///< the channel it came on
  int64_t status_rx_ns = 0;         ///< when it arrived, monitor clock, ns
  int64_t status_count = 0;         ///< status messages received

  /// Receive time of the newest message of either kind (0 when none).
  int64_t lastHeardNs() const;
};

/// The monitor's state: one CameraView per camera name, sorted by name.
class MonitorModel {
 public:
  /// camera_filter: only messages whose camera field equals it are kept ("" = all).
  explicit MonitorModel(std::string camera_filter = "") : filter_(std::move(camera_filter)) {}

  /// Stores msg as the newest extrinsics of msg.camera; false if the filter drops it.
  bool onExtrinsics(const std::string& channel, const extrinsics_t& msg, int64_t rx_ns);
  /// Stores msg as the newest extrinsics_v3_t of msg.camera; false if the filter drops it.
  bool onExtrinsicsV3(const std::string& channel, const extrinsics_v3_t& msg, int64_t rx_ns);
  /// Stores msg as the newest status of msg.camera; false if the filter drops it.
  bool onStatus(const std::string& channel, const status_t& msg, int64_t rx_ns);
  /// Counts a message that could not be decoded on a subscribed channel.
  void onDecodeError(const std::string& channel);

  const std::map<std::string, CameraView>& cameras() const { return cameras_; }
  /// At least one camera was heard and every camera heard has sent extrinsics.
  bool everyCameraHasExtrinsics() const;
  /// Cameras heard from (status) that have sent no extrinsics yet.
  std::vector<std::string> camerasWithoutExtrinsics() const;
  int64_t decodeErrors() const { return decode_errors_; }
  const std::string& lastDecodeErrorChannel() const { return last_decode_error_channel_; }
  const std::string& cameraFilter() const { return filter_; }

 private:
  std::string filter_;
  std::map<std::string, CameraView> cameras_;
  int64_t decode_errors_ = 0;
  std::string last_decode_error_channel_;
};

/// How snapshots are drawn.
struct RenderOptions {
  bool ansi = false;            ///< ANSI colours (only for a terminal)
  bool redraw = false;          ///< ANSI in-place redraw: cursor home, clear to end of line/screen
  double stale_after_s = 2.0;   ///< a camera is stale when nothing was heard for longer
  int progress_bar_width = 30;  ///< characters inside the brackets
  std::string url;              ///< LCM URL shown in the header

  bool isValid(std::string* why) const;
};

/// "uncalibrated", "calibrating", "calibrated", "recalibrating", "invalid" or "unknown(N)".
std::string statusName(int8_t status);
/// "ok", "warning", "alarm" or "unknown(N)".
std::string driftLevelName(int8_t level);
/// "[#####-----]" with round(pct / 100 * width) '#' (pct clamped to 0..100; NaN counts as 0).
std::string progressBar(double pct, int width);
/// Seconds since the camera was last heard, or a negative value if it never was.
double ageSeconds(const CameraView& view, int64_t now_ns);
/// Nothing heard from the camera for more than stale_after_s.
bool isStale(const CameraView& view, int64_t now_ns, double stale_after_s);
/// Problems a technician must act on (stale, camera/vehicle state, invalid, drift, drops,
/// rejected messages); empty when healthy.
std::vector<std::string> healthIssues(const CameraView& view, int64_t now_ns, double stale_after_s);

/// The newest extrinsics_v3_t of view when it carries an uncertainty (std_valid), else nullptr.
const extrinsics_v3_t* uncertainty(const CameraView& view);

/// A multi-line block for one camera (status, progress, angles and height with their 95% bounds
/// when extrinsics_v3_t carries them, spread, drift, health, frame rate, drops, CAN age, gated %,
/// CPU %, last update age).
std::string renderCameraBlock(const CameraView& view, int64_t now_ns, const RenderOptions& opts);
/// The whole screen: a header and one block per camera (or a hint when nothing arrived).
/// With opts.redraw it starts with cursor-home and clears old text, for in-place redraw.
std::string renderSnapshot(const MonitorModel& model, int64_t now_ns, const RenderOptions& opts);
/// One plain line per camera (for logs, when stdout is not a terminal).
std::string renderCameraLine(const CameraView& view, int64_t now_ns, double stale_after_s);

/// Every field of the message as JSON; height_m is null when height_valid is false, NaN
/// values become null, rejections become an object {reason: count}.
nlohmann::json toJson(const extrinsics_t& msg);
/// As toJson(extrinsics_t), plus v2's and v3's fields.
nlohmann::json toJson(const extrinsics_v3_t& msg);
nlohmann::json toJson(const status_t& msg);
/// One JSON line (no newline): {"channel": ..., "type": "vcalib.extrinsics_t", "msg": {...}}.
std::string jsonLine(const std::string& channel, const extrinsics_t& msg);
std::string jsonLine(const std::string& channel, const extrinsics_v3_t& msg);
std::string jsonLine(const std::string& channel, const status_t& msg);

}  // namespace vcalib::monitor
