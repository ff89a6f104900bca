// Tests of the drop-oldest bounded queue.
#include "daemon/frame_queue.h"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

using std::chrono::milliseconds;

TEST(FrameQueue, DropsTheOldestWhenFullAndCountsIt) {
  BoundedQueue<int> q(3);
  for (int i = 0; i < 5; ++i) q.push(i);
  EXPECT_EQ(q.dropped(), 2);
  EXPECT_EQ(q.size(), 3u);
  int v = -1;
  for (int expect = 2; expect < 5; ++expect) {
    ASSERT_TRUE(q.pop(&v, milliseconds(0)));
    EXPECT_EQ(v, expect);
  }
  EXPECT_FALSE(q.pop(&v, milliseconds(1)));
}

TEST(FrameQueue, FramesKeepTheirSequenceSoDropsAreVisible) {
  FrameQueue q(2);
  for (uint64_t s = 10; s < 14; ++s) {
    Frame f;
    f.sequence = s;
    q.push(f);
  }
  Frame f;
  ASSERT_TRUE(q.pop(&f, milliseconds(0)));
  EXPECT_EQ(f.sequence, 12u);
}

TEST(FrameQueue, CloseWakesAWaitingConsumer) {
  BoundedQueue<int> q(2);
  std::thread t([&q] {
    std::this_thread::sleep_for(milliseconds(20));
    q.close();
  });
  int v = 0;
  EXPECT_FALSE(q.pop(&v, milliseconds(5000)));
  t.join();
  EXPECT_TRUE(q.closed());
  EXPECT_FALSE(q.push(1));
}

// GIVEN a consumer waiting on an empty queue
// WHEN another thread wakes it (a vehicle sample arrived)
// THEN pop() returns early without an item, once: the next pop() waits again
TEST(FrameQueue, WakeEndsAWaitWithoutAnItem) {
  BoundedQueue<int> q(2);
  std::thread t([&q] {
    std::this_thread::sleep_for(milliseconds(20));
    q.wake();
  });
  int v = 0;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(q.pop(&v, milliseconds(5000)));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(4000));
  t.join();
  EXPECT_FALSE(q.closed());
  EXPECT_FALSE(q.pop(&v, milliseconds(30)));  // timed out: the wake was used up
  EXPECT_TRUE(q.push(7));
  EXPECT_TRUE(q.pop(&v, milliseconds(0)));
  EXPECT_EQ(v, 7);
}

TEST(FrameQueue, ItemsPushedBeforeCloseCanStillBePopped) {
  BoundedQueue<int> q(4);
  q.push(1);
  q.close();
  int v = 0;
  EXPECT_TRUE(q.pop(&v, milliseconds(0)));
  EXPECT_EQ(v, 1);
}

TEST(FrameQueue, ProducerAndConsumerThreadsLoseNothingWhenNotFull) {
  BoundedQueue<int> q(1000);
  constexpr int kN = 500;
  std::thread producer([&q] {
    for (int i = 0; i < kN; ++i) q.push(i);
  });
  int v = 0, next = 0;
  while (next < kN && q.pop(&v, milliseconds(2000))) {
    ASSERT_EQ(v, next);
    ++next;
  }
  producer.join();
  EXPECT_EQ(next, kN);
  EXPECT_EQ(q.dropped(), 0);
}

}  // namespace
}  // namespace vcalib
