// The verifier on hand-made closed loops: each check fails where it should, and an update is
// checked from every hot-swap point with fluents read over the whole run.
#include "ama/verify/closed_loop.hpp"

#include <gtest/gtest.h>

#include "ama/logic/automata.hpp"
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

}  // namespace
}  // namespace ama::verify
