// ama-ground command KIND --vehicle ID: an operator command (start, abort, hold, land, rtl, resume),
// signed and numbered like a package, and the vehicle's answer.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/station/station.hpp"
#include "refused.hpp"
#include "station_cli.hpp"

namespace {

int run_command(const std::vector<std::string>& argv) {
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
  if (out.result != ama::station::UploadResult::accepted) return ama::refused_exit(out, vehicle);
  std::cout << "accepted " << args.positionals()[0] << " by " << vehicle << (out.reason.empty() ? "" : ": " + out.reason)
            << "\n";
  return 0;
}

const ama::cli::Registration reg{ama::cli::Command{
    "command", "send an operator command (start, abort, hold, land, rtl, resume) to a vehicle",
    "command KIND --vehicle ID [--argument A] [--timeout S] [--domain N] [--signing-key KEY.pem | --unsigned]\n"
    "  Sends START, ABORT, HOLD, LAND, RTL or RESUME to vehicle ID and waits up to S seconds (default 10)\n"
    "  for its answer.\n" +
        std::string(ama::kSigningUsage) +
        "  --unsigned sends it without a signature (to test that vehicles refuse it).\n"
        "  Exit 0 accepted, 3 rejected (reason printed), 4 no answer, 1 no signing key, 2 usage.",
    run_command}};

}  // namespace
