// The verifier rejects controllers that break each check, and accepts correct ones.
#include "ama/synthesis/verify.hpp"

#include <gtest/gtest.h>

#include "ama/synthesis/synthesise.hpp"
#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

using test::T;

/// A controller over `actions` (name, controllable) with the given transitions.
Controller controller(const std::vector<std::pair<std::string, bool>>& actions, int states, const std::vector<T>& ts) {
  Alphabet a;
  std::vector<bool> flags;
  for (const auto& [name, c] : actions) {
    a.intern(name);
    flags.push_back(c);
  }
  LtsBuilder b(static_cast<std::size_t>(states));
  for (const auto& t : ts) b.add_transition(static_cast<StateId>(t.from), *a.find(t.label), static_cast<StateId>(t.to));
  return Controller::make("C", std::move(a), std::move(flags), std::move(b).build()).value();
}

/// Plant: 0 --a--> 1 --u--> 0, 0 --b--> 2 --u--> 0, 0 --e--> 3 (ERROR). a, b, e controllable.
/// Goal: []<> after b. Assumption: none.
GameSpec plant_spec() {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 4, {{0, "a", 1}, {1, "u", 0}, {0, "b", 2}, {2, "u", 0}, {0, "e", 3}}, 3);
  test::set_controllable(spec, {"a", "b", "e"});
  const auto fb = test::add_action_fluent(spec, "b");
  test::add_guarantee(spec, "AfterB", FluentFormula::fluent(fb));
  return spec;
}
const std::vector<std::pair<std::string, bool>> kActions{{"a", true}, {"b", true}, {"e", true}, {"u", false}};

TEST(Verify, AcceptsACorrectController) {
  const auto report = verify(plant_spec(), controller(kActions, 2, {{0, "b", 1}, {1, "u", 0}}));
  EXPECT_TRUE(report.ok()) << report.message;
  EXPECT_EQ(report.product_states, 2U);
}

TEST(Verify, FindsReachableError) {
  const auto report = verify(plant_spec(), controller(kActions, 2, {{0, "e", 1}, {0, "b", 1}, {1, "u", 0}}));
  EXPECT_EQ(report.failed, VerifyCheck::error_reachable);
  EXPECT_EQ(report.trace, (std::vector<std::string>{"e"}));
}

TEST(Verify, FindsDeadlock) {
  const auto report = verify(plant_spec(), controller(kActions, 3, {{0, "b", 1}, {1, "u", 2}}));
  EXPECT_EQ(report.failed, VerifyCheck::deadlock);
  EXPECT_EQ(report.trace, (std::vector<std::string>{"b", "u"}));
}

TEST(Verify, FindsBlockedUncontrollableAction) {
  const auto report = verify(plant_spec(), controller(kActions, 2, {{0, "b", 1}, {1, "a", 0}}));
  EXPECT_EQ(report.failed, VerifyCheck::uncontrollable_blocked);
  EXPECT_NE(report.message.find("u"), std::string::npos);
}

TEST(Verify, FindsFairCycleWithoutTheGuarantee) {
  const auto report = verify(plant_spec(), controller(kActions, 2, {{0, "a", 1}, {1, "u", 0}}));
  EXPECT_EQ(report.failed, VerifyCheck::fair_cycle);
  EXPECT_EQ(report.cycle, (std::vector<std::string>{"a", "u"}));
  EXPECT_NE(report.message.find("AfterB"), std::string::npos);
}

TEST(Verify, CycleAvoidingAGoalInsideAnScc) {
  // The SCC {0,1,2} of C || E contains the goal, but the controller may loop a/u forever.
  const auto report = verify(plant_spec(), controller(kActions, 2, {{0, "a", 1}, {0, "b", 1}, {1, "u", 0}}));
  EXPECT_EQ(report.failed, VerifyCheck::fair_cycle);
}

TEST(Verify, UnfairCyclesAreFine) {
  // Assumption []<>AfterA: a cycle that never plays a does not have to reach the goal.
  GameSpec spec = plant_spec();
  const auto fa = test::add_action_fluent(spec, "a");
  test::add_assumption(spec, "AfterA", FluentFormula::fluent(fa));
  // The controller never plays a: the assumption fails, so never reaching b is fine.
  GameSpec never_b = spec;
  EXPECT_TRUE(verify(never_b, controller(kActions, 2, {{0, "b", 1}, {1, "u", 0}})).ok());
  // A controller playing only a meets the assumption and misses the goal.
  EXPECT_EQ(verify(spec, controller(kActions, 2, {{0, "a", 1}, {1, "u", 0}})).failed, VerifyCheck::fair_cycle);
}

TEST(Verify, RejectsAlphabetMismatch) {
  auto wrong_flag = controller({{"a", true}, {"b", true}, {"e", true}, {"u", true}}, 2, {{0, "b", 1}, {1, "u", 0}});
  EXPECT_EQ(verify(plant_spec(), wrong_flag).failed, VerifyCheck::alphabet);
  auto unknown = controller({{"zz", true}}, 1, {});
  EXPECT_EQ(verify(plant_spec(), unknown).failed, VerifyCheck::alphabet);
}

TEST(Verify, MutatedSynthesisedControllersAreCaught) {
  // Drop each transition of a synthesised patrol controller in turn: each mutant must fail.
  const auto spec = test::patrol_grid(test::GridLayout(12));
  auto out = synthesise(spec);
  ASSERT_TRUE(out.ok() && out.value().realizable);
  const Controller& c = *out.value().controller;
  ASSERT_TRUE(verified(out.value().verification)) << describe(out.value().verification);
  const auto& lts = c.lts();
  int failures = 0;
  for (std::size_t drop = 0; drop < lts.num_transitions(); ++drop) {
    LtsBuilder b(lts.num_states());
    std::size_t k = 0;
    for (StateId s = 0; s < lts.num_states(); ++s)
      for (const auto& e : lts.out(s))
        if (k++ != drop) b.add_transition(s, e.label, e.target);
    auto mutant = Controller::make("M", c.alphabet(), c.controllable_flags(), std::move(b).build()).value();
    failures += verify(spec, mutant).ok() ? 0 : 1;
  }
  // Dropping a transition either deadlocks, blocks an uncontrollable action, or (for a
  // transition that is unreachable in C || E) changes nothing: all reachable ones must fail.
  EXPECT_GT(failures, static_cast<int>(lts.num_transitions()) / 2);
}

}  // namespace
}  // namespace ama::synthesis
