// libFuzzer target: arbitrary bytes into the timestamp-file parser (must never crash or throw).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vcalib/drivers/recorded/timestamps.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<int64_t> t_ns;
  std::string why;
  if (vcalib::recorded::parseTimestampFile(text, "fuzz", &t_ns, &why)) {
    // Accepted files are strictly increasing and not empty.
    if (t_ns.empty()) __builtin_trap();
    for (size_t i = 1; i < t_ns.size(); ++i)
      if (t_ns[i] <= t_ns[i - 1]) __builtin_trap();
  } else if (why.empty()) {
    __builtin_trap();  // every rejection names its reason
  }
  return 0;
}
