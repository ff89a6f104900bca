// DaemonConfig: the vcalibd YAML configuration, every key validated, errors naming the key path.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "vcalib/core/drift_monitor.h"
#include "vcalib/core/gating.h"
#include "vcalib/drivers/can/vehicle_signals.h"
#include "vcalib/drivers/log.h"
#include "vcalib/drivers/output/gpio_lines.h"
#include "vcalib/drivers/output/lcm_publisher.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {

/// Exit code of vcalibd for configuration errors (sysexits.h EX_CONFIG).
inline constexpr int kExitConfig = 78;

/// `camera:` — which frames to read.
struct CameraConfig {
  /// kRecording: no camera.source, the frames come from the recording `vcalib replay` reads.
  enum class Source { kV4l2, kSim, kRecording };
  std::string name;                    ///< camera name: channels, state file, log prefix
  Source source = Source::kSim;        ///< "v4l2:<device>" or "sim:<scenario>"
  std::string device;                  ///< V4L2 device path (v4l2:)
  std::string sim_scenario = "front";  ///< simulator scenario: front, side, rear (sim:)
  int width = 640;                     ///< image width, px
  int height = 480;                    ///< image height, px
  double fps = 30.0;                   ///< frame rate, Hz
  std::string format = "GREY";         ///< V4L2 pixel format: GREY, YUYV, MJPG
  double sim_duration_s = 40.0;        ///< length of the simulated drive, s (sim:)
  uint64_t sim_seed = 1;               ///< simulator seed (sim:)
  bool sim_realtime = false;           ///< pace the simulator at fps (else as fast as possible)
  bool sim_prerender = false;  ///< render the whole drive into memory before READY (benchmarks)
};

/// `vehicle:` — where speed and yaw rate come from.
struct VehicleConfig {
  enum class Source { kNone, kCan, kSim };
  Source source = Source::kSim;  ///< "can:<interface>", "sim:" (simulated CAN bus) or "none"
  std::string interface;         ///< SocketCAN interface (can:)
  std::string dbc_path;          ///< DBC file (can:)
  VehicleSignalConfig signals;   ///< DBC signal mapping (defaults to the simulated car for sim:)
  int64_t time_offset_ns = 0;    ///< t_can = t_frame + offset for the same instant (time_offset_ms)
  /// Read the vehicle data with the estimated offset once its std is within
  /// apply_time_offset_max_std_ms (apply_estimated_time_offset).
  bool apply_estimated_time_offset = false;
  double apply_time_offset_max_std_ms = 10.0;
};

/// `output:` — LCM.
struct OutputConfig {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";  ///< also memq://, file://PATH?mode=w
  /// output.{extrinsics,status,extrinsics_v2,extrinsics_v3}_channel, the camera's defaults
  /// (LcmChannels) where not set
  LcmChannels channels;
  double publish_rate_hz = 4.0;  ///< fixed-rate publishing (plus on every status change)
};

/// `state:` — persistence.
struct StateConfig {
  std::string directory;          ///< state directory; empty: no persistence
  double save_interval_s = 30.0;  ///< periodic save (and at shutdown)
};

/// `gpio:` — status output lines (each optional).
struct GpioConfig {
  GpioLineConfig calibrated;   ///< asserted while status is "calibrated"
  GpioLineConfig drift_alarm;  ///< asserted while the drift level is "alarm"
};

/// The whole configuration of one vcalibd process.
struct DaemonConfig {
  CameraConfig camera;
  std::string intrinsics_path;  ///< intrinsics file; may be empty for sim: (scenario's camera) and
                                ///< for a recording that brings its own (RecordingSupplies)
  Mounting nominal;             ///< initial guess and default drift reference
  VehicleConfig vehicle;
  GateOptions gating;
  std::string method = "vcalib";  ///< estimator: "vcalib" or "opencv-baseline"
  CalibratorOptions estimator;
  DriftOptions drift;
  std::optional<Eigen::Matrix3d> drift_reference;  ///< empty: first converged estimate
  OutputConfig output;
  StateConfig state;
  GpioConfig gpio;
  LogLevel log_level = LogLevel::kInfo;
  std::string source_file;  ///< the file it was read from (for messages)
};

/// What a recording replayed by `vcalib replay` brings in place of configuration keys
/// (vcalibd: nothing, so camera.source is required).
struct RecordingSupplies {
  bool frames = false;      ///< camera.source may be omitted (--kitti, --frames, --video)
  bool intrinsics = false;  ///< intrinsics may be omitted (--kitti; replay --intrinsics FILE)
};

/// Parses YAML text. Relative paths are resolved against base_dir. False with *why as
/// "<file>:<line>:<column>: <key.path>: <problem>" on the first error; unknown keys are errors.
bool parseConfig(const std::string& yaml_text, const std::string& file_name,
                 const std::string& base_dir, DaemonConfig* config, std::string* why,
                 const RecordingSupplies& supplies = {});
/// Reads and parses a configuration file (relative paths relative to the file's folder).
bool loadConfigFile(const std::string& path, DaemonConfig* config, std::string* why,
                    const RecordingSupplies& supplies = {});

/// The state directory in effect: state.directory when configured, else the first entry of
/// `state_directory_env` (the value of $STATE_DIRECTORY, which systemd's StateDirectory= sets;
/// colon-separated when there are several; null or empty: none), else "" (no persistence).
std::string effectiveStateDirectory(const StateConfig& state, const char* state_directory_env);

}  // namespace vcalib
