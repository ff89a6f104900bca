// SocketCAN raw-socket driver: filters, kernel timestamps on CLOCK_MONOTONIC, bus-off, reopen.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vcalib/drivers/can/can_frame.h"

namespace vcalib {

/// Options of a SocketCanBus.
struct SocketCanOptions {
  std::vector<CanId> filter_ids;  ///< kernel receive filter; empty = every frame
  bool error_frames = true;       ///< receive bus-off / controller error frames
  int reopen_initial_ms = 100;    ///< first reopen delay after the interface went away, > 0
  int reopen_max_ms = 5000;       ///< back-off cap, >= reopen_initial_ms

  /// False (with *why naming the field) when out of range.
  bool isValid(std::string* why) const;
};

/// Counters of a SocketCanBus.
struct SocketCanCounters {
  uint64_t frames = 0;          ///< data frames returned
  uint64_t error_frames = 0;    ///< error frames received
  uint64_t bus_off = 0;         ///< bus-off events
  uint64_t interface_down = 0;  ///< times the interface went down or away
  uint64_t reopens = 0;         ///< successful reopens after that
  uint64_t dropped = 0;         ///< frames the kernel dropped (SO_RXQ_OVFL)
};

/// Delay before reopen attempt number attempt (0-based): initial * 2^attempt, capped at max.
int reopenDelayMs(int attempt, int initial_ms, int max_ms);

/// CLOCK_REALTIME kernel timestamp to CLOCK_MONOTONIC, given both clocks sampled together.
int64_t realtimeToMonotonicNs(int64_t realtime_ns, int64_t realtime_now_ns,
                              int64_t monotonic_now_ns);

/// Converts a struct can_frame (nbytes == CAN_MTU) or canfd_frame (CANFD_MTU) as read from a
/// raw socket into frame (t_ns untouched). False for any other size or a bad length.
bool canFrameFromKernel(const void* buf, size_t nbytes, CanFrame* frame);

/// Fills a struct can_frame or canfd_frame (buffer of at least CANFD_MTU bytes) from frame;
/// returns the number of bytes to write (CAN_MTU or CANFD_MTU), or 0 for an invalid frame.
size_t canFrameToKernel(const CanFrame& frame, void* buf, size_t capacity);

/// A raw CAN socket on one named interface (modelled on libcamera's V4L2VideoDevice).
class SocketCanBus {
 public:
  enum class State { kClosed, kUp, kBusOff, kDown, kReopening };

  SocketCanBus(std::string interface, SocketCanOptions options = {});
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  /// Opens and binds the socket (FD frames on, filters, error mask, timestamps). 0 or -errno;
  /// lastError() tells which step failed on which interface.
  int open();
  void close();

  /// Waits up to timeout_ms for one frame. 1: a data frame in *frame (t_ns on CLOCK_MONOTONIC);
  /// 0: timeout, or an error frame (counted, state updated); -errno on failure. When the
  /// interface goes down or away the socket is closed and reopened with back-off by later
  /// calls (state kDown, then kReopening); those calls return -ENETDOWN until it is back.
  int read(CanFrame* frame, int timeout_ms);

  /// Sends one frame. 0 or -errno.
  int write(const CanFrame& frame);

  State state() const { return state_; }
  const SocketCanCounters& counters() const { return counters_; }
  const std::string& lastError() const { return last_error_; }
  const std::string& interfaceName() const { return interface_; }

 private:
  int fail(int err, const std::string& step);
  void goneDown(int err);
  int tryReopen();
  void handleErrorFrame(const CanFrame& frame);

  std::string interface_;
  SocketCanOptions options_;
  std::string log_prefix_;
  int fd_ = -1;
  State state_ = State::kClosed;
  SocketCanCounters counters_;
  std::string last_error_;
  int reopen_attempt_ = 0;
  int64_t next_reopen_ns_ = 0;
  uint32_t last_drop_count_ = 0;
};

}  // namespace vcalib
