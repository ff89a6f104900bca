// Logic of the dbc-info and can-decode subcommands (listing a DBC, decoding a candump log to CSV).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "vcalib/drivers/can/dbc.h"

namespace vcalib {

/// Human-readable listing: counts, then each message with its signals and diagnostics.
void writeDbcInfoText(const Dbc& dbc, const std::vector<DbcDiagnostic>& diags, std::ostream& out);

/// The same as one JSON object: {"file", "messages": n, "signals": n, "warnings": n, "errors": n,
/// "message_list": [{"id", "extended", "name", "dlc", "transmitter", "signals": [...]}, ...]}.
void writeDbcInfoJson(const Dbc& dbc, const std::string& file,
                      const std::vector<DbcDiagnostic>& diags, std::ostream& out);

/// Counters of decodeCandumpToCsv.
struct CanDecodeStats {
  uint64_t frames = 0;                ///< frames read from the log
  uint64_t rows = 0;                  ///< CSV rows written
  uint64_t decode_errors = 0;         ///< selected signals that did not fit in their frame
  std::vector<std::string> warnings;  ///< first decode errors, "file:line: ..." (at most 20)
};

/// Writes "t,signal,value" CSV rows (t in seconds with 6 decimals, as in the log; signal as
/// MESSAGE.SIGNAL) of the selected signals for every frame of the log. False with *why when a
/// selected name is not MESSAGE.SIGNAL of the DBC, the log cannot be read, or a log line is
/// malformed (naming file and line). Frames too short for a signal are counted, not fatal.
bool decodeCandumpToCsv(const Dbc& dbc, const std::string& log_path,
                        const std::vector<std::string>& signals, std::ostream& out,
                        CanDecodeStats* stats, std::string* why);

/// Shortest text that reads back as the same double ("0.1", "12.34", "-3").
std::string formatDouble(double value);

}  // namespace vcalib
