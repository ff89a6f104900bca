// libFuzzer target: the vcalibd configuration loader never crashes and always names a key.
#include <cstddef>
#include <cstdint>
#include <string>

#include "daemon/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vcalib::DaemonConfig config;
  std::string why;
  if (!vcalib::parseConfig(text, "fuzz.yaml", "/tmp", &config, &why) && why.empty())
    __builtin_trap();  // every rejection must say why
  return 0;
}
