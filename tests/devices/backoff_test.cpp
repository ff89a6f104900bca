// Tests of the reconnection back-off.
#include "vcalib/drivers/camera/backoff.h"

#include <gtest/gtest.h>

namespace vcalib {
namespace {

TEST(Backoff, DoublesUpToTheMaximumAndResets) {
  Backoff b(100, 700);
  EXPECT_EQ(b.next(), 100);
  EXPECT_EQ(b.next(), 200);
  EXPECT_EQ(b.next(), 400);
  EXPECT_EQ(b.next(), 700);
  EXPECT_EQ(b.next(), 700);
  b.reset();
  EXPECT_EQ(b.peek(), 100);
  EXPECT_EQ(b.next(), 100);
}

TEST(Backoff, HugeMaximumDoesNotOverflow) {
  Backoff b(1, INT64_MAX);
  for (int i = 0; i < 100; ++i) EXPECT_GT(b.next(), 0);
  EXPECT_EQ(b.next(), INT64_MAX);
}

}  // namespace
}  // namespace vcalib
