// One CAN or CAN FD frame with its timestamp, as read from SocketCAN or a candump log.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace vcalib {

struct CanFrame {
  int64_t t_ns = 0;       ///< receive time, ns, on the run's clock
  uint32_t id = 0;        ///< 11-bit or 29-bit identifier (no flag bits)
  bool extended = false;  ///< 29-bit identifier
  bool fd = false;        ///< CAN FD frame
  bool remote = false;    ///< remote transmission request (no data)
  bool error = false;     ///< error frame (id holds the CAN_ERR_* class bits)
  uint8_t len = 0;        ///< payload length in bytes (0..8, or 0..64 for FD)
  std::array<uint8_t, 64> data{};
};

/// A CAN identifier as used for receive filters and message lookup.
struct CanId {
  uint32_t id = 0;        ///< 11-bit or 29-bit identifier (no flag bits)
  bool extended = false;  ///< 29-bit identifier
  bool operator==(const CanId&) const = default;
};

/// "ID#DATA" as candump writes it (e.g. "0B4#0000000000001234", "1ABCDEF0##1...").
std::string toCandumpString(const CanFrame& frame);

}  // namespace vcalib
