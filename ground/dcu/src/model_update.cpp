#include "ama/dcu/model_update.hpp"

#include <algorithm>

#include "ama/synthesis/model_spec.hpp"
#include "ama/verify/model_loop.hpp"

namespace ama::dcu {
namespace {

using synthesis::FluentFormula;

/// A fluent-only formula (action atoms become fluents true just after the action) as a FluentFormula.
class FluentConverter {
 public:
  FluentConverter(std::vector<logic::Fluent>& fluents, const Alphabet& alphabet)
      : fluents_(fluents), alphabet_(alphabet) {}

  Result<FluentFormula> convert(const logic::Formula& f, const std::string& where) {
    return synthesis::to_fluent_formula(
        f, [](std::uint32_t i) { return i; },
        [this](const std::vector<LabelId>& labels) { return action_fluent(labels); }, where);
  }

 private:
  std::uint32_t action_fluent(const std::vector<LabelId>& labels) {
    for (std::uint32_t i = 0; i < fluents_.size(); ++i)
      if (fluents_[i].name.rfind("@action", 0) == 0 && fluents_[i].initiating == labels) return i;
    logic::Fluent f;
    f.name = "@action" + std::to_string(fluents_.size());
    f.initiating = labels;
    for (LabelId l = 0; l < alphabet_.size(); ++l)
      if (!std::binary_search(labels.begin(), labels.end(), l)) f.terminating.push_back(l);
    fluents_.push_back(std::move(f));
    return static_cast<std::uint32_t>(fluents_.size() - 1);
  }
  std::vector<logic::Fluent>& fluents_;
  const Alphabet& alphabet_;
};

Result<std::vector<NamedSafety>> safety_list(lts::CompiledModel& model, const std::vector<std::string>& names,
                                             const std::string& where) {
  std::vector<NamedSafety> out;
  for (const auto& n : names) {
    const auto* p = model.find_safety_property(n);
    if (!p) return Failure{where + " names '" + n + "', which is not an ltl_property or constraint"};
    out.push_back({n, p->formula, p->is_constraint});
  }
  return out;
}

/// E and an identical E' joined by reconfigure at every state (g = identity).
Lts identity_mapping(const Lts& e, LabelId reconfigure) {
  const auto n = static_cast<StateId>(e.num_states());
  LtsBuilder b(2 * n);
  b.set_initial(e.initial());
  if (e.error_state()) b.set_error_state(*e.error_state());  // both copies' ERROR meet in the first one
  auto map2 = [&](StateId s) { return e.is_error(s) ? s : s + n; };
  for (StateId s = 0; s < n; ++s) {
    for (const auto& edge : e.out(s)) {
      b.add_transition(s, edge.label, edge.target);
      if (!e.is_error(s)) b.add_transition(s + n, edge.label, map2(edge.target));
    }
    if (!e.is_error(s)) b.add_transition(s, reconfigure, s + n);
  }
  return std::move(b).build();
}

}  // namespace

namespace {

/// The deployed controller is an update controller (it performs the update's own actions).
bool is_update_controller(const Controller& c) { return c.alphabet().find(kStartNewSpec).has_value(); }

Result<ModelUpdateProblem> single_old_run(lts::CompiledModel& model, const lts::UpdatingControllerDefinition& update,
                                          const ModelUpdateOptions& options) {
  const auto* def = &update;
  const std::string& name = def->name;
  const lts::ControllerDefinition* old_def = nullptr;
  for (const auto& c : model.controllers())
    if (c.spec == def->old_goal) {
      old_def = &c;
      break;
    }
  if (!old_def) return Failure{name + ": no controller definition synthesises oldGoal '" + def->old_goal + "'"};

  ModelUpdateProblem result;
  result.old_controller_name = old_def->name;
  if (options.deployed && is_update_controller(*options.deployed))
    return Failure{name + ": the vehicle runs " + options.deployed->id().value +
                   ", the controller of an update; an update of it names that updatingController as its oldController "
                   "(oldController = ..., docs/dcu.md), not " +
                   def->old_controller};
  synthesis::SynthesisOptions so;
  so.verify = true;
  so.progress = options.update.progress;
  so.strategy = options.update.strategy;
  so.guided = options.update.guided;
  auto old = synthesis::synthesise_in_model(model, old_def->name, so);
  if (!old) return Failure{old.reason()};
  if (!old.value().realizable)
    return Failure{"the old controller " + old_def->name + " is unrealizable: " + old.value().reason()};
  if (options.deployed) {
    const Controller& d = *options.deployed;
    if (d.hash() == old.value().controller->hash()) {
      result.deployed_identical = true;
    } else {
      const auto report = verify::verify_in_model(model, old_def->name, d);
      if (!report.ok())
        return Failure{"the deployed controller " + d.id().value + " does not match the model's " + old_def->name +
                       ": it differs from the model's synthesis, and as a controller of " + old_def->environment +
                       " for " + def->old_goal + " it fails: " + synthesis::to_string(report.failed) + ": " +
                       report.message};
      result.note = "the deployed controller differs from the model's synthesis of " + old_def->name +
                    " but is a correct controller for it (verified)";
    }
    result.old_controller = d;
    model.define(old_def->name, synthesis::controller_lts_in_model(d, model.alphabet()));
  } else {
    result.old_controller = *old.value().controller;
  }

  // On the fly (as the old controller of a `heuristic` definition is, or when asked), E and the
  // mapping environment are left as their parallel parts; complete_problem follows this choice.
  const auto strategy = options.update.strategy;
  if (strategy == synthesis::Strategy::on_the_fly ||
      (strategy == synthesis::Strategy::automatic && old_def->kind == lts::DefinitionKind::heuristic)) {
    auto parts = model.parallel_parts(old_def->environment);
    if (!parts) return Failure{parts.reason()};
    for (const Lts* part : parts.value()) result.problem.old_environment_parts.push_back(*part);
    result.problem.tau = model.tau_label();
  } else {
    auto env = model.lts(old_def->environment);
    if (!env) return Failure{env.reason()};
    result.problem.old_environment = *env.value();
  }
  result.problem.old_controller = result.old_controller;
  return result;
}

/// The parts of the problem every update has: the mapping environment, the goals and Theta.
Result<ModelUpdateProblem> complete_problem(lts::CompiledModel& model, const lts::UpdatingControllerDefinition& update,
                                            const lts::ControllerSpec& old_spec_def,
                                            const lts::ControllerSpec& new_spec_def, ModelUpdateProblem result) {
  const auto* def = &update;
  const auto* old_spec = &old_spec_def;
  const auto* new_spec = &new_spec_def;
  const std::string& name = def->name;
  UpdateProblem& p = result.problem;
  p.name = name;
  if (!def->mapping.empty() && !p.old_environment_parts.empty()) {
    auto parts = model.parallel_parts(def->mapping);
    if (!parts) return Failure{parts.reason()};
    for (const Lts* part : parts.value()) p.mapping_parts.push_back(*part);
  } else if (!def->mapping.empty()) {
    auto m = model.lts(def->mapping);
    if (!m) return Failure{m.reason()};
    p.mapping_environment = *m.value();
  } else if (!p.old_environment_parts.empty() && !def->old_environment.empty() &&
             def->old_environment == def->new_environment) {
    // E reconfigured into itself: E's parts beside a part that lets reconfigure happen once (the
    // composition behaves as identity_mapping's).
    auto parts = model.parallel_parts(def->old_environment);
    if (!parts) return Failure{parts.reason()};
    for (const Lts* part : parts.value()) p.mapping_parts.push_back(*part);
    LtsBuilder once(2);
    once.set_initial(0);
    once.add_transition(0, model.alphabet().intern(kReconfigure), 1);
    p.mapping_parts.push_back(std::move(once).build());
  } else if (!def->old_environment.empty() && !def->new_environment.empty()) {
    auto e_old = model.lts(def->old_environment);
    if (!e_old) return Failure{e_old.reason()};
    auto e_new = model.lts(def->new_environment);
    if (!e_new) return Failure{e_new.reason()};
    if (!(*e_old.value() == *e_new.value()))
      return Failure{name +
                     ": oldEnvironment and newEnvironment differ; give a mapping environment (mapping = ...) "
                     "that says how the old environment is reconfigured into the new one"};
    p.mapping_environment = identity_mapping(*e_old.value(), model.alphabet().intern(kReconfigure));
  } else {
    return Failure{name + ": needs mapping = ... (or oldEnvironment and newEnvironment)"};
  }
  p.alphabet = model.alphabet();
  p.fluents = model.fluents();
  p.controllable = old_spec->controllable;
  p.controllable.insert(p.controllable.end(), new_spec->controllable.begin(), new_spec->controllable.end());
  std::sort(p.controllable.begin(), p.controllable.end());
  p.controllable.erase(std::unique(p.controllable.begin(), p.controllable.end()), p.controllable.end());
  auto old_safety = safety_list(model, old_spec->safety, def->old_goal);
  if (!old_safety) return Failure{old_safety.reason()};
  p.old_safety = std::move(old_safety).value();
  auto new_safety = safety_list(model, new_spec->safety, def->new_goal);
  if (!new_safety) return Failure{new_safety.reason()};
  p.new_safety = std::move(new_safety).value();
  auto theta = safety_list(model, def->transition, name + " transition");
  if (!theta) return Failure{theta.reason()};
  p.transition = std::move(theta).value();
  FluentConverter conv(p.fluents, p.alphabet);
  for (const auto& [list, target] :
       {std::pair{&new_spec->assumptions, &p.new_assumptions}, std::pair{&new_spec->liveness, &p.new_guarantees}})
    for (const auto& a : *list) {
      const auto* f = model.find_assert(a);
      if (!f) return Failure{def->new_goal + " names '" + a + "', which is not an assert"};
      auto ff = conv.convert(*f->formula, def->new_goal + ": " + a);
      if (!ff) return Failure{ff.reason()};
      target->push_back({a, ff.value()});
    }

  return result;
}

Result<ModelUpdateProblem> problem_of(lts::CompiledModel& model, const std::string& name,
                                      const ModelUpdateOptions& options, std::vector<std::string>& visiting);

/// An update of a running update: the old run is the chain of `previous` (synthesised, or the one
/// the vehicle flew, verified), the old controller its C', the old environment its mapping environment.
Result<ModelUpdateProblem> chained_old_run(lts::CompiledModel& model, const lts::UpdatingControllerDefinition& def,
                                           const lts::UpdatingControllerDefinition& previous,
                                           const ModelUpdateOptions& options, std::vector<std::string>& visiting) {
  const std::string& name = def.name;
  if (def.old_goal != previous.new_goal)
    return Failure{name + ": oldController " + previous.name + " is an update to " + previous.new_goal +
                   ", so its oldGoal must be " + previous.new_goal + " (it is " + def.old_goal + ")"};
  ModelUpdateOptions before = options;
  const ControllerUpdate* flown = nullptr;
  if (options.deployed) {
    if (options.flown.empty())
      return Failure{
          name + " updates the running update " + previous.name + ", but the updates the vehicle flew are not known" +
          (is_update_controller(*options.deployed)
               ? std::string(" (give the controller first deployed and the updates since)")
               : ": the vehicle runs " + options.deployed->id().value + ", which is not an update controller; " +
                     "update it with an updatingController whose oldController is its controller")};
    flown = &options.flown.back();
    if (flown->update_controller.hash() != options.deployed->hash())
      return Failure{name + ": the last update flown (" + flown->update_id + ") is not the one the vehicle runs (" +
                     options.deployed->id().value + ")"};
    before.flown.pop_back();
    before.deployed = before.flown.empty() ? options.first : &before.flown.back().update_controller;
  }
  auto prev = problem_of(model, previous.name, before, visiting);
  if (!prev) return Failure{prev.reason()};
  ModelUpdateProblem result;
  ControllerUpdate running;
  if (flown) {
    const auto report = verify_update(prev.value().problem, *flown);
    if (!report.ok())
      return Failure{"the update the vehicle flew, " + flown->update_id + ", is not a correct update " + previous.name +
                     " of the model: " + synthesis::to_string(report.failed) + ": " + report.message};
    running = *flown;
  } else {
    auto solved = solve_update(prev.value().problem, options.update);
    if (!solved) return Failure{previous.name + ": " + solved.reason()};
    const auto& o = solved.value();
    if (!o.update)
      return Failure{name + ": the update it updates, " + previous.name + ", is unrealizable: " + o.reason()};
    if (o.verification && !o.verification->ok())
      return Failure{name + ": the update it updates, " + previous.name + ", fails verification: " +
                     synthesis::to_string(o.verification->failed) + ": " + o.verification->message};
    running = *o.update;
  }
  // The chain is played on explicit environments: the earlier update's, composed if given as parts.
  auto earlier = with_composed_environments(prev.value().problem);
  if (!earlier) return Failure{previous.name + ": " + earlier.reason()};
  UpdateProblem& p = result.problem;
  p.earlier = earlier.value().earlier;
  p.earlier.push_back({earlier.value().old_controller, earlier.value().old_environment, running.state_map});
  p.old_controller = running.update_controller;
  p.old_environment = earlier.value().mapping_environment;
  result.old_controller_name = previous.name;
  result.old_controller = running.update_controller;
  result.note = prev.value().note;
  if (flown)
    result.note += (result.note.empty() ? "" : "; ") + std::string("the vehicle runs update ") + flown->update_id +
                   ", verified as " + previous.name + " of the model";
  return result;
}

Result<ModelUpdateProblem> problem_of(lts::CompiledModel& model, const std::string& name,
                                      const ModelUpdateOptions& options, std::vector<std::string>& visiting) {
  const auto* def = model.find_updating_controller(name);
  if (!def) return Failure{"no updatingController named '" + name + "'"};
  if (std::find(visiting.begin(), visiting.end(), name) != visiting.end())
    return Failure{name + ": its oldController chain leads back to itself"};
  visiting.push_back(name);
  const auto* old_spec = model.find_controller_spec(def->old_goal);
  if (!old_spec) return Failure{name + ": oldGoal '" + def->old_goal + "' is not a controllerSpec"};
  const auto* new_spec = model.find_controller_spec(def->new_goal);
  if (!new_spec) return Failure{name + ": newGoal '" + def->new_goal + "' is not a controllerSpec"};
  ModelUpdateProblem result;
  if (const auto* previous = model.find_updating_controller(def->old_controller)) {
    auto chained = chained_old_run(model, *def, *previous, options, visiting);
    if (!chained) return Failure{chained.reason()};
    result = std::move(chained).value();
  } else {
    auto single = single_old_run(model, *def, options);
    if (!single) return Failure{single.reason()};
    result = std::move(single).value();
  }
  return complete_problem(model, *def, *old_spec, *new_spec, std::move(result));
}

}  // namespace

Result<ModelUpdateProblem> update_problem_from_model(lts::CompiledModel& model, const std::string& name,
                                                     const ModelUpdateOptions& options) {
  std::vector<std::string> visiting;
  return problem_of(model, name, options, visiting);
}

Result<ModelUpdateOutcome> synthesise_update_in_model(lts::CompiledModel& model, const std::string& name,
                                                      const ModelUpdateOptions& options) {
  auto problem = update_problem_from_model(model, name, options);
  if (!problem) return Failure{problem.reason()};
  ModelUpdateOutcome result;
  result.old_controller_name = problem.value().old_controller_name;
  result.old_controller = problem.value().old_controller;
  result.deployed_identical = problem.value().deployed_identical;
  result.note = problem.value().note;
  auto solved = solve_update(problem.value().problem, options.update);
  if (!solved) return Failure{name + ": " + solved.reason()};
  result.outcome = std::move(solved).value();
  if (result.outcome.full_controller) {
    const auto& fa = result.outcome.full_alphabet;
    std::vector<LabelId> to_model(fa.size());
    for (LabelId l = 0; l < fa.size(); ++l) to_model[l] = model.alphabet().intern(fa.name(l));
    const Lts& full = *result.outcome.full_controller;
    LtsBuilder b(full.num_states());
    b.set_initial(full.initial());
    for (StateId s = 0; s < full.num_states(); ++s)
      for (const auto& e : full.out(s)) b.add_transition(s, to_model[e.label], e.target);
    model.define(name, std::move(b).build());
  }
  return result;
}

lts::Resolver synthesising_resolver() {
  return [](lts::CompiledModel& model, const std::string& name) -> Result<Lts> {
    if (model.find_updating_controller(name)) {
      auto r = synthesise_update_in_model(model, name);
      if (!r) return Failure{r.reason()};
      const auto& o = r.value().outcome;
      if (!o.full_controller) return Failure{"no update controller: " + o.reason()};
      if (o.verification && !o.verification->ok())
        return Failure{"the update fails verification: " + std::string(synthesis::to_string(o.verification->failed)) +
                       ": " + o.verification->message};
    } else {
      auto r = synthesis::synthesise_in_model(model, name);
      if (!r) return Failure{r.reason()};
      if (!r.value().realizable) return Failure{"unrealizable: " + r.value().reason()};
      if (r.value().verification && !r.value().verification->ok())
        return Failure{
            "the controller fails verification: " + std::string(synthesis::to_string(r.value().verification->failed)) +
            ": " + r.value().verification->message};
    }
    auto defined = model.lts(name);  // defined by the synthesis above
    if (!defined) return Failure{defined.reason()};
    return *defined.value();
  };
}

}  // namespace ama::dcu
