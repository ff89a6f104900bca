// vcalib replay: command-line front end of runReplay (daemon/replay.h).
#include <cstdio>
#include <memory>
#include <string>

#include "daemon/cli/commands.h"
#include "daemon/replay.h"

namespace vcalib::cli {

void addReplayCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "replay", "Run the daemon's pipeline on a recorded or simulated drive as fast as possible");
  auto args = std::make_shared<ReplayOptions>();
  sub->add_option("--config", args->config, "vcalibd configuration (YAML)")->required();
  sub->add_option("--frames", args->frames_dir, "folder of images (+ timestamps.txt)");
  sub->add_option("--video", args->video, "video file");
  sub->add_option("--kitti", args->kitti, "KITTI odometry sequence or raw drive folder");
  sub->add_option("--can-log", args->can_log, "candump -l log (decoded with vehicle.dbc)");
  sub->add_option("--motion-csv", args->motion_csv, "CSV t, speed_m_s, yaw_rate_rad_s");
  sub->add_option("--intrinsics", args->intrinsics,
                  "intrinsics file (overrides the configuration's intrinsics:)");
  sub->add_option("--output", args->output, "result JSON")->required();
  sub->add_option("--lcm-log", args->lcm_log, "write the published LCM messages to this log");
  sub->add_option("--viz", args->viz_dir, "write pictures into this folder");
  sub->add_flag("--strict", args->strict,
                "stop at the first frame that cannot be read (default: drop it and go on)");
  sub->add_option("--method", args->method, "estimator: vcalib or opencv-baseline")
      ->check(CLI::IsMember({"vcalib", "opencv-baseline"}));
  sub->callback([args] {
    std::string why;
    const int rc = runReplay(*args, &why);
    if (rc != 0) {
      std::fprintf(stderr, "vcalib replay: %s\n", why.c_str());
      throw CLI::RuntimeError(rc);
    }
  });
}

}  // namespace vcalib::cli
