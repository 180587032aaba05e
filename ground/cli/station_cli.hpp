#pragma once
// The station of a ground command that publishes packages or commands: its DDS domain and its
// signing key (--signing-key FILE, else $AMA_SIGNING_KEY). Vehicles obey only signed packages and
// commands; `--unsigned` sends without a signature (to test that vehicles refuse them).

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "ama/common/cli.hpp"
#include "ama/common/signing.hpp"
#include "ama/station/station.hpp"
#include "domain.hpp"

namespace ama {

/// The options every publishing command takes besides its own.
inline std::vector<std::string> with_station_options(std::vector<std::string> options) {
  options.push_back("--signing-key");
  return options;
}

/// Thrown when the signing key cannot be had; the command prints it and exits 1.
struct SigningKeyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline std::shared_ptr<const signing::PrivateKey> cli_signing_key(const cli::Args& args, bool unsigned_ok = false) {
  if (unsigned_ok && args.flag("--unsigned")) return nullptr;
  std::string file = args.value_or("--signing-key", "");
  if (file.empty())
    if (const char* env = std::getenv("AMA_SIGNING_KEY")) file = env;
  if (file.empty())
    throw SigningKeyError(
        "no signing key: give --signing-key KEY.pem or set AMA_SIGNING_KEY (make one with "
        "`ama-ground keygen KEY.pem` or deploy/security/make-pki.sh)");
  auto key = signing::PrivateKey::load(file);
  if (!key) throw SigningKeyError("signing key: " + key.reason());
  return std::make_shared<const signing::PrivateKey>(std::move(key).value());
}

inline station::Station cli_station(const cli::Args& args, bool unsigned_ok = false) {
  return station::Station(cli_domain(args), cli_signing_key(args, unsigned_ok));
}

}  // namespace ama
