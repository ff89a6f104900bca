// The simulated vehicle's CAN bus: its DBC and the encoding of vehicle samples into CAN frames.
#pragma once

#include <string>
#include <vector>

#include "vcalib/drivers/can/can_frame.h"
#include "vcalib/estimator/types.h"

namespace vcalib::sim {

/// DBC text of the simulated vehicle: vehicle speed (km/h), four wheel speeds and yaw rate
/// (deg/s), Motorola and Intel signals with factors, offsets and quantisation like a real car.
const std::string& simVehicleDbcText();

/// YAML of the vehicle-signal mapping for that DBC (the `vehicle:` keys of the daemon config).
const std::string& simVehicleSignalMappingYaml();

/// Encodes samples into CAN frames per simVehicleDbcText() (t_ns copied from the samples).
std::vector<CanFrame> encodeVehicleSamples(const std::vector<VehicleSample>& samples);

}  // namespace vcalib::sim
