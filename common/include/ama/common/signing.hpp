#pragma once
/// Ed25519 keys of ground stations (OpenSSL libcrypto; see docs/security.md): the private key a
/// station signs packages and commands with, the public keys a vehicle trusts, and key ids.
/// Keys are PEM files (PKCS#8 private, SubjectPublicKeyInfo public) as `openssl genpkey -algorithm
/// ed25519` and `openssl pkey -pubout` write them.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ama/common/result.hpp"

struct evp_pkey_st;

namespace ama::signing {

inline constexpr std::size_t kSignatureSize = 64;  ///< [bytes] of an Ed25519 signature

/// A key id: "ed25519:" + the first 16 hex digits of SHA-256 over the raw 32-byte public key.
[[nodiscard]] std::string key_id_of(const std::vector<std::uint8_t>& raw_public_key);

class PublicKey {
 public:
  [[nodiscard]] static Result<PublicKey> from_pem(std::string_view pem);
  [[nodiscard]] static Result<PublicKey> load(const std::filesystem::path& file);
  /// True when `signature` is this key's Ed25519 signature of `message`.
  [[nodiscard]] bool verify(std::string_view message, const std::uint8_t* signature, std::size_t size) const;
  [[nodiscard]] const std::string& key_id() const { return key_id_; }
  [[nodiscard]] std::string pem() const;

 private:
  friend class PrivateKey;
  std::shared_ptr<evp_pkey_st> key_;
  std::string key_id_;
};

class PrivateKey {
 public:
  /// A fresh key from the system's random source.
  [[nodiscard]] static Result<PrivateKey> generate();
  [[nodiscard]] static Result<PrivateKey> load(const std::filesystem::path& file);
  [[nodiscard]] std::vector<std::uint8_t> sign(std::string_view message) const;
  [[nodiscard]] const std::string& key_id() const { return key_id_; }
  [[nodiscard]] const PublicKey& public_key() const { return public_; }
  /// Writes the private key (mode 0600) to `file` and the public key to `file` + ".pub".
  [[nodiscard]] Result<bool> save(const std::filesystem::path& file) const;

 private:
  static Result<PrivateKey> from_evp(evp_pkey_st* key);
  std::shared_ptr<evp_pkey_st> key_;
  std::string key_id_;
  PublicKey public_;
};

/// The ground keys a vehicle trusts: every *.pem public key in one directory, by key id.
class TrustedKeys {
 public:
  /// Reads `dir` (missing: no keys). A file that is not an Ed25519 public key is an error.
  [[nodiscard]] static Result<TrustedKeys> load_dir(const std::filesystem::path& dir);
  /// Copies the public key in `file` into `dir` (named after its key id); returns the key id.
  [[nodiscard]] static Result<std::string> install(const std::filesystem::path& file, const std::filesystem::path& dir);
  [[nodiscard]] const PublicKey* find(const std::string& key_id) const;
  [[nodiscard]] std::size_t size() const { return keys_.size(); }
  [[nodiscard]] std::vector<std::string> ids() const;

 private:
  std::map<std::string, PublicKey> keys_;
};

}  // namespace ama::signing
