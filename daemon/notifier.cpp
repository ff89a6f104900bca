// Notifier: systemd's sd_notify protocol over a non-blocking socket (never stalls the daemon).
#include "daemon/notifier.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace vcalib {

Notifier::~Notifier() {
  close();
}

int Notifier::open(const char* socket_path, std::string* why) {
  close();
  if (socket_path == nullptr || socket_path[0] == '\0') return 0;
  const std::string path(socket_path);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path[0] != '/' && path[0] != '@') {
    if (why) *why = "NOTIFY_SOCKET '" + path + "': not a path or @abstract name";
    return -EAFNOSUPPORT;
  }
  if (path.size() >= sizeof(a.sun_path)) {
    if (why) *why = "NOTIFY_SOCKET '" + path + "': too long";
    return -ENAMETOOLONG;
  }
  std::memcpy(a.sun_path, path.data(), path.size());
  if (path[0] == '@') a.sun_path[0] = '\0';
  const size_t len = offsetof(sockaddr_un, sun_path) + path.size() + (path[0] == '/' ? 1 : 0);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) {
    const int e = errno;
    if (why) *why = std::string("NOTIFY_SOCKET: socket(): ") + std::strerror(e);
    return -e;
  }
  address_.assign(reinterpret_cast<const char*>(&a), len);
  return 0;
}

void Notifier::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool Notifier::notify(const std::string& message) {
  if (fd_ < 0) return false;
  const ssize_t n = ::sendto(fd_, message.data(), message.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(address_.data()),
                             static_cast<socklen_t>(address_.size()));
  if (n == static_cast<ssize_t>(message.size())) return true;
  ++dropped_;
  return false;
}

}  // namespace vcalib
