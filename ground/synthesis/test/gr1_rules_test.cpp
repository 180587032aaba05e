// One hand-made game per rule of the semantics; every synthesised controller is verified.
#include <gtest/gtest.h>

#include "ama/synthesis/synthesise.hpp"
#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

using test::T;

SynthesisOutcome run(const GameSpec& spec) {
  auto r = synthesise(spec);
  EXPECT_TRUE(r.ok()) << r.reason();
  SynthesisOutcome out = std::move(r).value();
  if (out.realizable) {
    EXPECT_TRUE(out.controller.has_value());
    EXPECT_TRUE(out.verification.has_value());
    if (out.verification) {
      EXPECT_TRUE(ama::synthesis::verified(out.verification)) << ama::synthesis::describe(out.verification);
    }
  } else {
    EXPECT_FALSE(out.controller.has_value());
    EXPECT_TRUE(out.explanation.has_value());
  }
  return out;
}

// GR1Test10 of the corpus: a | c from A0; b, d uncontrollable follow-ups.
GameSpec choice_spec(const std::vector<std::string>& controllable) {
  GameSpec spec;
  spec.name = "C";
  spec.plant = test::make_lts(spec, 3, {{0, "a", 1}, {0, "c", 2}, {1, "b", 0}, {2, "d", 0}});
  test::set_controllable(spec, controllable);
  const auto f1 = test::add_action_fluent(spec, "b");
  const auto f2 = test::add_action_fluent(spec, "d");
  test::add_guarantee(spec, "S1", FluentFormula::fluent(f1));
  test::add_guarantee(spec, "S2", FluentFormula::fluent(f2));
  return spec;
}

TEST(Gr1Rules, ControllerAlternatesBetweenGoals) {
  const auto out = run(choice_spec({"a", "c"}));
  EXPECT_TRUE(out.realizable);
  // Memory: the controller must remember which goal comes next, so it needs more than the 3 plant states.
  EXPECT_GT(out.controller_states, 3U);
}

TEST(Gr1Rules, EnvironmentChoosesWhenItOwnsTheChoice) {
  const auto out = run(choice_spec({"b", "d"}));
  EXPECT_FALSE(out.realizable);
  ASSERT_TRUE(out.explanation);
  EXPECT_EQ(out.explanation->kind, LossKind::liveness);
  EXPECT_FALSE(out.explanation->cycle.empty());
}

TEST(Gr1Rules, MixedStatesBelongToTheEnvironment) {
  // GR1Test3: A1 offers b (uncontrollable) and c (controllable); the environment decides.
  GameSpec spec;
  spec.plant = test::make_lts(spec, 4, {{0, "a", 1}, {1, "b", 2}, {1, "c", 3}, {2, "d", 0}, {3, "e", 0}});
  test::set_controllable(spec, {"a", "c"});
  const auto fa = test::add_action_fluent(spec, "a");
  const auto fd = test::add_action_fluent(spec, "d");
  test::add_guarantee(spec, "S1", FluentFormula::fluent(fa));
  test::add_guarantee(spec, "S2", FluentFormula::fluent(fd));
  EXPECT_TRUE(run(spec).realizable);  // b is taken by the environment, d follows
  // Asking for e (only after the controllable c) fails: the environment always takes b.
  GameSpec want_e = spec;
  want_e.guarantees.clear();
  const auto fe = test::add_action_fluent(want_e, "e");
  test::add_guarantee(want_e, "S3", FluentFormula::fluent(fe));
  const auto out = run(want_e);
  EXPECT_FALSE(out.realizable);
  EXPECT_EQ(out.explanation->failed_part, "S3");
}

TEST(Gr1Rules, DeadEndsLose) {
  // The controller can pick a (loop) or s (to a dead end); with only a dead end it loses.
  GameSpec spec;
  spec.plant = test::make_lts(spec, 2, {{0, "a", 0}, {0, "s", 1}});
  test::set_controllable(spec, {"a", "s"});
  auto out = run(spec);
  EXPECT_TRUE(out.realizable);
  // 0 --u--> 1 --s--> 2, and 2 has no action: the environment's u leads to a forced dead end.
  GameSpec forced;
  forced.plant = test::make_lts(forced, 3, {{0, "u", 1}, {1, "s", 2}});
  test::set_controllable(forced, {"s"});
  out = run(forced);
  EXPECT_FALSE(out.realizable);
  ASSERT_TRUE(out.explanation);
  EXPECT_EQ(out.explanation->kind, LossKind::safety);
  EXPECT_NE(out.explanation->ending.find("dead end"), std::string::npos);
  EXPECT_EQ(out.explanation->trace, (std::vector<std::string>{"u", "s"}));
}

TEST(Gr1Rules, ErrorThroughAnUncontrollableActionLoses) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 3, {{0, "go", 1}, {0, "stay", 0}, {1, "fail", 2}, {1, "back", 0}}, 2);
  test::set_controllable(spec, {"go", "stay"});
  // go leads to a state where the environment may fail into ERROR: the controller must stay.
  auto out = run(spec);
  EXPECT_TRUE(out.realizable);
  // A goal that needs go is lost on liveness: staying is safe, but never reaches the goal.
  GameSpec need_go = spec;
  const auto f = test::add_action_fluent(need_go, "back");
  test::add_guarantee(need_go, "Back", FluentFormula::fluent(f));
  out = run(need_go);
  EXPECT_FALSE(out.realizable);
  EXPECT_EQ(out.explanation->kind, LossKind::liveness);
  // When the environment moves first, ERROR is forced.
  GameSpec env_first;
  env_first.plant = test::make_lts(env_first, 3, {{0, "fail", 2}, {0, "ok", 1}, {1, "go", 0}}, 2);
  test::set_controllable(env_first, {"go"});
  out = run(env_first);
  EXPECT_FALSE(out.realizable);
  EXPECT_EQ(out.explanation->kind, LossKind::safety);
  EXPECT_EQ(out.explanation->trace, (std::vector<std::string>{"fail"}));
  EXPECT_NE(out.explanation->ending.find("plant"), std::string::npos);
  EXPECT_NE(out.explanation->summary().find("safety"), std::string::npos);
}

TEST(Gr1Rules, SafetyPropertyThroughAControllableActionIsAvoided) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 1, {{0, "a", 0}, {0, "b", 0}});
  test::set_controllable(spec, {"a", "b"});
  spec.monitors.push_back(
      Monitor{"NoB", Monitor::Kind::safety, test::make_lts(spec, 2, {{0, "b", 1}, {0, "a", 0}}, 1)});
  const auto out = run(spec);
  ASSERT_TRUE(out.realizable);
  const auto& c = *out.controller;
  for (const auto& e : c.lts().edges()) EXPECT_NE(c.alphabet().name(e.label), "b");
  // If b were uncontrollable, the property could be violated.
  GameSpec unc = spec;
  unc.controllable.assign(unc.alphabet.size(), false);
  test::set_controllable(unc, {"a"});
  const auto lost = run(unc);
  EXPECT_FALSE(lost.realizable);
  EXPECT_NE(lost.explanation->ending.find("NoB"), std::string::npos);
}

TEST(Gr1Rules, AssumptionsMakeAGoalAchievable) {
  // GR1Test45 shape: the environment picks up or down; the controller needs c1..c4 each infinitely
  // often; c3/c4 only after up, c1/c2 only after down. Without assumptions the environment can
  // always pick up; with []<>up and []<>down it cannot.
  GameSpec spec;
  spec.plant = test::make_lts(spec, 7,
                              {{0, "u1", 1},
                               {0, "u2", 4},
                               {1, "up1", 2},
                               {2, "c3", 3},
                               {2, "c4", 3},
                               {3, "up3", 0},
                               {4, "down1", 5},
                               {5, "c1", 6},
                               {5, "c2", 6},
                               {6, "down3", 0}});
  test::set_controllable(spec, {"c1", "c2", "c3", "c4"});
  for (const char* c : {"c1", "c2", "c3", "c4"}) {
    const auto f = test::add_action_fluent(spec, c);
    test::add_guarantee(spec, std::string("S_") + c, FluentFormula::fluent(f));
  }
  auto out = run(spec);
  EXPECT_FALSE(out.realizable);
  const auto up = test::add_action_fluent(spec, "u1");
  const auto down = test::add_action_fluent(spec, "u2");
  test::add_assumption(spec, "A1", FluentFormula::fluent(up));
  test::add_assumption(spec, "A2", FluentFormula::fluent(down));
  out = run(spec);
  EXPECT_TRUE(out.realizable);
}

TEST(Gr1Rules, AssumptionTheEnvironmentCanMeetDoesNotHelp) {
  // GRTest39: after a, the controller must play a1 and the goal FG = <a, a1> never holds again.
  GameSpec spec;
  spec.plant =
      test::make_lts(spec, 5, {{0, "a", 1}, {0, "na", 3}, {1, "a1", 2}, {2, "a2", 1}, {3, "na1", 4}, {4, "na2", 3}});
  test::set_controllable(spec, {"a1"});
  const auto fa = test::add_action_fluent(spec, "a1");
  const auto fg = test::add_fluent(spec, "FG", {"a"}, {"a1"});
  test::add_assumption(spec, "A1", FluentFormula::fluent(fa));
  test::add_guarantee(spec, "G1", FluentFormula::fluent(fg));
  const auto out = run(spec);
  EXPECT_FALSE(out.realizable);
  EXPECT_EQ(out.explanation->failed_part, "G1");
}

TEST(Gr1Rules, FluentsInitiallyTrue) {
  // F starts true and nothing ends it: the goal holds forever with no controller effort.
  GameSpec spec;
  spec.plant = test::make_lts(spec, 2, {{0, "a", 1}, {1, "b", 0}});
  test::set_controllable(spec, {"a"});
  const auto f = test::add_fluent(spec, "F", {"c"}, {"d"}, true);
  test::add_guarantee(spec, "G", FluentFormula::fluent(f));
  EXPECT_TRUE(run(spec).realizable);
  // The same fluent initially false is never initiated: unrealizable.
  spec.fluents[f].initially = false;
  EXPECT_FALSE(run(spec).realizable);
  // Initially true but ended by a and never started again: holding once is not []<>.
  GameSpec once;
  once.plant = test::make_lts(once, 2, {{0, "a", 1}, {1, "b", 0}});
  test::set_controllable(once, {"a"});
  const auto g = test::add_fluent(once, "F", {"c"}, {"a"}, true);
  test::add_guarantee(once, "G", FluentFormula::fluent(g));
  EXPECT_FALSE(run(once).realizable);
  // Initially true assumption that stays true: the guarantee must then really hold.
  GameSpec assumed = once;
  const auto h = test::add_fluent(assumed, "H", {"c"}, {"d"}, true);
  test::add_assumption(assumed, "A", FluentFormula::fluent(h));
  EXPECT_FALSE(run(assumed).realizable);
}

TEST(Gr1Rules, SafetyOnlyKeepsEveryUncontrollableOption) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 3, {{0, "x", 1}, {0, "y", 2}, {1, "a", 0}, {1, "bad", 2}, {2, "a", 0}});
  test::set_controllable(spec, {"a", "bad"});
  spec.monitors.push_back(Monitor{"NoBad", Monitor::Kind::safety, test::make_lts(spec, 2, {{0, "bad", 1}}, 1)});
  const auto out = run(spec);
  ASSERT_TRUE(out.realizable);
  const auto& lts = out.controller->lts();
  // Initial state: both uncontrollable x and y are allowed.
  EXPECT_EQ(lts.out(lts.initial()).size(), 2U);
}

TEST(Gr1Rules, SameInputSameControllerByteForByte) {
  const auto a = run(choice_spec({"a", "c"}));
  const auto b = run(choice_spec({"a", "c"}));
  ASSERT_TRUE(a.controller && b.controller);
  EXPECT_EQ(a.controller->hash(), b.controller->hash());
}

TEST(Gr1Rules, ControllerIsDeterministicInControllableChoices) {
  const auto out = run(test::patrol_grid(test::GridLayout(24)));
  ASSERT_TRUE(out.realizable);
  const auto& c = *out.controller;
  for (StateId s = 0; s < c.lts().num_states(); ++s) {
    std::size_t controllable = 0;
    for (const auto& e : c.lts().out(s)) controllable += c.controllable(e.label) ? 1 : 0;
    EXPECT_LE(controllable, 1U);
  }
}

// A long play is told briefly: repeated blocks counted, the middle of a very long one left out.
TEST(Explanation, RepeatedBlocksAreCountedAndLongPlaysShortened) {
  Unrealizability u;
  u.kind = LossKind::liveness;
  u.failed_part = "Done";
  for (int i = 0; i < 1200; ++i)
    for (const char* a : {"has_next", "yes_next", "remove_next"}) u.trace.emplace_back(a);
  u.trace.emplace_back("no_next");
  u.cycle = {"tick"};
  const std::string s = u.summary();
  EXPECT_NE(s.find("e.g. (has_next, yes_next, remove_next) x 1200, no_next, then (tick) forever"), std::string::npos)
      << s;
  Unrealizability v;
  v.kind = LossKind::safety;
  v.ending = "ERROR";
  for (int i = 0; i < 200; ++i) v.trace.push_back("a" + std::to_string(i));
  const std::string t = v.summary();
  EXPECT_NE(t.find("a19, ... (160 more) ..., a180"), std::string::npos) << t;
  EXPECT_LT(t.size(), 600u);
  Unrealizability w;
  w.kind = LossKind::safety;
  w.ending = "ERROR";
  w.trace = {"a", "b", "a", "b"};  // twice is not shortened
  EXPECT_NE(w.summary().find("a, b, a, b -> ERROR"), std::string::npos) << w.summary();
}

}  // namespace
}  // namespace ama::synthesis
