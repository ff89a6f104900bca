// Leveled logging to stderr with syslog "<N>" prefixes that journald understands.
#include "vcalib/drivers/log.h"

#include <unistd.h>

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <string>

namespace vcalib {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
std::atomic<int> g_prefixes{-1};  // -1: decide from isatty(stderr)
std::mutex g_mutex;
}  // namespace

void setLogLevel(LogLevel level) {
  g_level = static_cast<int>(level);
}
LogLevel logLevel() {
  return static_cast<LogLevel>(g_level.load());
}
void setLogPrefixes(bool on) {
  g_prefixes = on ? 1 : 0;
}

bool parseLogLevel(std::string_view name, LogLevel* level) {
  static constexpr std::pair<std::string_view, LogLevel> kNames[] = {
      {"error", LogLevel::kError},
      {"warning", LogLevel::kWarning},
      {"notice", LogLevel::kNotice},
      {"info", LogLevel::kInfo},
      {"debug", LogLevel::kDebug}};
  for (const auto& [n, l] : kNames) {
    if (n == name) {
      *level = l;
      return true;
    }
  }
  return false;
}

void logf(LogLevel level, std::string_view prefix, const char* fmt, ...) {
  if (static_cast<int>(level) > g_level.load()) return;
  char body[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(body, sizeof body, fmt, ap);
  va_end(ap);
  int prefixes = g_prefixes.load();
  if (prefixes < 0) prefixes = isatty(STDERR_FILENO) ? 0 : 1;
  std::string line;
  if (prefixes) {
    char tag[8];
    std::snprintf(tag, sizeof tag, "<%d>", static_cast<int>(level));
    line = tag;
  }
  if (!prefix.empty()) {
    line.append(prefix);
    line += ": ";
  }
  line += body;
  line += '\n';
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fwrite(line.data(), 1, line.size(), stderr);
}

}  // namespace vcalib
