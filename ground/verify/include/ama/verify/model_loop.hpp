#pragma once
/// Closed loops read from a compiled MTSA model: the verifier's own way in from the model source,
/// beside the solver's (it does not use the game specification the solver builds, nor its
/// determinised environments).

#include <string>

#include "ama/common/result.hpp"
#include "ama/lts/model.hpp"
#include "ama/verify/closed_loop.hpp"

namespace ama::verify {

/// `controller` closed with the environment of the model's controller definition `name` (as the
/// model composes it, nondeterminism included), its controllerSpec's safety properties (the
/// model's monitors: ltl_property, constraint or FSP property), assumptions and liveness goals.
/// With EnvironmentForm::parts the environment is left as its parallel parts
/// (CompiledModel::parallel_parts; ClosedLoop::environment_parts), explored only where the closed
/// loop goes, for plants too large to compose whole.
enum class EnvironmentForm { composed, parts };
[[nodiscard]] Result<ClosedLoop> controller_loop(lts::CompiledModel& model, const std::string& name,
                                                 const Controller& controller,
                                                 EnvironmentForm form = EnvironmentForm::composed);

/// Checks `controller` against the model's definition `name` (controller_loop, then verify).
[[nodiscard]] Report verify_in_model(lts::CompiledModel& model, const std::string& name, const Controller& controller,
                                     EnvironmentForm form = EnvironmentForm::composed);

}  // namespace ama::verify
