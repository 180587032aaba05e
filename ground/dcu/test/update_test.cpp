#include "ama/dcu/update.hpp"

#include <gtest/gtest.h>

#include <set>

#include "ama/logic/automata.hpp"

namespace ama::dcu {
namespace {

using synthesis::FluentFormula;

// A drone on a line of cells 0..n-1: at(i) --go[j]--> moving(j) --arrived[j]--> at(j), j a neighbour.
struct Line {
  Alphabet alpha;
  std::vector<LabelId> go, arrived;
  std::vector<logic::Fluent> at;  // At[i] = <arrived[i], go[*]>
};

Line make_line_alphabet(int n) {
  Line l;
  for (int i = 0; i < n; ++i) {
    l.go.push_back(l.alpha.intern("go[" + std::to_string(i) + "]"));
    l.arrived.push_back(l.alpha.intern("arrived[" + std::to_string(i) + "]"));
  }
  for (int i = 0; i < n; ++i) {
    logic::Fluent f{"At[" + std::to_string(i) + "]", {l.arrived[i]}, l.go, i == 0};
    std::sort(f.terminating.begin(), f.terminating.end());
    l.at.push_back(f);
  }
  return l;
}

// States: 2i = at(i), 2i+1 = moving to i. `offset` shifts state numbers (to build two copies).
void add_line_moves(LtsBuilder& b, const Line& l, int n, StateId offset) {
  for (int i = 0; i < n; ++i) {
    for (int j : {i - 1, i + 1})
      if (j >= 0 && j < n) b.add_transition(offset + 2 * i, l.go[j], offset + 2 * j + 1);
    b.add_transition(offset + 2 * i + 1, l.arrived[i], offset + 2 * i);
  }
}

Lts line_env(const Line& l, int n) {
  LtsBuilder b(2 * n);
  add_line_moves(b, l, n, 0);
  return std::move(b).build();
}

// E interrupted by reconfigure into an identical E', at every state.
Lts line_mapping_env(Line& l, int n) {
  const LabelId reconf = l.alpha.intern(kReconfigure);
  LtsBuilder b(4 * n);
  add_line_moves(b, l, n, 0);
  add_line_moves(b, l, n, 2 * n);
  for (int s = 0; s < 2 * n; ++s) b.add_transition(s, reconf, 2 * n + s);
  return std::move(b).build();
}

logic::FormulaPtr fluent_formula(std::uint32_t i) {
  auto f = std::make_shared<logic::Formula>();
  f->op = logic::Op::fluent;
  f->fluent_index = i;
  return f;
}
logic::FormulaPtr unary(logic::Op op, logic::FormulaPtr a) {
  auto f = std::make_shared<logic::Formula>();
  f->op = op;
  f->lhs = std::move(a);
  return f;
}

// Patrol of cells `targets` on a line of n cells, avoiding `forbidden` ([]!At[k]).
synthesis::GameSpec patrol_spec(const Line& l, int n, const std::vector<int>& targets,
                                const std::vector<int>& forbidden) {
  synthesis::GameSpec s;
  s.name = "Patrol";
  s.alphabet = l.alpha;
  s.plant = line_env(l, n);
  for (const auto& f : l.at) s.fluents.push_back({f.name, f.initiating, f.terminating, f.initially});
  s.controllable.assign(l.alpha.size(), false);
  for (auto g : l.go) s.controllable[g] = true;
  for (int t : targets)
    s.guarantees.push_back({"At" + std::to_string(t), FluentFormula::fluent(static_cast<std::uint32_t>(t))});
  // Forbidden cells as a monitor: go[k] leads to ERROR.
  for (int k : forbidden) {
    LtsBuilder m(2);
    m.set_error_state(1);
    m.add_transition(0, l.go[k], 1);
    s.monitors.push_back({"NoFly" + std::to_string(k), synthesis::Monitor::Kind::safety, std::move(m).build()});
  }
  return s;
}

TEST(SafetyMonitor, InvariantOverFluent) {
  Line l = make_line_alphabet(3);
  std::vector<LabelId> labels;
  for (LabelId i = 0; i < l.alpha.size(); ++i) labels.push_back(i);
  // [] !At[2]
  auto m = logic::build_safety_monitor(*unary(logic::Op::always, unary(logic::Op::not_, fluent_formula(2))), l.at, [&] {
    logic::MonitorOptions o;
    o.labels = labels;
    return o;
  }());
  ASSERT_TRUE(m.ok()) << m.reason();
  const Lts& lts = m.value();
  ASSERT_TRUE(lts.error_state().has_value());
  // arrived[2] violates at once; go[2] does not.
  EXPECT_TRUE(lts.is_error(*lts.successor(lts.initial(), l.arrived[2])));
  EXPECT_FALSE(lts.is_error(*lts.successor(lts.initial(), l.go[2])));
  // Complete on its labels outside ERROR.
  for (StateId s = 0; s < lts.num_states(); ++s)
    if (!lts.is_error(s)) {
      EXPECT_EQ(lts.out(s).size(), labels.size());
    }
}

TEST(SafetyMonitor, WeakUntilObligation) {
  Line l = make_line_alphabet(2);
  std::vector<LabelId> labels;
  for (LabelId i = 0; i < l.alpha.size(); ++i) labels.push_back(i);
  // [](go[1] -> (!go[0] W arrived[1])) : after go[1], no go[0] until arrived[1]
  auto act = [&](LabelId x) {
    auto f = std::make_shared<logic::Formula>();
    f->op = logic::Op::action;
    f->labels = {x};
    return logic::FormulaPtr(f);
  };
  auto w = std::make_shared<logic::Formula>();
  w->op = logic::Op::weak_until;
  w->lhs = unary(logic::Op::not_, act(l.go[0]));
  w->rhs = act(l.arrived[1]);
  auto imp = std::make_shared<logic::Formula>();
  imp->op = logic::Op::implies;
  imp->lhs = act(l.go[1]);
  imp->rhs = w;
  auto m = logic::build_safety_monitor(*unary(logic::Op::always, imp), l.at, [&] {
    logic::MonitorOptions o;
    o.labels = labels;
    return o;
  }());
  ASSERT_TRUE(m.ok()) << m.reason();
  const Lts& lts = m.value();
  auto run = [&](std::vector<LabelId> word) {
    StateId s = lts.initial();
    for (auto x : word) {
      auto n = lts.successor(s, x);
      if (!n) return false;
      s = *n;
      if (lts.is_error(s)) return true;
    }
    return false;
  };
  EXPECT_FALSE(run({l.go[1], l.arrived[1], l.go[0]}));
  EXPECT_TRUE(run({l.go[1], l.go[0]}));
  EXPECT_FALSE(run({l.go[0], l.go[1], l.arrived[1]}));
}

// Follows `c` from `s` for `steps` steps: controllable actions as the controller offers them (first),
// uncontrollable ones chosen round-robin; returns the action names.
std::vector<std::string> simulate(const Controller& c, StateId s, int steps) {
  std::vector<std::string> trace;
  int turn = 0;
  for (int i = 0; i < steps; ++i) {
    auto out = c.lts().out(s);
    if (out.empty()) break;
    const auto& e = out[static_cast<std::size_t>(turn++) % out.size()];
    trace.push_back(c.alphabet().name(e.label));
    s = e.target;
  }
  return trace;
}

TEST(Update, PatrolToPatrolOnALineFromEveryState) {
  const int n = 5;
  Line l = make_line_alphabet(n);
  auto old_spec = patrol_spec(l, n, {0, 2}, {4});
  auto old = synthesis::synthesise(old_spec);
  ASSERT_TRUE(old.ok()) << old.reason();
  ASSERT_TRUE(old.value().realizable);
  UpdateProblem p;
  p.name = "Upd";
  p.mapping_environment = line_mapping_env(l, n);
  p.alphabet = l.alpha;
  p.fluents = l.at;
  p.old_controller = *old.value().controller;
  p.old_environment = line_env(l, n);
  for (auto g : l.go) p.controllable.push_back(g);
  // old: never At[4]; new: never At[0], patrol 3 and 4
  auto never = [&](int k) {
    return unary(logic::Op::always, unary(logic::Op::not_, fluent_formula(static_cast<std::uint32_t>(k))));
  };
  p.old_safety = {{"NoFlyOld", never(4)}};
  p.new_safety = {{"NoFlyNew", never(0)}};
  p.new_guarantees = {{"At3", FluentFormula::fluent(3)}, {"At4", FluentFormula::fluent(4)}};
  auto r = solve_update(p);
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value();
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(o.verification.has_value());
  EXPECT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const auto& u = *o.update;
  EXPECT_EQ(u.state_map.size(), p.old_controller.lts().num_states());
  EXPECT_EQ(u.old_controller_hash, p.old_controller.hash());
  // From every old state, C' completes the update and then visits 3 and 4 again and again.
  for (StateId c = 0; c < p.old_controller.lts().num_states(); ++c) {
    const auto trace = simulate(u.update_controller, u.state_map.at(c), 60);
    std::set<std::string> seen(trace.begin(), trace.end());
    EXPECT_TRUE(seen.count(kStopOldSpec) && seen.count(kStartNewSpec) && seen.count(kReconfigure)) << "from " << c;
    EXPECT_TRUE(seen.count("arrived[3]") && seen.count("arrived[4]")) << "from " << c;
    // After startNewSpec the drone never arrives at cell 0.
    auto it = std::find(trace.begin(), trace.end(), kStartNewSpec);
    ASSERT_NE(it, trace.end());
    EXPECT_EQ(std::find(it, trace.end(), "arrived[0]"), trace.end()) << "from " << c;
  }
  // Deterministic: the same problem gives the same update, byte for byte.
  auto again = solve_update(p);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value().update->update_controller.hash(), u.update_controller.hash());
  EXPECT_EQ(again.value().update->state_map, u.state_map);
}

TEST(Update, InconsistentGoalsNeedATransitionRequirement) {
  // The paper's Example 3 on a line: the old mission patrols 0 and 2 and may not enter 3 or 4;
  // the new one patrols 3 and 4 and may not enter 0, 1 or 2. No cell satisfies both, so with
  // Theta_empty = [](!StopOldSpec || StartNewSpec) the update is unrealizable; with no Theta, or
  // with [](StopOldSpec -> ((At[2] || At[3]) W StartNewSpec)), it is realizable.
  const int n = 5;
  Line l = make_line_alphabet(n);
  auto old = synthesis::synthesise(patrol_spec(l, n, {0, 2}, {3, 4}));
  ASSERT_TRUE(old.ok() && old.value().realizable);
  UpdateProblem p;
  p.name = "Upd";
  p.mapping_environment = line_mapping_env(l, n);
  p.alphabet = l.alpha;
  p.fluents = l.at;
  p.old_controller = *old.value().controller;
  p.old_environment = line_env(l, n);
  for (auto g : l.go) p.controllable.push_back(g);
  auto never = [&](int k) {
    return unary(logic::Op::always, unary(logic::Op::not_, fluent_formula(static_cast<std::uint32_t>(k))));
  };
  p.old_safety = {{"NoFlyOld3", never(3)}, {"NoFlyOld4", never(4)}};
  for (int k = 0; k < 3; ++k) p.new_safety.push_back({"NoFlyNew" + std::to_string(k), never(k)});
  p.new_guarantees = {{"At3", FluentFormula::fluent(3)}, {"At4", FluentFormula::fluent(4)}};
  const LabelId stop = p.alphabet.intern(kStopOldSpec), start = p.alphabet.intern(kStartNewSpec),
                begin = p.alphabet.intern(kBeginUpdate);
  p.fluents.push_back({"StopOldSpec", {stop}, {begin}, false});
  p.fluents.push_back({"StartNewSpec", {start}, {begin}, false});
  const auto so = static_cast<std::uint32_t>(p.fluents.size() - 2), sn = so + 1;
  auto binary = [](logic::Op op, logic::FormulaPtr a, logic::FormulaPtr b) {
    auto f = std::make_shared<logic::Formula>();
    f->op = op;
    f->lhs = std::move(a);
    f->rhs = std::move(b);
    return logic::FormulaPtr(f);
  };
  p.transition = {
      {"ThetaEmpty", unary(logic::Op::always,
                           binary(logic::Op::or_, unary(logic::Op::not_, fluent_formula(so)), fluent_formula(sn)))}};
  auto r = solve_update(p);
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_FALSE(r.value().realizable);
  // Safety can be kept forever by never switching: what fails is the completion of the update.
  EXPECT_EQ(r.value().failed_part, "(4) update completion: stopOldSpec, startNewSpec and reconfigure")
      << r.value().reason();

  p.transition.clear();
  auto r2 = solve_update(p);
  ASSERT_TRUE(r2.ok()) << r2.reason();
  EXPECT_TRUE(r2.value().realizable) << r2.value().reason();
  ASSERT_TRUE(ama::synthesis::verified(r2.value().verification));

  // InCorridor: last arrived at 2 or 3 (stays true while flying between them).
  p.fluents.push_back({"InCorridor", {l.arrived[2], l.arrived[3]}, {l.arrived[0], l.arrived[1], l.arrived[4]}, false});
  std::sort(p.fluents.back().initiating.begin(), p.fluents.back().initiating.end());
  std::sort(p.fluents.back().terminating.begin(), p.fluents.back().terminating.end());
  const auto corridor_fluent = static_cast<std::uint32_t>(p.fluents.size() - 1);
  auto corridor = binary(logic::Op::weak_until, fluent_formula(corridor_fluent), fluent_formula(sn));
  p.transition = {{"Corridor", unary(logic::Op::always, binary(logic::Op::implies, fluent_formula(so), corridor))}};
  auto r3 = solve_update(p);
  ASSERT_TRUE(r3.ok()) << r3.reason();
  ASSERT_TRUE(r3.value().realizable) << r3.value().reason();
  ASSERT_TRUE(ama::synthesis::verified(r3.value().verification));
  // Between stopOldSpec and startNewSpec the drone only arrives at 2 or 3.
  const auto& u = *r3.value().update;
  for (StateId c = 0; c < p.old_controller.lts().num_states(); ++c) {
    const auto trace = simulate(u.update_controller, u.state_map.at(c), 40);
    auto a = std::find(trace.begin(), trace.end(), kStopOldSpec);
    auto b = std::find(trace.begin(), trace.end(), kStartNewSpec);
    ASSERT_NE(a, trace.end());
    ASSERT_NE(b, trace.end());
    for (auto it = a; it < b; ++it)
      EXPECT_TRUE(it->rfind("arrived[", 0) != 0 || *it == "arrived[2]" || *it == "arrived[3]") << *it << " from " << c;
  }
}

}  // namespace
}  // namespace ama::dcu
