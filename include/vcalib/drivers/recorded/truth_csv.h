// Ground-truth mounting per frame from truth.csv (simulator drives), for checking replay results.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vcalib/estimator/mounting.h"

namespace vcalib::recorded {

/// The true mounting and motion at one frame.
struct MountingTruthSample {
  int64_t t_ns = 0;             ///< frame time, ns, on the drive's clock
  MountingAngles mount;         ///< true mounting angles, degrees
  double height_m = 0.0;        ///< true camera height, m
  double speed_m_s = 0.0;       ///< true speed, m/s
  double yaw_rate_rad_s = 0.0;  ///< true yaw rate, rad/s
};

/// Parses truth CSV text with the header t,yaw_deg,pitch_deg,roll_deg,height_m,speed_m_s,
/// yaw_rate_rad_s (columns in any order, others ignored; t in decimal seconds), strictly
/// increasing times. Errors read "<name>:<line>: <problem>" naming the column; never throws.
bool parseTruthCsv(std::string_view text, const std::string& name,
                   std::vector<MountingTruthSample>* samples, std::string* why);

/// Reads and parses a truth CSV file (see parseTruthCsv).
bool readTruthCsv(const std::string& path, std::vector<MountingTruthSample>* samples,
                  std::string* why);

}  // namespace vcalib::recorded
