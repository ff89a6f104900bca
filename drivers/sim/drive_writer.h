// Writes a simulated drive to disk in the recorded-drive formats that `vcalib replay` reads.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/sim/simulator.h"

namespace vcalib::sim {

/// Offset added to the drive's clock in every file written (s): the files look like a recording
/// made on 2023-11-14; frames, CAN and motion share this clock.
inline constexpr int64_t kDriveEpochS = 1700000000;

/// Writes into `dir` (created if needed): frames/%06d.png, frames/timestamps.txt (decimal
/// seconds, one per frame), intrinsics.yaml (OpenCV FileStorage: camera_matrix,
/// distortion_coefficients, image_width, image_height), can.log (candump -l, interface vcan0,
/// encoded with simVehicleDbcText()), vehicle.dbc, motion.csv (t,speed_m_s,yaw_rate_rad_s: the
/// sensor samples, on the CAN clock) and truth.csv (per frame: t, mounting yaw/pitch/roll in
/// degrees, height, true rear-axle speed and yaw rate, body pitch/roll and road pitch in degrees,
/// the camera's velocity direction vs the heading in degrees, lever arm, CAN time offset). False
/// with *why naming the file on the first failure.
bool writeDrive(const DriveSimulator& simulator, const std::string& dir, std::string* why);

}  // namespace vcalib::sim
