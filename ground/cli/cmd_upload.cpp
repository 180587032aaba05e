// ama-ground upload FILE --vehicle ID [--timeout S] [--domain N]
// It runs in the station plugin; its help is in station_commands.cpp.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/station/station.hpp"
#include "domain.hpp"
#include "refused.hpp"
#include "station_cli.hpp"
#include "station_plugin.hpp"

namespace {

int run_upload(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv, ama::with_station_options({"--vehicle", "--timeout", "--domain"}),
                      {"--unchecked", "--unsigned"});
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one controller FILE");
  const std::string file = args.positionals()[0];
  const std::string vehicle = args.required("--vehicle");
  const double timeout_s = args.number_or("--timeout", 10.0);
  if (timeout_s <= 0) throw ama::cli::UsageError("--timeout must be positive");
  auto text = ama::read_file(file);
  if (!text) {
    std::cerr << "ama-ground upload: " << text.reason() << "\n";
    return 1;
  }
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  ama::station::UploadOutcome outcome;
  std::string id, hash;
  if (args.flag("--unchecked")) {
    auto raw = ama::wire::raw_body_from_json(text.value());
    if (!raw) {
      std::cerr << file << ": error: " << raw.reason() << "\n";
      return 1;
    }
    id = raw.value().id;
    hash = raw.value().hash;
    std::cerr << "uploading " << id << " unchecked to vehicle " << vehicle << "\n";
    auto station = ama::cli_station(args, true);
    outcome = station.upload_unchecked(std::move(raw).value(), vehicle, timeout);
  } else {
    auto controller = ama::controller_from_document(text.value());
    if (!controller) {
      std::cerr << file << ": error: " << controller.reason() << " (--unchecked sends it anyway)\n";
      return 1;
    }
    const auto& c = controller.value();
    id = c.id().value;
    hash = c.hash();
    std::cerr << "uploading " << id << " (" << c.lts().num_states() << " states, " << c.lts().num_transitions()
              << " transitions) to vehicle " << vehicle << "\n";
    auto station = ama::cli_station(args, true);
    outcome = station.upload(c, vehicle, timeout);
  }
  if (outcome.result != ama::station::UploadResult::accepted) return ama::refused_exit(outcome, vehicle);
  std::cout << "accepted " << id << " " << hash << " by " << vehicle << "\n";
  return 0;
}

const ama::cli::station_plugin::Registration reg{"upload", run_upload};

}  // namespace
