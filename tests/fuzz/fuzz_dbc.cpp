// libFuzzer target: arbitrary bytes into the DBC parser, then decoding and listing what it
// accepted.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "vcalib/drivers/can/can_tools.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/dbc_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  vcalib::Dbc dbc;
  std::vector<vcalib::DbcDiagnostic> diags;
  bool ok = vcalib::parseDbc(text, "fuzz.dbc", &dbc, &diags);
  size_t errors = 0;
  for (const auto& d : diags) {
    if (d.severity == vcalib::DbcSeverity::kError) ++errors;
    if (d.line < 0 || d.column < 0 || d.message.empty()) __builtin_trap();
  }
  if (ok != (errors == 0)) __builtin_trap();  // the result agrees with the diagnostics
  // Decode every accepted message from a payload of its declared length, and of 64 bytes.
  uint8_t payload[64];
  for (size_t i = 0; i < sizeof payload; ++i)
    payload[i] = size ? data[i % size] : static_cast<uint8_t>(i);
  std::vector<vcalib::DecodedSignal> out;
  std::string why;
  for (const auto& m : dbc.messages) {
    if (m.dlc > 64) __builtin_trap();
    std::vector<uint8_t> exact(payload, payload + m.dlc);  // heap: ASan sees any over-read
    vcalib::decodeMessage(m, exact.data(), exact.size(), &out, &why);
    if (!vcalib::decodeMessage(m, payload, sizeof payload, &out, &why)) __builtin_trap();
    for (const auto& s : m.signals) {
      uint8_t buf[64] = {};
      double v = 0;
      vcalib::encodeSignal(s, 1.5, buf, sizeof buf, &why);
      vcalib::decodeSignal(s, buf, sizeof buf, &v, &why);
    }
  }
  std::ostringstream sink;
  vcalib::writeDbcInfoText(dbc, diags, sink);
  vcalib::writeDbcInfoJson(dbc, "fuzz.dbc", diags, sink);
  return 0;
}
