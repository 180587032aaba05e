#pragma once
/// From a compiled MTSA model to synthesis problems, and synthesised controllers back into it.

#include <functional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/result.hpp"
#include "ama/lts/model.hpp"
#include "ama/synthesis/game_spec.hpp"
#include "ama/synthesis/synthesise.hpp"

namespace ama::synthesis {

/// The synthesis problem of `controller ||NAME = ENV~{SPEC}.` (or `heuristic ||NAME = ...`):
/// the plant is ENV's Lts, `safety` names become monitors (ltl_property: ERROR; constraint:
/// removed), `assumption` / `liveness` asserts become []<> formulas over the fluents they use
/// (action atoms become fluents true just after the action). Only the fluents the formulas use
/// are part of the game. Fails with a reason naming the model element at fault.
/// With PlantForm::parts, the plant is left as its parallel parts (GameSpec::plant_parts, from
/// CompiledModel::parallel_parts) for synthesis on the fly, and a nondeterministic plant is not
/// determinised.
enum class PlantForm { composed, parts };
[[nodiscard]] Result<GameSpec> game_spec_from_model(lts::CompiledModel& model, const std::string& controller_name,
                                                    PlantForm form = PlantForm::composed);

/// A fluent-only FLTL formula as a FluentFormula: `fluent(i)` gives the index standing for the model's
/// fluent i, `action(labels)` the index of a fluent true just after an action in `labels`. Fails,
/// naming `where`, on temporal operators.
[[nodiscard]] Result<FluentFormula> to_fluent_formula(
    const logic::Formula& f, const std::function<std::uint32_t(std::uint32_t)>& fluent,
    const std::function<std::uint32_t(const std::vector<LabelId>&)>& action, const std::string& where);

/// The controller's Lts over the model's label ids (for CompiledModel::define).
[[nodiscard]] Lts controller_lts_in_model(const Controller& controller, Alphabet& model_alphabet);

/// Synthesises `controller_name` from the model; when realizable, defines it in the model so that
/// later composites (e.g. `||Sys = (C || Plant).`) use it. By options.strategy: `heuristic`
/// definitions on the fly (synthesise_on_the_fly over the environment's parts; a nondeterministic
/// composition falls back to the monolithic path, said in the outcome's note), `controller`
/// definitions monolithic.
[[nodiscard]] Result<SynthesisOutcome> synthesise_in_model(lts::CompiledModel& model,
                                                           const std::string& controller_name,
                                                           const SynthesisOptions& options = {});

}  // namespace ama::synthesis
