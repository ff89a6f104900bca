// vcalib can-decode: placeholder until implemented.
#include <cstdio>

#include "daemon/cli/commands.h"

namespace vcalib::cli {

void addCanDecodeCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("can-decode", "(not implemented yet)");
  sub->callback([] {
    std::fprintf(stderr, "vcalib can-decode: not implemented yet\n");
    throw CLI::RuntimeError(1);
  });
}

}  // namespace vcalib::cli
