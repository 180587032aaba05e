#include "ama/synthesis/game.hpp"

#include <gtest/gtest.h>

#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

using test::T;

TEST(BuildGame, MixedStateBelongsToEnvironmentAndKeepsOnlyUncontrollableMoves) {
  GameSpec spec;
  // 0 --c (controllable)--> 1, 0 --u--> 2, 1 --c--> 0, 2 --c--> 0
  spec.plant = test::make_lts(spec, 3, {{0, "c", 1}, {0, "u", 2}, {1, "c", 0}, {2, "c", 0}});
  test::set_controllable(spec, {"c"});
  auto built = build_game(spec);
  ASSERT_TRUE(built.ok()) << built.reason();
  const Game& g = built.value().game;
  ASSERT_EQ(g.num_states(), 2U);  // plant state 1 is only reachable by the dropped move
  EXPECT_EQ(g.owner(0), Owner::environment);
  ASSERT_EQ(g.out(0).size(), 1U);
  EXPECT_EQ(g.alphabet().name(g.out(0)[0].label), "u");
  EXPECT_EQ(g.owner(g.out(0)[0].target), Owner::controller);
  // The controllable move from the mixed state is dropped, so plant state 1 is unreachable.
  EXPECT_EQ(g.num_transitions(), 2U);
}

TEST(BuildGame, FluentValuesArePartOfTheState) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 1, {{0, "a", 0}, {0, "b", 0}});
  test::set_controllable(spec, {"a", "b"});
  test::add_fluent(spec, "F", {"a"}, {"b"});
  test::add_guarantee(spec, "G", FluentFormula::fluent(0));
  auto built = build_game(spec);
  ASSERT_TRUE(built.ok());
  const Game& g = built.value().game;
  EXPECT_EQ(g.num_states(), 2U);  // plant state 0 with F false, and with F true
  EXPECT_FALSE(g.guarantees()[0].test(0));
  EXPECT_TRUE(g.guarantees()[0].test(1));
  const auto info = built.value().info(spec, 1);
  ASSERT_EQ(info.fluents.size(), 1U);
  EXPECT_TRUE(info.fluents[0]);
  // Predecessor lists mirror the moves.
  std::size_t preds = 0;
  for (StateId s = 0; s < g.num_states(); ++s) preds += g.in(s).size();
  EXPECT_EQ(preds, g.num_transitions());
}

TEST(BuildGame, SafetyMonitorErrorAndConstraintRemoval) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 1, {{0, "a", 0}, {0, "b", 0}, {0, "c", 0}});
  test::set_controllable(spec, {"a", "b", "c"});
  // Safety: b goes to ERROR. Constraint: c is removed.
  spec.monitors.push_back(Monitor{"NoB", Monitor::Kind::safety, test::make_lts(spec, 2, {{0, "b", 1}}, 1)});
  spec.monitors.push_back(Monitor{"NoC", Monitor::Kind::constraint, test::make_lts(spec, 2, {{0, "c", 1}}, 1)});
  auto built = build_game(spec);
  ASSERT_TRUE(built.ok());
  const Game& g = built.value().game;
  ASSERT_EQ(g.num_states(), 2U);
  const auto out = g.out(0);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(g.alphabet().name(out[0].label), "a");
  EXPECT_EQ(g.alphabet().name(out[1].label), "b");
  EXPECT_TRUE(g.is_error(out[1].target));
  EXPECT_EQ(built.value().error_state, out[1].target);
}

TEST(BuildGame, MonitorWithoutTheLabelBlocksIt) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 2, {{0, "a", 1}, {1, "b", 0}});
  test::set_controllable(spec, {"a"});
  // The monitor knows a and b but only allows a once.
  spec.monitors.push_back(Monitor{"Once", Monitor::Kind::safety, test::make_lts(spec, 2, {{0, "a", 1}, {1, "b", 1}})});
  auto built = build_game(spec);
  ASSERT_TRUE(built.ok());
  const Game& g = built.value().game;
  EXPECT_EQ(g.num_states(), 3U);
  EXPECT_TRUE(g.is_dead_end(2));
  EXPECT_FALSE(g.is_error(2));
}

TEST(BuildGame, DeterministicNumbering) {
  const auto spec = test::patrol_grid(test::GridLayout(30));
  auto a = build_game(spec), b = build_game(spec);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value().game.num_states(), b.value().game.num_states());
  EXPECT_EQ(a.value().tuples, b.value().tuples);
  for (StateId s = 0; s < a.value().game.num_states(); ++s) {
    const auto x = a.value().game.out(s), y = b.value().game.out(s);
    ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end()));
  }
}

TEST(BuildGame, RejectsInconsistentSpecs) {
  GameSpec spec;
  spec.plant = test::make_lts(spec, 1, {{0, "a", 0}});
  test::add_fluent(spec, "F", {"a"}, {"a"});
  auto r = build_game(spec);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("both initiates and terminates"), std::string::npos);

  GameSpec unknown;
  unknown.plant = test::make_lts(unknown, 1, {{0, "a", 0}});
  test::add_guarantee(unknown, "G", FluentFormula::fluent(3));
  EXPECT_FALSE(build_game(unknown).ok());

  GameSpec nondet;
  nondet.plant = test::make_lts(nondet, 3, {{0, "a", 1}, {0, "a", 2}, {1, "b", 0}, {2, "b", 0}});
  auto n = build_game(nondet);
  EXPECT_FALSE(n.ok());
  EXPECT_NE(n.reason().find("nondeterministic"), std::string::npos);
}

TEST(GameBuilder, SortsMovesAndRejectsBadIds) {
  Alphabet a;
  a.intern("x");
  a.intern("y");
  GameBuilder b(a, {true, false}, {}, {"G"});
  const auto s0 = b.add_state(Owner::controller);
  const auto s1 = b.add_state(Owner::environment);
  b.add_move(s0, 1, s1);
  b.add_move(s0, 0, s1);
  b.add_move(s1, 1, s0);
  b.mark_guarantee(0, s1);
  Game g = std::move(b).build();
  ASSERT_EQ(g.out(s0).size(), 2U);
  EXPECT_EQ(g.out(s0)[0].label, 0U);
  EXPECT_TRUE(g.guarantees()[0].test(s1));
  EXPECT_EQ(g.in(s1).size(), 2U);

  GameBuilder bad(a, {true, false}, {}, {});
  bad.add_state(Owner::controller);
  bad.add_move(0, 0, 5);
  EXPECT_THROW((void)std::move(bad).build(), std::invalid_argument);
}

}  // namespace
}  // namespace ama::synthesis
