// SocketCAN raw-socket driver: open/bind with filters, poll + recvmsg with timestamps, reopen.
#include "vcalib/drivers/can/socketcan.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "vcalib/drivers/log.h"

namespace vcalib {

namespace {

int64_t clockNs(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

bool validFdLength(size_t n) {
  return n <= 8 || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}

}  // namespace

bool SocketCanOptions::isValid(std::string* why) const {
  if (reopen_initial_ms <= 0) {
    if (why) *why = "reopen_initial_ms: must be > 0";
    return false;
  }
  if (reopen_max_ms < reopen_initial_ms) {
    if (why) *why = "reopen_max_ms: must be >= reopen_initial_ms";
    return false;
  }
  for (const auto& id : filter_ids) {
    if (id.id > (id.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) {
      if (why) *why = "filter_ids: id " + std::to_string(id.id) + " does not fit its format";
      return false;
    }
  }
  return true;
}

int reopenDelayMs(int attempt, int initial_ms, int max_ms) {
  int64_t d = initial_ms;
  for (int i = 0; i < attempt && d < max_ms; ++i) d *= 2;
  return static_cast<int>(std::min<int64_t>(d, max_ms));
}

int64_t realtimeToMonotonicNs(int64_t realtime_ns, int64_t realtime_now_ns,
                              int64_t monotonic_now_ns) {
  return realtime_ns - (realtime_now_ns - monotonic_now_ns);
}

bool canFrameFromKernel(const void* buf, size_t nbytes, CanFrame* frame) {
  if (nbytes != CAN_MTU && nbytes != CANFD_MTU) return false;
  canfd_frame k{};
  std::memcpy(&k, buf, nbytes);
  CanFrame f;
  f.t_ns = frame->t_ns;
  f.fd = nbytes == CANFD_MTU;
  f.error = (k.can_id & CAN_ERR_FLAG) != 0;
  f.remote = !f.fd && (k.can_id & CAN_RTR_FLAG) != 0;
  f.extended = !f.error && (k.can_id & CAN_EFF_FLAG) != 0;
  f.id =
      f.error ? (k.can_id & CAN_ERR_MASK) : (k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
  size_t len = k.len;
  if (f.fd ? (len > CANFD_MAX_DLEN || !validFdLength(len)) : len > CAN_MAX_DLEN) return false;
  f.len = static_cast<uint8_t>(len);
  if (!f.remote) std::memcpy(f.data.data(), k.data, len);
  *frame = f;
  return true;
}

size_t canFrameToKernel(const CanFrame& f, void* buf, size_t capacity) {
  size_t max_len = f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  if (f.len > max_len || (f.fd && !validFdLength(f.len)) || f.error) return 0;
  if (f.id > (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK) || (f.fd && f.remote)) return 0;
  size_t mtu = f.fd ? CANFD_MTU : CAN_MTU;
  if (capacity < mtu) return 0;
  canfd_frame k{};
  k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
  k.len = f.len;
  if (!f.remote) std::memcpy(k.data, f.data.data(), f.len);
  std::memcpy(buf, &k, mtu);
  return mtu;
}

SocketCanBus::SocketCanBus(std::string interface, SocketCanOptions options)
    : interface_(std::move(interface)),
      options_(std::move(options)),
      log_prefix_("can " + interface_) {}

SocketCanBus::~SocketCanBus() {
  close();
}

int SocketCanBus::fail(int err, const std::string& step) {
  last_error_ = "CAN interface " + interface_ + ": " + step + ": " + std::strerror(err);
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  return -err;
}

int SocketCanBus::open() {
  if (fd_ >= 0) close();
  std::string why;
  if (!options_.isValid(&why)) {
    last_error_ = "CAN interface " + interface_ + ": " + why;
    return -EINVAL;
  }
  if (interface_.empty() || interface_.size() >= IFNAMSIZ) {
    last_error_ = "CAN interface '" + interface_ + "': name must have 1.." +
                  std::to_string(IFNAMSIZ - 1) + " characters";
    return -EINVAL;
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (fd_ < 0) return fail(errno, "socket(PF_CAN, SOCK_RAW, CAN_RAW) (is the can module loaded?)");
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_.c_str(), interface_.size() + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) return fail(errno, "no such interface");
  int on = 1;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0)
    return fail(errno, "setsockopt(CAN_RAW_FD_FRAMES)");
  if (!options_.filter_ids.empty()) {
    std::vector<can_filter> filters;
    for (const auto& id : options_.filter_ids) {
      can_filter f{};
      f.can_id = id.id | (id.extended ? CAN_EFF_FLAG : 0u);
      f.can_mask = (id.extended ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
      filters.push_back(f);
    }
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0)
      return fail(errno, "setsockopt(CAN_RAW_FILTER)");
  }
  if (options_.error_frames) {
    can_err_mask_t mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED | CAN_ERR_BUSERROR;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0)
      return fail(errno, "setsockopt(CAN_RAW_ERR_FILTER)");
  }
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0)
    return fail(errno, "setsockopt(SO_TIMESTAMPNS)");
  if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0)
    return fail(errno, "setsockopt(SO_RXQ_OVFL)");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail(errno, "bind");
  state_ = State::kUp;
  reopen_attempt_ = 0;
  last_drop_count_ = 0;
  last_error_.clear();
  VCALIB_LOG_INFO(log_prefix_, "open, %zu filter ids", options_.filter_ids.size());
  return 0;
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = State::kClosed;
}

void SocketCanBus::goneDown(int err) {
  fail(err, "interface went down");
  ++counters_.interface_down;
  state_ = State::kDown;
  reopen_attempt_ = 0;
  next_reopen_ns_ =
      clockNs(CLOCK_MONOTONIC) +
      int64_t{reopenDelayMs(0, options_.reopen_initial_ms, options_.reopen_max_ms)} * 1'000'000;
  VCALIB_LOG_WARN(log_prefix_, "%s; reopening with back-off", last_error_.c_str());
}

int SocketCanBus::tryReopen() {
  int64_t now = clockNs(CLOCK_MONOTONIC);
  if (now < next_reopen_ns_) return -ENETDOWN;
  state_ = State::kReopening;
  int attempt = reopen_attempt_;
  int r = open();
  if (r == 0) {
    ++counters_.reopens;
    VCALIB_LOG_NOTICE(log_prefix_, "reopened after %d attempts", attempt + 1);
    return 0;
  }
  state_ = State::kReopening;
  reopen_attempt_ = attempt + 1;
  next_reopen_ns_ = now + int64_t{reopenDelayMs(reopen_attempt_, options_.reopen_initial_ms,
                                                options_.reopen_max_ms)} *
                              1'000'000;
  return -ENETDOWN;
}

void SocketCanBus::handleErrorFrame(const CanFrame& f) {
  ++counters_.error_frames;
  if (f.id & CAN_ERR_BUSOFF) {
    if (state_ != State::kBusOff) {
      ++counters_.bus_off;
      VCALIB_LOG_WARN(log_prefix_, "bus off");
    }
    state_ = State::kBusOff;
  } else if (f.id & CAN_ERR_RESTARTED) {
    if (state_ == State::kBusOff) VCALIB_LOG_NOTICE(log_prefix_, "controller restarted");
    state_ = State::kUp;
  }
}

int SocketCanBus::read(CanFrame* frame, int timeout_ms) {
  if (state_ == State::kClosed) return -EBADF;
  if (state_ == State::kDown || state_ == State::kReopening) {
    int r = tryReopen();
    if (r < 0) {
      if (timeout_ms > 0) {  // wait (bounded) instead of spinning on a dead interface
        int64_t wait_ms = (next_reopen_ns_ - clockNs(CLOCK_MONOTONIC)) / 1'000'000;
        wait_ms = std::clamp<int64_t>(wait_ms, 0, timeout_ms);
        timespec ts{static_cast<time_t>(wait_ms / 1000),
                    static_cast<long>(wait_ms % 1000) * 1'000'000};
        nanosleep(&ts, nullptr);
      }
      return r;
    }
  }
  pollfd p{fd_, POLLIN, 0};
  int n = ::poll(&p, 1, timeout_ms);
  if (n < 0) return errno == EINTR ? 0 : -errno;
  if (n == 0) return 0;
  alignas(canfd_frame) uint8_t buf[CANFD_MTU];
  alignas(cmsghdr) uint8_t control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t))];
  iovec iov{buf, sizeof buf};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  ssize_t got = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (got < 0) {
    int err = errno;
    if (err == EAGAIN || err == EINTR) return 0;
    if (err == ENETDOWN || err == ENODEV || err == ENXIO) {
      goneDown(err);
      return -ENETDOWN;
    }
    fail(err, "recvmsg");
    state_ = State::kClosed;
    return -err;
  }
  int64_t t_ns = 0;
  bool have_ts = false;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      t_ns = realtimeToMonotonicNs(int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec,
                                   clockNs(CLOCK_REALTIME), clockNs(CLOCK_MONOTONIC));
      have_ts = true;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
      counters_.dropped += drops - last_drop_count_;
      last_drop_count_ = drops;
    }
  }
  if (!have_ts) t_ns = clockNs(CLOCK_MONOTONIC);
  CanFrame f;
  f.t_ns = t_ns;
  if (!canFrameFromKernel(buf, static_cast<size_t>(got), &f)) return 0;  // not a CAN frame
  if (f.error) {
    handleErrorFrame(f);
    return 0;
  }
  if (state_ == State::kBusOff) state_ = State::kUp;  // traffic again: the bus recovered
  ++counters_.frames;
  *frame = f;
  return 1;
}

int SocketCanBus::write(const CanFrame& frame) {
  if (fd_ < 0) return -EBADF;
  alignas(canfd_frame) uint8_t buf[CANFD_MTU];
  size_t n = canFrameToKernel(frame, buf, sizeof buf);
  if (n == 0) return -EINVAL;
  ssize_t w = ::write(fd_, buf, n);
  if (w < 0) {
    int err = errno;
    if (err == ENETDOWN || err == ENODEV) goneDown(err);
    return -err;
  }
  return w == static_cast<ssize_t>(n) ? 0 : -EIO;
}

}  // namespace vcalib
