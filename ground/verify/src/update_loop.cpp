#include "ama/verify/update_loop.hpp"

#include <algorithm>

#include "ama/logic/automata.hpp"

namespace ama::verify {
namespace {

logic::FormulaPtr fluent(std::uint32_t i) { return logic::make_fluent(i); }
logic::FormulaPtr always(logic::FormulaPtr f) { return logic::make_unary(logic::Op::always, std::move(f)); }
logic::FormulaPtr implies(logic::FormulaPtr a, logic::FormulaPtr b) {
  return logic::make_binary(logic::Op::implies, std::move(a), std::move(b));
}
logic::FormulaPtr both(logic::FormulaPtr a, logic::FormulaPtr b) {
  return logic::make_binary(logic::Op::and_, std::move(a), std::move(b));
}

}  // namespace

Result<ClosedLoop> update_loop(const UpdateRequirements& r, const Controller& old, const ControllerUpdate& update) {
  return update_loop(r, old, {}, update);
}

Result<ClosedLoop> update_loop(const UpdateRequirements& r, const Controller& first,
                               const std::vector<FlownUpdate>& flown, const ControllerUpdate& update) {
  const Controller* running = &first;
  for (const auto& u : flown) {
    if (u.update.old_controller_hash != running->hash())
      return Failure{"the earlier update " + u.update.update_id + " is for controller " +
                     u.update.old_controller_id.value + ", not for " + running->id().value};
    running = &u.update.update_controller;
  }
  const Controller& old = *running;
  if (update.old_controller_hash != old.hash())
    return Failure{"the update is for controller " + update.old_controller_id.value + " (" +
                   update.old_controller_hash + "), not for " + old.id().value + " (" + old.hash() + ")"};
  ClosedLoop loop;
  loop.alphabet = r.alphabet;
  const LabelId begin = loop.alphabet.intern("beginUpdate");
  const LabelId stop = loop.alphabet.intern("stopOldSpec");
  const LabelId start = loop.alphabet.intern("startNewSpec");
  const LabelId reconf = loop.alphabet.intern("reconfigure");
  std::vector<const Controller*> controllers{&first, &update.update_controller};
  for (const auto& u : flown) controllers.push_back(&u.update.update_controller);
  for (const Controller* c : controllers)
    for (LabelId l = 0; l < c->alphabet().size(); ++l) loop.alphabet.intern(c->alphabet().name(l));
  loop.controllable.assign(loop.alphabet.size(), false);
  for (LabelId l : r.controllable)
    if (l < loop.controllable.size()) loop.controllable[l] = true;
  for (LabelId l : {stop, start, reconf}) loop.controllable[l] = true;
  loop.controllable[begin] = false;

  // The update's fluents, unless the model defines them (MTSA models declare them by these names).
  loop.fluents = r.fluents;
  auto fluent_named = [&](const char* name, std::vector<LabelId> on, std::vector<LabelId> off) {
    for (std::uint32_t i = 0; i < loop.fluents.size(); ++i)
      if (loop.fluents[i].name == name) return i;
    loop.fluents.push_back({name, std::move(on), std::move(off), false});
    return static_cast<std::uint32_t>(loop.fluents.size() - 1);
  };
  const auto f_stop = fluent_named("StopOldSpec", {stop}, {begin});
  const auto f_start = fluent_named("StartNewSpec", {start}, {begin});
  const auto f_reconf = fluent_named("Reconfigure", {reconf}, {begin});
  const auto f_swapped = fluent_named("@HotSwapped", {begin}, {});

  // Safety goals as monitors over every label: an action atom ends with any other action.
  std::vector<LabelId> all(loop.alphabet.size());
  for (LabelId l = 0; l < all.size(); ++l) all[l] = l;
  logic::MonitorOptions mo;
  mo.labels = all;
  auto add = [&](const std::string& name, const logic::FormulaPtr& f, bool constraint) -> Result<bool> {
    auto m = logic::build_safety_monitor(*f, loop.fluents, mo);
    if (!m) return Failure{name + ": " + m.reason()};
    loop.properties.push_back({name, constraint, std::move(m).value()});
    return true;
  };
  // After earlier updates, (1) and (2) are read from this update's hot swap on.
  const bool chained = !flown.empty();
  const auto not_stopped = chained ? both(fluent(f_swapped), logic::make_unary(logic::Op::not_, fluent(f_stop)))
                                   : logic::make_unary(logic::Op::not_, fluent(f_stop));
  for (const auto& s : r.old_safety)
    if (auto a = add("(1) old safety " + s.name + " until stopOldSpec",
                     always(implies(not_stopped, logic::invariant_body(s.formula))), s.constraint);
        !a)
      return Failure{a.reason()};
  for (const auto& s : r.transition)
    if (auto a = add("(2) transition requirement " + s.name,
                     always(chained ? implies(fluent(f_swapped), logic::invariant_body(s.formula))
                                    : logic::invariant_body(s.formula)),
                     s.constraint);
        !a)
      return Failure{a.reason()};
  for (const auto& s : r.new_safety)
    if (auto a = add("(3) new safety " + s.name + " from startNewSpec",
                     always(implies(fluent(f_start), logic::invariant_body(s.formula))), s.constraint);
        !a)
      return Failure{a.reason()};

  loop.assumptions.push_back({"the hot swap happened (beginUpdate)", fluent(f_swapped)});
  for (const auto& a : r.new_assumptions)
    loop.assumptions.push_back({a.name + " from startNewSpec", implies(fluent(f_start), a.formula)});
  loop.guarantees.push_back({"(4) the update completes (stopOldSpec, startNewSpec and reconfigure)",
                             both(both(fluent(f_stop), fluent(f_start)), fluent(f_reconf))});
  for (const auto& g : r.new_guarantees) loop.guarantees.push_back({"(3) new liveness " + g.name, g.formula});

  loop.environment = r.old_environment;
  loop.environment_parts = r.old_environment_parts;
  loop.environment_tau = r.tau;
  loop.controller = first;
  for (const auto& u : flown)
    loop.earlier.push_back({begin, u.mapping, u.update.update_controller, u.update.state_map.targets(), {}, r.tau});
  UpdatePhase phase;
  phase.begin = begin;
  phase.mapping = r.mapping_environment;
  phase.mapping_parts = r.mapping_parts;
  phase.mapping_tau = r.tau;
  phase.next = update.update_controller;
  phase.state_map = update.state_map.targets();
  loop.update = std::move(phase);
  return loop;
}

}  // namespace ama::verify
