#pragma once
// What the game constructions share (game.cpp, on_the_fly.cpp): the index of fixed-width state
// tuples and the consistency check of a specification.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/lts.hpp"
#include "ama/synthesis/game_spec.hpp"
#include "ama/synthesis/synthesise.hpp"
#include "huge_pages.hpp"

namespace ama::synthesis::detail {

/// Open-addressing hash set of fixed-width tuples stored in an arena; values are state ids.
/// Each slot holds the id and 32 bits of the hash (which also place it: growing never reads the
/// tuples again), so most failed probes never touch the arena (a container of words with data()).
template <class Arena>
class BasicTupleIndex {
 public:
  BasicTupleIndex(const Arena& arena, std::size_t width) : arena_(arena), width_(width) { slots_.assign(1024, kEmpty); }

  /// Looks `key` (width_ words, not inside the arena) up; when absent, records it under `next_id`
  /// and the caller must append it to the arena as tuple `next_id`.
  std::pair<StateId, bool> insert(const std::uint32_t* key, StateId next_id) {
    if ((count_ + 1) * 2 > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    const auto tag = static_cast<std::uint32_t>(hash(key) >> 32);
    std::size_t i = home(tag);
    while (true) {
      const std::uint64_t v = slots_[i];
      if (v == kEmpty) {
        slots_[i] = (static_cast<std::uint64_t>(tag) << 32) | next_id;
        ++count_;
        return {next_id, true};
      }
      if (static_cast<std::uint32_t>(v >> 32) == tag) {
        const auto id = static_cast<StateId>(v);
        const std::uint32_t* t = arena_.data() + static_cast<std::size_t>(id) * width_;
        bool same = true;
        for (std::size_t k = 0; k < width_ && same; ++k) same = t[k] == key[k];
        if (same) return {id, false};
      }
      i = (i + 1) & mask;
    }
  }

  /// The id recorded for `key`, or kNotFound.
  static constexpr StateId kNotFound = 0xFFFFFFFFU;
  [[nodiscard]] StateId find(const std::uint32_t* key) const {
    const std::size_t mask = slots_.size() - 1;
    const auto tag = static_cast<std::uint32_t>(hash(key) >> 32);
    for (std::size_t i = home(tag);; i = (i + 1) & mask) {
      const std::uint64_t v = slots_[i];
      if (v == kEmpty) return kNotFound;
      if (static_cast<std::uint32_t>(v >> 32) != tag) continue;
      const auto id = static_cast<StateId>(v);
      const std::uint32_t* t = arena_.data() + static_cast<std::size_t>(id) * width_;
      if (std::equal(t, t + width_, key)) return id;
    }
  }

  /// Starts loading the slot `key` hashes to (call before insert, for several keys at once).
  void prefetch(const std::uint32_t* key) const {
    __builtin_prefetch(slots_.data() + home(static_cast<std::uint32_t>(hash(key) >> 32)));
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  [[nodiscard]] std::uint64_t hash(const std::uint32_t* key) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (std::size_t k = 0; k < width_; ++k) {
      h ^= key[k];
      h *= 0xBF58476D1CE4E5B9ULL;
      h ^= h >> 29;
    }
    h *= 0x94D049BB133111EBULL;
    return h ^ (h >> 32);
  }
  void grow() {
    std::vector<std::uint64_t> old = std::move(slots_);
    slots_ = {};
    detail::assign_huge(slots_, old.size() * 2, kEmpty);
    const std::size_t mask = slots_.size() - 1;
    for (std::uint64_t v : old) {  // the slot's tag gives its place: no tuple is read again
      if (v == kEmpty) continue;
      std::size_t i = home(static_cast<std::uint32_t>(v >> 32));
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = v;
    }
  }
  /// The first slot a tag probes: the tag scaled to the table.
  [[nodiscard]] std::size_t home(std::uint32_t tag) const {
    const std::size_t size = slots_.size();
    if (size <= (std::size_t{1} << 32)) return static_cast<std::size_t>((std::uint64_t{tag} * size) >> 32);
    return std::size_t{tag} * (size >> 32);  // past 2^32 slots (2^31 states), spaced out
  }
  const Arena& arena_;
  std::size_t width_;
  std::vector<std::uint64_t> slots_;
  std::size_t count_ = 0;
};
using TupleIndex = BasicTupleIndex<std::vector<std::uint32_t>>;

/// Each label's effect on the fluent valuation, 32 fluents per word: a state's word w becomes
/// (w & ~clear) | set after the label.
struct FluentEffects {
  std::size_t words = 0;                  ///< words per valuation
  std::vector<std::uint32_t> set, clear;  ///< by label * words + word
  std::vector<char> touches;              ///< by label: whether it changes some fluent
  explicit FluentEffects(const GameSpec& spec)
      : words((spec.fluents.size() + 31) / 32),
        set(spec.alphabet.size() * words, 0),
        clear(spec.alphabet.size() * words, 0),
        touches(spec.alphabet.size(), 0) {
    for (std::size_t i = 0; i < spec.fluents.size(); ++i) {
      const auto bit = std::uint32_t{1} << (i % 32);
      for (auto l : spec.fluents[i].initiating) {
        set[l * words + i / 32] |= bit;
        touches[l] = 1;
      }
      for (auto l : spec.fluents[i].terminating) {
        clear[l * words + i / 32] |= bit;
        touches[l] = 1;
      }
    }
  }
};

/// Predecessor lists (counting sort) of the CSR successor arrays of `n` states.
void build_predecessors(std::size_t n, const std::vector<std::uint32_t>& offsets, const std::vector<Edge>& edges,
                        std::vector<std::uint32_t>& pred_offsets, std::vector<StateId>& pred);

/// Extracts the controller of a realizable `game` into `out` (and verifies it when `check`);
/// the reason when extraction fails.
[[nodiscard]] std::optional<std::string> add_controller(SynthesisOutcome& out, const Game& game,
                                                        const Gr1Solution& solution, const GameSpec& spec,
                                                        const std::vector<LabelId>& plant_alphabet, bool check);

/// The controller's actions: the labels of `plant_alphabet` in id order with their controllable
/// flags, and each game label's index among them (kNotAnAction where it is none).
inline constexpr LabelId kNotAnAction = 0xFFFFFFFFU;
struct ControllerActions {
  Alphabet actions;
  std::vector<bool> flags;
  std::vector<LabelId> to_local;
};
[[nodiscard]] Result<ControllerActions> controller_actions(const Game& game,
                                                           const std::vector<LabelId>& plant_alphabet);

/// Why `spec` is inconsistent (label or fluent ids out of range, a fluent both initiated and
/// terminated by one label), or nothing.
[[nodiscard]] std::optional<std::string> check_spec(const GameSpec& spec);

}  // namespace ama::synthesis::detail
