// Vehicle motion from a CSV file (t, speed_m_s, yaw_rate_rad_s) for drives without a CAN log.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vcalib/estimator/types.h"

namespace vcalib::recorded {

/// Parses motion CSV text. The first line is a header naming the columns, in any order: a time
/// column `t` or `t_s` (decimal seconds, exact to the ns) or `t_ns` (integer ns), `speed_m_s`
/// and `yaw_rate_rad_s`; other columns are ignored. Every row has as many fields as the header,
/// finite numbers, strictly increasing times. Lines starting with '#' and trailing empty lines
/// are skipped. Errors read "<name>:<line>: <problem>" (naming the column); never throws.
bool parseMotionCsv(std::string_view text, const std::string& name,
                    std::vector<VehicleSample>* samples, std::string* why);

/// Reads and parses a motion CSV file (see parseMotionCsv).
bool readMotionCsv(const std::string& path, std::vector<VehicleSample>* samples, std::string* why);

}  // namespace vcalib::recorded
