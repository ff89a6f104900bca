// Timestamp files of recorded drives (decimal seconds or KITTI date-time), exact to the ns.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vcalib::recorded {

enum class TimestampFormat {
  kDecimalSeconds,  ///< "1317354456.123456789", "0.1", "1.036224e-01" (KITTI odometry times.txt)
  kKittiDateTime,   ///< "2011-09-26 13:02:25.964389445" (KITTI raw; read as UTC)
};
const char* toString(TimestampFormat format);

/// Decimal seconds (optional sign, fraction and exponent) -> ns, from the digits (no double
/// rounding); digits below 1 ns are rounded half up. False with the problem in *why.
bool parseDecimalSecondsNs(std::string_view text, int64_t* t_ns, std::string* why);

/// "YYYY-MM-DD HH:MM:SS[.fraction]" (or 'T' between date and time) -> ns since 1970-01-01 UTC.
/// Fields are range-checked (month, day of that month, hour, minute, second). False with *why.
bool parseKittiDateTimeNs(std::string_view text, int64_t* t_ns, std::string* why);

/// Parses either format (detected from the text); *format receives the one found.
bool parseTimestampNs(std::string_view text, int64_t* t_ns, TimestampFormat* format,
                      std::string* why);

/// Parses a timestamp file's content: one timestamp per line, all in one format, strictly
/// increasing; trailing empty lines are allowed, empty lines in between are not. Errors read
/// "<name>:<line>: <problem>". Never throws, for any bytes.
bool parseTimestampFile(std::string_view text, const std::string& name, std::vector<int64_t>* t_ns,
                        std::string* why);

/// Reads and parses a timestamp file (see parseTimestampFile).
bool readTimestampFile(const std::string& path, std::vector<int64_t>* t_ns, std::string* why);

/// Formats ns as decimal seconds with 9 fractional digits ("-0.500000000" for -5e8).
std::string formatSeconds(int64_t t_ns);

}  // namespace vcalib::recorded
