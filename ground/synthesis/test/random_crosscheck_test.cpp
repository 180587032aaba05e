// The fast solver against the textbook fixpoint on thousands of small random games (seeded).
#include <gtest/gtest.h>

#include <random>

#include "ama/synthesis/synthesise.hpp"
#include "reference_solver.hpp"
#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

/// A random deterministic plant with fluents, an optional safety monitor and GR(1) formulas.
GameSpec random_spec(std::mt19937& rng) {
  GameSpec spec;
  spec.name = "R";
  const int states = 2 + static_cast<int>(rng() % 7);
  const int labels = 2 + static_cast<int>(rng() % 4);
  std::vector<std::string> names;
  for (int l = 0; l < labels; ++l) names.push_back(std::string(1, static_cast<char>('a' + l)));
  for (const auto& nme : names) spec.alphabet.intern(nme);
  spec.controllable.assign(spec.alphabet.size(), false);
  for (int l = 0; l < labels; ++l) spec.controllable[static_cast<std::size_t>(l)] = rng() % 2 == 0;
  const bool with_error = rng() % 3 == 0;
  const int total = states + (with_error ? 1 : 0);
  LtsBuilder plant(static_cast<std::size_t>(total));
  for (int s = 0; s < states; ++s)
    for (int l = 0; l < labels; ++l)
      if (rng() % 100 < 45) {
        int t = static_cast<int>(rng() % static_cast<unsigned>(total));
        plant.add_transition(static_cast<StateId>(s), static_cast<LabelId>(l), static_cast<StateId>(t));
      }
  if (with_error) plant.set_error_state(static_cast<StateId>(states));
  for (int l = 0; l < labels; ++l) plant.add_label(static_cast<LabelId>(l));
  spec.plant = std::move(plant).build();
  if (rng() % 4 == 0) {
    // A monitor over two labels: allows them in alternation, errors otherwise (or removes, as a constraint).
    spec.monitors.push_back(
        test::alternation_monitor(rng() % 2 == 0 ? Monitor::Kind::safety : Monitor::Kind::constraint));
  }
  const auto fluents = static_cast<std::uint32_t>(rng() % 4);
  for (std::uint32_t f = 0; f < fluents; ++f) {
    logic::Fluent fl{"F" + std::to_string(f), {}, {}, rng() % 3 == 0};
    for (int l = 0; l < labels; ++l) {
      const auto r = rng() % 4;
      if (r == 0) fl.initiating.push_back(static_cast<LabelId>(l));
      if (r == 1) fl.terminating.push_back(static_cast<LabelId>(l));
    }
    spec.fluents.push_back(std::move(fl));
  }
  const auto na = rng() % 3, ng = rng() % 4;
  for (unsigned i = 0; i < na; ++i)
    spec.assumptions.push_back({"A" + std::to_string(i), test::random_formula(rng, fluents, 2)});
  for (unsigned j = 0; j < ng; ++j)
    spec.guarantees.push_back({"G" + std::to_string(j), test::random_formula(rng, fluents, 2)});
  return spec;
}

TEST(RandomCrossCheck, SolverAgreesWithTextbookFixpointAndControllersVerify) {
  std::mt19937 rng(20261213);
  int realizable = 0, unrealizable = 0, with_assumptions_won = 0;
  for (int round = 0; round < 4000; ++round) {
    const GameSpec spec = random_spec(rng);
    auto built = build_game(spec);
    ASSERT_TRUE(built.ok()) << built.reason();
    const Game& g = built.value().game;
    const auto sol = solve_gr1(g);
    const auto ref = test::reference_winning(g);
    for (StateId s = 0; s < g.num_states(); ++s)
      ASSERT_EQ(sol.winning.test(s), ref[s] != 0) << "round " << round << " state " << s;
    if (sol.realizable(g)) {
      ++realizable;
      if (!spec.assumptions.empty() && !spec.guarantees.empty()) ++with_assumptions_won;
      auto c = extract_controller(g, sol, spec.name, spec.plant.alphabet());
      ASSERT_TRUE(c.ok()) << c.reason();
      const auto report = verify(spec, c.value().controller);
      ASSERT_TRUE(report.ok()) << "round " << round << ": " << to_string(report.failed) << " " << report.message;
    } else {
      ++unrealizable;
      const auto why = explain_unrealizable(built.value(), sol, &spec);
      ASSERT_NE(why.kind, LossKind::none);
      EXPECT_FALSE(why.summary().empty());
    }
  }
  // The sample must exercise both answers and assumptions that matter.
  EXPECT_GT(realizable, 400);
  EXPECT_GT(unrealizable, 400);
  EXPECT_GT(with_assumptions_won, 50);
}

TEST(RandomCrossCheck, RawGamesWithArbitraryOwners) {
  // Games straight from GameBuilder: owners at random, environment dead ends, several ERROR states.
  std::mt19937 rng(7);
  for (int round = 0; round < 3000; ++round) {
    const int n = 1 + static_cast<int>(rng() % 12);
    Alphabet alphabet;
    alphabet.intern("x");
    alphabet.intern("y");
    const auto na = rng() % 3, ng = rng() % 3;
    std::vector<std::string> an, gn;
    for (unsigned i = 0; i < na; ++i) an.push_back("A" + std::to_string(i));
    for (unsigned j = 0; j < ng; ++j) gn.push_back("G" + std::to_string(j));
    GameBuilder b(alphabet, {true, false}, an, gn);
    std::vector<char> err(static_cast<std::size_t>(n));
    for (int s = 0; s < n; ++s) {
      err[static_cast<std::size_t>(s)] = rng() % 10 == 0;
      b.add_state(rng() % 2 ? Owner::controller : Owner::environment, err[static_cast<std::size_t>(s)] != 0);
    }
    for (int s = 0; s < n; ++s) {
      if (err[static_cast<std::size_t>(s)]) continue;
      const int deg = static_cast<int>(rng() % 4);
      for (int k = 0; k < deg; ++k)
        b.add_move(static_cast<StateId>(s), static_cast<LabelId>(rng() % 2),
                   static_cast<StateId>(rng() % static_cast<unsigned>(n)));
      for (unsigned i = 0; i < na; ++i)
        if (rng() % 3 == 0) b.mark_assumption(i, static_cast<StateId>(s));
      for (unsigned j = 0; j < ng; ++j)
        if (rng() % 3 == 0) b.mark_guarantee(j, static_cast<StateId>(s));
    }
    const Game g = std::move(b).build();
    const auto sol = solve_gr1(g);
    const auto ref = test::reference_winning(g);
    for (StateId s = 0; s < g.num_states(); ++s) ASSERT_EQ(sol.winning.test(s), ref[s] != 0) << "round " << round;
    // Ranks: every winning controller state has a successor of no larger rank, environment
    // states only such successors; rank 0 only on goal states.
    for (std::size_t j = 0; j < sol.rank.size(); ++j) {
      for (StateId s = 0; s < g.num_states(); ++s) {
        const auto r = sol.rank[j][s];
        ASSERT_EQ(r != Gr1Solution::kInfinite, sol.winning.test(s));
        if (r == Gr1Solution::kInfinite) continue;
        if (r == 0) {
          ASSERT_TRUE(g.guarantees().empty() || g.guarantees()[j].test(s));
          continue;
        }
        bool ok = g.owner(s) == Owner::environment;
        for (const auto& e : g.out(s)) {
          if (g.owner(s) == Owner::controller)
            ok = ok || sol.rank[j][e.target] <= r;
          else
            ok = ok && sol.rank[j][e.target] <= r;
        }
        ASSERT_TRUE(ok) << "round " << round << " state " << s;
      }
    }
  }
}

}  // namespace
}  // namespace ama::synthesis
