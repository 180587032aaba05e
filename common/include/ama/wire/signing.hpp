#pragma once
/// What a ground station signs in each package and command, and the signature fields on the wire
/// (docs/security.md, "Signed packages"). The signing payload is a canonical byte string: a tag, the
/// message kind, the vehicle id, the schema version, the sequence number and every field that
/// decides what the vehicle does; controller content enters by its SHA-256 hash, which the vehicle
/// checks against the content before it uses it.

#include <cstdint>
#include <string>
#include <vector>

#include "ama.h"
#include "ama/common/signing.hpp"

namespace ama::wire {

[[nodiscard]] std::string signing_payload(const ama_wire_ControllerPackage& m);
[[nodiscard]] std::string signing_payload(const ama_wire_UpdatePackage& m);
[[nodiscard]] std::string signing_payload(const ama_wire_ModulePackage& m);
[[nodiscard]] std::string signing_payload(const ama_wire_Command& m);

/// Storage for the signer and signature fields of one outgoing message.
struct SignatureStorage {
  std::string signer;
  std::vector<std::uint8_t> signature;
};

/// Signs `m` with `key`: fills `storage` and points m.signer and m.signature at it.
template <class M>
void sign_message(M& m, const signing::PrivateKey& key, SignatureStorage& storage) {
  storage.signer = key.key_id();
  storage.signature = key.sign(signing_payload(m));
  m.signer = const_cast<char*>(storage.signer.c_str());
  m.signature = {static_cast<std::uint32_t>(storage.signature.size()),
                 static_cast<std::uint32_t>(storage.signature.size()), storage.signature.data(), false};
}

/// Why a received message's signature is not acceptable, or empty when it is: signed, by a key in
/// `trusted`, over this very content.
template <class M>
[[nodiscard]] std::string signature_problem(const M& m, const signing::TrustedKeys& trusted) {
  const std::string signer = m.signer ? m.signer : "";
  if (signer.empty() || m.signature._length == 0) return "unsigned (a ground station signs every package and command)";
  const signing::PublicKey* key = trusted.find(signer);
  if (key == nullptr) return "signed by " + signer + ", not a trusted ground key";
  if (m.signature._buffer == nullptr || !key->verify(signing_payload(m), m.signature._buffer, m.signature._length))
    return "bad signature (content altered, or not signed by " + signer + ")";
  return {};
}

}  // namespace ama::wire
