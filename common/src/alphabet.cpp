#include "ama/common/alphabet.hpp"

#include <functional>

namespace ama {

std::size_t Alphabet::hash(std::string_view s) { return std::hash<std::string_view>{}(s); }

std::size_t Alphabet::slot_of(std::string_view name, std::size_t h) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = h & mask;; i = (i + 1) & mask) {
    const std::uint32_t v = slots_[i];
    if (v == 0 || names_[v - 1] == name) return i;
  }
}

void Alphabet::rehash(std::size_t slots) {
  slots_.assign(slots, 0);
  const std::size_t mask = slots - 1;
  for (std::size_t id = 0; id < names_.size(); ++id) {
    std::size_t i = hash(names_[id]) & mask;
    while (slots_[i] != 0) i = (i + 1) & mask;
    slots_[i] = static_cast<std::uint32_t>(id + 1);
  }
}

void Alphabet::reserve(std::size_t n) {
  names_.reserve(n);
  std::size_t slots = 16;
  while (slots < 2 * n) slots *= 2;
  if (slots > slots_.size()) rehash(slots);
}

LabelId Alphabet::intern(std::string_view name) {
  if (2 * (names_.size() + 1) > slots_.size()) rehash(slots_.empty() ? 16 : 2 * slots_.size());
  const std::size_t i = slot_of(name, hash(name));
  if (slots_[i] != 0) return slots_[i] - 1;
  const auto id = static_cast<LabelId>(names_.size());
  names_.emplace_back(name);
  slots_[i] = id + 1;
  return id;
}

std::optional<LabelId> Alphabet::find(std::string_view name) const {
  if (slots_.empty()) return std::nullopt;
  const std::uint32_t v = slots_[slot_of(name, hash(name))];
  if (v == 0) return std::nullopt;
  return v - 1;
}

}  // namespace ama
