// Dynamic controller update on the fly against the monolithic path: every updating controller of
// the corpus, and random update problems (seeded) whose environments are given as parts, get the
// same answer both ways; an update found on the fly passes the independent verifier on the parts
// and on the composed environments; where the strategy found on the fly needs more than the old
// controller's state, the monolithic path answers and says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>

#include "ama/dcu/model_update.hpp"
#include "ama/lts/operators.hpp"

namespace ama::dcu {
namespace {

namespace fs = std::filesystem;
using synthesis::FluentFormula;
using synthesis::Strategy;

std::vector<fs::path> corpus_models() {
  std::vector<fs::path> files;
  for (const char* dir : {"/corpus/mtsa/dcu", "/corpus/mtsa/dcu/older"})
    for (const auto& e : fs::directory_iterator(std::string(AMA_SHARED_DIR) + dir))
      if (e.is_regular_file() && e.path().extension() == ".lts") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

Result<ModelUpdateOutcome> run(const fs::path& file, const std::string& name, Strategy strategy) {
  auto model = lts::compile_model_file(file);
  if (!model.ok()) return Failure{"model does not compile"};
  ModelUpdateOptions o;
  o.update.strategy = strategy;
  return synthesise_update_in_model(model, name, o);
}

TEST(UpdateOnTheFly, EveryCorpusUpdateHasTheMonolithicAnswer) {
  int compared = 0, on_the_fly = 0, fell_back = 0;
  for (const auto& file : corpus_models()) {
    auto model = lts::compile_model_file(file);
    ASSERT_TRUE(model.ok()) << file;
    for (const auto& u : model.updating_controllers()) {
      SCOPED_TRACE(file.filename().string() + " " + u.name);
      auto mono = run(file, u.name, Strategy::monolithic);
      auto fly = run(file, u.name, Strategy::on_the_fly);
      ASSERT_EQ(mono.ok(), fly.ok()) << (mono.ok() ? fly.reason() : mono.reason());
      if (!mono.ok()) continue;
      const auto& m = mono.value().outcome;
      const auto& f = fly.value().outcome;
      ++compared;
      EXPECT_EQ(m.strategy, "monolithic");
      EXPECT_EQ(f.realizable, m.realizable) << f.reason() << " / " << m.reason();
      EXPECT_EQ(f.history_dependent, m.history_dependent);
      if (f.strategy == "on-the-fly") {
        ++on_the_fly;
        EXPECT_TRUE(f.note.empty()) << f.note;
        EXPECT_GT(f.states_expanded, 0U);
      } else {
        ++fell_back;
        EXPECT_NE(f.note.find("played on the composed environments"), std::string::npos) << f.note;
        EXPECT_EQ(f.note.find("fails the verifier"), std::string::npos) << f.note;
      }
      if (f.realizable) {
        ASSERT_TRUE(f.verification.has_value());
        EXPECT_TRUE(f.verification->ok()) << f.verification->message;
        ASSERT_TRUE(f.update.has_value());
        EXPECT_EQ(f.update->state_map.size(), fly.value().old_controller.lts().num_states());
      } else {
        ASSERT_TRUE(f.explanation.has_value());
        EXPECT_FALSE(f.failed_part.empty());
      }
    }
  }
  std::printf("compared %d updates: %d answered on the fly, %d by the monolithic path\n", compared, on_the_fly,
              fell_back);
  EXPECT_GE(compared, 8);
  EXPECT_GE(on_the_fly, 12);
}

// The Industry case study's update reads a fluent the old controller does not track: the strategy
// of the full-information game exists, but not from the old controller's state alone.
TEST(UpdateOnTheFly, AStrategyThatNeedsTheWholeOldRunFallsBackAndSaysWhy) {
  const fs::path file = std::string(AMA_SHARED_DIR) + "/corpus/mtsa/dcu/2017-TSE-Industry.lts";
  auto model = lts::compile_model_file(file);
  ASSERT_TRUE(model.ok());
  ASSERT_FALSE(model.updating_controllers().empty());
  auto r = run(file, model.updating_controllers().front().name, Strategy::on_the_fly);
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  EXPECT_FALSE(o.realizable);
  EXPECT_TRUE(o.history_dependent);
  EXPECT_EQ(o.strategy, "monolithic");
  EXPECT_NE(o.note.find("uses more than that state"), std::string::npos) << o.note;
}

// The fleet: on the fly the mapping environment is never composed, and the update game is explored
// only where the update strategy goes (its frontier while the solves are cheap).
TEST(UpdateOnTheFly, TheFleetUpdateExploresAFractionOfTheWholeGame) {
  const fs::path file = AMA_SOURCE_DIR "/tests/dcu/models/fleet_update.lts";
  auto fly = run(file, "Upd", Strategy::automatic);  // the old controller is a heuristic
  auto mono = run(file, "Upd", Strategy::monolithic);
  ASSERT_TRUE(fly.ok()) << fly.reason();
  ASSERT_TRUE(mono.ok()) << mono.reason();
  const auto& f = fly.value().outcome;
  const auto& m = mono.value().outcome;
  EXPECT_EQ(f.strategy, "on-the-fly");
  ASSERT_TRUE(f.realizable) << f.reason();
  ASSERT_TRUE(m.realizable) << m.reason();
  ASSERT_TRUE(f.verification.has_value());
  EXPECT_TRUE(f.verification->ok()) << f.verification->message;
  EXPECT_LT(f.game_states * 4, m.game_states) << f.game_states << " of " << m.game_states;
  EXPECT_EQ(f.update->state_map.size(), fly.value().old_controller.lts().num_states());
}

// --- Random update problems.

struct RandomProblem {
  UpdateProblem parts;  ///< E and the mapping environment as parts only
  UpdateProblem whole;  ///< the same, composed
};

/// A random deterministic LTS over `alphabet` with `states` states, sometimes with ERROR.
Lts random_lts(std::mt19937& rng, const std::vector<LabelId>& alphabet, std::size_t states, bool may_fail) {
  const bool error = may_fail && rng() % 5 == 0;
  LtsBuilder b(states + (error ? 1 : 0));
  for (LabelId l : alphabet) b.add_label(l);
  for (StateId s = 0; s < states; ++s)
    for (LabelId l : alphabet)
      if (rng() % 100 < 65) b.add_transition(s, l, static_cast<StateId>(rng() % (states + (error ? 1 : 0))));
  if (error) b.set_error_state(static_cast<StateId>(states));
  return std::move(b).build();
}

/// E_i interrupted by reconfigure (from each of its states, into a random state) into E'_i, another
/// random LTS over the same alphabet. With `drop`, one of E_i's moves is missing from it: the
/// mapping environment may then be unable to follow the old run (both paths refuse the problem).
Lts mapping_of(std::mt19937& rng, const Lts& e, LabelId reconfigure, bool drop) {
  const auto n = static_cast<StateId>(e.num_states());
  const std::size_t m = 1 + rng() % 3;
  const Lts e2 = random_lts(rng, e.alphabet(), m, true);
  LtsBuilder b(n + e2.num_states());
  b.set_initial(e.initial());
  for (LabelId l : e.alphabet()) b.add_label(l);
  b.add_label(reconfigure);
  std::optional<StateId> error = e.error_state();
  if (!error && e2.error_state()) error = n + *e2.error_state();
  const std::size_t dropped = drop && e.num_transitions() > 0 ? rng() % e.num_transitions() : e.num_transitions();
  std::size_t k = 0;
  for (StateId s = 0; s < n; ++s) {
    for (const auto& x : e.out(s))
      if (k++ != dropped) b.add_transition(s, x.label, x.target);
    if (!e.is_error(s)) b.add_transition(s, reconfigure, n + static_cast<StateId>(rng() % e2.num_states()));
  }
  for (StateId s = 0; s < e2.num_states(); ++s)
    for (const auto& x : e2.out(s)) b.add_transition(n + s, x.label, e2.is_error(x.target) ? *error : n + x.target);
  if (error) b.set_error_state(*error);
  return std::move(b).build();
}

logic::FormulaPtr always_not(std::uint32_t fluent) {
  auto f = std::make_shared<logic::Formula>();
  f->op = logic::Op::fluent;
  f->fluent_index = fluent;
  auto n = std::make_shared<logic::Formula>();
  n->op = logic::Op::not_;
  n->lhs = f;
  auto a = std::make_shared<logic::Formula>();
  a->op = logic::Op::always;
  a->lhs = n;
  return a;
}

FluentFormula random_goal(std::mt19937& rng, std::uint32_t fluents) {
  auto atom = [&] {
    const auto f = FluentFormula::fluent(static_cast<std::uint32_t>(rng() % fluents));
    return rng() % 3 == 0 ? FluentFormula::negation(f) : f;
  };
  return rng() % 3 == 0 ? FluentFormula::conjunction(atom(), atom()) : atom();
}

RandomProblem random_problem(std::mt19937& rng) {
  UpdateProblem p;
  p.name = "U";
  const std::size_t pool = 2 + rng() % 3;
  std::vector<LabelId> labels;
  for (std::size_t l = 0; l < pool; ++l)
    labels.push_back(p.alphabet.intern(std::string(1, static_cast<char>('a' + l))));
  const LabelId reconf = p.alphabet.intern(kReconfigure);
  for (LabelId l : labels)
    if (rng() % 2 == 0) p.controllable.push_back(l);
  // E's parts, each over a random subset of the labels, and the mapping environment's.
  const std::size_t n = 1 + rng() % 2;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<LabelId> alphabet;
    for (LabelId l : labels)
      if (rng() % 3 != 0) alphabet.push_back(l);
    if (alphabet.empty()) alphabet.push_back(labels[rng() % labels.size()]);
    p.old_environment_parts.push_back(random_lts(rng, alphabet, 1 + rng() % 3, i == 0));
    p.mapping_parts.push_back(mapping_of(rng, p.old_environment_parts.back(), reconf, rng() % 8 == 0));
  }
  // The old controller: a random deterministic LTS over some of the labels.
  {
    Alphabet ca;
    std::vector<bool> ctrl;
    std::vector<LabelId> local;
    for (LabelId l : labels)
      if (rng() % 3 != 0) {
        local.push_back(ca.intern(p.alphabet.name(l)));
        ctrl.push_back(std::binary_search(p.controllable.begin(), p.controllable.end(), l));
      }
    const Lts c = random_lts(rng, local, 1 + rng() % 3, false);
    auto made = Controller::make("C", std::move(ca), std::move(ctrl), c);
    if (!made) std::abort();
    p.old_controller = std::move(made).value();
  }
  p.controllable.push_back(reconf);
  std::sort(p.controllable.begin(), p.controllable.end());
  const auto fluents = static_cast<std::uint32_t>(1 + rng() % 3);
  for (std::uint32_t f = 0; f < fluents; ++f) {
    logic::Fluent fl{"F" + std::to_string(f), {}, {}, rng() % 3 == 0};
    for (LabelId l : labels) {
      const auto r = rng() % 3;
      if (r == 0) fl.initiating.push_back(l);
      if (r == 1) fl.terminating.push_back(l);
    }
    p.fluents.push_back(std::move(fl));
  }
  if (rng() % 3 == 0) p.old_safety.push_back({"OldSafe", always_not(rng() % fluents)});
  if (rng() % 3 == 0) p.new_safety.push_back({"NewSafe", always_not(rng() % fluents)});
  if (rng() % 4 == 0) p.transition.push_back({"Theta", always_not(rng() % fluents)});
  if (rng() % 3 == 0) p.new_assumptions.push_back({"A", random_goal(rng, fluents)});
  for (unsigned j = 0, ng = rng() % 3; j < ng; ++j)
    p.new_guarantees.push_back({"G" + std::to_string(j), random_goal(rng, fluents)});
  RandomProblem r;
  r.parts = p;
  auto composed = with_composed_environments(p);
  if (!composed) std::abort();
  r.whole = std::move(composed).value();
  r.whole.old_environment_parts.clear();
  r.whole.mapping_parts.clear();
  return r;
}

TEST(UpdateOnTheFly, RandomUpdateProblemsHaveTheMonolithicAnswer) {
  std::mt19937 rng(20261217);
  int realizable = 0, unrealizable = 0, on_the_fly = 0, early = 0, diagnosed = 0, refused = 0;
  std::map<std::string, int> fallbacks, failed;
  for (int round = 0; round < 2000; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const RandomProblem p = random_problem(rng);
    UpdateOptions fly_options;
    fly_options.strategy = Strategy::on_the_fly;
    auto fly = solve_update(p.parts, fly_options);
    UpdateOptions mono_options;
    mono_options.strategy = Strategy::monolithic;
    auto mono = solve_update(p.whole, mono_options);
    ASSERT_EQ(fly.ok(), mono.ok()) << (fly.ok() ? mono.reason() : fly.reason());
    if (!mono.ok()) {
      // The mapping environment cannot follow the old run: refused both ways, saying so.
      EXPECT_NE(fly.reason().find("cannot follow the old system"), std::string::npos) << fly.reason();
      EXPECT_NE(mono.reason().find("cannot follow the old system"), std::string::npos) << mono.reason();
      ++refused;
      continue;
    }
    const auto& f = fly.value();
    const auto& m = mono.value();
    ASSERT_EQ(f.realizable, m.realizable) << f.reason() << " / " << m.reason() << " (" << f.note << ")";
    EXPECT_EQ(f.history_dependent, m.history_dependent);
    (f.realizable ? realizable : unrealizable)++;
    if (f.strategy != "on-the-fly") {
      // The update found on the fly fails the verifier only where E moves into its ERROR on a move
      // M does not offer: the monolithic path lets the old run end there without M (so the update
      // is unrealizable), the game of parts has M block that move, and the verifier, which asks M
      // to follow every move of the old run, refuses the update found.
      if (f.note.find("fails the verifier") != std::string::npos) {
        EXPECT_NE(f.note.find("cannot follow the old system"), std::string::npos) << f.note;
        EXPECT_FALSE(m.realizable);
      }
      ++fallbacks[f.note.substr(0, f.note.find(" from old controller state"))];
      continue;
    }
    ++on_the_fly;
    if (f.game_states < m.game_states) ++early;
    if (f.realizable) {
      ASSERT_TRUE(f.update.has_value());
      ASSERT_TRUE(f.verification.has_value());
      EXPECT_TRUE(f.verification->ok()) << f.verification->message;
      // The same update against the composed environments, by the verifier's other form.
      const auto report = verify_update(p.whole, *f.update);
      EXPECT_TRUE(report.ok()) << synthesis::to_string(report.failed) << ": " << report.message;
    } else {
      ASSERT_TRUE(f.explanation.has_value());
      EXPECT_FALSE(f.failed_part.empty());
      ++failed[f.failed_part.substr(0, 30)];
      // The requirements to blame, from the smaller games of either form.
      ASSERT_TRUE(m.explanation.has_value());
      EXPECT_EQ(f.explanation->culprits, m.explanation->culprits);
      if (!f.explanation->culprits.empty()) ++diagnosed;
      // The part that fails is read from the explanation's play; a game lost in several ways (a
      // property's ERROR, the environment's, a liveness goal) may be explained by any of them, so
      // the parts are compared for plays that end the same way.
      if (f.explanation->kind == m.explanation->kind && f.explanation->error_monitor == m.explanation->error_monitor) {
        EXPECT_EQ(f.failed_part, m.failed_part);
      }
    }
  }
  for (const auto& [why, count] : failed) std::printf("  unrealizable %d: %s\n", count, why.c_str());
  std::printf(
      "realizable %d, unrealizable %d (%d with requirements named), refused %d; on the fly %d (%d with fewer states "
      "than the whole game)\n",
      realizable, unrealizable, diagnosed, refused, on_the_fly, early);
  for (const auto& [why, count] : fallbacks) std::printf("  monolithic %d: %s\n", count, why.c_str());
  EXPECT_GT(realizable, 200);
  EXPECT_GT(unrealizable, 200);
  EXPECT_GT(on_the_fly, 1500);
  EXPECT_GT(early, 100);
  EXPECT_GT(diagnosed, 100);
  EXPECT_GT(refused, 20);
  EXPECT_GT(fallbacks.size(), 0U);  // the strategy on the fly sometimes needs the whole old run
}

}  // namespace
}  // namespace ama::dcu
