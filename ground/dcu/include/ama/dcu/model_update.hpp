#pragma once
/// DCU from a compiled MTSA model: `updatingController U = {...}` to an update problem, solved.

#include <string>
#include <vector>

#include "ama/dcu/update.hpp"
#include "ama/lts/model.hpp"

namespace ama::dcu {

struct ModelUpdateOptions {
  /// The controller running on the vehicle; when null, the model's old controller is synthesised
  /// (as MTSA does) and the state map refers to its states.
  const Controller* deployed = nullptr;
  /// An update of a running update (its oldController names an updatingController): the controller
  /// first deployed and the updates hot-swapped since, first one first (`deployed` is then the last
  /// one's C'). Each is checked by the verifier against the model's updatingController it stands
  /// for. Without them the chain is synthesised from the model.
  const Controller* first = nullptr;
  std::vector<ControllerUpdate> flown;
  UpdateOptions update;
};

struct ModelUpdateOutcome {
  UpdateOutcome outcome;
  std::string old_controller_name;  ///< the model's controller for oldGoal
  Controller old_controller;        ///< the controller f is expressed in (deployed or synthesised)
  bool deployed_identical = false;  ///< the deployed controller equals the model's synthesis
  std::string note;
};

/// The update problem of a model's updating controller, with the old controller it is pinned to.
struct ModelUpdateProblem {
  UpdateProblem problem;
  std::string old_controller_name;
  Controller old_controller;
  bool deployed_identical = false;
  std::string note;
};

/// Builds the problem (see synthesise_update_in_model for the checks on a deployed controller).
[[nodiscard]] Result<ModelUpdateProblem> update_problem_from_model(lts::CompiledModel& model, const std::string& name,
                                                                   const ModelUpdateOptions& options = {});

/// Reads the updating controller `name` (fields oldController, mapping or oldEnvironment /
/// newEnvironment, oldGoal, newGoal, transition), synthesises or checks the old controller, and
/// solves the update. A deployed controller that differs from the model's synthesis is accepted
/// only when the independent verifier finds it a correct controller for the old environment and
/// goal; otherwise the update is refused with the failed check. When realizable, the whole update
/// controller is defined in the model under `name`, so that `||U = name.` and asserts on it work.
[[nodiscard]] Result<ModelUpdateOutcome> synthesise_update_in_model(lts::CompiledModel& model, const std::string& name,
                                                                    const ModelUpdateOptions& options = {});

/// A model resolver that synthesises what a composite names, as MTSA does when it composes
/// `||Sys = (DirectedController || Plant).` or `||UPDATE_CONTROLLER = UpdCont.`: `controller` and
/// `heuristic` definitions by GR(1) synthesis, `updatingController` definitions by DCU (the update
/// controller as the vehicle runs it). Every synthesised controller is verified; an unrealizable one,
/// or one that fails verification, is a reason, not an Lts.
[[nodiscard]] lts::Resolver synthesising_resolver();

}  // namespace ama::dcu
