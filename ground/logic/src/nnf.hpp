#pragma once
// The one negation normal form of FLTL formulas: hash-consed obligation nodes over tracker slots
// (fluents first, then action atoms), used by the safety monitors and by the model checker.

#include <cstdint>
#include <map>
#include <set>
#include <unordered_map>
#include <vector>

#include "ama/logic/formula.hpp"

namespace ama::logic::detail {

struct VecHash {
  std::size_t operator()(const std::vector<std::uint32_t>& v) const {
    std::size_t h = 1469598103934665603ull;
    for (auto x : v) h = (h ^ x) * 1099511628211ull;
    return h;
  }
};

/// Node kinds: constants, literals (an atom or its negation), n-ary and/or, next, until, weak until.
enum class K : std::uint8_t { t, f, lit, and_, or_, x, u, w };
struct Node {
  K k;
  bool pos = true;
  std::uint32_t atom = 0;
  std::vector<std::uint32_t> kids;
};

/// Hash-consed nodes: equal obligations have equal ids; and/or are flattened, sorted and simplified.
class Table {
 public:
  Table();
  static constexpr std::uint32_t kTrue = 0, kFalse = 1;
  [[nodiscard]] const Node& at(std::uint32_t id) const { return nodes_[id]; }
  std::uint32_t lit(std::uint32_t atom, bool pos);
  std::uint32_t next(std::uint32_t a);
  std::uint32_t until(std::uint32_t a, std::uint32_t b);
  std::uint32_t weak(std::uint32_t a, std::uint32_t b);
  std::uint32_t conj(std::vector<std::uint32_t> ks);
  std::uint32_t disj(std::vector<std::uint32_t> ks);
  std::uint32_t conj2(std::uint32_t a, std::uint32_t b) { return conj({a, b}); }
  std::uint32_t disj2(std::uint32_t a, std::uint32_t b) { return disj({a, b}); }
  [[nodiscard]] std::size_t size() const { return nodes_.size(); }

 private:
  std::uint32_t nary(K k, std::vector<std::uint32_t> ks);
  std::uint32_t mk(K k, bool pos, std::uint32_t atom, std::vector<std::uint32_t> kids);
  std::vector<Node> nodes_;
  std::unordered_map<std::vector<std::uint32_t>, std::uint32_t, VecHash> index_;
};

/// A formula's atoms mapped to tracker slots, and its NNF in a Table.
struct Translation {
  Table table;
  std::vector<std::uint32_t> fluent_slots;             ///< tracked fluent indices, in slot order
  std::vector<std::vector<LabelId>> action_sets;       ///< action atoms, slots after the fluents
  std::map<std::uint32_t, std::uint32_t> fluent_slot;  ///< fluent index -> slot
  std::map<std::vector<LabelId>, std::uint32_t> action_slot;
  std::uint32_t root = Table::kTrue;

  /// Collects the atoms of `f` (formulas are DAGs: named asserts are shared, so traversals are memoised).
  void collect(const Formula& f);
  /// The NNF of `f` (negated when `neg`).
  std::uint32_t nnf(const Formula& f, bool neg);
  [[nodiscard]] std::size_t slots() const { return fluent_slots.size() + action_sets.size(); }

 private:
  std::uint32_t nnf_uncached(const Formula& f, bool neg);
  std::set<const Formula*> seen_;
  std::map<std::pair<const Formula*, bool>, std::uint32_t> nnf_memo_;
};

/// The obligation left for the rest of the run after a position with slot values `v`.
std::uint32_t progress(Table& t, std::uint32_t id, const std::vector<bool>& v,
                       std::unordered_map<std::uint32_t, std::uint32_t>& memo);

/// Marks in `used` the slots node `id` depends on.
void atoms_of(const Table& t, std::uint32_t id, std::vector<bool>& used, std::vector<char>& seen);

/// The labels that change the formula's atoms: its fluents' initiating and terminating labels and
/// the labels of its action atoms, sorted.
std::vector<LabelId> formula_labels(const std::vector<Fluent>& fluents, const Translation& tr);

}  // namespace ama::logic::detail
