// Formatting of CAN frames in candump's ID#DATA notation.
#include "vcalib/drivers/can/can_frame.h"

#include <cstdio>

namespace vcalib {

std::string toCandumpString(const CanFrame& f) {
  char buf[16];
  std::snprintf(buf, sizeof buf, f.extended ? "%08X" : "%03X", f.id);
  std::string s = buf;
  if (f.fd) {
    s += "##0";
  } else {
    s += "#";
    if (f.remote) return s + "R";
  }
  for (int i = 0; i < f.len; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    s += buf;
  }
  return s;
}

}  // namespace vcalib
