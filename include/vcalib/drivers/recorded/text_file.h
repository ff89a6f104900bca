// Line-oriented text-file helpers for the recorded-drive readers: reading, lines, numeric fields.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vcalib::recorded {

/// Reads a whole file into *text. False (with "path: reason" in *why) when it cannot be read.
bool readTextFile(const std::string& path, std::string* text, std::string* why);

/// Splits text into lines at '\n'; a trailing '\r' is removed from each line. A final newline
/// does not produce an extra empty line. A leading UTF-8 byte-order mark is skipped.
std::vector<std::string_view> splitLines(std::string_view text);

/// Removes leading and trailing spaces, tabs and carriage returns.
std::string_view trim(std::string_view s);

/// Splits at runs of spaces, tabs or (when comma is true) single commas.
std::vector<std::string_view> splitFields(std::string_view line, bool comma = false);

/// 's' in single quotes for error messages, at most 40 characters, non-printables as '?'.
std::string quoted(std::string_view s);

/// Parses a whole field as a finite double (decimal or scientific). False on anything else.
bool parseDouble(std::string_view field, double* value);

/// Parses a whole field as a decimal int64. False on anything else (including overflow).
bool parseInt64(std::string_view field, int64_t* value);

/// Parses a line of whitespace-separated finite numbers; false with the 1-based field index and
/// its text in *why when a field is not a number.
bool parseNumbers(std::string_view line, std::vector<double>* values, std::string* why);

}  // namespace vcalib::recorded
