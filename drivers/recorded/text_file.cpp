// Line-oriented text-file helpers for the recorded-drive readers: reading, lines, numeric fields.
#include "vcalib/drivers/recorded/text_file.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace vcalib::recorded {

bool readTextFile(const std::string& path, std::string* text, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (why) *why = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    if (why) *why = path + ": read error";
    return false;
  }
  *text = ss.str();
  return true;
}

std::vector<std::string_view> splitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;  // UTF-8 byte-order mark
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

std::string_view trim(std::string_view s) {
  constexpr std::string_view kSpace = " \t\r";
  const size_t b = s.find_first_not_of(kSpace);
  if (b == std::string_view::npos) return {};
  const size_t e = s.find_last_not_of(kSpace);
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> splitFields(std::string_view line, bool comma) {
  std::vector<std::string_view> fields;
  if (comma) {
    size_t start = 0;
    while (true) {
      const size_t end = line.find(',', start);
      fields.push_back(trim(line.substr(start, end == std::string_view::npos ? end : end - start)));
      if (end == std::string_view::npos) break;
      start = end + 1;
    }
    return fields;
  }
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) fields.push_back(line.substr(b, i - b));
  }
  return fields;
}

std::string quoted(std::string_view s) {
  constexpr size_t kMax = 40;
  std::string out = "'";
  for (char c : s.substr(0, kMax)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (s.size() > kMax) out += "...";
  return out + "'";
}

bool parseDouble(std::string_view field, double* value) {
  if (field.empty()) return false;
  const char* b = field.data();
  const char* e = b + field.size();
  if (*b == '+') {  // from_chars rejects a leading '+'
    ++b;
    if (b == e || *b == '+' || *b == '-') return false;
  }
  double v = 0;
  const auto r = std::from_chars(b, e, v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool parseInt64(std::string_view field, int64_t* value) {
  const char* b = field.data();
  const char* e = b + field.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  int64_t v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return false;
  *value = v;
  return true;
}

bool parseNumbers(std::string_view line, std::vector<double>* values, std::string* why) {
  values->clear();
  const auto fields = splitFields(line);
  for (size_t i = 0; i < fields.size(); ++i) {
    double v = 0;
    if (!parseDouble(fields[i], &v)) {
      if (why)
        *why =
            "field " + std::to_string(i + 1) + " " + quoted(fields[i]) + " is not a finite number";
      return false;
    }
    values->push_back(v);
  }
  return true;
}

}  // namespace vcalib::recorded
