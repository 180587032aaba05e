#pragma once
/// The input of game construction: a plant LTS, safety monitors and environment constraints,
/// fluents, the controllable actions, and GR(1) assumptions and guarantees over fluents.

#include <string>
#include <vector>

#include "ama/common/alphabet.hpp"
#include "ama/common/lts.hpp"
#include "ama/logic/formula.hpp"
#include "ama/synthesis/formula.hpp"

namespace ama::synthesis {

/// A deterministic automaton composed with the plant. It synchronises on the labels of its
/// Lts::alphabet(); a label it does not know cannot happen while it is in a state lacking it.
struct Monitor {
  enum class Kind {
    safety,      ///< ltl_property: reaching its error state is ERROR (the controller loses)
    constraint,  ///< constraint: transitions into its error state are removed (the environment keeps it)
  };
  /// What the monitor stands for where requirements of several origins are played together: in an
  /// update game, the old mission's safety (until stopOldSpec), the transition requirement, or the
  /// new mission's safety (from startNewSpec). The game does not depend on it.
  enum class Role {
    requirement,  ///< a requirement of the model
    old_safety,
    transition,
    new_safety,
  };
  std::string name;
  Kind kind = Kind::safety;
  Lts lts;
  Role role = Role::requirement;
};

/// A named assumption or guarantee, read as []<> formula.
struct NamedFormula {
  std::string name;
  FluentFormula formula;
};

/// A complete synthesis problem. Every LTS uses label ids of `alphabet`.
/// Only actions the plant offers ever happen; monitors observe and restrict them.
struct GameSpec {
  std::string name;   ///< the controller's name, e.g. "DirectedController"
  Alphabet alphabet;  ///< names of all label ids used below
  Lts plant;          ///< its error state (if any) is ERROR
  /// When non-empty, the plant is the parallel composition of these LTSs (shared labels move the
  /// parts that have them in their alphabet together, the others move one part; ERROR when a part
  /// reaches its error state), explored on the fly (synthesise_on_the_fly); `plant` is then unused.
  /// Its label for hidden actions is `tau`.
  std::vector<Lts> plant_parts;
  LabelId tau = 0xFFFFFFFFU;
  std::vector<Monitor> monitors;
  std::vector<logic::Fluent> fluents;     ///< labels are ids of `alphabet`
  std::vector<bool> controllable;         ///< indexed by LabelId; missing entries are uncontrollable
  std::vector<NamedFormula> assumptions;  ///< each read as []<> A_i
  std::vector<NamedFormula> guarantees;   ///< each read as []<> G_j; none means safety only

  [[nodiscard]] bool is_controllable(LabelId l) const { return l < controllable.size() && controllable[l]; }
};

}  // namespace ama::synthesis
