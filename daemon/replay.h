// Replay: the daemon's pipeline on a recorded or simulated drive, deterministically, fast.
#pragma once

#include <string>

namespace vcalib {

/// Inputs and outputs of one replay (the options of `vcalib replay`).
struct ReplayOptions {
  std::string config;      ///< vcalibd configuration (YAML)
  std::string frames_dir;  ///< folder of images (+ timestamps.txt); or:
  std::string video;       ///< a video file; or:
  std::string kitti;       ///< a KITTI odometry sequence or raw drive folder; or none: sim: camera
  std::string can_log;     ///< candump -l log, decoded with vehicle.dbc and the mapping
  std::string motion_csv;  ///< motion CSV (t, speed_m_s, yaw_rate_rad_s)
  std::string intrinsics;  ///< intrinsics file; overrides the configuration's intrinsics:
  std::string output;      ///< result JSON path
  std::string lcm_log;     ///< LCM log of the messages that would have been published
  std::string viz_dir;     ///< pictures (pair overlays every 30 fed pairs, convergence plot)
  std::string method;      ///< overrides estimator.method when not empty
  bool progress = true;    ///< progress bar on a terminal (stderr)
  bool strict = false;     ///< stop at the first frame that cannot be read (else: dropped)
};

/// Runs the replay with the recording's clock: vehicle samples up to each frame's time are fed
/// before the frame. With a recording camera.source may be omitted, and intrinsics: too when the
/// recording (KITTI) or `intrinsics` gives them; timeline entries at output.publish_rate_hz of that
/// clock and on every status change. A KITTI drive (--kitti) gives its intrinsics (unless the
/// configuration names a file) and its vehicle motion (poses.txt or oxts/, unless --motion-csv or
/// --can-log is given); its frame times are times.txt / timestamps.txt, or 10 Hz. A frame that
/// is missing from the recording or cannot be decoded is dropped with a warning (its pairs are
/// frames_not_consecutive) and counted (frames_dropped), unless `strict`. A run that stops once
/// frames were read (a read error, `strict`, SIGINT or SIGTERM) still writes the result so far,
/// with "complete": false and the "stopped_reason", and returns its exit code (74 read error,
/// 128 + the signal). 0, or an exit code (78 configuration, 64 usage, 65/66 input, 73/74 output,
/// 130/143 signal) with *why.
int runReplay(const ReplayOptions& options, std::string* why);

}  // namespace vcalib
