// Timestamp files of recorded drives (decimal seconds or KITTI date-time), exact to the ns.
#include "vcalib/drivers/recorded/timestamps.h"

#include <cstdio>
#include <limits>

#include "vcalib/drivers/recorded/text_file.h"

namespace vcalib::recorded {
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

bool isDigit(char c) {
  return c >= '0' && c <= '9';
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
int64_t daysFromCivil(int64_t y, int64_t m, int64_t d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

int daysInMonth(int y, int m) {
  static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return m == 2 && leap ? 29 : kDays[m - 1];
}

// Reads exactly n digits at s[pos...] into *v.
bool fixedDigits(std::string_view s, size_t pos, int n, int* v) {
  if (pos + n > s.size()) return false;
  int r = 0;
  for (int i = 0; i < n; ++i) {
    if (!isDigit(s[pos + i])) return false;
    r = r * 10 + (s[pos + i] - '0');
  }
  *v = r;
  return true;
}

// Fraction digits (after the point) -> ns, rounded half up; *carry set when it rounds to 1 s.
int64_t fractionNs(std::string_view digits, bool* carry) {
  int64_t ns = 0;
  for (size_t i = 0; i < 9; ++i) ns = ns * 10 + (i < digits.size() ? digits[i] - '0' : 0);
  if (digits.size() > 9 && digits[9] >= '5') ++ns;
  *carry = ns == 1000000000;
  return *carry ? 0 : ns;
}

}  // namespace

const char* toString(TimestampFormat format) {
  switch (format) {
    case TimestampFormat::kDecimalSeconds:
      return "decimal seconds";
    case TimestampFormat::kKittiDateTime:
      return "KITTI date-time";
  }
  return "decimal seconds";
}

bool parseDecimalSecondsNs(std::string_view s, int64_t* t_ns, std::string* why) {
  const std::string bad = "timestamp " + quoted(s) + " is not a decimal number of seconds";
  size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  // Mantissa digits without the point, and how many of them precede it.
  std::string digits;
  size_t int_len = 0;
  while (i < s.size() && isDigit(s[i])) digits += s[i++];
  int_len = digits.size();
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && isDigit(s[i])) digits += s[i++];
  }
  if (digits.empty()) return fail(why, bad);
  int64_t exponent = 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) exp_negative = s[i++] == '-';
    if (i == s.size() || !isDigit(s[i])) return fail(why, bad);
    while (i < s.size() && isDigit(s[i])) {
      exponent = exponent * 10 + (s[i++] - '0');
      if (exponent > 1000) return fail(why, "timestamp " + quoted(s) + ": exponent out of range");
    }
    if (exp_negative) exponent = -exponent;
  }
  if (i != s.size()) return fail(why, bad);
  // The first k mantissa digits (zero-padded) form the integer number of ns.
  const int64_t k = static_cast<int64_t>(int_len) + exponent + 9;
  constexpr int64_t kMax = std::numeric_limits<int64_t>::max();
  int64_t ns = 0;
  for (int64_t j = 0; j < k; ++j) {
    const int d = j < static_cast<int64_t>(digits.size()) ? digits[j] - '0' : 0;
    if (ns > (kMax - d) / 10) return fail(why, "timestamp " + quoted(s) + " is out of range");
    ns = ns * 10 + d;
    if (ns == 0 && j >= static_cast<int64_t>(digits.size())) break;  // zero stays zero
  }
  if (k >= 0 && k < static_cast<int64_t>(digits.size()) && digits[k] >= '5') {
    if (ns == kMax) return fail(why, "timestamp " + quoted(s) + " is out of range");
    ++ns;
  }
  *t_ns = negative ? -ns : ns;
  return true;
}

bool parseKittiDateTimeNs(std::string_view s, int64_t* t_ns, std::string* why) {
  const std::string bad = "timestamp " + quoted(s) + " is not a date-time YYYY-MM-DD HH:MM:SS.f";
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, se = 0;
  if (s.size() < 19 || !fixedDigits(s, 0, 4, &y) || s[4] != '-' || !fixedDigits(s, 5, 2, &mo) ||
      s[7] != '-' || !fixedDigits(s, 8, 2, &d) || (s[10] != ' ' && s[10] != 'T') ||
      !fixedDigits(s, 11, 2, &h) || s[13] != ':' || !fixedDigits(s, 14, 2, &mi) || s[16] != ':' ||
      !fixedDigits(s, 17, 2, &se))
    return fail(why, bad);
  std::string_view fraction;
  if (s.size() > 19) {
    if (s[19] != '.' || s.size() == 20) return fail(why, bad);
    fraction = s.substr(20);
    for (char c : fraction)
      if (!isDigit(c)) return fail(why, bad);
  }
  const std::string where = "timestamp " + quoted(s) + ": ";
  if (y < 1900 || y > 2200) return fail(why, where + "year out of range 1900..2200");
  if (mo < 1 || mo > 12) return fail(why, where + "month out of range 1..12");
  if (d < 1 || d > daysInMonth(y, mo)) return fail(why, where + "day out of range for the month");
  if (h > 23) return fail(why, where + "hour out of range 0..23");
  if (mi > 59) return fail(why, where + "minute out of range 0..59");
  if (se > 59) return fail(why, where + "second out of range 0..59");
  bool carry = false;
  const int64_t frac_ns = fractionNs(fraction, &carry);
  const int64_t secs = daysFromCivil(y, mo, d) * 86400 + h * 3600 + mi * 60 + se + (carry ? 1 : 0);
  *t_ns = secs * 1000000000 + frac_ns;
  return true;
}

bool parseTimestampNs(std::string_view text, int64_t* t_ns, TimestampFormat* format,
                      std::string* why) {
  const bool date = text.size() >= 10 && text[4] == '-' && text[7] == '-';
  *format = date ? TimestampFormat::kKittiDateTime : TimestampFormat::kDecimalSeconds;
  return date ? parseKittiDateTimeNs(text, t_ns, why) : parseDecimalSecondsNs(text, t_ns, why);
}

bool parseTimestampFile(std::string_view text, const std::string& name, std::vector<int64_t>* t_ns,
                        std::string* why) {
  t_ns->clear();
  const auto lines = splitLines(text);
  size_t last = lines.size();
  while (last > 0 && trim(lines[last - 1]).empty()) --last;
  if (last == 0) return fail(why, name + ": no timestamps (empty file)");
  TimestampFormat first_format = TimestampFormat::kDecimalSeconds;
  t_ns->reserve(last);
  for (size_t i = 0; i < last; ++i) {
    const std::string where = name + ":" + std::to_string(i + 1) + ": ";
    const std::string_view line = trim(lines[i]);
    if (line.empty()) return fail(why, where + "empty line between timestamps");
    int64_t t = 0;
    TimestampFormat format;
    std::string problem;
    if (!parseTimestampNs(line, &t, &format, &problem)) return fail(why, where + problem);
    if (i == 0) first_format = format;
    if (format != first_format)
      return fail(why, where + toString(format) + ", but line 1 is " + toString(first_format));
    if (i > 0 && t <= t_ns->back())
      return fail(why, where + "timestamp " + formatSeconds(t) + " s is not after line " +
                           std::to_string(i) + " (" + formatSeconds(t_ns->back()) + " s)");
    t_ns->push_back(t);
  }
  return true;
}

bool readTimestampFile(const std::string& path, std::vector<int64_t>* t_ns, std::string* why) {
  std::string text;
  if (!readTextFile(path, &text, why)) return false;
  return parseTimestampFile(text, path, t_ns, why);
}

std::string formatSeconds(int64_t t_ns) {
  const bool negative = t_ns < 0;
  // Unsigned magnitude so that INT64_MIN does not overflow.
  const uint64_t mag = negative ? 0 - static_cast<uint64_t>(t_ns) : static_cast<uint64_t>(t_ns);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(mag / 1000000000ULL),
                static_cast<unsigned long long>(mag % 1000000000ULL));
  return buf;
}

}  // namespace vcalib::recorded
