// Notifier: systemd's sd_notify protocol over a non-blocking socket (never stalls the daemon).
#pragma once

#include <cstdint>
#include <string>

namespace vcalib {

/// Sends service notifications ("READY=1", "STATUS=...", "WATCHDOG=1") to $NOTIFY_SOCKET as
/// sd_notify does, but with MSG_DONTWAIT: when the receiver does not read (a full datagram
/// queue), the message is dropped and counted instead of blocking the caller.
class Notifier {
 public:
  Notifier() = default;
  ~Notifier();
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;

  /// Opens a socket for `socket_path` (a path, or "@name" for the abstract namespace; null or
  /// empty: notifications are off and open() succeeds). 0 or -errno with *why.
  int open(const char* socket_path, std::string* why);
  void close();
  bool enabled() const { return fd_ >= 0; }

  /// Sends one notification; false when it was dropped (or notifications are off).
  bool notify(const std::string& message);
  /// Notifications dropped because the receiver's queue was full or sending failed.
  int64_t dropped() const { return dropped_; }

 private:
  int fd_ = -1;
  std::string address_;  ///< sockaddr_un bytes
  int64_t dropped_ = 0;
};

}  // namespace vcalib
