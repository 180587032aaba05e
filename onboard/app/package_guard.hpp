#pragma once
/// Admission of packages and operator commands on board, before anything in them is used:
///  - a rate limit per publishing DDS participant (token bucket), so that a flood from one
///    participant is dropped cheaply and cannot starve another;
///  - an Ed25519 signature by a ground key the vehicle trusts (STATE/trusted_keys/*.pem);
///  - a sequence number above every one accepted before (no replays, controllers included),
///    stored atomically in STATE/sequence before the package or command takes effect.
/// See docs/security.md.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "ama/common/result.hpp"
#include "ama/common/signing.hpp"
#include "ama/wire/signing.hpp"

namespace ama::onboard {

struct RateLimit {
  double burst = 32;      ///< messages a participant may send at once
  double per_second = 8;  ///< sustained messages per second and participant
};

class PackageGuard {
 public:
  /// Loads the trusted keys and the last accepted sequence number of `state_dir`; throws on an
  /// unreadable key or sequence file (a vehicle that cannot tell whom to trust must not start).
  explicit PackageGuard(std::filesystem::path state_dir, RateLimit limit = {});

  /// Whether participant `publisher` may send one more message at `now` [s]; false: drop it.
  [[nodiscard]] bool within_rate(const std::string& publisher, double now);

  /// Signature and freshness of `m` (sequence number `seq`). On success the sequence number is
  /// consumed (stored) whatever the vehicle then makes of the content; on failure, the reason.
  template <class M>
  [[nodiscard]] Result<bool> admit(const M& m, std::uint64_t seq) {
    if (const std::string problem = wire::signature_problem(m, keys_); !problem.empty()) return Failure{problem};
    return consume(seq);
  }
  /// Whether `m` is validly signed by a trusted key (for repeats of an already accepted command).
  template <class M>
  [[nodiscard]] bool authentic(const M& m) const {
    return wire::signature_problem(m, keys_).empty();
  }

  [[nodiscard]] std::uint64_t last_sequence() const { return last_; }
  [[nodiscard]] const signing::TrustedKeys& trusted() const { return keys_; }
  [[nodiscard]] static std::filesystem::path keys_dir(const std::filesystem::path& state_dir) {
    return state_dir / "trusted_keys";
  }

 private:
  Result<bool> consume(std::uint64_t seq);
  struct Bucket {
    double tokens = 0;
    double time = 0;
  };
  std::filesystem::path state_dir_;
  RateLimit limit_;
  signing::TrustedKeys keys_;
  std::uint64_t last_ = 0;
  std::map<std::string, Bucket> buckets_;
};

}  // namespace ama::onboard
