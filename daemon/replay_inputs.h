// Replay's inputs: configuration, frames (recording or simulator), camera model, vehicle samples.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "daemon/config.h"
#include "daemon/replay.h"
#include "daemon/sim_drive.h"
#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

/// What one replay runs on, chosen from its options and the configuration they name.
struct ReplayInputs {
  DaemonConfig config;  ///< with the options' overrides; gating.require_vehicle as the data allow
  std::unique_ptr<FrameSource> source;  ///< a recording (--frames, --video, --kitti); or:
  std::unique_ptr<SimDrive> sim;        ///< the configured simulator (camera.source sim:)
  std::vector<VehicleSample> vehicle;   ///< the recording's vehicle samples, sorted by time
  bool sim_vehicle = false;             ///< the simulator makes the vehicle samples
  CameraModel camera;                   ///< the recording's, the file's or the simulator's
};

/// Opens the inputs: the recording replaces camera.source; a KITTI drive, --intrinsics or an image
/// folder's intrinsics.yaml the intrinsics: key; a KITTI drive's motion is its vehicle data unless
/// --motion-csv or --can-log is given. 0, or an exit code (64 usage, 65/66 input, 73 output,
/// 78 configuration) with *why.
int openReplayInputs(const ReplayOptions& options, ReplayInputs* inputs, std::string* why);

}  // namespace vcalib
