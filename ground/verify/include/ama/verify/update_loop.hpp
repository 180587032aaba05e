#pragma once
/// The closed loop of a Dynamic Controller Update as the vehicle runs it, built from the update
/// problem's parts (not from the update game): the old controller with its environment until
/// beginUpdate, then C' from f's state with the mapping environment, and the four requirements of
/// an update read over the whole run (fluents evaluated from the start, old part included):
///  (1) old safety until stopOldSpec, (2) the transition requirement, (3) new safety from
///  startNewSpec, (4) []<>(stopOldSpec, startNewSpec and reconfigure happened) and the new
///  liveness goals, under []<>HotSwapped and the new assumptions from startNewSpec.
/// Safety goals are read as MTSA reads them in an update: invariants of the formula without its
/// leading always operators, action atoms ended by every action.

#include <string>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/verify/closed_loop.hpp"

namespace ama::verify {

struct NamedRequirement {
  std::string name;
  logic::FormulaPtr formula;
  bool constraint = false;  ///< an environment constraint: behaviour it forbids does not happen
};

struct UpdateRequirements {
  Alphabet alphabet;
  std::vector<logic::Fluent> fluents;
  Lts old_environment;      ///< E
  Lts mapping_environment;  ///< E ->reconfigure E'
  /// When non-empty, E (resp. the mapping environment) is the composition of these parts, explored
  /// only where the loop goes; the Lts above is then not read.
  std::vector<Lts> old_environment_parts, mapping_parts;
  LabelId tau = 0xFFFFFFFFU;          ///< the label the parts never synchronise on (the model's tau)
  std::vector<LabelId> controllable;  ///< old and new controllable actions
  std::vector<NamedRequirement> old_safety, new_safety, transition;
  std::vector<Condition> new_assumptions, new_guarantees;  ///< state predicates
};

/// The closed loop of `update` replacing `old` (fails when the update is for another controller).
[[nodiscard]] Result<ClosedLoop> update_loop(const UpdateRequirements& r, const Controller& old,
                                             const ControllerUpdate& update);

/// An update the vehicle flew before the one checked, with the mapping environment its C' runs in.
struct FlownUpdate {
  Lts mapping;
  ControllerUpdate update;
};

/// An update of a running update: the vehicle ran `first` in r.old_environment, then each of
/// `flown` in order (each hot-swapped at any moment, the second and later ones once the one before
/// completed), and `update` replaces the last one's C' once that update completed. The old safety
/// goals and the transition requirement are read from this update's beginUpdate on (the earlier
/// missions were checked with their own updates).
[[nodiscard]] Result<ClosedLoop> update_loop(const UpdateRequirements& r, const Controller& first,
                                             const std::vector<FlownUpdate>& flown, const ControllerUpdate& update);

}  // namespace ama::verify
