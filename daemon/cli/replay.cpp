// vcalib replay: placeholder until implemented.
#include <cstdio>

#include "daemon/cli/commands.h"

namespace vcalib::cli {

void addReplayCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("replay", "(not implemented yet)");
  sub->callback([] {
    std::fprintf(stderr, "vcalib replay: not implemented yet\n");
    throw CLI::RuntimeError(1);
  });
}

}  // namespace vcalib::cli
