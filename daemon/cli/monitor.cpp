// vcalib monitor: placeholder until implemented.
#include <cstdio>

#include "daemon/cli/commands.h"

namespace vcalib::cli {

void addMonitorCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("monitor", "(not implemented yet)");
  sub->callback([] {
    std::fprintf(stderr, "vcalib monitor: not implemented yet\n");
    throw CLI::RuntimeError(1);
  });
}

}  // namespace vcalib::cli
