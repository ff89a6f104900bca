// V4L2Device: the thin system-call layer under V4L2Camera (kernel implementation; fakes in tests).
#include "vcalib/drivers/camera/v4l2_device.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <ctime>

namespace vcalib {

namespace {

class KernelV4L2Device final : public V4L2Device {
 public:
  ~KernelV4L2Device() override { close(); }

  int open(const std::string& path) override {
    close();
    fd_ = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    return fd_ < 0 ? -errno : 0;
  }

  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  int ioctl(unsigned long request, void* arg) override {
    if (fd_ < 0) return -EBADF;
    int rc;
    do {
      rc = ::ioctl(fd_, request, arg);
    } while (rc < 0 && errno == EINTR);
    return rc < 0 ? -errno : rc;
  }

  int poll(int timeout_ms, short* revents) override {
    if (fd_ < 0) return -EBADF;
    pollfd p{fd_, POLLIN | POLLPRI, 0};
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc < 0) return -errno;
    *revents = p.revents;
    return rc;
  }

  void* map(size_t length, int64_t offset) override {
    void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_,
                     static_cast<off_t>(offset));
    return p == MAP_FAILED ? nullptr : p;
  }

  void unmap(void* address, size_t length) override { ::munmap(address, length); }

  int64_t nowNs() override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }

  void sleepNs(int64_t ns) override {
    if (ns <= 0) return;
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
    }
  }

 private:
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<V4L2Device> makeKernelV4L2Device() {
  return std::make_unique<KernelV4L2Device>();
}

}  // namespace vcalib
