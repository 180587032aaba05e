// ama-ground keygen KEY.pem: a fresh Ed25519 package signing key for a ground station.
// It runs in the station plugin; its help is in station_commands.cpp.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/common/signing.hpp"
#include "station_plugin.hpp"

namespace {

int run_keygen(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv, {}, {"--force"});
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one KEY file");
  const std::filesystem::path file = args.positionals()[0];
  std::error_code ec;
  if (std::filesystem::exists(file, ec) && !args.flag("--force")) {
    std::cerr << "ama-ground keygen: " << file.string() << " exists (--force replaces it)\n";
    return 1;
  }
  auto key = ama::signing::PrivateKey::generate();
  if (!key) {
    std::cerr << "ama-ground keygen: " << key.reason() << "\n";
    return 1;
  }
  if (auto w = key.value().save(file); !w) {
    std::cerr << "ama-ground keygen: " << w.reason() << "\n";
    return 1;
  }
  std::cerr << "private key " << file.string() << " (keep it on the ground station), public key " << file.string()
            << ".pub (give it to vehicles: ama-onboard --trust-key)\n";
  std::cout << key.value().key_id() << "\n";
  return 0;
}

const ama::cli::station_plugin::Registration reg{"keygen", run_keygen};

}  // namespace
