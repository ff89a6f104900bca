// vcalib dbc-info FILE [--json]: messages and signals of a DBC (thin CLI11 layer over can_tools).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "daemon/cli/commands.h"
#include "vcalib/drivers/can/can_tools.h"
#include "vcalib/drivers/can/dbc.h"

namespace vcalib::cli {

void addDbcInfoCommand(CLI::App& app) {
  struct Args {
    std::string file;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("dbc-info", "List the messages and signals of a DBC file");
  sub->add_option("FILE", args->file, "DBC file")->required();
  sub->add_flag("--json", args->json, "Print one JSON object instead of text");
  sub->callback([args] {
    Dbc dbc;
    std::vector<DbcDiagnostic> diags;
    bool ok = loadDbcFile(args->file, &dbc, &diags);
    if (args->json) {
      writeDbcInfoJson(dbc, args->file, diags, std::cout);
    } else {
      writeDbcInfoText(dbc, diags, std::cout);
    }
    std::cout.flush();
    if (!ok) {
      std::fprintf(stderr, "vcalib dbc-info: %s has errors\n", args->file.c_str());
      throw CLI::RuntimeError(1);
    }
  });
}

}  // namespace vcalib::cli
