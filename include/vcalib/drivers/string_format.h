// printf-style formatting into a std::string.
#pragma once

#include <string>

namespace vcalib {

/// Formats like std::snprintf, into a string of whatever length the result needs.
std::string stringPrintf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace vcalib
