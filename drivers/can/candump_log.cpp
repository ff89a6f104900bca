// candump -l log format: line parser, line formatter and file reader.
#include "vcalib/drivers/can/candump_log.h"

#include <cstdio>

namespace vcalib {

namespace {

constexpr uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG as candump prints it in the id

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool fail(std::string* why, size_t column, const std::string& msg) {
  if (why) *why = "column " + std::to_string(column + 1) + ": " + msg;
  return false;
}

bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

}  // namespace

bool parseCandumpLine(std::string_view line, CanFrame* frame, std::string* iface,
                      std::string* why) {
  *frame = CanFrame{};
  size_t i = 0;
  while (i < line.size() && isBlank(line[i])) ++i;
  if (i >= line.size() || line[i] != '(') return fail(why, i, "expected '(' of the timestamp");
  ++i;
  // Timestamp: seconds '.' fraction (candump writes 6 digits; 1..9 accepted).
  size_t sec_begin = i;
  int64_t sec = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
    if (i - sec_begin >= 12) return fail(why, i, "timestamp seconds too large");
    sec = sec * 10 + (line[i] - '0');
    ++i;
  }
  if (i == sec_begin) return fail(why, i, "expected the seconds of the timestamp");
  if (sec > 9'000'000'000) return fail(why, sec_begin, "timestamp seconds too large");
  if (i >= line.size() || line[i] != '.') return fail(why, i, "expected '.' in the timestamp");
  ++i;
  size_t frac_begin = i;
  int64_t frac_ns = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
    if (i - frac_begin >= 9) return fail(why, i, "more than 9 fractional digits in the timestamp");
    frac_ns = frac_ns * 10 + (line[i] - '0');
    ++i;
  }
  size_t digits = i - frac_begin;
  if (digits == 0) return fail(why, i, "expected the fraction of the timestamp");
  for (size_t d = digits; d < 9; ++d) frac_ns *= 10;
  if (i >= line.size() || line[i] != ')') return fail(why, i, "expected ')' after the timestamp");
  ++i;
  frame->t_ns = sec * 1'000'000'000 + frac_ns;
  // Interface name.
  if (i >= line.size() || !isBlank(line[i])) return fail(why, i, "expected a blank after ')'");
  while (i < line.size() && isBlank(line[i])) ++i;
  size_t if_begin = i;
  while (i < line.size() && !isBlank(line[i])) ++i;
  if (i == if_begin) return fail(why, i, "expected the interface name");
  if (iface) *iface = std::string(line.substr(if_begin, i - if_begin));
  while (i < line.size() && isBlank(line[i])) ++i;
  // Identifier: 3 hex digits standard, 8 extended (or an error frame with CAN_ERR_FLAG).
  size_t id_begin = i;
  uint32_t id = 0;
  while (i < line.size() && hexValue(line[i]) >= 0) {
    if (i - id_begin >= 8) return fail(why, i, "identifier longer than 8 hex digits");
    id = id * 16 + static_cast<uint32_t>(hexValue(line[i]));
    ++i;
  }
  size_t id_digits = i - id_begin;
  if (id_digits != 3 && id_digits != 8)
    return fail(why, id_begin,
                "identifier must have 3 or 8 hex digits, has " + std::to_string(id_digits));
  if (id_digits == 3) {
    if (id > 0x7FF) return fail(why, id_begin, "standard identifier above 7FF");
  } else if (id & kErrFlag) {
    frame->error = true;
    id &= ~kErrFlag;
    if (id > 0x1FFFFFFF) return fail(why, id_begin, "error frame id with flag bits above 29");
  } else {
    if (id > 0x1FFFFFFF) return fail(why, id_begin, "extended identifier above 1FFFFFFF");
    frame->extended = true;
  }
  frame->id = id;
  if (i >= line.size() || line[i] != '#') return fail(why, i, "expected '#' after the id");
  if (frame->error && i + 1 < line.size() &&
      (line[i + 1] == '#' || line[i + 1] == 'R' || line[i + 1] == 'r'))
    return fail(why, i + 1, "an error frame is neither CAN FD nor remote");
  ++i;
  size_t max_len = 8;
  if (i < line.size() && line[i] == '#') {  // CAN FD: '##' then one hex digit of flags
    ++i;
    if (i >= line.size() || hexValue(line[i]) < 0)
      return fail(why, i, "expected the CAN FD flags digit after '##'");
    frame->fd = true;
    max_len = 64;
    ++i;
  } else if (i < line.size() && (line[i] == 'R' || line[i] == 'r')) {
    frame->remote = true;
    ++i;
    if (i < line.size() && hexValue(line[i]) >= 0) {  // "R<len>"
      int n = hexValue(line[i]);
      if (n > 8) return fail(why, i, "remote frame length above 8");
      frame->len = static_cast<uint8_t>(n);
      ++i;
    }
  }
  if (!frame->remote) {
    size_t n = 0;
    while (i < line.size() && hexValue(line[i]) >= 0) {
      if (i + 1 >= line.size() || hexValue(line[i + 1]) < 0)
        return fail(why, i, "odd number of hex digits in the data");
      if (n >= max_len) return fail(why, i, "more than " + std::to_string(max_len) + " data bytes");
      frame->data[n++] = static_cast<uint8_t>(hexValue(line[i]) * 16 + hexValue(line[i + 1]));
      i += 2;
    }
    if (frame->fd && n > 8 && n != 12 && n != 16 && n != 20 && n != 24 && n != 32 && n != 48 &&
        n != 64)
      return fail(why, i, "CAN FD length " + std::to_string(n) + " is not a valid FD length");
    frame->len = static_cast<uint8_t>(n);
    if (!frame->fd && n == 8 && i < line.size() && line[i] == '_') {  // len8_dlc "_<dlc>"
      if (i + 1 >= line.size() || hexValue(line[i + 1]) < 9)
        return fail(why, i, "expected a DLC 9..F after '_'");
      i += 2;
    }
  }
  // Optional direction flag of newer candump versions (" R" / " T"), then nothing.
  while (i < line.size() && isBlank(line[i])) ++i;
  if (i < line.size() && (line[i] == 'R' || line[i] == 'T') && i + 1 == line.size()) ++i;
  while (i < line.size() && isBlank(line[i])) ++i;
  if (i != line.size()) return fail(why, i, "unexpected '" + std::string(1, line[i]) + "'");
  return true;
}

std::string formatCandumpLine(const CanFrame& frame, std::string_view iface) {
  char ts[48];
  int64_t t = frame.t_ns < 0 ? 0 : frame.t_ns;
  std::snprintf(ts, sizeof ts, "(%lld.%06lld) ", static_cast<long long>(t / 1'000'000'000),
                static_cast<long long>(t % 1'000'000'000 / 1000));
  std::string s = ts;
  s += iface;
  s += ' ';
  if (frame.error) {
    char id[16];
    std::snprintf(id, sizeof id, "%08X#", frame.id | kErrFlag);
    s += id;
    for (int i = 0; i < frame.len && i < 8; ++i) {
      std::snprintf(id, sizeof id, "%02X", frame.data[static_cast<size_t>(i)]);
      s += id;
    }
    return s;
  }
  s += toCandumpString(frame);
  if (frame.remote && !frame.fd && frame.len > 0) s += static_cast<char>('0' + frame.len);
  return s;
}

CandumpReader::CandumpReader(std::string path) : path_(std::move(path)) {}

bool CandumpReader::open(std::string* why) {
  close();
  in_.open(path_, std::ios::binary);
  if (!in_) {
    if (why) *why = path_ + ": cannot open the file";
    return false;
  }
  return true;
}

void CandumpReader::close() {
  if (in_.is_open()) in_.close();
  in_.clear();
  line_ = 0;
}

CandumpReader::Result CandumpReader::next(CanFrame* frame, std::string* iface, std::string* why) {
  if (!in_.is_open()) {
    if (why) *why = path_ + ": not open";
    return Result::kError;
  }
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    bool blank = true;
    for (char c : line) blank = blank && isBlank(c);
    if (blank) continue;
    std::string err;
    if (!parseCandumpLine(line, frame, iface, &err)) {
      if (why) *why = path_ + ":" + std::to_string(line_) + ": " + err;
      return Result::kError;
    }
    return Result::kFrame;
  }
  if (in_.bad()) {
    if (why) *why = path_ + ": read error after line " + std::to_string(line_);
    return Result::kError;
  }
  return Result::kEnd;
}

}  // namespace vcalib
