// Exponential back-off between reconnection attempts.
#pragma once

#include <cstdint>

namespace vcalib {

/// Delays min, 2 min, 4 min, ... capped at max; reset() after a success.
class Backoff {
 public:
  Backoff(int64_t min_ns, int64_t max_ns);
  /// The delay before the next attempt; doubles the following one (up to max).
  int64_t next();
  /// The delay next() will return.
  int64_t peek() const { return current_ns_; }
  void reset() { current_ns_ = min_ns_; }

 private:
  int64_t min_ns_;
  int64_t max_ns_;
  int64_t current_ns_;
};

}  // namespace vcalib
