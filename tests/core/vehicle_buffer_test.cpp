// Tests of VehicleBuffer: interpolation, integration over frame intervals, staleness.
#include "vcalib/core/vehicle_buffer.h"

#include <gtest/gtest.h>

namespace vcalib {
namespace {

constexpr int64_t kMs = 1'000'000;

VehicleSample sample(int64_t t_ns, double speed, double yaw) {
  VehicleSample s;
  s.t_ns = t_ns;
  s.speed_m_s = speed;
  s.yaw_rate_rad_s = yaw;
  s.has_speed = s.has_yaw_rate = true;
  return s;
}

TEST(VehicleBuffer, IntegratesALinearSpeedRampExactly) {
  // GIVEN speed v(t) = 10 + 2 t (t in s), sampled at 50 Hz
  VehicleBuffer buf;
  for (int i = 0; i <= 100; ++i) buf.push(sample(i * 20 * kMs, 10.0 + 2.0 * i * 0.02, 0.001));
  // WHEN the motion over [0.505 s, 0.538 s] (not on sample times) is asked for
  const int64_t t0 = 505 * kMs, t1 = 538 * kMs;
  const IntervalMotion m = buf.motion(t0, t1);
  // THEN distance is the integral of v: 10 dt + (t1^2 - t0^2)
  const double a = 0.505, b = 0.538;
  ASSERT_TRUE(m.speed_known);
  EXPECT_NEAR(m.distance_m, 10.0 * (b - a) + (b * b - a * a), 1e-9);
  EXPECT_NEAR(m.speed_m_s, 10.0 + (a + b), 1e-9);
  ASSERT_TRUE(m.yaw_rate_known);
  EXPECT_NEAR(m.yaw_rate_rad_s, 0.001, 1e-12);
  ASSERT_TRUE(m.accel_known);
  EXPECT_NEAR(m.accel_m_s2, 2.0, 1e-9);
  EXPECT_EQ(m.speed_gap_ns, 20 * kMs);
}

TEST(VehicleBuffer, MeanYawRateOfAStep) {
  VehicleBuffer buf;
  // yaw 0 until 100 ms, 0.1 rad/s from 120 ms on (linear in between)
  for (int i = 0; i <= 20; ++i) buf.push(sample(i * 20 * kMs, 15.0, i <= 5 ? 0.0 : 0.1));
  const IntervalMotion m = buf.motion(80 * kMs, 140 * kMs);
  // integral: [80,100]: 0; [100,120]: ramp 0->0.1 = 0.001; [120,140]: 0.002 -> 0.003 / 0.06 s
  EXPECT_NEAR(m.yaw_rate_rad_s, 0.003 / 0.06, 1e-12);
}

TEST(VehicleBuffer, HoldsTheNewestValueOnlyWithinTheExtrapolationLimit) {
  VehicleBufferOptions o;
  o.max_extrapolation_ns = 50 * kMs;
  VehicleBuffer buf(o);
  for (int i = 0; i <= 10; ++i) buf.push(sample(i * 20 * kMs, 12.0, 0.0));  // up to 200 ms
  IntervalMotion m = buf.motion(190 * kMs, 240 * kMs);
  ASSERT_TRUE(m.speed_known);
  EXPECT_NEAR(m.distance_m, 12.0 * 0.05, 1e-12);
  EXPECT_EQ(m.speed_gap_ns, 40 * kMs);  // 200 ms -> 240 ms held
  m = buf.motion(190 * kMs, 260 * kMs);
  EXPECT_FALSE(m.speed_known);
  // Before the first sample: its value held back as far.
  m = buf.motion(-10 * kMs, 10 * kMs);
  ASSERT_TRUE(m.speed_known);
  EXPECT_NEAR(m.distance_m, 12.0 * 0.02, 1e-12);
  EXPECT_EQ(m.speed_gap_ns, 20 * kMs);  // -10 ms held -> 0 ms, then 0 -> 20 ms
  EXPECT_FALSE(buf.motion(-51 * kMs, 10 * kMs).speed_known);
}

// GIVEN speed samples up to 200 ms and yaw-rate samples up to 180 ms
// WHEN asked whether an interval ending at 170, 180 or 190 ms is covered without holding
// THEN only up to the older of the two newest samples
TEST(VehicleBuffer, CoversUpToTheOlderNewestSignal) {
  VehicleBuffer buf;
  EXPECT_FALSE(buf.covers(0));
  for (int i = 0; i <= 10; ++i) {
    VehicleSample s = sample(i * 20 * kMs, 8.0, 0.0);
    s.has_yaw_rate = i <= 9;
    buf.push(s);
  }
  EXPECT_TRUE(buf.covers(170 * kMs));
  EXPECT_TRUE(buf.covers(180 * kMs));
  EXPECT_FALSE(buf.covers(190 * kMs));
}

TEST(VehicleBuffer, ReportsTheLargestGapAndDropsOutOfOrderSamples) {
  VehicleBuffer buf;
  buf.push(sample(0, 10.0, 0.0));
  buf.push(sample(20 * kMs, 10.0, 0.0));
  buf.push(sample(300 * kMs, 10.0, 0.0));  // 280 ms gap
  buf.push(sample(250 * kMs, 10.0, 0.0));  // out of order
  EXPECT_EQ(buf.outOfOrder(), 2);          // speed and yaw rate
  const IntervalMotion m = buf.motion(100 * kMs, 133 * kMs);
  EXPECT_EQ(m.speed_gap_ns, 280 * kMs);
  EXPECT_EQ(buf.newestNs(), 300 * kMs);
}

TEST(VehicleBuffer, SpeedAndYawRateAreIndependentSignals) {
  VehicleBuffer buf;
  for (int i = 0; i <= 10; ++i) {
    VehicleSample s = sample(i * 20 * kMs, 8.0, 0.0);
    s.has_yaw_rate = false;
    buf.push(s);
  }
  const IntervalMotion m = buf.motion(50 * kMs, 83 * kMs);
  EXPECT_TRUE(m.speed_known);
  EXPECT_FALSE(m.yaw_rate_known);
}

TEST(VehicleBuffer, ForgetsSamplesOlderThanTheRetention) {
  VehicleBufferOptions o;
  o.retention_ns = 1000 * kMs;
  VehicleBuffer buf(o);
  for (int i = 0; i <= 200; ++i) buf.push(sample(i * 20 * kMs, 10.0, 0.0));  // 4 s
  EXPECT_FALSE(buf.motion(1000 * kMs, 1033 * kMs).speed_known);
  EXPECT_TRUE(buf.motion(3500 * kMs, 3533 * kMs).speed_known);
}

}  // namespace
}  // namespace vcalib
