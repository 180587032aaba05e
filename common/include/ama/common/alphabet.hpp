#pragma once
/// Interned action labels.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ama {

using LabelId = std::uint32_t;

/// A set of action names, each interned once and referred to by a dense LabelId. The names are
/// indexed by an open-addressing table (linear probing, at most half full) whose slots hold the id
/// and 32 bits of the name's hash, so that a probe reads a name only when the hashes agree: a
/// controller of 10^6 actions keeps 32 MB of names and 16 MB of index, built in one pass.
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
  /// Makes room for `n` names without growing the index again.
  void reserve(std::size_t n);
  /// The alphabet of `names`, in their order, indexed in one pass that visits the index table in
  /// order (the names' hashes partitioned by table region first): several times faster than
  /// interning them one by one when there are millions. Nothing when a name is listed twice;
  /// `duplicate` is then the index of its second listing.
  [[nodiscard]] static std::optional<Alphabet> from_names(std::vector<std::string> names, std::size_t& duplicate);

  friend bool operator==(const Alphabet& a, const Alphabet& b) { return a.names_ == b.names_; }

 private:
  [[nodiscard]] static std::size_t hash(std::string_view s);
  /// The slot holding `name`, or the empty slot where it would go.
  [[nodiscard]] std::size_t slot_of(std::string_view name, std::size_t h) const;
  void rehash(std::size_t slots);

  std::vector<std::string> names_;
  /// 0: empty, else (hash >> 32) << 32 | (id + 1); size a power of two (or 0)
  std::vector<std::uint64_t> slots_;
};

}  // namespace ama
