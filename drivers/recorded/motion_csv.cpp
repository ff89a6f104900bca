// Vehicle motion from a CSV file (t, speed_m_s, yaw_rate_rad_s) for drives without a CAN log.
#include "vcalib/drivers/recorded/motion_csv.h"

#include "vcalib/drivers/recorded/text_file.h"
#include "vcalib/drivers/recorded/timestamps.h"

namespace vcalib::recorded {
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

}  // namespace

bool parseMotionCsv(std::string_view text, const std::string& name,
                    std::vector<VehicleSample>* samples, std::string* why) {
  samples->clear();
  const auto lines = splitLines(text);
  size_t last = lines.size();
  while (last > 0 && trim(lines[last - 1]).empty()) --last;
  size_t i = 0;
  while (i < last && trim(lines[i]).rfind('#', 0) == 0) ++i;
  if (i == last) return fail(why, name + ": no header line (t,speed_m_s,yaw_rate_rad_s)");
  const auto header = splitFields(lines[i], true);
  const std::string header_at = name + ":" + std::to_string(i + 1) + ": ";
  int col_t = -1, col_speed = -1, col_yaw = -1;
  bool t_is_ns = false;
  for (size_t c = 0; c < header.size(); ++c) {
    int* slot = nullptr;
    if (header[c] == "t" || header[c] == "t_s" || header[c] == "t_ns") {
      slot = &col_t;
      t_is_ns = header[c] == "t_ns";
    } else if (header[c] == "speed_m_s") {
      slot = &col_speed;
    } else if (header[c] == "yaw_rate_rad_s") {
      slot = &col_yaw;
    }
    if (!slot) continue;
    if (*slot >= 0) return fail(why, header_at + "column " + quoted(header[c]) + " appears twice");
    *slot = static_cast<int>(c);
  }
  if (col_t < 0) return fail(why, header_at + "header has no time column (t, t_s or t_ns)");
  if (col_speed < 0) return fail(why, header_at + "header has no column speed_m_s");
  if (col_yaw < 0) return fail(why, header_at + "header has no column yaw_rate_rad_s");

  for (++i; i < last; ++i) {
    const std::string where = name + ":" + std::to_string(i + 1) + ": ";
    const std::string_view line = trim(lines[i]);
    if (line.rfind('#', 0) == 0) continue;
    if (line.empty()) return fail(why, where + "empty line between rows");
    const auto fields = splitFields(line, true);
    if (fields.size() != header.size())
      return fail(why, where + std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(header.size()));
    VehicleSample s;
    std::string problem;
    if (t_is_ns ? !parseInt64(fields[col_t], &s.t_ns)
                : !parseDecimalSecondsNs(fields[col_t], &s.t_ns, &problem))
      return fail(why, where + "column " + std::string(header[col_t]) + ": " +
                           quoted(fields[col_t]) + " is not a time");
    if (!parseDouble(fields[col_speed], &s.speed_m_s))
      return fail(why, where + "column speed_m_s: " + quoted(fields[col_speed]) +
                           " is not a finite number");
    if (!parseDouble(fields[col_yaw], &s.yaw_rate_rad_s))
      return fail(why, where + "column yaw_rate_rad_s: " + quoted(fields[col_yaw]) +
                           " is not a finite number");
    if (!samples->empty() && s.t_ns <= samples->back().t_ns)
      return fail(why, where + "time " + formatSeconds(s.t_ns) +
                           " s is not after the previous row's " +
                           formatSeconds(samples->back().t_ns) + " s");
    s.has_speed = true;
    s.has_yaw_rate = true;
    samples->push_back(s);
  }
  if (samples->empty()) return fail(why, name + ": no data rows after the header");
  return true;
}

bool readMotionCsv(const std::string& path, std::vector<VehicleSample>* samples, std::string* why) {
  std::string text;
  if (!readTextFile(path, &text, why)) return false;
  return parseMotionCsv(text, path, samples, why);
}

}  // namespace vcalib::recorded
