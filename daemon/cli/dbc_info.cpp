// vcalib dbc-info: placeholder until implemented.
#include <cstdio>

#include "daemon/cli/commands.h"

namespace vcalib::cli {

void addDbcInfoCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("dbc-info", "(not implemented yet)");
  sub->callback([] {
    std::fprintf(stderr, "vcalib dbc-info: not implemented yet\n");
    throw CLI::RuntimeError(1);
  });
}

}  // namespace vcalib::cli
