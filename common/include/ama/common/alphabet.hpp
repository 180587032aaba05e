#pragma once
/// Interned action labels.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ama {

using LabelId = std::uint32_t;

/// A set of action names, each interned once and referred to by a dense LabelId.
class Alphabet {
 public:
  Alphabet() = default;

  /// Returns the id of `name`, adding it when new.
  LabelId intern(std::string_view name);
  /// The id of `name`, or nothing when it was never interned.
  [[nodiscard]] std::optional<LabelId> find(std::string_view name) const;
  [[nodiscard]] const std::string& name(LabelId id) const { return names_.at(id); }
  [[nodiscard]] std::size_t size() const { return names_.size(); }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }

  friend bool operator==(const Alphabet& a, const Alphabet& b) { return a.names_ == b.names_; }

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };
  std::vector<std::string> names_;
  std::unordered_map<std::string, LabelId, Hash, std::equal_to<>> index_;
};

}  // namespace ama
