// Test tool: sends an operator command (START, ABORT, HOLD, RTL, LAND, RESUME) to a vehicle through
// the ground station's DDS side (Station::command) and prints the vehicle's acknowledgement.
// usage: ama_test_command KIND --vehicle ID [--domain N] [--timeout S]
// Exit 0 accepted, 3 rejected, 4 no answer, 2 usage.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/station/station.hpp"

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> argv_list(argv + 1, argv + argc);
    for (const auto& a : argv_list)
      if (a == "--help" || a == "-h") {
        std::cout << "usage: ama_test_command START|ABORT|HOLD|RTL|LAND|RESUME --vehicle ID [--domain N] [--timeout S]\n";
        return 0;
      }
    ama::cli::Args args(argv_list, {"--vehicle", "--domain", "--timeout"}, {});
    if (args.positionals().size() != 1) throw ama::cli::UsageError("expected the command kind");
    std::string kind_name = args.positionals()[0];
    for (auto& ch : kind_name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const auto kind = ama::station::command_kind_from_string(kind_name);
    if (!kind) throw ama::cli::UsageError("unknown command " + args.positionals()[0]);
    const std::string vehicle = args.required("--vehicle");
    const char* env_domain = std::getenv("AMA_DDS_DOMAIN");
    const auto domain = static_cast<std::uint32_t>(args.number_or("--domain", env_domain ? std::atof(env_domain) : 0));
    const auto timeout = std::chrono::milliseconds(static_cast<long>(args.number_or("--timeout", 30) * 1000));
    ama::station::Station station(domain);
    const auto out = station.command(*kind, vehicle, timeout);
    switch (out.result) {
      case ama::station::UploadResult::accepted:
      {
        // A CommandAck carries what the vehicle did in its reason field, accepted or not.
        const std::string& what = out.detail.empty() ? out.reason : out.detail;
        std::cout << "accepted by " << vehicle << (what.empty() ? "" : ": " + what) << "\n";
      }
        return 0;
      case ama::station::UploadResult::rejected:
        std::cout << "rejected by " << vehicle << ": " << out.reason << "\n";
        return 3;
      default:
        std::cout << "no answer from " << vehicle << ": " << out.reason << "\n";
        return 4;
    }
  } catch (const ama::cli::UsageError& e) {
    std::cerr << "ama_test_command: " << e.what() << "\n";
    return 2;
  }
}
