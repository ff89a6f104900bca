// vcalibd: the calibration daemon (one process per camera).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "daemon/config.h"
#include "daemon/runtime.h"
#include "vcalib/drivers/log.h"

int main(int argc, char** argv) {
  CLI::App app{"vcalibd: online extrinsic calibration of one camera"};
  std::string config_path;
  vcalib::RuntimeOptions options;
  bool check_only = false;
  app.add_option("--config", config_path, "configuration file (YAML)")->required();
  app.add_flag("--progress", options.print_progress,
               "print a summary line per second and the final extrinsics");
  app.add_flag("--check-config", check_only, "validate the configuration and exit");
  CLI11_PARSE(app, argc, argv);

  vcalib::DaemonConfig config;
  std::string why;
  if (!vcalib::loadConfigFile(config_path, &config, &why)) {
    VCALIB_LOG_ERROR("vcalibd", "configuration error: %s", why.c_str());
    return vcalib::kExitConfig;
  }
  vcalib::setLogLevel(config.log_level);
  if (config.camera.source == vcalib::CameraConfig::Source::kSim) {
    VCALIB_LOG_ERROR("vcalibd",
                     "%s: camera.source: sim: vcalibd has no simulator; run a simulated drive with "
                     "`vcalib simulate --config %s`",
                     config_path.c_str(), config_path.c_str());
    return vcalib::kExitConfig;
  }
  if (check_only) {
    std::printf("%s: ok\n", config_path.c_str());
    return 0;
  }
  options.exit_at_once = true;  // everything is saved and closed when run() ends
  return vcalib::runDaemon(config, options);
}
