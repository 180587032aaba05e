#pragma once
/// Boolean formulas over fluent values: the state predicates of a game (assumptions, guarantees).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ama/logic/formula.hpp"

namespace ama::synthesis {

/// A boolean formula over fluents, referred to by their index in a GameSpec's fluent list.
/// Immutable value; composed with the static constructors.
class FluentFormula {
 public:
  enum class Op : std::uint8_t { true_, false_, fluent, not_, and_, or_, implies, iff };

  /// The constant true (the default).
  FluentFormula();
  static FluentFormula constant(bool value);
  static FluentFormula fluent(std::uint32_t index);
  static FluentFormula negation(const FluentFormula& a);
  static FluentFormula conjunction(const FluentFormula& a, const FluentFormula& b);
  static FluentFormula disjunction(const FluentFormula& a, const FluentFormula& b);
  static FluentFormula implication(const FluentFormula& a, const FluentFormula& b);
  static FluentFormula equivalence(const FluentFormula& a, const FluentFormula& b);

  /// Value under a valuation: bit `i` of `words` is fluent i (64 fluents per word).
  [[nodiscard]] bool evaluate(std::span<const std::uint64_t> words) const;
  /// The largest fluent index used plus one (0 when the formula names no fluent).
  [[nodiscard]] std::uint32_t fluent_bound() const;
  /// How the formula can become true: bit 1 of polarity[i] when making fluent i true can help
  /// (it occurs under an even number of negations), bit 2 when making it false can. `polarity`
  /// is grown to fluent_bound() and or-ed into.
  void polarities(std::vector<std::uint8_t>& polarity) const;
  /// The same formula as an FLTL formula over the same fluent indices.
  [[nodiscard]] logic::FormulaPtr to_formula() const;
  /// Text with fluent names taken from `names`, e.g. "(F1 && !F2)".
  [[nodiscard]] std::string to_string(const std::vector<std::string>& names) const;

  friend bool operator==(const FluentFormula&, const FluentFormula&) = default;

 private:
  struct Node {
    Op op;
    std::uint32_t arg;  ///< fluent index for Op::fluent
    std::uint32_t lhs;  ///< node indices into nodes_ (children precede parents)
    std::uint32_t rhs;
    friend bool operator==(const Node&, const Node&) = default;
  };
  static FluentFormula binary(Op op, const FluentFormula& a, const FluentFormula& b);
  void node_polarity(std::uint32_t n, std::uint8_t sign, std::vector<std::uint8_t>& polarity) const;
  [[nodiscard]] bool eval_node(std::uint32_t n, std::span<const std::uint64_t> words) const;
  [[nodiscard]] std::string node_string(std::uint32_t n, const std::vector<std::string>& names) const;
  std::vector<Node> nodes_;  ///< the root is nodes_.back()
};

}  // namespace ama::synthesis
