// Ground-truth mounting per frame from truth.csv (simulator drives), for checking replay results.
#include "vcalib/drivers/recorded/truth_csv.h"

#include <array>

#include "vcalib/drivers/recorded/text_file.h"
#include "vcalib/drivers/recorded/timestamps.h"

namespace vcalib::recorded {
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

constexpr std::array<const char*, 7> kColumns = {
    "t", "yaw_deg", "pitch_deg", "roll_deg", "height_m", "speed_m_s", "yaw_rate_rad_s"};

}  // namespace

bool parseTruthCsv(std::string_view text, const std::string& name,
                   std::vector<MountingTruthSample>* samples, std::string* why) {
  samples->clear();
  const auto lines = splitLines(text);
  size_t last = lines.size();
  while (last > 0 && trim(lines[last - 1]).empty()) --last;
  if (last == 0) return fail(why, name + ": no header line");
  const auto header = splitFields(lines[0], true);
  std::array<int, kColumns.size()> col;
  col.fill(-1);
  for (size_t k = 0; k < kColumns.size(); ++k) {
    for (size_t c = 0; c < header.size(); ++c) {
      if (header[c] != kColumns[k]) continue;
      if (col[k] >= 0) return fail(why, name + ":1: column " + kColumns[k] + " appears twice");
      col[k] = static_cast<int>(c);
    }
    if (col[k] < 0) return fail(why, name + ":1: header has no column " + kColumns[k]);
  }
  for (size_t i = 1; i < last; ++i) {
    const std::string where = name + ":" + std::to_string(i + 1) + ": ";
    const auto fields = splitFields(trim(lines[i]), true);
    if (fields.size() != header.size())
      return fail(why, where + std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(header.size()));
    MountingTruthSample s;
    std::string problem;
    if (!parseDecimalSecondsNs(fields[col[0]], &s.t_ns, &problem))
      return fail(why, where + "column t: " + problem);
    double* const values[] = {&s.mount.yaw_deg, &s.mount.pitch_deg, &s.mount.roll_deg,
                              &s.height_m,      &s.speed_m_s,       &s.yaw_rate_rad_s};
    for (size_t k = 1; k < kColumns.size(); ++k)
      if (!parseDouble(fields[col[k]], values[k - 1]))
        return fail(why, where + "column " + kColumns[k] + ": " + quoted(fields[col[k]]) +
                             " is not a finite number");
    if (!samples->empty() && s.t_ns <= samples->back().t_ns)
      return fail(why, where + "time " + formatSeconds(s.t_ns) +
                           " s is not after the previous row's " +
                           formatSeconds(samples->back().t_ns) + " s");
    samples->push_back(s);
  }
  if (samples->empty()) return fail(why, name + ": no data rows after the header");
  return true;
}

bool readTruthCsv(const std::string& path, std::vector<MountingTruthSample>* samples,
                  std::string* why) {
  std::string text;
  if (!readTextFile(path, &text, why)) return false;
  return parseTruthCsv(text, path, samples, why);
}

}  // namespace vcalib::recorded
