// SimDrive: the simulator as the daemon's camera and CAN bus (samples -> DBC encode -> decode).
#include "daemon/sim_drive.h"

#include <cmath>

#include "drivers/sim/sim_can.h"

namespace vcalib {

sim::Scenario scenarioFor(const CameraConfig& c) {
  sim::Scenario s = sim::scenarioByName(c.sim_scenario, c.width, c.height);
  s.fps = c.fps;
  s.seed = c.sim_seed;
  // Stretch or shorten the preset's motion profile to the configured duration.
  double total = 0.0;
  for (const auto& seg : s.motion) total += seg.duration_s;
  if (total > 0.0) {
    for (auto& seg : s.motion) seg.duration_s *= c.sim_duration_s / total;
  }
  return s;
}

SimDrive::SimDrive(const CameraConfig& camera)
    : sim_(std::make_unique<sim::DriveSimulator>(scenarioFor(camera))) {}

int64_t SimDrive::framePeriodNs() const {
  return static_cast<int64_t>(std::llround(1e9 / sim_->scenario().fps));
}

bool SimDrive::configureVehicle(const VehicleSignalConfig& signals, std::string* why) {
  std::vector<DbcDiagnostic> diags;
  if (!parseDbc(sim::simVehicleDbcText(), "sim_vehicle.dbc", &dbc_, &diags)) {
    if (why) *why = diags.empty() ? "sim_vehicle.dbc: parse error" : diags.front().toString();
    return false;
  }
  return decoder_.configure(dbc_, signals, why);
}

std::vector<CanFrame> SimDrive::canFrames(int64_t t0_ns, int64_t t1_ns) const {
  return sim::encodeVehicleSamples(sim_->vehicleSamples(t0_ns, t1_ns));
}

std::vector<VehicleSample> SimDrive::vehicleSamples(int64_t t0_ns, int64_t t1_ns) {
  std::vector<VehicleSample> out;
  for (const CanFrame& f : canFrames(t0_ns, t1_ns)) {
    if (auto s = decoder_.decode(f)) out.push_back(*s);
  }
  return out;
}

}  // namespace vcalib
