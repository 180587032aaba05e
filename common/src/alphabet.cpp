#include "ama/common/alphabet.hpp"

#include <algorithm>
#include <bit>
#include <functional>

#include "ama/common/huge_pages.hpp"

namespace ama {
namespace {
constexpr std::uint64_t kIdMask = 0xffffffffu;
std::uint64_t tag_of(std::size_t h) { return static_cast<std::uint64_t>(h) & ~kIdMask; }
}  // namespace

std::size_t Alphabet::hash(std::string_view s) { return std::hash<std::string_view>{}(s); }

std::size_t Alphabet::slot_of(std::string_view name, std::size_t h) const {
  const std::size_t mask = slots_.size() - 1;
  const std::uint64_t tag = tag_of(h);
  for (std::size_t i = h & mask;; i = (i + 1) & mask) {
    const std::uint64_t v = slots_[i];
    if (v == 0 || ((v & ~kIdMask) == tag && names_[(v & kIdMask) - 1] == name)) return i;
  }
}

void Alphabet::rehash(std::size_t slots) {
  std::vector<std::uint64_t> fresh;
  reserve_huge(fresh, slots);
  fresh.resize(slots, 0);
  slots_ = std::move(fresh);
  const std::size_t mask = slots - 1;
  for (std::size_t id = 0; id < names_.size(); ++id) {
    const std::size_t h = hash(names_[id]);
    std::size_t i = h & mask;
    while (slots_[i] != 0) i = (i + 1) & mask;
    slots_[i] = tag_of(h) | (id + 1);
  }
}

void Alphabet::reserve(std::size_t n) {
  reserve_huge(names_, n);
  std::size_t slots = 16;
  while (slots < 2 * n) slots *= 2;
  if (slots > slots_.size()) rehash(slots);
}

std::optional<Alphabet> Alphabet::from_names(std::vector<std::string> names, std::size_t& duplicate) {
  Alphabet a;
  const std::size_t n = names.size();
  std::size_t slots = 16;
  while (slots < 2 * n) slots *= 2;
  const std::size_t mask = slots - 1;
  // The table in regions of 1024 slots: the names' hashes are put in region order first, so that
  // filling the table visits it in order instead of at random.
  const int slot_bits = std::countr_zero(slots);
  const int region_bits = std::max(0, slot_bits - 10);
  const int shift = slot_bits - region_bits;
  std::vector<std::uint32_t> start((std::size_t{1} << region_bits) + 1, 0);
  std::vector<std::uint64_t> by_hash;
  std::vector<std::uint32_t> by_id;
  {
    std::vector<std::uint64_t> hashes;
    reserve_huge(hashes, n);
    for (const auto& name : names) {
      hashes.push_back(hash(name));
      ++start[((hashes.back() & mask) >> shift) + 1];
    }
    for (std::size_t r = 1; r < start.size(); ++r) start[r] += start[r - 1];
    reserve_huge(by_hash, n);
    by_hash.resize(n);
    reserve_huge(by_id, n);
    by_id.resize(n);
    for (std::size_t id = 0; id < n; ++id) {
      const std::uint32_t at = start[(hashes[id] & mask) >> shift]++;
      by_hash[at] = hashes[id];
      by_id[at] = static_cast<std::uint32_t>(id);
    }
  }
  a.names_ = std::move(names);
  reserve_huge(a.slots_, slots);
  a.slots_.resize(slots, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t h = by_hash[k];
    const std::uint32_t id = by_id[k];
    const std::uint64_t tag = tag_of(h);
    std::size_t i = h & mask;
    for (; a.slots_[i] != 0; i = (i + 1) & mask) {
      const std::uint64_t v = a.slots_[i];
      // Equal names hash alike and land in one region in listing order: `id` is the later one.
      if ((v & ~kIdMask) == tag && a.names_[(v & kIdMask) - 1] == a.names_[id]) {
        duplicate = id;
        return std::nullopt;
      }
    }
    a.slots_[i] = tag | (std::uint64_t{id} + 1);
  }
  return a;
}

LabelId Alphabet::intern(std::string_view name) {
  if (2 * (names_.size() + 1) > slots_.size()) rehash(slots_.empty() ? 16 : 2 * slots_.size());
  const std::size_t h = hash(name);
  const std::size_t i = slot_of(name, h);
  if (slots_[i] != 0) return static_cast<LabelId>((slots_[i] & kIdMask) - 1);
  const auto id = static_cast<LabelId>(names_.size());
  names_.emplace_back(name);
  slots_[i] = tag_of(h) | (std::uint64_t{id} + 1);
  return id;
}

std::optional<LabelId> Alphabet::find(std::string_view name) const {
  if (slots_.empty()) return std::nullopt;
  const std::uint64_t v = slots_[slot_of(name, hash(name))];
  if (v == 0) return std::nullopt;
  return static_cast<LabelId>((v & kIdMask) - 1);
}

}  // namespace ama
