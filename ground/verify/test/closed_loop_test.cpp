// The verifier on hand-made closed loops: each check fails where it should, and an update is
// checked from every hot-swap point with fluents read over the whole run. An environment given as
// parts gives the verdicts of its composition, built whole by lts::compose.
#include "ama/verify/closed_loop.hpp"

#include <gtest/gtest.h>

#include <random>

#include "ama/logic/automata.hpp"
#include "ama/lts/operators.hpp"
#include "ama/verify/update_loop.hpp"

namespace ama::verify {
namespace {

struct T {
  int from;
  std::string label;
  int to;
};

Lts lts(Alphabet& a, int states, const std::vector<T>& ts, int error = -1) {
  LtsBuilder b(static_cast<std::size_t>(states));
  for (const auto& t : ts)
    b.add_transition(static_cast<StateId>(t.from), a.intern(t.label), static_cast<StateId>(t.to));
  if (error >= 0) b.set_error_state(static_cast<StateId>(error));
  b.set_initial(0);
  return std::move(b).build();
}

Controller controller(const std::vector<std::pair<std::string, bool>>& actions, int states, const std::vector<T>& ts) {
  Alphabet a;
  std::vector<bool> flags;
  for (const auto& [name, c] : actions) {
    a.intern(name);
    flags.push_back(c);
  }
  LtsBuilder b(static_cast<std::size_t>(states));
  for (const auto& t : ts) b.add_transition(static_cast<StateId>(t.from), *a.find(t.label), static_cast<StateId>(t.to));
  b.set_initial(0);
  return Controller::make("C", std::move(a), std::move(flags), std::move(b).build()).value();
}

/// E: 0 -a-> 1 -u-> 0, 0 -b-> 2 -u-> 0, 0 -e-> ERROR. a, b, e controllable; []<> b.
ClosedLoop loop_with(Controller c) {
  ClosedLoop loop;
  loop.environment = lts(loop.alphabet, 4, {{0, "a", 1}, {1, "u", 0}, {0, "b", 2}, {2, "u", 0}, {0, "e", 3}}, 3);
  loop.controllable.assign(loop.alphabet.size(), false);
  for (const char* l : {"a", "b", "e"}) loop.controllable[*loop.alphabet.find(l)] = true;
  loop.guarantees.push_back({"AfterB", logic::make_action({*loop.alphabet.find("b")})});
  loop.controller = std::move(c);
  return loop;
}
const std::vector<std::pair<std::string, bool>> kActions{{"a", true}, {"b", true}, {"e", true}, {"u", false}};

TEST(ClosedLoop, EachCheck) {
  EXPECT_TRUE(verify(loop_with(controller(kActions, 2, {{0, "b", 1}, {1, "u", 0}}))).ok());
  auto error = verify(loop_with(controller(kActions, 2, {{0, "e", 1}, {0, "b", 1}, {1, "u", 0}})));
  EXPECT_EQ(error.failed, Check::error_reachable);
  EXPECT_EQ(error.trace, (std::vector<std::string>{"e"}));
  auto dead = verify(loop_with(controller(kActions, 3, {{0, "b", 1}, {1, "u", 2}})));
  EXPECT_EQ(dead.failed, Check::deadlock);
  EXPECT_EQ(dead.trace, (std::vector<std::string>{"b", "u"}));
  EXPECT_EQ(verify(loop_with(controller(kActions, 2, {{0, "b", 1}, {1, "a", 0}}))).failed,
            Check::uncontrollable_blocked);
  auto cycle = verify(loop_with(controller(kActions, 2, {{0, "a", 1}, {1, "u", 0}})));
  EXPECT_EQ(cycle.failed, Check::fair_cycle);
  EXPECT_EQ(cycle.cycle, (std::vector<std::string>{"a", "u"}));
  auto unknown = verify(loop_with(controller({{"zz", true}}, 1, {})));
  EXPECT_EQ(unknown.failed, Check::alphabet);
}

TEST(ClosedLoop, NondeterministicEnvironmentIsExploredWhole) {
  // a leads to 1 or to ERROR: a controller that plays a loses, whatever the first branch does.
  ClosedLoop loop;
  loop.environment = lts(loop.alphabet, 3, {{0, "a", 1}, {0, "a", 2}, {1, "u", 0}, {0, "b", 0}}, 2);
  loop.controllable.assign(loop.alphabet.size(), false);
  loop.controllable[*loop.alphabet.find("a")] = true;
  loop.controllable[*loop.alphabet.find("b")] = true;
  loop.controller = controller({{"a", true}, {"b", true}, {"u", false}}, 2, {{0, "a", 1}, {1, "u", 0}});
  EXPECT_EQ(verify(loop).failed, Check::error_reachable);
  loop.controller = controller({{"a", true}, {"b", true}, {"u", false}}, 1, {{0, "b", 0}});
  EXPECT_TRUE(verify(loop).ok());
}

/// E = (x -> P | y -> P), P = (go -> E | skip -> E); F = <x, y>. New safety: [](go -> F).
struct UpdateCase {
  UpdateRequirements r;
  Controller old;
  LabelId go = 0, skip = 0;

  UpdateCase() {
    Alphabet& a = r.alphabet;
    r.old_environment = lts(a, 2, {{0, "x", 1}, {0, "y", 1}, {1, "go", 0}, {1, "skip", 0}});
    // The mapping environment: E, and E again after reconfigure (from any state, once).
    r.mapping_environment = lts(a, 4,
                                {{0, "x", 1},
                                 {0, "y", 1},
                                 {1, "go", 0},
                                 {1, "skip", 0},
                                 {2, "x", 3},
                                 {2, "y", 3},
                                 {3, "go", 2},
                                 {3, "skip", 2},
                                 {0, "reconfigure", 2},
                                 {1, "reconfigure", 3}});
    go = *a.find("go");
    skip = *a.find("skip");
    r.controllable = {go, skip, *a.find("reconfigure")};
    r.fluents.push_back({"F", {*a.find("x")}, {*a.find("y")}, false});
    r.new_safety.push_back(
        {"NewSafe",
         logic::make_unary(logic::Op::always,
                           logic::make_binary(logic::Op::implies, logic::make_action({go}), logic::make_fluent(0)))});
    // The old controller always goes; it does not know F.
    old = controller({{"x", false}, {"y", false}, {"go", true}, {"skip", true}}, 2,
                     {{0, "x", 1}, {0, "y", 1}, {1, "go", 0}});
  }

  /// C': states 0 (at E) and 1 (at P) before the update's actions; `go_at_p` says whether C' goes at
  /// once at P; it stops, starts and reconfigures at P, then skips until it sees x.
  ControllerUpdate update(bool go_at_p) const {
    std::vector<T> ts{{0, "x", 1}, {0, "y", 1}};
    if (go_at_p) {
      ts.push_back({1, "stopOldSpec", 2});
      ts.push_back({2, "startNewSpec", 3});
      ts.push_back({3, "reconfigure", 4});
      ts.push_back({4, "go", 5});
    } else {
      ts.push_back({1, "stopOldSpec", 2});
      ts.push_back({2, "startNewSpec", 3});
      ts.push_back({3, "reconfigure", 4});
      ts.push_back({4, "skip", 5});
    }
    // 5: at E, F unknown; x -> 6 (F), y -> 7 (not F)
    ts.push_back({5, "x", 6});
    ts.push_back({5, "y", 7});
    ts.push_back({6, "go", 5});
    ts.push_back({7, "skip", 5});
    ControllerUpdate u;
    u.update_controller = controller({{"x", false},
                                      {"y", false},
                                      {"go", true},
                                      {"skip", true},
                                      {"stopOldSpec", true},
                                      {"startNewSpec", true},
                                      {"reconfigure", true}},
                                     8, ts);
    u.state_map = StateMap({0, 1});
    u.old_controller_id = old.id();
    u.old_controller_hash = old.hash();
    return u;
  }
};

TEST(UpdateLoop, FluentsAreReadOverTheWholeRunOldPartIncluded) {
  UpdateCase c;
  auto good = update_loop(c.r, c.old, c.update(false));
  ASSERT_TRUE(good.ok()) << good.reason();
  const auto ok = verify(good.value());
  EXPECT_TRUE(ok.ok()) << ok.message;
  // Going at once after the update's actions is wrong when the old part ended with y.
  auto bad = update_loop(c.r, c.old, c.update(true));
  ASSERT_TRUE(bad.ok());
  const auto report = verify(bad.value());
  EXPECT_EQ(report.failed, Check::error_reachable) << report.message;
  EXPECT_NE(report.message.find("NewSafe"), std::string::npos) << report.message;
  EXPECT_EQ(report.trace,
            (std::vector<std::string>{"y", "beginUpdate", "stopOldSpec", "startNewSpec", "reconfigure", "go"}));
}

TEST(UpdateLoop, RefusesAnUpdateForAnotherController) {
  UpdateCase c;
  auto u = c.update(false);
  u.old_controller_hash = "sha256:0";
  EXPECT_FALSE(update_loop(c.r, c.old, u).ok());
  auto short_map = c.update(false);
  short_map.state_map = StateMap({0});
  auto loop = update_loop(c.r, c.old, short_map);
  ASSERT_TRUE(loop.ok());
  EXPECT_EQ(verify(loop.value()).failed, Check::alphabet);
}

TEST(UpdateLoop, AnUpdateThatNeverCompletesIsAFairCycle) {
  UpdateCase c;
  auto u = c.update(false);
  // C' that never reconfigures: skips forever.
  u.update_controller =
      controller({{"x", false}, {"y", false}, {"skip", true}}, 2, {{0, "x", 1}, {0, "y", 1}, {1, "skip", 0}});
  auto loop = update_loop(c.r, c.old, u);
  ASSERT_TRUE(loop.ok());
  const auto report = verify(loop.value());
  EXPECT_EQ(report.failed, Check::fair_cycle) << report.message;
  EXPECT_NE(report.message.find("update completes"), std::string::npos) << report.message;
}

/// The loop with its environment_parts composed whole into `environment`.
ClosedLoop composed(ClosedLoop loop) {
  std::vector<const Lts*> parts;
  for (const auto& p : loop.environment_parts) parts.push_back(&p);
  // lts::compose needs a tau; without one, a label no part has.
  const LabelId tau =
      loop.environment_tau == 0xFFFFFFFFU ? static_cast<LabelId>(loop.alphabet.size()) : loop.environment_tau;
  auto whole = lts::compose(parts, tau);
  EXPECT_TRUE(whole.ok());
  loop.environment = std::move(whole).value();
  loop.environment_parts.clear();
  return loop;
}

/// Both forms explore isomorphic closed loops in the same order when the environment moves to one
/// state per label: every figure of the report agrees.
void expect_same_report(const Report& parts, const Report& whole) {
  EXPECT_EQ(parts.failed, whole.failed);
  EXPECT_EQ(parts.message, whole.message);
  EXPECT_EQ(parts.trace, whole.trace);
  EXPECT_EQ(parts.cycle, whole.cycle);
  EXPECT_EQ(parts.product_states, whole.product_states);
  EXPECT_EQ(parts.product_transitions, whole.product_transitions);
  EXPECT_EQ(parts.environment_states, whole.environment_states);
}

/// Arm: grab, an internal step t, then drop (uncontrollable). Belt: move, then grab; moving again
/// before the grab jams it (ERROR). The belt has t in its alphabet without offering it.
ClosedLoop arm_and_belt(const std::vector<T>& controller_moves, int controller_states) {
  ClosedLoop loop;
  auto& a = loop.alphabet;
  loop.environment_parts.push_back(lts(a, 3, {{0, "grab", 1}, {1, "t", 2}, {2, "drop", 0}}));
  const Lts belt = lts(a, 3, {{0, "move", 1}, {1, "grab", 0}, {1, "move", 2}}, 2);
  loop.environment_parts.push_back(lts::extend_alphabet(belt, {*a.find("t")}));
  loop.environment_tau = *a.find("t");
  loop.controllable.assign(a.size(), false);
  loop.controllable[*a.find("grab")] = true;
  loop.controllable[*a.find("move")] = true;
  loop.guarantees.push_back({"Dropped", logic::make_action({*a.find("drop")})});
  loop.controller = controller({{"grab", true}, {"move", true}, {"drop", false}}, controller_states, controller_moves);
  return loop;
}

TEST(EnvironmentParts, SharedLabelsSynchroniseAndErrorIsReachedOnlyWhereTheLoopGoes) {
  // Moves, grabs (with the belt), the arm drops: the belt never jams.
  const auto good = arm_and_belt({{0, "move", 1}, {1, "grab", 2}, {2, "drop", 0}}, 3);
  const auto ok = verify(good);
  EXPECT_TRUE(ok.ok()) << ok.message;
  const auto good_whole = composed(good);
  expect_same_report(ok, verify(good_whole));
  // The loop meets (0,0), (0,1), (1,0) and (2,0); the composition also has (1,1), (2,1) and ERROR.
  EXPECT_EQ(ok.environment_states, 4U);
  EXPECT_EQ(good_whole.environment.num_states(), 7U);
  // Moving twice jams the belt.
  const auto jam = arm_and_belt({{0, "move", 1}, {1, "move", 2}, {2, "grab", 0}}, 3);
  const auto error = verify(jam);
  EXPECT_EQ(error.failed, Check::error_reachable);
  EXPECT_EQ(error.trace, (std::vector<std::string>{"move", "move"}));
  expect_same_report(error, verify(composed(jam)));
  // Grabbing first: the belt, which reads grab, does not offer it yet.
  const auto early = arm_and_belt({{0, "grab", 1}, {1, "move", 0}}, 2);
  const auto dead = verify(early);
  EXPECT_EQ(dead.failed, Check::deadlock);
  EXPECT_TRUE(dead.trace.empty());
  expect_same_report(dead, verify(composed(early)));
  // As tau, t moves the arm alone although the belt reads it; as an ordinary label the belt blocks
  // it, and the arm never gets to drop.
  auto no_tau = good;
  no_tau.environment_tau = 0xFFFFFFFFU;
  const auto synchronised = verify(no_tau);
  EXPECT_EQ(synchronised.failed, Check::deadlock);
  EXPECT_EQ(synchronised.trace, (std::vector<std::string>{"move", "grab"}));
  expect_same_report(synchronised, verify(composed(no_tau)));
}

TEST(EnvironmentParts, AnUpdateRunsOverAnEnvironmentGivenAsParts) {
  // E split in two: E itself and a part that only reads go (always offering it), same product.
  for (const bool go_at_p : {false, true}) {
    UpdateCase c;
    auto loop = update_loop(c.r, c.old, c.update(go_at_p));
    ASSERT_TRUE(loop.ok());
    ClosedLoop whole = loop.value();
    ClosedLoop split = whole;
    split.environment_parts.push_back(whole.environment);
    split.environment_parts.push_back(lts(split.alphabet, 1, {{0, "go", 0}}));
    split.environment = Lts();
    const auto report = verify(split);
    EXPECT_EQ(report.ok(), !go_at_p) << report.message;
    expect_same_report(report, verify(whole));
  }
}

TEST(EnvironmentParts, OnlyTheStatesTheControllerReachesAreExplored) {
  // Three counters 0..4 with a reset, all controllable; the controller only counts the first one.
  ClosedLoop loop;
  auto& a = loop.alphabet;
  for (const char* i : {"0", "1", "2"}) {
    const std::string inc = std::string("inc") + i, reset = std::string("reset") + i;
    loop.environment_parts.push_back(lts(a, 5, {{0, inc, 1}, {1, inc, 2}, {2, inc, 3}, {3, inc, 4}, {4, reset, 0}}));
  }
  loop.controllable.assign(a.size(), true);
  loop.controller = controller({{"inc0", true}, {"reset0", true}}, 5,
                               {{0, "inc0", 1}, {1, "inc0", 2}, {2, "inc0", 3}, {3, "inc0", 4}, {4, "reset0", 0}});
  const auto whole = composed(loop);
  ASSERT_EQ(whole.environment.num_states(), 125U);
  const auto report = verify(loop);
  ASSERT_TRUE(report.ok()) << report.message;
  EXPECT_EQ(report.environment_states, 5U);
  EXPECT_LT(report.environment_states, whole.environment.num_states());
  expect_same_report(report, verify(whole));
}

TEST(EnvironmentParts, AgreesWithTheWholeCompositionOnRandomLoops) {
  std::mt19937 rng(20261217);
  auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const std::vector<std::string> pool{"a", "b", "c", "d", "e", "f"};
  int ok = 0, failed = 0, exact = 0;
  for (int round = 0; round < 300; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    ClosedLoop loop;
    auto& al = loop.alphabet;
    for (const auto& n : pool) al.intern(n);
    loop.environment_tau = al.intern("tau");
    loop.controllable.assign(al.size(), false);
    for (LabelId l = 0; l < pool.size(); ++l) loop.controllable[l] = chance(0.5);
    // 2-4 parts over random alphabets, some nondeterminism, some with an ERROR.
    const std::size_t nparts = 2 + pick(3);
    for (std::size_t p = 0; p < nparts; ++p) {
      const std::size_t states = 2 + pick(4);
      const bool error = chance(0.3);
      std::vector<LabelId> alpha;
      for (LabelId l = 0; l < pool.size(); ++l)
        if (chance(0.45)) alpha.push_back(l);
      if (alpha.empty()) alpha.push_back(static_cast<LabelId>(pick(pool.size())));
      if (chance(0.3)) alpha.push_back(loop.environment_tau);
      LtsBuilder b(states + (error ? 1 : 0));
      for (StateId s = 0; s < states; ++s)
        for (LabelId l : alpha) {
          if (!chance(0.55)) continue;
          const int copies = chance(0.15) ? 2 : 1;
          for (int k = 0; k < copies; ++k)
            b.add_transition(s, l,
                             error && chance(0.08) ? static_cast<StateId>(states) : static_cast<StateId>(pick(states)));
        }
      for (LabelId l : alpha) b.add_label(l);
      if (error) b.set_error_state(static_cast<StateId>(states));
      b.set_initial(0);
      loop.environment_parts.push_back(std::move(b).build());
    }
    // A deterministic controller over a subset of the labels, with the model's flags.
    {
      Alphabet ca;
      std::vector<bool> flags;
      std::vector<LabelId> named;
      for (LabelId l = 0; l < pool.size(); ++l)
        if (chance(0.6)) {
          ca.intern(pool[l]);
          flags.push_back(loop.controllable[l]);
          named.push_back(l);
        }
      const std::size_t states = 1 + pick(4);
      LtsBuilder b(states);
      for (StateId s = 0; s < states; ++s)
        for (LabelId k = 0; k < named.size(); ++k)
          if (chance(0.6)) b.add_transition(s, k, static_cast<StateId>(pick(states)));
      b.set_initial(0);
      loop.controller = Controller::make("C", std::move(ca), std::move(flags), std::move(b).build()).value();
    }
    // Occasionally a safety property or a constraint: a small deterministic monitor.
    if (chance(0.3)) {
      const LabelId x = static_cast<LabelId>(pick(pool.size())), y = static_cast<LabelId>(pick(pool.size()));
      LtsBuilder b(3);
      for (StateId s = 0; s < 2; ++s)
        for (LabelId l : {x, y})
          if (chance(0.85)) b.add_transition(s, l, chance(0.2) ? 2 : static_cast<StateId>(pick(2)));
      b.add_label(x);
      b.add_label(y);
      b.set_error_state(2);
      b.set_initial(0);
      loop.properties.push_back({"P", chance(0.3), std::move(b).build()});
    }
    // Occasionally a liveness guarantee on a fluent or an action, perhaps under an assumption.
    if (chance(0.35)) {
      const LabelId on = static_cast<LabelId>(pick(pool.size())), off = static_cast<LabelId>(pick(pool.size()));
      if (on != off) {
        loop.fluents.push_back({"F", {on}, {off}, chance(0.5)});
        loop.guarantees.push_back({"G", logic::make_fluent(0)});
      } else {
        loop.guarantees.push_back({"G", logic::make_action({on})});
      }
      if (chance(0.3)) loop.assumptions.push_back({"A", logic::make_action({static_cast<LabelId>(pick(pool.size()))})});
    }
    const ClosedLoop whole = composed(loop);
    const auto by_parts = verify(loop);
    const auto by_whole = verify(whole);
    (by_whole.ok() ? ok : failed) += 1;
    bool deterministic = true;
    for (StateId s = 0; s < whole.environment.num_states(); ++s) {
      const auto row = whole.environment.out(s);
      for (std::size_t k = 1; k < row.size(); ++k) deterministic = deterministic && row[k - 1].label != row[k].label;
    }
    if (deterministic) {
      ++exact;
      expect_same_report(by_parts, by_whole);
      continue;
    }
    // Several targets per label are numbered apart by the two forms, so the exploration order
    // differs. When the whole closed loop is explored (it holds, or only a cycle fails) both see
    // the same one; a failing safety check stops at some state of the first bad breadth-first
    // layer, so the layer agrees, not the state nor the check.
    ASSERT_EQ(by_parts.ok(), by_whole.ok()) << by_parts.message << " / " << by_whole.message;
    ASSERT_EQ(by_parts.failed == Check::fair_cycle, by_whole.failed == Check::fair_cycle);
    if (by_whole.ok() || by_whole.failed == Check::fair_cycle) {
      EXPECT_EQ(by_parts.message, by_whole.message);
      EXPECT_EQ(by_parts.product_states, by_whole.product_states);
      EXPECT_EQ(by_parts.product_transitions, by_whole.product_transitions);
      EXPECT_EQ(by_parts.environment_states, by_whole.environment_states);
      continue;
    }
    auto layer = [](const Report& r) { return r.trace.size() - (r.failed == Check::error_reachable ? 1 : 0); };
    EXPECT_EQ(layer(by_parts), layer(by_whole)) << by_parts.message << " / " << by_whole.message;
  }
  std::cout << ok << " loops hold, " << failed << " fail, " << exact << " with one target per label\n";
  EXPECT_GT(ok, 30);
  EXPECT_GT(failed, 30);
  EXPECT_GT(exact, 30);
  EXPECT_LT(exact, 270);
}

}  // namespace
}  // namespace ama::verify
