// Tests of the frame-pair gates, one per gate, and of their order in gatePair.
#include "vcalib/core/gating.h"

#include <gtest/gtest.h>

namespace vcalib {
namespace {

Frame frame(uint64_t seq, int64_t t_ns) {
  Frame f;
  f.sequence = seq;
  f.t_ns = t_ns;
  return f;
}

IntervalMotion straight(double speed = 15.0) {
  IntervalMotion m;
  m.speed_known = m.yaw_rate_known = m.accel_known = true;
  m.speed_m_s = speed;
  m.distance_m = speed * 0.033;
  m.speed_gap_ns = m.yaw_rate_gap_ns = 20'000'000;
  return m;
}

TEST(Gating, Consecutive) {
  EXPECT_TRUE(gateConsecutive(frame(7, 0), frame(8, 1)));
  EXPECT_FALSE(gateConsecutive(frame(7, 0), frame(9, 1)));
  EXPECT_FALSE(gateConsecutive(frame(7, 0), frame(7, 1)));
}

TEST(Gating, FrameTime) {
  EXPECT_TRUE(gateFrameTime(frame(1, 10), frame(2, 11)));
  EXPECT_FALSE(gateFrameTime(frame(1, 10), frame(2, 10)));
}

TEST(Gating, SpeedAtTheThreshold) {
  GateOptions o;
  o.min_speed_m_s = 5.0;
  EXPECT_TRUE(gateSpeed(straight(5.0), o));
  EXPECT_FALSE(gateSpeed(straight(4.99), o));
  IntervalMotion unknown = straight();
  unknown.speed_known = false;
  EXPECT_FALSE(gateSpeed(unknown, o));
}

TEST(Gating, YawRateBothSigns) {
  GateOptions o;
  o.max_yaw_rate_rad_s = 0.01;
  IntervalMotion m = straight();
  m.yaw_rate_rad_s = 0.0099;
  EXPECT_TRUE(gateYawRate(m, o));
  m.yaw_rate_rad_s = -0.0101;
  EXPECT_FALSE(gateYawRate(m, o));
  m.yaw_rate_rad_s = 0.0101;
  EXPECT_FALSE(gateYawRate(m, o));
}

TEST(Gating, AccelBrakingAndUnknown) {
  GateOptions o;
  o.max_accel_m_s2 = 0.5;
  IntervalMotion m = straight();
  m.accel_m_s2 = -0.6;
  EXPECT_FALSE(gateAccel(m, o));
  m.accel_m_s2 = 0.4;
  EXPECT_TRUE(gateAccel(m, o));
  m.accel_known = false;
  EXPECT_FALSE(gateAccel(m, o));
}

// GIVEN a lateral-acceleration limit of 0.4 m/s^2
// WHEN pairs at 10 m/s curve left and right just inside and just outside it (a_lat = v x yaw rate),
//   or lack the speed or the yaw rate
// THEN the gate passes only the pairs inside, whichever the curve's direction, and fails the
// unknown
TEST(Gating, LateralAccelBothSignsAndUnknown) {
  GateOptions o;
  o.max_lateral_accel_m_s2 = 0.4;
  IntervalMotion m = straight(10.0);
  m.yaw_rate_rad_s = 0.0399;  // 0.399 m/s^2
  EXPECT_TRUE(gateLateralAccel(m, o));
  m.yaw_rate_rad_s = -0.0399;
  EXPECT_TRUE(gateLateralAccel(m, o));
  m.yaw_rate_rad_s = 0.0401;
  EXPECT_FALSE(gateLateralAccel(m, o));
  m.yaw_rate_rad_s = -0.0401;
  EXPECT_FALSE(gateLateralAccel(m, o));
  m.speed_m_s = 5.0;  // the same yaw rate at half the speed: half the lateral acceleration
  EXPECT_TRUE(gateLateralAccel(m, o));
  m.speed_known = false;
  EXPECT_FALSE(gateLateralAccel(m, o));
  m = straight(10.0);
  m.yaw_rate_known = false;
  EXPECT_FALSE(gateLateralAccel(m, o));
}

TEST(Gating, VehicleFreshness) {
  GateOptions o;
  o.max_vehicle_gap_ns = 100'000'000;
  IntervalMotion m = straight();
  EXPECT_TRUE(gateVehicleFresh(m, o));
  m.yaw_rate_gap_ns = 100'000'001;
  EXPECT_FALSE(gateVehicleFresh(m, o));
  m = straight();
  m.speed_known = false;
  EXPECT_FALSE(gateVehicleFresh(m, o));
}

TEST(Gating, PairReportsTheFirstFailingGate) {
  GateOptions o;
  IntervalMotion m = straight(1.0);  // too slow
  m.yaw_rate_rad_s = 0.5;            // and turning
  EXPECT_EQ(gatePair(frame(1, 0), frame(2, 33), m, o), GateReason::kSpeedTooLow);
  EXPECT_EQ(gatePair(frame(1, 0), frame(3, 33), m, o), GateReason::kFramesNotConsecutive);
  m.speed_m_s = 20.0;
  EXPECT_EQ(gatePair(frame(1, 0), frame(2, 33), m, o), GateReason::kYawRateTooHigh);
  m.yaw_rate_rad_s = 0.04;  // 2.3 deg/s passes the yaw-rate gate, but 0.8 m/s^2 at 20 m/s
  EXPECT_EQ(gatePair(frame(1, 0), frame(2, 33), m, o), GateReason::kLateralAccelTooHigh);
  m.accel_m_s2 = 2.0;  // braking in the curve: the acceleration gate comes first
  EXPECT_EQ(gatePair(frame(1, 0), frame(2, 33), m, o), GateReason::kAccelTooHigh);
  m.accel_m_s2 = 0.0;
  m.yaw_rate_rad_s = 0.0;
  EXPECT_EQ(gatePair(frame(1, 0), frame(2, 33), m, o), GateReason::kPass);
  EXPECT_STREQ(toString(GateReason::kYawRateTooHigh), "yaw_rate_too_high");
  EXPECT_STREQ(toString(GateReason::kLateralAccelTooHigh), "lateral_accel_too_high");
}

TEST(Gating, WithoutVehicleOnlyFrameGatesApply) {
  GateOptions o;
  o.require_vehicle = false;
  EXPECT_EQ(gatePair(frame(1, 0), frame(2, 33), IntervalMotion{}, o), GateReason::kPass);
  EXPECT_EQ(gatePair(frame(1, 0), frame(4, 33), IntervalMotion{}, o),
            GateReason::kFramesNotConsecutive);
}

TEST(Gating, OptionsValidation) {
  GateOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.max_yaw_rate_rad_s = 0.0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("max_yaw_rate"), std::string::npos);
  o = GateOptions{};
  o.max_lateral_accel_m_s2 = std::nan("");
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("gating.max_lateral_accel_m_s2"), std::string::npos) << why;
}

TEST(Gating, PairMotionCarriesOnlyMeasuredValues) {
  IntervalMotion m = straight(12.0);
  m.speed_known = false;
  const PairMotion p = toPairMotion(m);
  EXPECT_FALSE(p.speed_known);
  EXPECT_EQ(p.distance_m, 0.0);
  EXPECT_EQ(toPairMotion(straight(12.0)).speed_m_s, 12.0);
}

}  // namespace
}  // namespace vcalib
