// Tests of SimDrive: vehicle samples go through the simulated car's DBC (encode -> decode).
#include "daemon/sim_drive.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

TEST(SimDrive, DecodedCanSamplesMatchTheSimulatorsSamples) {
  DaemonConfig config;
  std::string why;
  ASSERT_TRUE(
      parseConfig("camera: {name: t, source: \"sim:front\", width: 160, height: 120, "
                  "sim: {duration_s: 2}}\nmounting: {height_m: 1.4}\n",
                  "t.yaml", ".", &config, &why))
      << why;
  SimDrive drive(config.camera);
  ASSERT_TRUE(drive.configureVehicle(config.vehicle.signals, &why)) << why;
  EXPECT_EQ(drive.frameCount(), 60);
  const auto direct = drive.simulator().vehicleSamples(0, 1'000'000'000);
  const auto decoded = drive.vehicleSamples(0, 1'000'000'000);
  ASSERT_FALSE(direct.empty());
  ASSERT_GE(decoded.size(), direct.size() / 2);
  EXPECT_GT(drive.decoderStats().frames, 0u);
  EXPECT_EQ(drive.decoderStats().decode_errors, 0u);
  // Every decoded speed is one of the simulator's, within the DBC's quantisation.
  int with_speed = 0;
  for (const VehicleSample& s : decoded) {
    if (!s.has_speed) continue;
    ++with_speed;
    double best = 1e9;
    for (const VehicleSample& d : direct)
      if (d.t_ns == s.t_ns) best = std::abs(d.speed_m_s - s.speed_m_s);
    EXPECT_LT(best, 0.05) << "t_ns " << s.t_ns;
  }
  EXPECT_GT(with_speed, 10);
}

}  // namespace
}  // namespace vcalib
