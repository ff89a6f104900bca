// dbc-info listings (text, JSON) and candump-to-CSV decoding for the vcalib subcommands.
#include "vcalib/drivers/can/can_tools.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>

#include "vcalib/drivers/can/candump_log.h"
#include "vcalib/drivers/can/dbc_codec.h"

namespace vcalib {

namespace {

std::string jsonString(const std::string& s) {
  std::string r = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      r += '\\';
      r += static_cast<char>(c);
    } else if (c == '\n') {
      r += "\\n";
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      r += buf;
    } else {
      r += static_cast<char>(c);
    }
  }
  return r + "\"";
}

std::string jsonNumber(double v) {
  return std::isfinite(v) ? formatDouble(v) : "null";
}

const char* muxText(const DbcSignal& s) {
  switch (s.mux_role) {
    case DbcMuxRole::kNone:
      return "";
    case DbcMuxRole::kMultiplexor:
      return "multiplexor";
    case DbcMuxRole::kMultiplexed:
      return "multiplexed";
    case DbcMuxRole::kMultiplexedMultiplexor:
      return "multiplexed multiplexor";
  }
  return "";
}

std::string idText(const DbcMessage& m) {
  char buf[16];
  std::snprintf(buf, sizeof buf, m.extended ? "0x%08X" : "0x%03X", m.id);
  return buf;
}

}  // namespace

std::string formatDouble(double value) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

void writeDbcInfoText(const Dbc& dbc, const std::vector<DbcDiagnostic>& diags, std::ostream& out) {
  size_t warnings = 0, errors = 0;
  for (const auto& d : diags) (d.severity == DbcSeverity::kError ? errors : warnings)++;
  out << dbc.messages.size() << " messages, " << dbc.signalCount() << " signals, " << warnings
      << " warnings, " << errors << " errors\n";
  for (const auto& m : dbc.messages) {
    out << idText(m) << (m.extended ? " ext " : " std ") << m.name << " dlc " << m.dlc << ", "
        << m.signals.size() << " signals\n";
    for (const auto& s : m.signals) {
      out << "  " << s.name << " " << s.start_bit << "|" << s.length << "@"
          << (s.little_endian ? "1" : "0") << (s.is_signed ? "-" : "+") << " ("
          << formatDouble(s.factor) << "," << formatDouble(s.offset) << ") ["
          << formatDouble(s.minimum) << "|" << formatDouble(s.maximum) << "] \"" << s.unit << "\"";
      if (s.mux_role != DbcMuxRole::kNone) {
        out << " " << muxText(s);
        if (!s.multiplexor.empty() && !s.mux_ranges.empty())
          out << " " << s.multiplexor << "=" << s.mux_ranges.front().first;
      }
      out << "\n";
    }
  }
  for (const auto& d : diags) out << d.toString() << "\n";
}

void writeDbcInfoJson(const Dbc& dbc, const std::string& file,
                      const std::vector<DbcDiagnostic>& diags, std::ostream& out) {
  size_t warnings = 0, errors = 0;
  for (const auto& d : diags) (d.severity == DbcSeverity::kError ? errors : warnings)++;
  out << "{\"file\": " << jsonString(file) << ", \"messages\": " << dbc.messages.size()
      << ", \"signals\": " << dbc.signalCount() << ", \"warnings\": " << warnings
      << ", \"errors\": " << errors << ",\n \"message_list\": [";
  for (size_t i = 0; i < dbc.messages.size(); ++i) {
    const DbcMessage& m = dbc.messages[i];
    out << (i ? ",\n  " : "\n  ") << "{\"id\": " << m.id
        << ", \"extended\": " << (m.extended ? "true" : "false")
        << ", \"name\": " << jsonString(m.name) << ", \"dlc\": " << m.dlc
        << ", \"transmitter\": " << jsonString(m.transmitter) << ", \"signals\": [";
    for (size_t j = 0; j < m.signals.size(); ++j) {
      const DbcSignal& s = m.signals[j];
      out << (j ? ", " : "") << "{\"name\": " << jsonString(s.name)
          << ", \"start_bit\": " << s.start_bit << ", \"length\": " << s.length
          << ", \"byte_order\": " << (s.little_endian ? "\"intel\"" : "\"motorola\"")
          << ", \"signed\": " << (s.is_signed ? "true" : "false")
          << ", \"factor\": " << jsonNumber(s.factor) << ", \"offset\": " << jsonNumber(s.offset)
          << ", \"min\": " << jsonNumber(s.minimum) << ", \"max\": " << jsonNumber(s.maximum)
          << ", \"unit\": " << jsonString(s.unit) << ", \"mux\": " << jsonString(muxText(s)) << "}";
    }
    out << "]}";
  }
  out << "],\n \"diagnostics\": [";
  for (size_t i = 0; i < diags.size(); ++i)
    out << (i ? ",\n  " : "\n  ") << jsonString(diags[i].toString());
  out << "]}\n";
}

bool decodeCandumpToCsv(const Dbc& dbc, const std::string& log_path,
                        const std::vector<std::string>& signals, std::ostream& out,
                        CanDecodeStats* stats, std::string* why) {
  CanDecodeStats local;
  CanDecodeStats& st = stats ? *stats : local;
  st = CanDecodeStats{};
  // Selected signals grouped by message.
  std::map<const DbcMessage*, std::vector<std::pair<const DbcSignal*, std::string>>> wanted;
  for (const auto& q : signals) {
    size_t dot = q.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 >= q.size()) {
      if (why) *why = "signal '" + q + "' is not MESSAGE.SIGNAL";
      return false;
    }
    const DbcMessage* m = dbc.messageByName(q.substr(0, dot));
    if (!m) {
      if (why) *why = "message " + q.substr(0, dot) + " is not in the DBC";
      return false;
    }
    const DbcSignal* s = m->signal(q.substr(dot + 1));
    if (!s) {
      if (why) *why = "signal " + q.substr(dot + 1) + " is not in message " + m->name;
      return false;
    }
    wanted[m].emplace_back(s, q);
  }
  std::map<std::pair<uint32_t, bool>, const DbcMessage*> by_id;
  for (const auto& [m, list] : wanted) by_id[{m->id, m->extended}] = m;

  CandumpReader reader(log_path);
  if (!reader.open(why)) return false;
  out << "t,signal,value\n";
  CanFrame f;
  std::string iface;
  while (true) {
    CandumpReader::Result r = reader.next(&f, &iface, why);
    if (r == CandumpReader::Result::kEnd) break;
    if (r == CandumpReader::Result::kError) return false;
    ++st.frames;
    if (f.error || f.remote) continue;
    auto it = by_id.find({f.id, f.extended});
    if (it == by_id.end()) continue;
    char t[40];
    std::snprintf(t, sizeof t, "%lld.%06lld", static_cast<long long>(f.t_ns / 1'000'000'000),
                  static_cast<long long>(f.t_ns % 1'000'000'000 / 1000));
    // Each selected signal on its own: a frame shorter than the message may still hold it.
    for (const auto& [s, name] : wanted[it->second]) {
      std::string err;
      uint64_t raw = 0;
      bool selected = true;
      if (!s->multiplexor.empty()) {
        const DbcSignal* mux = it->second->signal(s->multiplexor);
        uint64_t sel = 0;
        selected = false;
        if (mux && extractRaw(*mux, f.data.data(), f.len, &sel, &err)) {
          for (const auto& r : s->mux_ranges)
            selected = selected || (sel >= r.first && sel <= r.second);
        } else if (mux) {
          selected = true;  // report the short frame below
        }
      }
      if (!selected) continue;
      if (!extractRaw(*s, f.data.data(), f.len, &raw, &err)) {
        ++st.decode_errors;
        if (st.warnings.size() < 20)
          st.warnings.push_back(log_path + ":" + std::to_string(reader.lineNumber()) +
                                ": message " + it->second->name + ": " + err);
        continue;
      }
      out << t << "," << name << "," << formatDouble(rawToPhysical(*s, raw)) << "\n";
      ++st.rows;
    }
  }
  return true;
}

}  // namespace vcalib
