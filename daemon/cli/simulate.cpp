// vcalib simulate: vcalibd's runtime on a simulated drive (camera.source sim:), with its truth.
#include <cstdio>
#include <memory>
#include <string>

#include "daemon/cli/commands.h"
#include "daemon/config.h"
#include "daemon/runtime.h"
#include "daemon/sim_drive_source.h"
#include "vcalib/drivers/log.h"

namespace vcalib::cli {
namespace {

struct SimulateOptions {
  std::string config_path;
  bool quiet = false;
};

int runSimulate(const SimulateOptions& o) {
  DaemonConfig config;
  std::string why;
  if (!loadConfigFile(o.config_path, &config, &why)) {
    VCALIB_LOG_ERROR("vcalib", "configuration error: %s", why.c_str());
    return kExitConfig;
  }
  if (config.camera.source != CameraConfig::Source::kSim) {
    VCALIB_LOG_ERROR("vcalib", "%s: camera.source: not sim: (run a real camera with vcalibd)",
                     o.config_path.c_str());
    return kExitConfig;
  }
  setLogLevel(config.log_level);
  RuntimeOptions options;
  options.print_progress = !o.quiet;
  options.exit_at_once = true;  // as vcalibd: everything is saved and closed when run() ends
  options.simulated_camera = openSimDriveSource;
  return runDaemon(config, options);
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto opts = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand(
      "simulate",
      "Run vcalibd's runtime (threads, LCM, GPIO, state) on the simulated drive of a "
      "camera.source: sim: configuration, and print the result against the simulator's truth");
  sub->add_option("--config", opts->config_path, "configuration file (YAML)")->required();
  sub->add_flag("--quiet", opts->quiet, "no progress lines and no final extrinsics on stdout");
  sub->callback([opts] {
    if (const int rc = runSimulate(*opts); rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace vcalib::cli
