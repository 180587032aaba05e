#pragma once
/// The independent verifier: a controller (or an update as the vehicle runs it) closed with its
/// environment, explored explicitly, and checked against every requirement. It shares no code with
/// the solver (no game, no attractors, no ranks): it composes the LTSs itself, follows the
/// controller's own moves, and looks for violations by reachability and strongly connected
/// components.

#include <optional>
#include <string>
#include <vector>

#include "ama/common/alphabet.hpp"
#include "ama/common/controller.hpp"
#include "ama/common/lts.hpp"
#include "ama/logic/formula.hpp"

namespace ama::verify {

/// The checks, in the order they are made.
enum class Check {
  none,                    ///< all checks hold
  alphabet,                ///< controller actions unknown to the model or with other controllable flags
  error_reachable,         ///< the closed loop reaches ERROR (the environment's, or a property's)
  deadlock,                ///< the closed loop reaches a state without moves
  uncontrollable_blocked,  ///< the controller refuses an uncontrollable action the environment offers
  fair_cycle,              ///< a cycle visits every assumption but misses a guarantee
};

[[nodiscard]] const char* to_string(Check c);

struct Report {
  Check failed = Check::none;
  std::string message;             ///< what failed, in model vocabulary
  std::vector<std::string> trace;  ///< counterexample: actions from the initial state
  std::vector<std::string> cycle;  ///< for fair_cycle: actions repeated forever after `trace`
  std::size_t product_states = 0;
  std::size_t product_transitions = 0;
  /// Distinct states of the environment (`environment`, or the product of `environment_parts`) met
  /// in the explored closed loop: the plant states the check had to visit.
  std::size_t environment_states = 0;
  std::vector<std::string> checked;  ///< what was checked, one line each (for reports)
  [[nodiscard]] bool ok() const { return failed == Check::none; }
};

/// A safety requirement as a deterministic monitor over labels of the loop's alphabet: reaching its
/// error state is a violation; for a constraint, moves it does not allow are not environment moves.
struct Property {
  std::string name;
  bool constraint = false;
  Lts monitor;
};

/// A state predicate over fluents and action atoms (an atom holds just after one of its actions).
struct Condition {
  std::string name;
  logic::FormulaPtr formula;
};

/// What the vehicle runs after the hot swap: from old controller state c, the update controller
/// `next` from state `state_map[c]`, against the mapping environment (E interrupted by reconfigure
/// into E'). `begin` (beginUpdate) may happen at every state of the old closed loop.
struct UpdatePhase {
  LabelId begin = 0;
  Lts mapping;
  Controller next;
  std::vector<StateId> state_map;
  /// When non-empty, the mapping environment is the parallel composition of these LTSs, explored
  /// only where the loop goes (`mapping` is then not read), as `environment_parts` is.
  std::vector<Lts> mapping_parts;
  LabelId mapping_tau = 0xFFFFFFFFU;  ///< the label the parts of `mapping_parts` never synchronise on
};

/// The closed loop to check. Labels of every LTS are ids of `alphabet`; controllers name actions.
/// Before an update (or without one) the loop is controller || environment: a label the
/// controller names happens only when it offers it, the others as the environment offers them.
/// With an update, the mapping environment follows the old loop (it must offer the labels of its
/// alphabet the old loop takes) and takes over after `begin`.
struct ClosedLoop {
  Alphabet alphabet;
  std::vector<bool> controllable;  ///< by label; missing entries are uncontrollable
  Lts environment;
  /// When non-empty, the environment is the parallel composition of these LTSs, explored by the
  /// verifier only where the closed loop goes (`environment` is then not read): a label in the
  /// alphabet of several parts moves all of them together (every combination of their targets), a
  /// label in one part's alphabet, and `environment_tau`, moves that part alone, and a product
  /// state is ERROR when some part is at its ERROR. The same product as lts::compose(parts, tau),
  /// never built whole. With an update, this is the environment before the hot swap.
  std::vector<Lts> environment_parts;
  /// The label the parts of `environment_parts` never synchronise on (the model's tau); the default
  /// names no label.
  LabelId environment_tau = 0xFFFFFFFFU;
  Controller controller;
  std::optional<UpdatePhase> update;
  /// An update of a running update: the updates the vehicle flew before `update`, first one first.
  /// earlier[0] replaces `controller` at any state; each later one, and then `update`, replaces the
  /// controller before it at any state where the update before completed (stopOldSpec, reconfigure
  /// and startNewSpec happened). Each mapping environment follows the run from the start, except an
  /// earlier update's own actions (beginUpdate, stopOldSpec, reconfigure, startNewSpec): properties
  /// and fluents do not read those either; traces name them `<action>#<n>` for the n-th update.
  std::vector<UpdatePhase> earlier;
  std::vector<Property> properties;
  std::vector<logic::Fluent> fluents;  ///< the fluents conditions name
  std::vector<Condition> assumptions;  ///< each read as []<> A
  std::vector<Condition> guarantees;   ///< each read as []<> G; none means safety only
  std::size_t max_states = 20'000'000;
};

/// Checks, in order: controller alphabets against the model, no ERROR, no deadlock, no blocked
/// uncontrollable action (after the hot swap for an update: the old controller was checked when it
/// was deployed), and every cycle that meets all assumptions meets every guarantee.
[[nodiscard]] Report verify(const ClosedLoop& loop);

}  // namespace ama::verify
