#pragma once
// Interchangeable parts of a composition (synthesis on the fly): plant parts that are copies of one
// another up to their own actions (Mouse(m), Cat(c), Airplane(p)), where swapping two of them, with
// their actions, maps every other part, every monitor, the fluents and the controllable actions
// onto themselves (each other part and monitor up to a renaming of its states). Symmetric states
// of the game then win or lose together, so the game is explored over one state per symmetry
// class found (its parts' states sorted): a reduction by up to n! for n interchangeable parts.

#include <cstdint>
#include <string>
#include <vector>

#include "ama/synthesis/game_spec.hpp"

namespace ama::synthesis::detail {

/// Classes of interchangeable plant parts and, for each adjacent pair of a class, the swap of
/// those two parts: a symmetry of the game. Components are numbered as in the on-the-fly tuple:
/// parts 0..P-1, then monitors P..P+M-1 (the fluents never change under a swap).
class Symmetry {
 public:
  /// The symmetries of `spec` found by swapping parts of the same shape (none found: empty()).
  static Symmetry of(const GameSpec& spec);

  [[nodiscard]] bool empty() const { return classes_.empty(); }
  /// The classes, each as its size and an action of its first and last part's own:
  /// "3 interchangeable parts (mouse[0].move[0] ... mouse[2].move[0])".
  [[nodiscard]] std::string describe() const { return description_; }

  /// Replaces `tuple` (parts, then monitors, then whatever follows) by a symmetric one: each
  /// class's parts in increasing order of their states, the other components renamed to match.
  /// With `from` (members() entries; the k-th member of class c is entry offset c + k): the
  /// member of the given tuple whose state each member now has.
  void canonicalise(std::uint32_t* tuple, std::uint32_t* from = nullptr) const;

  /// The members of all classes (the length of a permutation of them).
  [[nodiscard]] std::size_t members() const { return members_; }
  /// `label` seen from another frame, where member k of each class stands for member to[k]: a
  /// member's own action becomes the same action of the member it stands for; others stay.
  [[nodiscard]] LabelId rename(LabelId label, const std::vector<std::uint32_t>& to) const;

 private:
  struct Renaming {
    std::uint32_t component;
    std::vector<std::uint32_t> to;  ///< the component's new state, by its state
  };
  struct Swap {
    std::uint32_t a, b;             ///< the parts swapped
    std::vector<Renaming> renamed;  ///< the components whose states the swap renames
    std::vector<LabelId> sigma;     ///< the relabelling: a's own actions to b's and back
  };
  void apply(const Swap& s, std::uint32_t* tuple) const;
  /// Each member's own actions as images of the class's first member's (its roles); false when
  /// the swaps do not line them up.
  bool name_roles(const GameSpec& spec);

  std::vector<std::vector<std::uint32_t>> classes_;
  std::vector<std::vector<Swap>> swaps_;  ///< by class, swap r exchanges members r and r + 1
  std::string description_;
  std::size_t members_ = 0;
  std::vector<std::uint32_t> offsets_;  ///< by class: its first member's entry
  struct Role {
    std::uint32_t entry = 0xFFFFFFFFU;  ///< class offset + member (none: no member's own action)
    std::uint32_t role = 0;
  };
  std::vector<Role> role_;                 ///< by label
  std::vector<std::vector<LabelId>> own_;  ///< by entry: the member's action of each role
};

}  // namespace ama::synthesis::detail
