// BoundedQueue: thread-safe fixed-capacity queue that drops (and counts) the oldest item when full.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>

#include "vcalib/estimator/types.h"

namespace vcalib {

/// Producer never blocks: push() on a full queue drops the oldest item. pop() waits with a timeout.
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  /// Adds an item; returns false when the oldest item was dropped to make room (or closed).
  bool push(T item) {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (closed_) return false;
      if (items_.size() >= capacity_) {
        items_.pop_front();
        ++dropped_;
        dropped = true;
      }
      items_.push_back(std::move(item));
    }
    cv_.notify_one();
    return !dropped;
  }

  /// Waits up to timeout for an item. False on timeout, on wake() or when closed and empty.
  bool pop(T* item, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool ready =
        cv_.wait_for(lock, timeout, [this] { return !items_.empty() || closed_ || woken_; });
    woken_ = false;
    if (!ready || items_.empty()) return false;
    *item = std::move(items_.front());
    items_.pop_front();
    return true;
  }

  /// Ends the current (or the next) pop() early, without an item: other input arrived.
  void wake() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      woken_ = true;
    }
    cv_.notify_all();
  }

  /// Wakes every waiter; later pushes are ignored, remaining items can still be popped.
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }

  bool closed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }
  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }
  /// Items dropped because the queue was full.
  int64_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<T> items_;
  bool closed_ = false;
  bool woken_ = false;
  int64_t dropped_ = 0;
};

/// The capture -> processing queue of vcalibd.
using FrameQueue = BoundedQueue<Frame>;

}  // namespace vcalib
