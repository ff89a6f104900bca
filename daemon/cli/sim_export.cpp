// vcalib sim-export: writes a simulated drive as raw video + candump log (the VM test) or as a
// recording that replay and the embedding example read (--recording).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "daemon/cli/commands.h"
#include "drivers/sim/drive_writer.h"
#include "drivers/sim/sim_can.h"
#include "drivers/sim/simulator.h"
#include "vcalib/drivers/can/can_frame.h"
#include "vcalib/drivers/recorded/intrinsics.h"

namespace vcalib::cli {
namespace {

struct SimExportOptions {
  std::string scenario = "front";
  int width = 640, height = 480;
  double fps = 30.0;
  double duration_s = 40.0;
  double speed_m_s = 15.0;
  double step_time_s = -1.0;
  double step_yaw_deg = 0, step_pitch_deg = 0, step_roll_deg = 0;
  uint64_t seed = 1;
  std::string format = "yuyv";
  std::string can_interface = "vcan0";
  std::string out_dir;
  bool recording = false;  ///< the recorded-drive layout of sim::writeDrive instead
};

int runSimExport(const SimExportOptions& o) {
  sim::Scenario s = sim::scenarioByName(o.scenario, o.width, o.height);
  s.seed = o.seed;
  s.fps = o.fps;
  s.motion = {sim::MotionSegment{o.duration_s, o.speed_m_s, o.speed_m_s, 0.0}};
  s.mount_step_time_s = o.step_time_s;
  s.mount_step_delta = {o.step_yaw_deg, o.step_pitch_deg, o.step_roll_deg};
  std::string why;
  if (!s.isValid(&why)) {
    std::fprintf(stderr, "vcalib sim-export: invalid scenario: %s\n", why.c_str());
    return 2;
  }
  const sim::DriveSimulator drive(s);
  const std::string dir = o.out_dir;
  if (o.recording) {
    if (!sim::writeDrive(drive, dir, &why)) {
      std::fprintf(stderr, "vcalib sim-export: %s\n", why.c_str());
      return 1;
    }
    std::printf("vcalib sim-export: %lld frames %dx%d at %.1f fps, %.1f s, as a recording in %s\n",
                static_cast<long long>(drive.frameCount()), o.width, o.height, o.fps,
                drive.durationS(), dir.c_str());
    return 0;
  }
  if (!recorded::saveIntrinsicsOpenCv(dir + "/intrinsics.yaml", s.camera, &why)) {
    std::fprintf(stderr, "vcalib sim-export: %s\n", why.c_str());
    return 1;
  }
  std::ofstream dbc(dir + "/vehicle.dbc");
  dbc << sim::simVehicleDbcText();
  std::ofstream mapping(dir + "/vehicle-mapping.yaml");
  mapping << sim::simVehicleSignalMappingYaml();

  // candump -l log: absolute times from an arbitrary epoch; canplayer replays the intervals.
  const int64_t kEpochNs = 1'700'000'000'000'000'000;
  std::ofstream can(dir + "/can.log");
  for (const CanFrame& f : sim::encodeVehicleSamples(
           drive.vehicleSamples(0, static_cast<int64_t>(drive.durationS() * 1e9)))) {
    const int64_t t = kEpochNs + f.t_ns;
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "(%lld.%06lld) ", static_cast<long long>(t / 1'000'000'000),
                  static_cast<long long>((t % 1'000'000'000) / 1000));
    can << stamp << o.can_interface << ' ' << toCandumpString(f) << '\n';
  }

  std::ofstream raw(dir + "/frames.raw", std::ios::binary);
  std::ofstream truth(dir + "/truth.csv");
  truth << "t,yaw_deg,pitch_deg,roll_deg,height_m\n";
  std::string line(static_cast<size_t>(o.width) * 2, '\0');
  for (int64_t i = 0; i < drive.frameCount(); ++i) {
    const Frame f = drive.render(i);
    const sim::FrameTruth t = drive.truth(i);
    truth << t.t_ns * 1e-9 << ',' << t.mount.yaw_deg << ',' << t.mount.pitch_deg << ','
          << t.mount.roll_deg << ',' << t.height_m << '\n';
    for (int r = 0; r < f.gray.rows; ++r) {
      const uint8_t* g = f.gray.ptr<uint8_t>(r);
      if (o.format == "grey") {
        raw.write(reinterpret_cast<const char*>(g), f.gray.cols);
        continue;
      }
      for (int c = 0; c < f.gray.cols; ++c) {  // YUYV with neutral chroma
        line[2 * c] = static_cast<char>(g[c]);
        line[2 * c + 1] = static_cast<char>(128);
      }
      raw.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
  }
  if (!raw || !can || !truth || !dbc) {
    std::fprintf(stderr, "vcalib sim-export: writing into %s failed: %s\n", dir.c_str(),
                 std::strerror(errno));
    return 1;
  }
  std::printf("vcalib sim-export: %lld frames %dx%d %s at %.1f fps, %.1f s, into %s\n",
              static_cast<long long>(drive.frameCount()), o.width, o.height, o.format.c_str(),
              o.fps, drive.durationS(), dir.c_str());
  return 0;
}

}  // namespace

void addSimExportCommand(CLI::App& app) {
  auto opts = std::make_shared<SimExportOptions>();
  auto* sub = app.add_subcommand(
      "sim-export",
      "Write a simulated straight drive as raw video (for a V4L2 output device), "
      "a candump log, its DBC and intrinsics");
  sub->add_option("--out", opts->out_dir, "Output folder (must exist)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--scenario", opts->scenario, "front, side or rear")
      ->check(CLI::IsMember({"front", "side", "rear"}));
  sub->add_option("--width", opts->width)->check(CLI::Range(64, 4096));
  sub->add_option("--height", opts->height)->check(CLI::Range(48, 4096));
  sub->add_option("--fps", opts->fps)->check(CLI::Range(1.0, 240.0));
  sub->add_option("--duration", opts->duration_s, "Seconds")->check(CLI::Range(0.1, 3600.0));
  sub->add_option("--speed", opts->speed_m_s, "m/s")->check(CLI::Range(0.0, 70.0));
  sub->add_option("--step-at", opts->step_time_s, "Mounting step time, s (default: none)");
  sub->add_option("--step-yaw", opts->step_yaw_deg, "Mounting step, deg");
  sub->add_option("--step-pitch", opts->step_pitch_deg, "Mounting step, deg");
  sub->add_option("--step-roll", opts->step_roll_deg, "Mounting step, deg");
  sub->add_option("--seed", opts->seed);
  sub->add_option("--format", opts->format, "yuyv or grey")->check(CLI::IsMember({"yuyv", "grey"}));
  sub->add_option("--can-interface", opts->can_interface, "Interface name written in the log");
  sub->add_flag("--recording", opts->recording,
                "Write a recording instead: frames/ (PNG, timestamps.txt), intrinsics.yaml, "
                "can.log, vehicle.dbc, motion.csv, truth.csv (vcalib replay --frames reads it)");
  sub->callback([opts] {
    if (const int rc = runSimExport(*opts); rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace vcalib::cli
