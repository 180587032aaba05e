#include "ama/verify/model_loop.hpp"

namespace ama::verify {

Result<ClosedLoop> controller_loop(lts::CompiledModel& model, const std::string& name, const Controller& controller,
                                   EnvironmentForm form) {
  const auto* def = model.find_controller(name);
  if (!def) return Failure{"no controller or heuristic definition named " + name};
  const auto* goal = model.find_controller_spec(def->spec);
  if (!goal) return Failure{name + ": no controllerSpec named " + def->spec};
  ClosedLoop loop;
  if (form == EnvironmentForm::parts) {
    auto parts = model.parallel_parts(def->environment);
    if (!parts) return Failure{name + ": environment " + def->environment + ": " + parts.reason()};
    for (const Lts* p : parts.value()) loop.environment_parts.push_back(*p);
    loop.environment_tau = model.tau_label();
  } else {
    auto env = model.lts(def->environment);
    if (!env) return Failure{name + ": environment " + def->environment + ": " + env.reason()};
    loop.environment = *env.value();
  }
  for (const auto& p : goal->safety) {
    auto monitors = model.safety_monitors(p);  // one per conjunct of a conjunction
    if (!monitors) return Failure{def->spec + ": safety property " + p + ": " + monitors.reason()};
    const auto* prop = model.find_safety_property(p);
    for (const Lts* m : monitors.value()) loop.properties.push_back({p, prop && prop->is_constraint, *m});
  }
  auto condition = [&](const std::string& n, const char* field) -> Result<Condition> {
    if (const auto* a = model.find_assert(n)) return Condition{n, a->formula};
    if (auto f = model.find_fluent(n)) return Condition{n, logic::make_fluent(*f)};
    return Failure{def->spec + ": " + field + " names " + n + ", which is not an assert or fluent"};
  };
  for (const auto& a : goal->assumptions) {
    auto c = condition(a, "assumption");
    if (!c) return Failure{c.reason()};
    loop.assumptions.push_back(std::move(c).value());
  }
  for (const auto& g : goal->liveness) {
    auto c = condition(g, "liveness");
    if (!c) return Failure{c.reason()};
    loop.guarantees.push_back(std::move(c).value());
  }
  loop.fluents = model.fluents();
  loop.alphabet = model.alphabet();
  loop.controllable.assign(loop.alphabet.size(), false);
  for (LabelId l : goal->controllable)
    if (l < loop.controllable.size()) loop.controllable[l] = true;
  loop.controller = controller;
  return loop;
}

Report verify_in_model(lts::CompiledModel& model, const std::string& name, const Controller& controller,
                       EnvironmentForm form) {
  auto loop = controller_loop(model, name, controller, form);
  if (!loop) {
    Report bad;
    bad.failed = Check::alphabet;
    bad.message = loop.reason();
    return bad;
  }
  return verify(loop.value());
}

}  // namespace ama::verify
