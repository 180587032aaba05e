#include "ama/common/signing.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>

#include <stdexcept>
#include <system_error>

#include "ama/common/controller_file.hpp"
#include "ama/common/sha256.hpp"

namespace ama::signing {
namespace {

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  ERR_clear_error();
  return buf;
}

std::shared_ptr<evp_pkey_st> own(EVP_PKEY* k) { return {k, EVP_PKEY_free}; }

struct Bio {
  BIO* b;
  explicit Bio(BIO* x) : b(x) {}
  ~Bio() { BIO_free(b); }
  Bio(const Bio&) = delete;
  Bio& operator=(const Bio&) = delete;
  [[nodiscard]] std::string text() const {
    char* data = nullptr;
    const long n = BIO_get_mem_data(b, &data);
    return std::string(data, static_cast<std::size_t>(n));
  }
};

Result<std::vector<std::uint8_t>> raw_public(EVP_PKEY* k) {
  if (EVP_PKEY_get_base_id(k) != EVP_PKEY_ED25519) return Failure{"not an Ed25519 key"};
  std::vector<std::uint8_t> raw(32);
  std::size_t n = raw.size();
  if (EVP_PKEY_get_raw_public_key(k, raw.data(), &n) != 1 || n != 32) return Failure{openssl_error()};
  return raw;
}

}  // namespace

std::string key_id_of(const std::vector<std::uint8_t>& raw_public_key) {
  const std::string bytes(raw_public_key.begin(), raw_public_key.end());
  return "ed25519:" + sha256_hex(bytes).substr(0, 16);
}

Result<PublicKey> PublicKey::from_pem(std::string_view pem) {
  Bio bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  EVP_PKEY* k = PEM_read_bio_PUBKEY(bio.b, nullptr, nullptr, nullptr);
  if (k == nullptr) return Failure{"not a PEM public key: " + openssl_error()};
  PublicKey p;
  p.key_ = own(k);
  auto raw = raw_public(k);
  if (!raw) return Failure{raw.reason()};
  p.key_id_ = key_id_of(raw.value());
  return p;
}

Result<PublicKey> PublicKey::load(const std::filesystem::path& file) {
  auto text = read_file(file);
  if (!text) return Failure{text.reason()};
  auto k = from_pem(text.value());
  if (!k) return Failure{file.string() + ": " + k.reason()};
  return k;
}

bool PublicKey::verify(std::string_view message, const std::uint8_t* signature, std::size_t size) const {
  if (!key_ || signature == nullptr || size != kSignatureSize) return false;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  if (ctx == nullptr) return false;
  bool ok = EVP_DigestVerifyInit(ctx, nullptr, nullptr, nullptr, key_.get()) == 1 &&
            EVP_DigestVerify(ctx, signature, size, reinterpret_cast<const unsigned char*>(message.data()),
                             message.size()) == 1;
  EVP_MD_CTX_free(ctx);
  ERR_clear_error();
  return ok;
}

std::string PublicKey::pem() const {
  Bio bio(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PUBKEY(bio.b, key_.get()) != 1)
    throw std::runtime_error("cannot write a public key: " + openssl_error());
  return bio.text();
}

Result<PrivateKey> PrivateKey::from_evp(EVP_PKEY* k) {
  PrivateKey p;
  p.key_ = own(k);
  auto raw = raw_public(k);
  if (!raw) return Failure{raw.reason()};
  p.key_id_ = key_id_of(raw.value());
  Bio bio(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PUBKEY(bio.b, k) != 1) return Failure{openssl_error()};
  auto pub = PublicKey::from_pem(bio.text());
  if (!pub) return Failure{pub.reason()};
  p.public_ = std::move(pub).value();
  return p;
}

Result<PrivateKey> PrivateKey::generate() {
  EVP_PKEY* k = EVP_PKEY_Q_keygen(nullptr, nullptr, "ED25519");
  if (k == nullptr) return Failure{"cannot generate an Ed25519 key: " + openssl_error()};
  return from_evp(k);
}

Result<PrivateKey> PrivateKey::load(const std::filesystem::path& file) {
  auto text = read_file(file);
  if (!text) return Failure{text.reason()};
  Bio bio(BIO_new_mem_buf(text.value().data(), static_cast<int>(text.value().size())));
  EVP_PKEY* k = PEM_read_bio_PrivateKey(bio.b, nullptr, nullptr, nullptr);
  if (k == nullptr) return Failure{file.string() + ": not a PEM private key: " + openssl_error()};
  auto p = from_evp(k);
  if (!p) return Failure{file.string() + ": " + p.reason()};
  return p;
}

std::vector<std::uint8_t> PrivateKey::sign(std::string_view message) const {
  std::vector<std::uint8_t> sig(kSignatureSize);
  std::size_t n = sig.size();
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  const bool ok =
      ctx != nullptr && EVP_DigestSignInit(ctx, nullptr, nullptr, nullptr, key_.get()) == 1 &&
      EVP_DigestSign(ctx, sig.data(), &n, reinterpret_cast<const unsigned char*>(message.data()), message.size()) == 1;
  EVP_MD_CTX_free(ctx);
  if (!ok || n != kSignatureSize) throw std::runtime_error("Ed25519 signing failed: " + openssl_error());
  return sig;
}

Result<bool> PrivateKey::save(const std::filesystem::path& file) const {
  Bio bio(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PrivateKey(bio.b, key_.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1)
    return Failure{openssl_error()};
  if (auto w = write_file_atomic(file, bio.text()); !w) return w;
  std::error_code ec;
  std::filesystem::permissions(file, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::replace, ec);
  if (ec) return Failure{"cannot restrict " + file.string() + ": " + ec.message()};
  return write_file_atomic(file.string() + ".pub", public_.pem());
}

Result<TrustedKeys> TrustedKeys::load_dir(const std::filesystem::path& dir) {
  TrustedKeys t;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return t;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".pem") continue;
    auto k = PublicKey::load(entry.path());
    if (!k) return Failure{"trusted key " + k.reason()};
    t.keys_.emplace(k.value().key_id(), std::move(k).value());
  }
  if (ec) return Failure{"cannot read " + dir.string() + ": " + ec.message()};
  return t;
}

Result<std::string> TrustedKeys::install(const std::filesystem::path& file, const std::filesystem::path& dir) {
  auto k = PublicKey::load(file);
  if (!k) return Failure{k.reason()};
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Failure{"cannot create " + dir.string() + ": " + ec.message()};
  std::string name = k.value().key_id();
  for (char& c : name)
    if (c == ':') c = '_';
  if (auto w = write_file_atomic(dir / (name + ".pem"), k.value().pem()); !w) return Failure{w.reason()};
  return k.value().key_id();
}

const PublicKey* TrustedKeys::find(const std::string& key_id) const {
  const auto it = keys_.find(key_id);
  return it == keys_.end() ? nullptr : &it->second;
}

std::vector<std::string> TrustedKeys::ids() const {
  std::vector<std::string> out;
  for (const auto& [id, k] : keys_) out.push_back(id);
  return out;
}

}  // namespace ama::signing
