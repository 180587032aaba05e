// ama-ground keygen KEY.pem: a fresh Ed25519 package signing key for a ground station.
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/common/signing.hpp"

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

const ama::cli::Registration reg{ama::cli::Command{
    "keygen", "make an Ed25519 key pair for signing packages and commands",
    "keygen KEY.pem [--force]\n"
    "  Writes a fresh Ed25519 private key to KEY.pem (mode 0600) and its public key to KEY.pem.pub,\n"
    "  and prints the key id (ed25519:<16 hex>). deploy/security/make-pki.sh makes the same with openssl.",
    run_keygen}};

}  // namespace
