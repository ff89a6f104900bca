// Exponential back-off between reconnection attempts.
#include "vcalib/drivers/camera/backoff.h"

#include <algorithm>

namespace vcalib {

Backoff::Backoff(int64_t min_ns, int64_t max_ns)
    : min_ns_(std::max<int64_t>(min_ns, 0)),
      max_ns_(std::max(max_ns, min_ns_)),
      current_ns_(min_ns_) {}

int64_t Backoff::next() {
  const int64_t delay = current_ns_;
  current_ns_ = current_ns_ > max_ns_ / 2 ? max_ns_ : std::max<int64_t>(2 * current_ns_, 1);
  current_ns_ = std::min(current_ns_, max_ns_);
  return delay;
}

}  // namespace vcalib
