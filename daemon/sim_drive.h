// SimDrive: the simulator as the daemon's camera and CAN bus (samples -> DBC encode -> decode).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "daemon/config.h"
#include "drivers/sim/simulator.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/vehicle_signals.h"

namespace vcalib {

/// A simulated drive per the `camera:` (sim:) and `vehicle:` (sim:) configuration.
class SimDrive {
 public:
  /// Builds the scenario (scenario preset, image size, fps, duration, seed).
  explicit SimDrive(const CameraConfig& camera);
  SimDrive(const SimDrive&) = delete;
  SimDrive& operator=(const SimDrive&) = delete;

  /// Sets up the simulated CAN bus decoder with the configured signal mapping. False with *why.
  bool configureVehicle(const VehicleSignalConfig& signals, std::string* why);

  const sim::DriveSimulator& simulator() const { return *sim_; }
  const CameraModel& camera() const { return sim_->scenario().camera; }
  int64_t frameCount() const { return sim_->frameCount(); }
  int64_t framePeriodNs() const;
  Frame render(int64_t index) const { return sim_->render(index); }
  /// Vehicle samples of [t0_ns, t1_ns) as the daemon receives them: encoded into CAN frames per
  /// the simulated car's DBC, then decoded by VehicleSignalDecoder with the configured mapping.
  std::vector<VehicleSample> vehicleSamples(int64_t t0_ns, int64_t t1_ns);
  /// CAN frames of [t0_ns, t1_ns) (for candump logs).
  std::vector<CanFrame> canFrames(int64_t t0_ns, int64_t t1_ns) const;
  const VehicleSignalStats& decoderStats() const { return decoder_.stats(); }

 private:
  std::unique_ptr<sim::DriveSimulator> sim_;
  Dbc dbc_;
  VehicleSignalDecoder decoder_;
};

/// The scenario a sim: camera configuration describes.
sim::Scenario scenarioFor(const CameraConfig& camera);

}  // namespace vcalib
