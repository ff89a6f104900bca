// RuntimeSources: vcalibd's camera and vehicle inputs, opened as the configuration names them.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "daemon/config.h"
#include "daemon/runtime_queues.h"
#include "daemon/simulated_camera.h"
#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/socketcan.h"
#include "vcalib/drivers/can/vehicle_signals.h"

namespace vcalib {

/// The camera (camera.source: a V4L2 device or the simulated drive) and the CAN bus with its
/// decoder (vehicle.source can). A simulated vehicle comes with the simulated camera.
class RuntimeSources {
 public:
  /// Opens the camera and the vehicle input. `simulated`: the camera when camera.source is sim:
  /// (it hands the simulated vehicle's samples to its InputQueues), else null. A CAN bus that
  /// does not open yet is not an error (it keeps reopening), nor is a disconnected camera. 0, or
  /// the exit code: 78 (configuration: the DBC, the signal mapping, the camera's format), 74
  /// (camera I/O).
  int open(const DaemonConfig& config, std::unique_ptr<SimulatedCamera> simulated);
  /// Closes the camera (last at exit: its stream-off can take a driver a while).
  void closeCamera();

  FrameSource& camera() { return *camera_; }
  const FrameSource& camera() const { return *camera_; }
  /// The camera when it is the simulated drive (its truth), else null.
  const SimulatedCamera* sim() const { return sim_; }
  /// The CAN bus, null unless vehicle.source is can.
  SocketCanBus* can() { return can_.get(); }
  bool hasCan() const { return can_ != nullptr; }
  /// CAN frames -> vehicle samples (vehicle.source can).
  VehicleSignalDecoder& decoder() { return decoder_; }

  /// Frames come at their own pace (a camera, a paced simulated drive). Else the capture thread
  /// waits for the processing thread instead of letting the queue drop frames.
  bool realtime() const { return !sim_ || sim_->realtime(); }
  /// CLOCK_MONOTONIC minus the camera's frame clock: 0 for V4L2 (its timestamps are
  /// monotonic), the start offset of a paced simulated drive; none for an unpaced one (its clock
  /// is its frames).
  std::optional<int64_t> monotonicOffsetNs() const {
    return sim_ ? sim_->monotonicOffsetNs() : std::optional<int64_t>(0);
  }

 private:
  int openCamera(const DaemonConfig& config);
  int openCan(const VehicleConfig& vehicle);

  std::unique_ptr<FrameSource> camera_;
  SimulatedCamera* sim_ = nullptr;  ///< camera_, when it is the simulated drive
  std::unique_ptr<SocketCanBus> can_;
  Dbc dbc_;
  VehicleSignalDecoder decoder_;
};

}  // namespace vcalib
