// Tests of the vehicle-signal mapping: units, sign and scale, averaging, staleness, errors.
#include <cmath>

#include <gtest/gtest.h>

#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/dbc_codec.h"
#include "vcalib/drivers/can/vehicle_signals.h"

namespace vcalib {
namespace {

constexpr char kDbc[] = R"(
BO_ 100 SPEED: 8 X
 SG_ V : 7|16@0+ (0.01,0) [0|655] "" Y
BO_ 101 WHEELS_FRONT: 4 X
 SG_ FL : 0|16@1+ (0.01,0) [0|655] "" Y
 SG_ FR : 16|16@1+ (0.01,0) [0|655] "" Y
BO_ 102 WHEELS_REAR: 4 X
 SG_ RL : 0|16@1+ (0.01,0) [0|655] "" Y
 SG_ RR : 16|16@1+ (0.01,0) [0|655] "" Y
BO_ 2147484160 YAW: 2 X
 SG_ R : 0|16@1- (0.01,0) [-300|300] "" Y
BO_ 103 MUXED: 8 X
 SG_ PAGE M : 0|8@1+ (1,0) [0|255] "" Y
 SG_ SPD m2 : 8|16@1+ (0.1,0) [0|255] "" Y
)";

class VehicleSignals : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(parseDbc(kDbc, "v.dbc", &dbc_, nullptr)); }

  CanFrame frame(const char* msg, std::initializer_list<std::pair<const char*, double>> v,
                 int64_t t_ns) {
    const DbcMessage* m = dbc_.messageByName(msg);
    EXPECT_NE(m, nullptr);
    CanFrame f;
    f.t_ns = t_ns;
    f.id = m->id;
    f.extended = m->extended;
    f.len = static_cast<uint8_t>(m->dlc);
    for (const auto& [name, value] : v)
      EXPECT_TRUE(encodeSignal(*m->signal(name), value, f.data.data(), f.len, nullptr));
    return f;
  }

  Dbc dbc_;
};

TEST_F(VehicleSignals, UnitsSignAndScale) {
  struct Case {
    SpeedUnit unit;
    double raw;
    double want_m_s;
  } cases[] = {
      {SpeedUnit::kKmH, 36.0, 10.0}, {SpeedUnit::kMS, 10.0, 10.0}, {SpeedUnit::kMph, 10.0, 4.4704}};
  for (const auto& c : cases) {
    VehicleSignalConfig cfg;
    cfg.speed_signals = {"SPEED.V"};
    cfg.speed_unit = c.unit;
    cfg.speed_scale = 1.02;
    cfg.yaw_rate_signal = "YAW.R";
    cfg.yaw_rate_unit = YawRateUnit::kDegS;
    cfg.yaw_rate_sign = -1;
    cfg.yaw_rate_scale = 0.5;
    VehicleSignalDecoder d;
    std::string why;
    ASSERT_TRUE(d.configure(dbc_, cfg, &why)) << why;
    auto s = d.decode(frame("SPEED", {{"V", c.raw}}, 1000));
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->has_speed);
    EXPECT_FALSE(s->has_yaw_rate);
    EXPECT_NEAR(s->speed_m_s, c.want_m_s * 1.02, 1e-9);
    s = d.decode(frame("YAW", {{"R", 20.0}}, 2000));
    ASSERT_TRUE(s);
    EXPECT_TRUE(s->has_speed);
    EXPECT_NEAR(s->yaw_rate_rad_s, -20.0 * M_PI / 180.0 * 0.5, 1e-9);
  }
  VehicleSignalConfig cfg;
  cfg.speed_signals = {"SPEED.V"};
  cfg.yaw_rate_signal = "YAW.R";
  cfg.yaw_rate_unit = YawRateUnit::kRadS;
  VehicleSignalDecoder d;
  ASSERT_TRUE(d.configure(dbc_, cfg, nullptr));
  auto s = d.decode(frame("YAW", {{"R", -0.25}}, 0));
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->has_speed);
  EXPECT_NEAR(s->yaw_rate_rad_s, -0.25, 1e-9);
}

TEST_F(VehicleSignals, WheelSpeedsAcrossMessagesAreAveragedWhenAllSeen) {
  VehicleSignalConfig cfg;
  cfg.speed_signals = {"WHEELS_FRONT.FL", "WHEELS_FRONT.FR", "WHEELS_REAR.RL", "WHEELS_REAR.RR"};
  cfg.speed_unit = SpeedUnit::kMS;
  VehicleSignalDecoder d;
  std::string why;
  ASSERT_TRUE(d.configure(dbc_, cfg, &why)) << why;
  auto ids = d.kernelFilterIds();
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids[0], (CanId{101, false}));
  EXPECT_EQ(ids[1], (CanId{102, false}));
  EXPECT_FALSE(d.decode(frame("WHEELS_FRONT", {{"FL", 10.0}, {"FR", 12.0}}, 1'000'000)));
  auto s = d.decode(frame("WHEELS_REAR", {{"RL", 11.0}, {"RR", 13.0}}, 2'000'000));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->speed_m_s, 11.5, 1e-9);
  EXPECT_EQ(s->t_ns, 2'000'000);
  // Only one message again: no new sample until the other one is seen.
  EXPECT_FALSE(d.decode(frame("WHEELS_REAR", {{"RL", 20.0}, {"RR", 20.0}}, 3'000'000)));
  s = d.decode(frame("WHEELS_FRONT", {{"FL", 20.0}, {"FR", 20.0}}, 4'000'000));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->speed_m_s, 20.0, 1e-9);
  EXPECT_EQ(d.stats().samples, 2u);
  EXPECT_EQ(d.stats().frames, 4u);
}

TEST_F(VehicleSignals, StaleValuesAreNotReported) {
  VehicleSignalConfig cfg;
  cfg.speed_signals = {"WHEELS_FRONT.FL", "WHEELS_REAR.RL"};
  cfg.yaw_rate_signal = "YAW.R";
  cfg.stale_timeout_ms = 100;
  VehicleSignalDecoder d;
  ASSERT_TRUE(d.configure(dbc_, cfg, nullptr));
  EXPECT_TRUE(d.speedStale(0));
  EXPECT_TRUE(d.yawRateStale(0));
  EXPECT_FALSE(d.decode(frame("WHEELS_FRONT", {{"FL", 36.0}}, 0)));
  // The front value is 150 ms old when the rear arrives: no speed sample.
  EXPECT_FALSE(d.decode(frame("WHEELS_REAR", {{"RL", 36.0}}, 150'000'000)));
  auto s = d.decode(frame("WHEELS_FRONT", {{"FL", 36.0}}, 200'000'000));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->speed_m_s, 10.0, 1e-9);
  EXPECT_FALSE(d.speedStale(300'000'000));
  EXPECT_TRUE(d.speedStale(300'000'001));
  s = d.decode(frame("YAW", {{"R", 1.0}}, 350'000'000));
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->has_speed);  // 150 ms old
  EXPECT_TRUE(s->has_yaw_rate);
  EXPECT_FALSE(d.yawRateStale(400'000'000));
}

TEST_F(VehicleSignals, MultiplexedSpeedOnlyOnItsPage) {
  VehicleSignalConfig cfg;
  cfg.speed_signals = {"MUXED.SPD"};
  cfg.speed_unit = SpeedUnit::kMS;
  VehicleSignalDecoder d;
  ASSERT_TRUE(d.configure(dbc_, cfg, nullptr));
  EXPECT_FALSE(d.decode(frame("MUXED", {{"PAGE", 1}, {"SPD", 5.0}}, 0)));
  auto s = d.decode(frame("MUXED", {{"PAGE", 2}, {"SPD", 5.0}}, 1));
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->speed_m_s, 5.0, 1e-9);
}

TEST_F(VehicleSignals, DecodeErrorsAreCountedPerIdNeverFatal) {
  VehicleSignalConfig cfg;
  cfg.speed_signals = {"SPEED.V"};
  cfg.yaw_rate_signal = "YAW.R";
  VehicleSignalDecoder d;
  ASSERT_TRUE(d.configure(dbc_, cfg, nullptr));
  CanFrame f = frame("SPEED", {{"V", 50.0}}, 0);
  f.len = 1;  // too short for the 16-bit speed
  EXPECT_FALSE(d.decode(f));
  f = frame("YAW", {{"R", 1.0}}, 0);
  f.len = 0;
  EXPECT_FALSE(d.decode(f));
  EXPECT_EQ(d.stats().decode_errors, 2u);
  EXPECT_EQ(d.stats().decode_errors_by_id.at(100), 1u);
  EXPECT_EQ(d.stats().decode_errors_by_id.at(512), 1u);
  EXPECT_NE(d.stats().last_error.find("CAN id 512"), std::string::npos) << d.stats().last_error;
  EXPECT_NE(d.stats().last_error.find("needs 2 bytes"), std::string::npos);
  // Unrelated ids, error frames and remote frames are ignored and not counted.
  CanFrame other;
  other.id = 0x333;
  EXPECT_FALSE(d.decode(other));
  CanFrame rtr = frame("SPEED", {}, 0);
  rtr.remote = true;
  EXPECT_FALSE(d.decode(rtr));
  EXPECT_EQ(d.stats().frames, 2u);
  // Standard id 512 is not the extended YAW message.
  CanFrame std512 = frame("YAW", {{"R", 1.0}}, 0);
  std512.extended = false;
  EXPECT_FALSE(d.decode(std512));
  EXPECT_TRUE(d.decode(frame("SPEED", {{"V", 50.0}}, 0)));
}

TEST_F(VehicleSignals, ConfigurationErrorsNameTheProblem) {
  struct Case {
    VehicleSignalConfig cfg;
    const char* fragment;
  };
  auto base = [] {
    VehicleSignalConfig c;
    c.speed_signals = {"SPEED.V"};
    return c;
  };
  std::vector<Case> cases;
  {
    Case c{base(), "speed_signals: at least one"};
    c.cfg.speed_signals.clear();
    cases.push_back(c);
  }
  {
    Case c{base(), "speed_signals: 'SPEEDV' is not MESSAGE.SIGNAL"};
    c.cfg.speed_signals = {"SPEEDV"};
    cases.push_back(c);
  }
  {
    Case c{base(), "yaw_rate_signal: 'YAW.' is not"};
    c.cfg.yaw_rate_signal = "YAW.";
    cases.push_back(c);
  }
  {
    Case c{base(), "speed_scale"};
    c.cfg.speed_scale = 0;
    cases.push_back(c);
  }
  {
    Case c{base(), "yaw_rate_scale"};
    c.cfg.yaw_rate_scale = NAN;
    cases.push_back(c);
  }
  {
    Case c{base(), "yaw_rate_sign"};
    c.cfg.yaw_rate_sign = 2;
    cases.push_back(c);
  }
  {
    Case c{base(), "stale_timeout_ms"};
    c.cfg.stale_timeout_ms = 0;
    cases.push_back(c);
  }
  {
    Case c{base(), "message NOPE (of NOPE.V) is not in the DBC"};
    c.cfg.speed_signals = {"NOPE.V"};
    cases.push_back(c);
  }
  {
    Case c{base(), "signal Q is not in message YAW"};
    c.cfg.yaw_rate_signal = "YAW.Q";
    cases.push_back(c);
  }
  for (const auto& c : cases) {
    VehicleSignalDecoder d;
    std::string why;
    EXPECT_FALSE(d.configure(dbc_, c.cfg, &why)) << c.fragment;
    EXPECT_NE(why.find(c.fragment), std::string::npos) << why;
    EXPECT_TRUE(d.kernelFilterIds().empty());
  }
  SpeedUnit su;
  YawRateUnit yu;
  EXPECT_TRUE(parseSpeedUnit("mph", &su));
  EXPECT_EQ(su, SpeedUnit::kMph);
  EXPECT_FALSE(parseSpeedUnit("kph", &su));
  EXPECT_TRUE(parseYawRateUnit("rad/s", &yu));
  EXPECT_EQ(yu, YawRateUnit::kRadS);
  EXPECT_FALSE(parseYawRateUnit("deg", &yu));
}

}  // namespace
}  // namespace vcalib
