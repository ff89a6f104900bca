// Reader and writer of candump -l log files: "(sec.usec) iface ID#DATA", FD "ID##F..", remote
// "ID#R".
#pragma once

#include <fstream>
#include <string>
#include <string_view>

#include "vcalib/drivers/can/can_frame.h"

namespace vcalib {

/// Parses one non-blank log line into frame (t_ns = sec * 1e9 + fraction) and iface. False with
/// *why (naming the column) on a malformed line.
bool parseCandumpLine(std::string_view line, CanFrame* frame, std::string* iface, std::string* why);

/// One log line for frame, as candump -l writes it (no newline).
std::string formatCandumpLine(const CanFrame& frame, std::string_view iface);

/// Reads a candump -l log file frame by frame. Blank lines are skipped; a malformed line is an
/// error naming the file and line.
class CandumpReader {
 public:
  enum class Result { kFrame, kEnd, kError };

  explicit CandumpReader(std::string path);
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  /// Opens the file. False (with *why) when it cannot be read.
  bool open(std::string* why);
  void close();

  /// The next frame; kEnd at the end of the file; kError (with *why "file:line: ...") on a
  /// malformed line (reading may continue with the next line).
  Result next(CanFrame* frame, std::string* iface, std::string* why);

  /// Line number of the line last read (1-based, 0 before the first).
  int lineNumber() const { return line_; }

 private:
  std::string path_;
  std::ifstream in_;
  int line_ = 0;
};

}  // namespace vcalib
