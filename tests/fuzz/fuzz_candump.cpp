// libFuzzer target: arbitrary bytes as candump -l log lines; accepted lines must round-trip.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "vcalib/drivers/can/candump_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  while (!text.empty()) {
    size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    vcalib::CanFrame f;
    std::string iface, why;
    if (!vcalib::parseCandumpLine(line, &f, &iface, &why)) {
      if (why.empty()) __builtin_trap();  // every rejection names its reason
      continue;
    }
    if (f.len > (f.fd ? 64 : 8) || f.t_ns < 0) __builtin_trap();
    // Formatting and parsing again gives the same frame (timestamps are kept to microseconds).
    vcalib::CanFrame g;
    std::string iface2;
    if (!vcalib::parseCandumpLine(vcalib::formatCandumpLine(f, iface), &g, &iface2, &why))
      __builtin_trap();
    if (g.id != f.id || g.extended != f.extended || g.fd != f.fd || g.remote != f.remote ||
        g.error != f.error || g.len != f.len || iface2 != iface || g.t_ns != f.t_ns / 1000 * 1000)
      __builtin_trap();
    if (!f.remote && g.data != f.data) __builtin_trap();
  }
  return 0;
}
