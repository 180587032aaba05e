#pragma once
/// SHA-256 (FIPS 180-4), incremental: OpenSSL's implementation (which uses the CPU's SHA
/// instructions where there are some), fed in blocks of a few KiB so that many small updates
/// (a controller's hash is made of 4-byte fields) stay cheap.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace ama {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, std::size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  /// Finishes and returns the digest as 64 lowercase hex digits.
  [[nodiscard]] std::string hex_digest();
  /// Finishes and returns the 32 bytes of the digest.
  [[nodiscard]] std::array<std::uint8_t, 32> digest();

 private:
  void flush();
  void* ctx_ = nullptr;  ///< EVP_MD_CTX
  std::array<std::uint8_t, 8192> buf_{};
  std::size_t buf_len_ = 0;
};

[[nodiscard]] std::string sha256_hex(std::string_view data);

}  // namespace ama
