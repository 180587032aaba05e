#pragma once
/// FLTL formulas to automata: deterministic safety monitors and model checking of a composed system.

#include <cstddef>
#include <string>
#include <vector>

#include "ama/common/alphabet.hpp"
#include "ama/common/lts.hpp"
#include "ama/common/result.hpp"
#include "ama/logic/formula.hpp"

namespace ama::logic {

/// Tracks fluent values along a run: positions are the states reached after each action.
/// An action atom `a` (or a set) is the fluent `<{a}, A\{a}>` over the alphabet A in use.
class FluentTracker {
 public:
  /// `tracked` are indices into `fluents`; `action_sets` the label sets of the action atoms;
  /// `universe` the labels that terminate action atoms (all labels seen by the automaton).
  FluentTracker(const std::vector<Fluent>& fluents, std::vector<std::uint32_t> tracked,
                std::vector<std::vector<LabelId>> action_sets, const std::vector<LabelId>& universe);
  [[nodiscard]] std::size_t size() const { return initially_.size(); }
  [[nodiscard]] const std::vector<bool>& initial() const { return initially_; }
  /// Values after `label` given the values before it.
  void step(std::vector<bool>& values, LabelId label) const;
  /// Values at a stuttering position (no action): fluents keep their values, action atoms are false.
  void stutter(std::vector<bool>& values) const;

 private:
  std::vector<bool> initially_;
  std::size_t fluent_slots_ = 0;
  std::vector<std::vector<std::pair<std::uint32_t, bool>>> effects_;  // by label: (slot, value)
};

/// How a safety monitor reads its formula.
struct MonitorOptions {
  /// Constraint: the violating transitions are left out, so composing the monitor removes that
  /// behaviour. Property (false): a violating action leads to the error state.
  bool constraint = false;
  /// The labels the monitor reads (its alphabet); every one of them ends an action atom. Empty: the
  /// labels the formula depends on (its fluents' sets and its action atoms), as LTSA's properties.
  std::vector<LabelId> labels;
  /// For each label, the label whose meaning it has in the formula (for atoms and fluents); empty or
  /// shorter means every label stands for itself. Lets copies of actions be read as the actions they copy.
  std::vector<LabelId> meaning;
  bool minimise = true;
  std::size_t max_states = 2'000'000;
};

/// Deterministic safety monitor of `f` by formula progression, minimised: a state is the residual
/// obligation plus the values of the fluents it still depends on. Only the safety part is monitored
/// (a bad prefix is one after which no continuation satisfies f; liveness obligations never fail a
/// finite prefix, `a U b` has the bad prefixes of `a W b`). The formula is read at the first
/// position as written; for an invariant reading build `[]` of `invariant_body(f)`. Fails above
/// `max_states` states. Deterministic and complete on its labels outside the error state.
Result<Lts> build_safety_monitor(const Formula& f, const std::vector<Fluent>& fluents, const MonitorOptions& options);

/// The same, reading only the formula's own labels.
Result<Lts> build_safety_monitor(const Formula& f, const std::vector<Fluent>& fluents, bool constraint,
                                 std::size_t max_states = 2'000'000);

/// `f` without its leading always operators (also inside a top-level conjunction): MTSA reads the
/// safety goals of an update game as invariants of this body (`[]A && []B` is `A && B` at every position).
[[nodiscard]] FormulaPtr invariant_body(const FormulaPtr& f);

/// Result of model checking.
struct LtlCheck {
  bool holds = false;
  std::vector<LabelId> trace;  ///< counterexample: prefix then cycle from loop_start
  std::size_t loop_start = 0;  ///< == trace.size() when the run ends in a deadlock (stuttering)
  std::size_t product_states = 0;
};

/// Checks that every infinite run of `system` (maximal finite runs stutter in their last state,
/// where no action happens: fluents keep their values, action atoms are false) satisfies `f`. Action atoms are true
/// just after one of their actions; `tau` changes no fluent. Fails when the product exceeds `max_states` or the formula
/// has more than 64 until-subformulas. With `fair_choice` (LTSA's default for LTL checks, and MTSA's), only fair runs
/// count: a run that visits a state infinitely often takes each of that state's transitions infinitely often.
Result<LtlCheck> check_ltl(const Lts& system, const Formula& f, const std::vector<Fluent>& fluents, LabelId tau,
                           std::size_t max_states = 20'000'000, bool fair_choice = true);

}  // namespace ama::logic
