// Tests of the simulated vehicle's CAN bus: its DBC parses cleanly and samples round-trip.
#include <cmath>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "drivers/sim/sim_can.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/vehicle_signals.h"

namespace vcalib {
namespace {

VehicleSignalConfig mappingFromYaml(const std::string& text) {
  YAML::Node n = YAML::Load(text);
  VehicleSignalConfig c;
  c.speed_signals = n["speed_signals"].as<std::vector<std::string>>();
  EXPECT_TRUE(parseSpeedUnit(n["speed_unit"].as<std::string>(), &c.speed_unit));
  c.speed_scale = n["speed_scale"].as<double>();
  c.yaw_rate_signal = n["yaw_rate_signal"].as<std::string>();
  EXPECT_TRUE(parseYawRateUnit(n["yaw_rate_unit"].as<std::string>(), &c.yaw_rate_unit));
  c.yaw_rate_sign = n["yaw_rate_sign"].as<int>();
  c.yaw_rate_scale = n["yaw_rate_scale"].as<double>();
  c.stale_timeout_ms = n["stale_timeout_ms"].as<int>();
  return c;
}

TEST(SimCan, DbcParsesWithoutDiagnostics) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(parseDbc(sim::simVehicleDbcText(), "sim.dbc", &dbc, &diags));
  for (const auto& d : diags) ADD_FAILURE() << d.toString();
  ASSERT_EQ(dbc.messages.size(), 3u);
  const DbcMessage* yaw = dbc.messageByName("YAW_RATE_SENSOR");
  ASSERT_NE(yaw, nullptr);
  EXPECT_TRUE(yaw->extended);
  EXPECT_EQ(yaw->id, 0x18FF0A10u);
  const DbcSignal* kph = dbc.messageByName("VEHICLE_SPEED")->signal("SPEED_KPH");
  ASSERT_NE(kph, nullptr);
  EXPECT_FALSE(kph->little_endian);
  EXPECT_DOUBLE_EQ(kph->factor, 0.01);
  EXPECT_EQ(kph->unit, "km/h");
}

TEST(SimCan, SamplesRoundTripThroughTheMapping) {
  Dbc dbc;
  ASSERT_TRUE(parseDbc(sim::simVehicleDbcText(), "sim.dbc", &dbc, nullptr));
  VehicleSignalDecoder decoder;
  std::string why;
  ASSERT_TRUE(decoder.configure(dbc, mappingFromYaml(sim::simVehicleSignalMappingYaml()), &why))
      << why;

  std::vector<VehicleSample> in;
  for (int i = 0; i < 50; ++i) {
    VehicleSample s;
    s.t_ns = 1'000'000'000 + i * 20'000'000LL;
    s.speed_m_s = 3.0 + 0.37 * i;
    s.yaw_rate_rad_s = 0.3 * std::sin(0.2 * i);  // positive = turning left
    s.has_speed = s.has_yaw_rate = true;
    in.push_back(s);
  }
  std::vector<CanFrame> frames = sim::encodeVehicleSamples(in);
  ASSERT_EQ(frames.size(), 3 * in.size());
  size_t k = 0;
  for (const auto& f : frames) {
    auto out = decoder.decode(f);
    if (!out || !out->has_speed || !out->has_yaw_rate || f.id != 0x18FF0A10u) continue;
    ASSERT_LT(k, in.size());
    const VehicleSample& truth = in[k];
    EXPECT_EQ(out->t_ns, truth.t_ns);
    // Quantisation: 0.01 km/h per wheel -> < 0.003 m/s; 0.01 deg/s -> < 1e-4 rad/s.
    EXPECT_NEAR(out->speed_m_s, truth.speed_m_s, 0.003) << k;
    EXPECT_NEAR(out->yaw_rate_rad_s, truth.yaw_rate_rad_s, 1e-4) << k;
    ++k;
  }
  EXPECT_EQ(k, in.size());
  EXPECT_EQ(decoder.stats().decode_errors, 0u);
}

}  // namespace
}  // namespace vcalib
