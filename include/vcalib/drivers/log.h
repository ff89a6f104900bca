// Leveled logging to stderr with syslog "<N>" prefixes that journald understands.
#pragma once

#include <string_view>

namespace vcalib {

/// syslog priorities, as journald reads them from "<N>" line prefixes.
enum class LogLevel { kError = 3, kWarning = 4, kNotice = 5, kInfo = 6, kDebug = 7 };

/// Messages above this level are dropped (default kInfo).
void setLogLevel(LogLevel level);
LogLevel logLevel();
/// Parses "error", "warning", "notice", "info", "debug"; false on anything else.
bool parseLogLevel(std::string_view name, LogLevel* level);
/// "<N>" prefixes on (journald, default when stderr is not a terminal) or off.
void setLogPrefixes(bool on);

/// Writes one line: "<N>prefix: message". Thread-safe; never throws.
void logf(LogLevel level, std::string_view prefix, const char* fmt, ...)
    __attribute__((format(printf, 3, 4)));

}  // namespace vcalib

#define VCALIB_LOG_ERROR(prefix, ...) \
  ::vcalib::logf(::vcalib::LogLevel::kError, prefix, __VA_ARGS__)
#define VCALIB_LOG_WARN(prefix, ...) \
  ::vcalib::logf(::vcalib::LogLevel::kWarning, prefix, __VA_ARGS__)
#define VCALIB_LOG_NOTICE(prefix, ...) \
  ::vcalib::logf(::vcalib::LogLevel::kNotice, prefix, __VA_ARGS__)
#define VCALIB_LOG_INFO(prefix, ...) ::vcalib::logf(::vcalib::LogLevel::kInfo, prefix, __VA_ARGS__)
#define VCALIB_LOG_DEBUG(prefix, ...) \
  ::vcalib::logf(::vcalib::LogLevel::kDebug, prefix, __VA_ARGS__)
