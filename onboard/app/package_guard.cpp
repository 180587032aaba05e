#include "package_guard.hpp"

#include <algorithm>
#include <stdexcept>

#include "ama/common/controller_file.hpp"

namespace ama::onboard {

PackageGuard::PackageGuard(std::filesystem::path state_dir, RateLimit limit)
    : state_dir_(std::move(state_dir)), limit_(limit) {
  auto keys = signing::TrustedKeys::load_dir(keys_dir(state_dir_));
  if (!keys) throw std::runtime_error(keys.reason());
  keys_ = std::move(keys).value();
  const auto file = state_dir_ / "sequence";
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) {
    auto text = read_file(file);
    if (!text) throw std::runtime_error(text.reason());
    try {
      std::size_t used = 0;
      last_ = std::stoull(text.value(), &used);
      if (text.value().find_first_not_of(" \n", used) != std::string::npos)
        throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw std::runtime_error(
          file.string() +
          ": not a sequence number; refusing to start (a lost counter would let old packages be replayed)");
    }
  }
}

bool PackageGuard::within_rate(const std::string& publisher, double now) {
  auto [it, fresh] = buckets_.try_emplace(publisher, Bucket{limit_.burst, now});
  Bucket& b = it->second;
  if (!fresh) b.tokens = std::min(limit_.burst, b.tokens + (now - b.time) * limit_.per_second);
  b.time = now;
  if (b.tokens < 1.0) return false;
  b.tokens -= 1.0;
  // Forget idle participants now and then so that the table stays small.
  if (buckets_.size() > 1024) std::erase_if(buckets_, [&](const auto& kv) { return now - kv.second.time > 60.0; });
  return true;
}

Result<bool> PackageGuard::consume(std::uint64_t seq) {
  if (seq <= last_)
    return Failure{"replayed or stale: sequence number " + std::to_string(seq) + " is not above " +
                   std::to_string(last_) + ", the last one accepted"};
  if (auto w = write_file_atomic(state_dir_ / "sequence", std::to_string(seq) + "\n"); !w)
    return Failure{"cannot store the sequence number: " + w.reason()};
  last_ = seq;
  return true;
}

}  // namespace ama::onboard
