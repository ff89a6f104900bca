// Google Benchmark: DBC parsing, signal decoding, vehicle-signal mapping and candump line parsing.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

#include "drivers/sim/sim_can.h"
#include "vcalib/drivers/can/candump_log.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/dbc_codec.h"
#include "vcalib/drivers/can/vehicle_signals.h"

namespace {

/// ../shared/data/opendbc/<name> relative to the source tree, or "" when absent.
std::string readOpenDbc(const std::string& name) {
  std::string src = __FILE__;
  std::string path = src.substr(0, src.rfind('/')) + "/../../shared/data/opendbc/" + name;
  std::ifstream in(path);
  if (!in) return "";
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void BM_ParseToyota2017Dbc(benchmark::State& state) {
  std::string text = readOpenDbc("generator/toyota/_toyota_2017.dbc");
  if (text.empty()) {
    state.SkipWithError("../shared/data/opendbc absent");
    return;
  }
  for (auto _ : state) {
    vcalib::Dbc dbc;
    benchmark::DoNotOptimize(vcalib::parseDbc(text, "t.dbc", &dbc, nullptr));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseToyota2017Dbc)->Unit(benchmark::kMicrosecond);

void BM_ParseLargestOpenDbc(benchmark::State& state) {
  std::string text = readOpenDbc("ford_lincoln_base_pt.dbc");
  if (text.empty()) {
    state.SkipWithError("../shared/data/opendbc absent");
    return;
  }
  for (auto _ : state) {
    vcalib::Dbc dbc;
    benchmark::DoNotOptimize(vcalib::parseDbc(text, "f.dbc", &dbc, nullptr));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseLargestOpenDbc)->Unit(benchmark::kMillisecond);

void BM_DecodeMotorola16(benchmark::State& state) {
  vcalib::DbcSignal s;
  s.start_bit = 7;
  s.length = 16;
  s.little_endian = false;
  s.factor = 0.01;
  uint8_t data[8] = {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0};
  double v = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(vcalib::decodeSignal(s, data, 8, &v, nullptr));
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_DecodeMotorola16);

void BM_VehicleSignalDecoderSimFrames(benchmark::State& state) {
  vcalib::Dbc dbc;
  vcalib::parseDbc(vcalib::sim::simVehicleDbcText(), "sim.dbc", &dbc, nullptr);
  vcalib::VehicleSignalConfig cfg;
  cfg.speed_signals = {"WHEEL_SPEEDS.WHEEL_SPEED_FL", "WHEEL_SPEEDS.WHEEL_SPEED_FR",
                       "WHEEL_SPEEDS.WHEEL_SPEED_RL", "WHEEL_SPEEDS.WHEEL_SPEED_RR"};
  cfg.yaw_rate_signal = "YAW_RATE_SENSOR.YAW_RATE";
  vcalib::VehicleSignalDecoder decoder;
  decoder.configure(dbc, cfg, nullptr);
  std::vector<vcalib::VehicleSample> samples(100);
  for (size_t i = 0; i < samples.size(); ++i) {
    samples[i].t_ns = static_cast<int64_t>(i) * 10'000'000;
    samples[i].speed_m_s = 20.0;
    samples[i].has_speed = samples[i].has_yaw_rate = true;
  }
  std::vector<vcalib::CanFrame> frames = vcalib::sim::encodeVehicleSamples(samples);
  for (auto _ : state)
    for (const auto& f : frames) benchmark::DoNotOptimize(decoder.decode(f));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * frames.size()));
}
BENCHMARK(BM_VehicleSignalDecoderSimFrames)->Unit(benchmark::kMicrosecond);

void BM_CandumpParseLine(benchmark::State& state) {
  const std::string line = "(1436509052.249713) can0 18FF0A10#2A366C2BBA001122";
  vcalib::CanFrame f;
  std::string iface;
  for (auto _ : state)
    benchmark::DoNotOptimize(vcalib::parseCandumpLine(line, &f, &iface, nullptr));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_CandumpParseLine);

}  // namespace

BENCHMARK_MAIN();
