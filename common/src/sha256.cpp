#include "ama/common/sha256.hpp"

#include <openssl/evp.h>

#include <cstring>
#include <stdexcept>

namespace ama {
namespace {
EVP_MD_CTX* ctx_of(void* p) { return static_cast<EVP_MD_CTX*>(p); }
}  // namespace

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  if (ctx_ == nullptr || EVP_DigestInit_ex(ctx_of(ctx_), EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256: OpenSSL digest context unavailable");
}

Sha256::~Sha256() { EVP_MD_CTX_free(ctx_of(ctx_)); }

void Sha256::flush() {
  if (buf_len_ > 0) EVP_DigestUpdate(ctx_of(ctx_), buf_.data(), buf_len_);
  buf_len_ = 0;
}

void Sha256::update(const void* data, std::size_t size) {
  if (size == 0) return;
  if (buf_len_ + size <= buf_.size()) {
    std::memcpy(buf_.data() + buf_len_, data, size);
    buf_len_ += size;
    return;
  }
  flush();
  if (size >= buf_.size()) {
    EVP_DigestUpdate(ctx_of(ctx_), data, size);
    return;
  }
  std::memcpy(buf_.data(), data, size);
  buf_len_ = size;
}

std::array<std::uint8_t, 32> Sha256::digest() {
  flush();
  std::array<std::uint8_t, 32> out{};
  unsigned int n = 0;
  EVP_DigestFinal_ex(ctx_of(ctx_), out.data(), &n);
  return out;
}

std::string Sha256::hex_digest() {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto d = digest();
  std::string s;
  s.reserve(64);
  for (const auto b : d) {
    s.push_back(kHex[b >> 4]);
    s.push_back(kHex[b & 15]);
  }
  return s;
}

std::string sha256_hex(std::string_view data) {
  Sha256 s;
  s.update(data);
  return s.hex_digest();
}

}  // namespace ama
