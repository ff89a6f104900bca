// SimulatedCamera: what vcalibd's runtime needs of a simulated drive used as its camera. The
// simulator itself is linked only into the vcalib tool (`vcalib simulate`) and the tests.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "daemon/config.h"
#include "daemon/runtime_queues.h"
#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {

/// The simulator's truth at a frame.
struct SimulatedTruth {
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();
  MountingAngles mount;
  double height_m = 0.0;
};

/// A simulated drive as a FrameSource, with its pacing and its truth.
class SimulatedCamera : public FrameSource {
 public:
  /// The simulated camera's intrinsics (when the configuration names no intrinsics file).
  virtual const CameraModel& cameraModel() const = 0;
  /// Paced: frames are due at their drive time plus monotonicOffsetNs().
  virtual bool realtime() const = 0;
  /// Paced: CLOCK_MONOTONIC minus the drive's clock. Unpaced: none (its clock is its frames).
  virtual std::optional<int64_t> monotonicOffsetNs() const = 0;
  /// CPU time spent rendering frames, s.
  virtual double renderCpuS() const = 0;
  /// The truth at the newest delivered frame.
  virtual SimulatedTruth newestTruth() const = 0;
};

/// Makes the simulated drive that a `camera.source: sim:` configuration describes; its vehicle
/// samples (vehicle.source sim) go to `vehicle_input`. 0, or the exit code (78: configuration).
using SimulatedCameraFactory = std::function<int(
    const DaemonConfig& config, InputQueues* vehicle_input, std::unique_ptr<SimulatedCamera>* out)>;

}  // namespace vcalib
