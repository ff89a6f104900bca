// Tests of the SocketCAN driver's pure parts (frame conversion, clocks, back-off) and open()
// errors.
#include <linux/can.h>
#include <linux/can/error.h>

#include <cstring>

#include <gtest/gtest.h>

#include "vcalib/drivers/can/socketcan.h"

namespace vcalib {
namespace {

TEST(SocketCan, ClassicFrameFromKernel) {
  can_frame k{};
  k.can_id = 0x18FF0A10 | CAN_EFF_FLAG;
  k.len = 3;
  k.data[0] = 0xDE;
  k.data[2] = 0xAD;
  CanFrame f;
  f.t_ns = 77;
  ASSERT_TRUE(canFrameFromKernel(&k, CAN_MTU, &f));
  EXPECT_EQ(f.t_ns, 77);
  EXPECT_EQ(f.id, 0x18FF0A10u);
  EXPECT_TRUE(f.extended);
  EXPECT_FALSE(f.fd);
  EXPECT_EQ(f.len, 3);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[2], 0xAD);

  k.can_id = 0x123 | CAN_RTR_FLAG;
  k.len = 2;
  ASSERT_TRUE(canFrameFromKernel(&k, CAN_MTU, &f));
  EXPECT_TRUE(f.remote);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.id, 0x123u);

  k.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  k.len = 8;
  ASSERT_TRUE(canFrameFromKernel(&k, CAN_MTU, &f));
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, static_cast<uint32_t>(CAN_ERR_BUSOFF));

  k.can_id = 0x1;
  k.len = 9;
  EXPECT_FALSE(canFrameFromKernel(&k, CAN_MTU, &f));
  EXPECT_FALSE(canFrameFromKernel(&k, 10, &f));
}

TEST(SocketCan, FdFrameRoundTrip) {
  CanFrame f;
  f.fd = true;
  f.id = 0x7FF;
  f.len = 64;
  for (int i = 0; i < 64; ++i) f.data[static_cast<size_t>(i)] = static_cast<uint8_t>(i * 3);
  alignas(canfd_frame) uint8_t buf[CANFD_MTU];
  ASSERT_EQ(canFrameToKernel(f, buf, sizeof buf), static_cast<size_t>(CANFD_MTU));
  canfd_frame k;
  std::memcpy(&k, buf, sizeof k);
  EXPECT_EQ(k.can_id, 0x7FFu);
  EXPECT_EQ(k.len, 64);
  EXPECT_EQ(k.data[63], static_cast<uint8_t>(63 * 3));
  CanFrame g;
  ASSERT_TRUE(canFrameFromKernel(buf, CANFD_MTU, &g));
  EXPECT_TRUE(g.fd);
  EXPECT_EQ(g.len, 64);
  EXPECT_EQ(g.data, f.data);

  k.len = 13;  // not an FD length
  std::memcpy(buf, &k, sizeof k);
  EXPECT_FALSE(canFrameFromKernel(buf, CANFD_MTU, &g));
}

TEST(SocketCan, ToKernelRejectsInvalidFrames) {
  alignas(canfd_frame) uint8_t buf[CANFD_MTU];
  CanFrame f;
  f.len = 9;
  EXPECT_EQ(canFrameToKernel(f, buf, sizeof buf), 0u);
  f.len = 8;
  f.id = 0x800;  // standard id too large
  EXPECT_EQ(canFrameToKernel(f, buf, sizeof buf), 0u);
  f.extended = true;
  ASSERT_EQ(canFrameToKernel(f, buf, sizeof buf), static_cast<size_t>(CAN_MTU));
  can_frame k;
  std::memcpy(&k, buf, sizeof k);
  EXPECT_EQ(k.can_id, 0x800u | CAN_EFF_FLAG);
  EXPECT_EQ(canFrameToKernel(f, buf, 4), 0u);  // capacity
  f.fd = true;
  f.len = 20;
  EXPECT_EQ(canFrameToKernel(f, buf, sizeof buf), static_cast<size_t>(CANFD_MTU));
  f.len = 21;
  EXPECT_EQ(canFrameToKernel(f, buf, sizeof buf), 0u);
}

TEST(SocketCan, RealtimeToMonotonic) {
  // Clocks sampled together: realtime 1000 s, monotonic 50 s. A frame stamped 0.25 s before.
  int64_t rt_now = 1000'000'000'000, mono_now = 50'000'000'000;
  EXPECT_EQ(realtimeToMonotonicNs(rt_now - 250'000'000, rt_now, mono_now), mono_now - 250'000'000);
}

TEST(SocketCan, BackOffDoublesUpToTheCap) {
  EXPECT_EQ(reopenDelayMs(0, 100, 5000), 100);
  EXPECT_EQ(reopenDelayMs(1, 100, 5000), 200);
  EXPECT_EQ(reopenDelayMs(5, 100, 5000), 3200);
  EXPECT_EQ(reopenDelayMs(6, 100, 5000), 5000);
  EXPECT_EQ(reopenDelayMs(1000, 100, 5000), 5000);
}

TEST(SocketCan, OptionsValidation) {
  SocketCanOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.reopen_initial_ms = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("reopen_initial_ms"), std::string::npos);
  o = SocketCanOptions{};
  o.reopen_max_ms = 10;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("reopen_max_ms"), std::string::npos);
  o = SocketCanOptions{};
  o.filter_ids = {{0x800, false}};
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("filter_ids"), std::string::npos);
}

TEST(SocketCan, OpenFailsClearlyWithoutTheInterface) {
  // This host has no CAN: socket() or the interface lookup fails, naming the interface.
  SocketCanBus bus("vcalibtest0");
  EXPECT_EQ(bus.state(), SocketCanBus::State::kClosed);
  int r = bus.open();
  ASSERT_LT(r, 0);
  EXPECT_EQ(bus.state(), SocketCanBus::State::kClosed);
  EXPECT_NE(bus.lastError().find("CAN interface vcalibtest0: "), std::string::npos)
      << bus.lastError();
  EXPECT_NE(bus.lastError().find(std::strerror(-r)), std::string::npos) << bus.lastError();
  CanFrame f;
  EXPECT_EQ(bus.read(&f, 0), -EBADF);
  EXPECT_EQ(bus.write(f), -EBADF);

  SocketCanBus bad_name("");
  EXPECT_EQ(bad_name.open(), -EINVAL);
  EXPECT_NE(bad_name.lastError().find("name must have"), std::string::npos);
  SocketCanOptions o;
  o.reopen_initial_ms = -1;
  SocketCanBus bad_opts("can0", o);
  EXPECT_EQ(bad_opts.open(), -EINVAL);
  EXPECT_NE(bad_opts.lastError().find("reopen_initial_ms"), std::string::npos);
}

}  // namespace
}  // namespace vcalib
