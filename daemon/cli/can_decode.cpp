// vcalib can-decode --dbc FILE --log CANDUMP.log --signals MSG.SIG,...: decoded values as CSV.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "daemon/cli/commands.h"
#include "vcalib/drivers/can/can_tools.h"
#include "vcalib/drivers/can/dbc.h"

namespace vcalib::cli {

void addCanDecodeCommand(CLI::App& app) {
  struct Args {
    std::string dbc;
    std::string log;
    std::vector<std::string> signals;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "can-decode", "Decode signals of a candump -l log as CSV t,signal,value (t in seconds)");
  sub->add_option("--dbc", args->dbc, "DBC file")->required();
  sub->add_option("--log", args->log, "candump -l log file")->required();
  sub->add_option("--signals", args->signals, "MESSAGE.SIGNAL[,MESSAGE.SIGNAL...]")
      ->required()
      ->delimiter(',');
  sub->callback([args] {
    Dbc dbc;
    std::vector<DbcDiagnostic> diags;
    if (!loadDbcFile(args->dbc, &dbc, &diags)) {
      for (const auto& d : diags)
        if (d.severity == DbcSeverity::kError)
          std::fprintf(stderr, "vcalib can-decode: %s\n", d.toString().c_str());
      throw CLI::RuntimeError(1);
    }
    CanDecodeStats stats;
    std::string why;
    bool ok = decodeCandumpToCsv(dbc, args->log, args->signals, std::cout, &stats, &why);
    std::cout.flush();
    for (const auto& w : stats.warnings)
      std::fprintf(stderr, "vcalib can-decode: warning: %s\n", w.c_str());
    if (!ok) {
      std::fprintf(stderr, "vcalib can-decode: %s\n", why.c_str());
      throw CLI::RuntimeError(1);
    }
    std::fprintf(stderr, "vcalib can-decode: %llu frames, %llu rows, %llu decode errors\n",
                 static_cast<unsigned long long>(stats.frames),
                 static_cast<unsigned long long>(stats.rows),
                 static_cast<unsigned long long>(stats.decode_errors));
  });
}

}  // namespace vcalib::cli
