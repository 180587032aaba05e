#pragma once
/// Fluents and resolved FLTL formulas: indices expanded, named asserts inlined, labels interned.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ama/common/alphabet.hpp"

namespace ama::logic {

/// A fluent `<initiating, terminating> initially v` over interned labels (sorted, unique).
/// Indexed fluents `F[i:R]` are expanded into one Fluent each, named `F[0]`, `F[1]`, ...
struct Fluent {
  std::string name;
  std::vector<LabelId> initiating;
  std::vector<LabelId> terminating;
  bool initially = false;
};

enum class Op : std::uint8_t {
  true_,       ///< constant true
  false_,      ///< constant false
  fluent,      ///< the fluent `fluent_index` (an index into the model's fluent list)
  action,      ///< true just after an action in `labels` (an action name or a set of them)
  not_,        ///< !a
  and_,        ///< a && b
  or_,         ///< a || b
  implies,     ///< a -> b
  iff,         ///< a <-> b
  next,        ///< X a
  always,      ///< [] a
  eventually,  ///< <> a
  until,       ///< a U b
  weak_until,  ///< a W b
  release,     ///< a R b
};

/// The highest formula the compiler builds (docs/spec-language.md, "Limits"); the traversals of
/// this library recurse over the tree, so their depth is bounded by it.
inline constexpr std::uint32_t kMaxFormulaHeight = 2000;

struct Formula;
using FormulaPtr = std::shared_ptr<const Formula>;

/// An immutable FLTL formula node. Unary operators use `lhs`; binary ones `lhs` and `rhs`.
struct Formula {
  Op op = Op::true_;
  std::uint32_t fluent_index = 0;  ///< for Op::fluent
  std::vector<LabelId> labels;     ///< for Op::action (sorted, unique)
  FormulaPtr lhs;
  FormulaPtr rhs;
  std::uint32_t height = 1;  ///< levels from this node down (set by the builders)
};

/// Builders.
FormulaPtr make_constant(bool value);
FormulaPtr make_fluent(std::uint32_t index);
FormulaPtr make_action(std::vector<LabelId> labels);
FormulaPtr make_unary(Op op, FormulaPtr a);
FormulaPtr make_binary(Op op, FormulaPtr a, FormulaPtr b);

/// Readable text of a formula, e.g. `[](F && <>go[1])`.
[[nodiscard]] std::string to_string(const Formula& f, const std::vector<Fluent>& fluents, const Alphabet& alphabet);

/// Whether the formula uses no action atoms (only fluents and constants): MTSA's "fluent-only" asserts.
[[nodiscard]] bool is_fluent_only(const Formula& f);

/// Every label the formula depends on: the labels of its action atoms and of the fluents it uses.
[[nodiscard]] std::vector<LabelId> formula_alphabet(const Formula& f, const std::vector<Fluent>& fluents);

}  // namespace ama::logic
