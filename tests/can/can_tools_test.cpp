// Tests of the dbc-info listing and the candump-to-CSV decoding behind the vcalib subcommands.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "drivers/sim/sim_can.h"
#include "test_paths.h"
#include "vcalib/drivers/can/can_tools.h"
#include "vcalib/drivers/can/candump_log.h"

namespace vcalib {
namespace {

TEST(CanTools, DbcInfoTextAndJson) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(parseDbc(sim::simVehicleDbcText(), "sim.dbc", &dbc, &diags));
  std::ostringstream text;
  writeDbcInfoText(dbc, diags, text);
  EXPECT_EQ(text.str().rfind("3 messages, 10 signals, 0 warnings, 0 errors\n", 0), 0u)
      << text.str();
  EXPECT_NE(text.str().find("0x18FF0A10 ext YAW_RATE_SENSOR dlc 8, 3 signals"), std::string::npos);
  EXPECT_NE(text.str().find("  SPEED_KPH 7|16@0+ (0.01,0) [0|655.35] \"km/h\""), std::string::npos)
      << text.str();
  std::ostringstream js;
  writeDbcInfoJson(dbc, "sim \"x\".dbc", diags, js);
  nlohmann::json j = nlohmann::json::parse(js.str());
  EXPECT_EQ(j["file"], "sim \"x\".dbc");
  EXPECT_EQ(j["messages"], 3);
  EXPECT_EQ(j["signals"], 10);
  ASSERT_EQ(j["message_list"].size(), 3u);
  EXPECT_EQ(j["message_list"][2]["id"], 0x18FF0A10);
  EXPECT_EQ(j["message_list"][2]["extended"], true);
  EXPECT_EQ(j["message_list"][0]["signals"][0]["byte_order"], "motorola");
  EXPECT_DOUBLE_EQ(j["message_list"][1]["signals"][0]["offset"].get<double>(), -67.67);
}

TEST(CanTools, FormatDoubleIsShortestRoundTrip) {
  EXPECT_EQ(formatDouble(0.1), "0.1");
  EXPECT_EQ(formatDouble(12.34), "12.34");
  EXPECT_EQ(formatDouble(-3.0), "-3");
  EXPECT_EQ(std::stod(formatDouble(1.0 / 3.0)), 1.0 / 3.0);
}

TEST(CanTools, DecodeCandumpToCsv) {
  Dbc dbc;
  ASSERT_TRUE(parseDbc(sim::simVehicleDbcText(), "sim.dbc", &dbc, nullptr));
  VehicleSample s;
  s.t_ns = 12'345'678'000;
  s.speed_m_s = 10.0;  // 36 km/h
  s.yaw_rate_rad_s = 0.0;
  s.has_speed = s.has_yaw_rate = true;
  std::string path = test::scratchDir() + "/drive.log";
  {
    std::ofstream out(path);
    for (const auto& f : sim::encodeVehicleSamples({s}))
      out << formatCandumpLine(f, "can0") << "\n";
    out << "\n(12.400000) can0 0B4#01\n";  // too short for SPEED_KPH: counted, not fatal
    out << "(12.500000) can0 0B4#0E10\n";  // shorter than the message, but holds SPEED_KPH
  }
  std::ostringstream csv;
  CanDecodeStats stats;
  std::string why;
  ASSERT_TRUE(decodeCandumpToCsv(dbc, path, {"VEHICLE_SPEED.SPEED_KPH", "YAW_RATE_SENSOR.YAW_RATE"},
                                 csv, &stats, &why))
      << why;
  EXPECT_EQ(csv.str(),
            "t,signal,value\n12.345678,VEHICLE_SPEED.SPEED_KPH,36\n"
            "12.345678,YAW_RATE_SENSOR.YAW_RATE,0\n12.500000,VEHICLE_SPEED.SPEED_KPH,36\n");
  EXPECT_EQ(stats.frames, 5u);
  EXPECT_EQ(stats.rows, 3u);
  EXPECT_EQ(stats.decode_errors, 1u);
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_NE(stats.warnings[0].find(path + ":5: message VEHICLE_SPEED"), std::string::npos)
      << stats.warnings[0];

  EXPECT_FALSE(decodeCandumpToCsv(dbc, path, {"VEHICLE_SPEED"}, csv, &stats, &why));
  EXPECT_NE(why.find("is not MESSAGE.SIGNAL"), std::string::npos);
  EXPECT_FALSE(decodeCandumpToCsv(dbc, path, {"X.Y"}, csv, &stats, &why));
  EXPECT_NE(why.find("message X is not in the DBC"), std::string::npos);
  EXPECT_FALSE(decodeCandumpToCsv(dbc, path, {"VEHICLE_SPEED.Y"}, csv, &stats, &why));
  EXPECT_NE(why.find("signal Y is not in message VEHICLE_SPEED"), std::string::npos);
  EXPECT_FALSE(
      decodeCandumpToCsv(dbc, "/nonexistent.log", {"VEHICLE_SPEED.SPEED_KPH"}, csv, &stats, &why));
  EXPECT_NE(why.find("cannot open"), std::string::npos);
  {
    std::ofstream out(path, std::ios::app);
    out << "garbage\n";
  }
  EXPECT_FALSE(decodeCandumpToCsv(dbc, path, {"VEHICLE_SPEED.SPEED_KPH"}, csv, &stats, &why));
  EXPECT_NE(why.find(path + ":7: column 1"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib
