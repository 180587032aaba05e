// ama-ground command KIND --vehicle ID: an operator command (start, abort, hold, land, rtl, resume),
// signed and numbered like a package, and the vehicle's answer.
// It runs in the station plugin; its help is in station_commands.cpp.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/station/station.hpp"
#include "refused.hpp"
#include "station_actions.hpp"
#include "station_cli.hpp"
#include "station_plugin.hpp"

namespace ama::cli {

int command(const std::vector<std::string>& argv, std::ostream& report, std::ostream& /*notes*/) {
  ama::cli::Args args(argv, ama::with_station_options({"--vehicle", "--timeout", "--domain", "--argument"}),
                      {"--unsigned"});
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one command KIND");
  const auto kind = ama::operator_command_from_string(args.positionals()[0]);
  if (!kind)
    throw ama::cli::UsageError("unknown command '" + args.positionals()[0] +
                               "' (start, abort, hold, land, rtl or resume)");
  const std::string vehicle = args.required("--vehicle");
  const double timeout_s = args.number_or("--timeout", 10.0);
  if (timeout_s <= 0) throw ama::cli::UsageError("--timeout must be positive");
  auto station = ama::cli_station(args, true);
  const auto out = station.command(*kind, vehicle, std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)),
                                   args.value_or("--argument", ""));
  if (out.result != ama::station::UploadResult::accepted) return ama::refused_exit(out, vehicle, report);
  report << "accepted " << args.positionals()[0] << " by " << vehicle << (out.reason.empty() ? "" : ": " + out.reason)
         << "\n";
  return 0;
}

}  // namespace ama::cli

namespace {

int run_command(const std::vector<std::string>& argv) { return ama::cli::command(argv, std::cout, std::cerr); }

const ama::cli::station_plugin::Registration reg{"command", run_command};

}  // namespace
