#include "ama/synthesis/model_spec.hpp"

#include <algorithm>
#include <map>

#include "ama/synthesis/determinise.hpp"
#include "ama/verify/model_loop.hpp"

namespace ama::synthesis {
namespace {

/// Converts fluent-only FLTL formulas to FluentFormula, collecting the fluents they use.
class FormulaConverter {
 public:
  FormulaConverter(const lts::CompiledModel& model, GameSpec& spec, std::vector<LabelId> plant_alphabet)
      : model_(model), spec_(spec), plant_alphabet_(std::move(plant_alphabet)) {}

  Result<FluentFormula> convert(const logic::Formula& f, const std::string& where) {
    return to_fluent_formula(
        f, [this](std::uint32_t i) { return model_fluent(i); },
        [this](const std::vector<LabelId>& labels) { return action_fluent(labels); }, where);
  }

 private:
  std::uint32_t model_fluent(std::uint32_t index) {
    auto [it, fresh] = model_index_.try_emplace(index, static_cast<std::uint32_t>(spec_.fluents.size()));
    if (fresh) {
      const auto& mf = model_.fluents().at(index);
      spec_.fluents.push_back(logic::Fluent{mf.name, mf.initiating, mf.terminating, mf.initially});
    }
    return it->second;
  }
  /// "true just after an action in `labels`": initiated by them, terminated by every other plant action.
  std::uint32_t action_fluent(const std::vector<LabelId>& labels) {
    auto [it, fresh] = action_index_.try_emplace(labels, static_cast<std::uint32_t>(spec_.fluents.size()));
    if (fresh) {
      logic::Fluent f;
      f.name = "after{";
      for (std::size_t i = 0; i < labels.size(); ++i) f.name += (i ? "," : "") + model_.alphabet().name(labels[i]);
      f.name += "}";
      f.initiating = labels;
      for (LabelId l : plant_alphabet_)
        if (!std::binary_search(labels.begin(), labels.end(), l)) f.terminating.push_back(l);
      spec_.fluents.push_back(std::move(f));
    }
    return it->second;
  }

  const lts::CompiledModel& model_;
  GameSpec& spec_;
  std::vector<LabelId> plant_alphabet_;
  std::map<std::uint32_t, std::uint32_t> model_index_;
  std::map<std::vector<LabelId>, std::uint32_t> action_index_;
};

}  // namespace

Result<FluentFormula> to_fluent_formula(const logic::Formula& f,
                                        const std::function<std::uint32_t(std::uint32_t)>& fluent,
                                        const std::function<std::uint32_t(const std::vector<LabelId>&)>& action,
                                        const std::string& where) {
  using logic::Op;
  auto sub = [&](const logic::FormulaPtr& p) -> Result<FluentFormula> {
    if (!p) return Failure{where + ": malformed formula"};
    return to_fluent_formula(*p, fluent, action, where);
  };
  switch (f.op) {
    case Op::true_:
      return FluentFormula::constant(true);
    case Op::false_:
      return FluentFormula::constant(false);
    case Op::fluent:
      return FluentFormula::fluent(fluent(f.fluent_index));
    case Op::action:
      return FluentFormula::fluent(action(f.labels));
    case Op::not_: {
      auto a = sub(f.lhs);
      if (!a) return a;
      return FluentFormula::negation(a.value());
    }
    case Op::and_:
    case Op::or_:
    case Op::implies:
    case Op::iff: {
      auto a = sub(f.lhs);
      if (!a) return a;
      auto b = sub(f.rhs);
      if (!b) return b;
      if (f.op == Op::and_) return FluentFormula::conjunction(a.value(), b.value());
      if (f.op == Op::or_) return FluentFormula::disjunction(a.value(), b.value());
      if (f.op == Op::implies) return FluentFormula::implication(a.value(), b.value());
      return FluentFormula::equivalence(a.value(), b.value());
    }
    default:
      return Failure{where +
                     " is not a fluent-only formula (GR(1) assumptions and liveness goals may not "
                     "use temporal operators)"};
  }
}

Result<GameSpec> game_spec_from_model(lts::CompiledModel& model, const std::string& controller_name, PlantForm form) {
  const auto* def = model.find_controller(controller_name);
  if (!def) return Failure{"no controller or heuristic definition named " + controller_name};
  const auto* goal = model.find_controller_spec(def->spec);
  if (!goal) return Failure{controller_name + ": no controllerSpec named " + def->spec};
  GameSpec spec;
  spec.name = controller_name;
  std::vector<LabelId> plant_alphabet;
  if (form == PlantForm::parts) {
    auto parts = model.parallel_parts(def->environment);
    if (!parts) return Failure{controller_name + ": environment " + def->environment + ": " + parts.reason()};
    for (const Lts* p : parts.value()) {
      spec.plant_parts.push_back(*p);  // copies share the transitions
      plant_alphabet.insert(plant_alphabet.end(), p->alphabet().begin(), p->alphabet().end());
    }
    std::sort(plant_alphabet.begin(), plant_alphabet.end());
    plant_alphabet.erase(std::unique(plant_alphabet.begin(), plant_alphabet.end()), plant_alphabet.end());
    spec.tau = model.tau_label();
  } else {
    auto plant = model.lts(def->environment);
    if (!plant) return Failure{controller_name + ": environment " + def->environment + ": " + plant.reason()};
    spec.plant = *plant.value();
    plant_alphabet = spec.plant.alphabet();
  }
  for (const auto& name : goal->safety) {
    const auto* prop = model.find_safety_property(name);
    const auto* any = model.find_definition(name);
    if (!prop && !any)
      return Failure{def->spec + ": safety names " + name + ", which is not an ltl_property, constraint or property"};
    // One monitor per conjunct of a conjunction (the monitor of the whole can be exponential).
    auto monitors = model.safety_monitors(name);
    if (!monitors) return Failure{def->spec + ": safety property " + name + ": " + monitors.reason()};
    // An FSP `property` process (or any process with ERROR) also serves as a safety monitor.
    const bool constraint = prop && prop->is_constraint;
    for (const Lts* m : monitors.value())
      spec.monitors.push_back(Monitor{name, constraint ? Monitor::Kind::constraint : Monitor::Kind::safety, *m});
  }
  FormulaConverter converter(model, spec, std::move(plant_alphabet));
  auto add = [&](const std::vector<std::string>& names, std::vector<NamedFormula>& into,
                 const char* field) -> std::optional<std::string> {
    for (const auto& name : names) {
      const auto* a = model.find_assert(name);
      logic::FormulaPtr formula = a ? a->formula : nullptr;
      if (!formula)
        if (auto fl = model.find_fluent(name)) formula = logic::make_fluent(*fl);  // a bare fluent name
      if (!formula) return def->spec + ": " + field + " names " + name + ", which is not an assert or fluent";
      auto f = converter.convert(*formula, def->spec + ": " + field + " " + name);
      if (!f) return f.reason();
      into.push_back(NamedFormula{name, f.value()});
    }
    return std::nullopt;
  };
  if (auto e = add(goal->assumptions, spec.assumptions, "assumption")) return Failure{*e};
  if (auto e = add(goal->liveness, spec.guarantees, "liveness")) return Failure{*e};
  spec.alphabet = model.alphabet();
  spec.controllable.assign(spec.alphabet.size(), false);
  for (LabelId l : goal->controllable)
    if (l < spec.controllable.size()) spec.controllable[l] = true;
  // A nondeterministic environment (e.g. one action leading to STOP or to ERROR) is played on the
  // controller's knowledge: the sets of states the environment may be in.
  if (form == PlantForm::composed && is_nondeterministic(spec.plant)) {
    auto det = determinise_plant(spec.plant, spec.controllable);
    if (!det) return Failure{controller_name + ": environment " + def->environment + ": " + det.reason()};
    spec.plant = std::move(det.value().lts);
  }
  return spec;
}

Lts controller_lts_in_model(const Controller& controller, Alphabet& model_alphabet) {
  std::vector<LabelId> to_model(controller.alphabet().size());
  for (LabelId l = 0; l < controller.alphabet().size(); ++l)
    to_model[l] = model_alphabet.intern(controller.alphabet().name(l));
  const Lts& lts = controller.lts();
  LtsBuilder b(lts.num_states());
  for (LabelId l : to_model) b.add_label(l);
  for (StateId s = 0; s < lts.num_states(); ++s)
    for (const auto& e : lts.out(s)) b.add_transition(s, to_model[e.label], e.target);
  b.set_initial(lts.initial());
  return std::move(b).build();
}

Result<SynthesisOutcome> synthesise_in_model(lts::CompiledModel& model, const std::string& controller_name,
                                             const SynthesisOptions& options) {
  const auto* def = model.find_controller(controller_name);
  bool on_the_fly = options.strategy == Strategy::on_the_fly ||
                    (options.strategy == Strategy::automatic && def && def->kind == lts::DefinitionKind::heuristic);
  SynthesisOptions solve_only = options;
  solve_only.verify = false;
  std::string note;
  std::optional<Result<SynthesisOutcome>> result;
  if (on_the_fly) {
    auto spec = game_spec_from_model(model, controller_name, PlantForm::parts);
    if (!spec) return Failure{spec.reason()};
    auto r = synthesise_on_the_fly(spec.value(), solve_only);
    if (r) {
      result = std::move(r);
    } else {
      // A nondeterministic composition is played on the controller's knowledge, which needs the
      // whole plant: the monolithic path.
      note = "on the fly not possible (" + r.reason() + "): synthesised from the composed plant";
      on_the_fly = false;
    }
  }
  if (!result) {
    auto spec = game_spec_from_model(model, controller_name, PlantForm::composed);
    if (!spec) return Failure{spec.reason()};
    result = synthesise(spec.value(), solve_only);
  }
  auto& out = *result;
  if (!out) return Failure{controller_name + ": " + out.reason()};
  if (!note.empty()) out.value().note = note;
  if (out.value().controller) {
    // Checked from the model source by the independent verifier, as `ama-ground verify` does; after
    // synthesis on the fly, on the closed loop of the plant's parts (never composed whole).
    if (options.verify)
      out.value().verification =
          verify::verify_in_model(model, controller_name, *out.value().controller,
                                  on_the_fly ? verify::EnvironmentForm::parts : verify::EnvironmentForm::composed);
    model.define(controller_name, controller_lts_in_model(*out.value().controller, model.alphabet()));
  }
  return out;
}

}  // namespace ama::synthesis
