// V4L2Device: the thin system-call layer under V4L2Camera (kernel implementation; fakes in tests).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace vcalib {

/// The system calls V4L2Camera makes, and its clock, behind one interface so that the camera
/// logic (negotiation, sequence gaps, stalls, reopen with back-off) runs against a fake in
/// simulated time. All functions return 0 (or a count) on success and -errno on failure.
class V4L2Device {
 public:
  virtual ~V4L2Device() = default;
  /// Opens path (O_RDWR | O_NONBLOCK | O_CLOEXEC; symbolic links such as /dev/v4l/by-id/...
  /// are followed).
  virtual int open(const std::string& path) = 0;
  virtual void close() = 0;
  /// ioctl(fd, request, arg), retried on EINTR.
  virtual int ioctl(unsigned long request, void* arg) = 0;
  /// Waits up to timeout_ms for POLLIN | POLLPRI. >0 ready (*revents set), 0 timeout, -errno.
  virtual int poll(int timeout_ms, short* revents) = 0;
  /// mmap(length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset); nullptr on failure.
  virtual void* map(size_t length, int64_t offset) = 0;
  virtual void unmap(void* address, size_t length) = 0;
  /// CLOCK_MONOTONIC, ns.
  virtual int64_t nowNs() = 0;
  /// Sleeps ns nanoseconds (CLOCK_MONOTONIC).
  virtual void sleepNs(int64_t ns) = 0;
};

/// The real implementation on a /dev/videoN node.
std::unique_ptr<V4L2Device> makeKernelV4L2Device();

}  // namespace vcalib
