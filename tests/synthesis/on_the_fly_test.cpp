// Synthesis on the fly against the monolithic path: every controller definition of the corpus's
// MTSA models, and random compositions (seeded), give the same answer; controllers of both paths
// pass the independent verifier.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>

#include "ama/lts/model.hpp"
#include "ama/lts/operators.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> corpus_models() {
  std::vector<fs::path> files;
  const fs::path root = fs::path(AMA_SHARED_DIR) / "corpus/mtsa";
  for (const char* dir : {"gr1/realizable", "gr1/unrealizable", "dcs", "uav"})
    for (const auto& e : fs::directory_iterator(root / dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

Result<SynthesisOutcome> run(const fs::path& file, const std::string& name, Strategy strategy) {
  lts::CompileOptions compile;
  compile.undefined_as_stop = true;  // as the corpus's older models need (corpus_test.cpp)
  auto model = lts::compile_model_file(file, compile);
  if (!model.ok()) return Failure{"model error"};
  SynthesisOptions options;
  options.strategy = strategy;
  return synthesise_in_model(model, name, options);
}

TEST(OnTheFly, EveryCorpusControllerHasTheMonolithicAnswer) {
  int compared = 0, on_the_fly = 0, realizable = 0, unrealizable = 0, smaller = 0, diagnosed = 0;
  for (const auto& file : corpus_models()) {
    lts::CompileOptions compile;
    compile.undefined_as_stop = true;
    auto model = lts::compile_model_file(file, compile);
    if (!model.ok()) continue;  // templates with parameters left open
    for (const auto& def : model.controllers()) {
      SCOPED_TRACE(file.filename().string() + " " + def.name);
      auto mono = run(file, def.name, Strategy::monolithic);
      auto fly = run(file, def.name, Strategy::on_the_fly);
      ASSERT_EQ(mono.ok(), fly.ok()) << (mono.ok() ? fly.reason() : mono.reason());
      if (!mono.ok()) continue;
      const auto& m = mono.value();
      const auto& f = fly.value();
      ++compared;
      EXPECT_EQ(m.strategy, "monolithic");
      EXPECT_EQ(m.realizable, f.realizable) << m.reason() << " / " << f.reason();
      if (f.strategy == "on-the-fly") {
        ++on_the_fly;
        EXPECT_TRUE(f.note.empty()) << f.note;
        EXPECT_LE(f.states_expanded, f.game_states);
        EXPECT_GE(f.game_solves, 1U);
        if (f.game_states < m.game_states) ++smaller;
      } else {
        EXPECT_NE(f.note.find("on the fly not possible"), std::string::npos) << f.note;
      }
      if (m.realizable) {
        ++realizable;
        EXPECT_TRUE(verified(m.verification)) << describe(m.verification);
        ASSERT_TRUE(f.controller);
        EXPECT_TRUE(verified(f.verification)) << describe(f.verification);
      } else {
        ++unrealizable;
        EXPECT_FALSE(f.controller);
        ASSERT_TRUE(f.explanation);
        EXPECT_NE(f.explanation->kind, LossKind::none);
        // The requirements to blame, found on the fly by the same smaller games.
        ASSERT_TRUE(m.explanation);
        if (!m.explanation->culprits.empty()) {
          ++diagnosed;
          EXPECT_EQ(f.explanation->culprits, m.explanation->culprits);
        }
      }
    }
  }
  std::printf("compared %d, unrealizable %d, diagnosed %d\n", compared, unrealizable, diagnosed);
  EXPECT_GT(diagnosed, 5);
  EXPECT_GT(compared, 70);
  EXPECT_GT(on_the_fly, 60);  // most compositions are deterministic
  EXPECT_GT(realizable, 30);
  EXPECT_GT(unrealizable, 15);
  EXPECT_GT(smaller, 5);  // some answers are known before the whole game is explored
}

/// `heuristic` synthesised on the fly guided and breadth first (over every state: the search
/// alone), and `controller` monolithic.
struct ThreeWays {
  Result<SynthesisOutcome> guided, breadth, mono;
};
ThreeWays three_ways(lts::CompiledModel& model, const std::string& heuristic, const std::string& controller) {
  SynthesisOptions options;
  options.strategy = Strategy::on_the_fly;
  options.symmetry = false;
  auto guided = synthesise_in_model(model, heuristic, options);
  options.guided = false;
  auto breadth = synthesise_in_model(model, heuristic, options);
  options.strategy = Strategy::monolithic;
  return {std::move(guided), std::move(breadth), synthesise_in_model(model, controller, options)};
}

TEST(OnTheFly, TheGuidedSearchExpandsLessThanBreadthFirstOnTheDcsFamilies) {
  // The corpus's N = K = 3 instance of each DCS family: the guided search (the best partial
  // solution of the greedy AND-OR search, deepened) expands fewer states than breadth first, with
  // the same answer, and for the families where the goal is near (BW, CM, TL) or where the
  // estimate sees it through the parts waited for (DP: a monitor waits for its philosopher's
  // eat) under a sixth of the monolithic game.
  const fs::path dir = fs::path(AMA_SHARED_DIR) / "corpus/mtsa/dcs";
  for (const char* family : {"AT", "BW", "CM", "DP", "TA", "TL"}) {
    SCOPED_TRACE(family);
    const fs::path file = dir / (std::string(family) + "-3-3.fsp");
    auto model = lts::compile_model_file(file);
    ASSERT_TRUE(model.ok());
    auto [guided, breadth, mono] = three_ways(model, "DirectedController", "MonolithicController");
    ASSERT_TRUE(guided.ok() && breadth.ok() && mono.ok());
    EXPECT_EQ(guided.value().strategy, "on-the-fly");
    EXPECT_TRUE(guided.value().realizable);
    EXPECT_EQ(breadth.value().realizable, guided.value().realizable);
    EXPECT_EQ(mono.value().realizable, guided.value().realizable);
    EXPECT_TRUE(verified(guided.value().verification)) << describe(guided.value().verification);
    EXPECT_LT(guided.value().states_expanded, breadth.value().states_expanded);
    const std::string f = family;
    if (f == "BW" || f == "CM" || f == "DP" || f == "TL") {
      EXPECT_LT(6 * guided.value().states_expanded, mono.value().game_states);
    }
  }
}

TEST(OnTheFly, InterchangeablePartsAreExploredAsOneOnTheDcsFamilies) {
  // The airplanes of AT, the cats and the mice of CM, the companies of BW: explored over one state
  // per class of symmetric states, the game is smaller (CM-3-3: 3! x 3! permutations), with the
  // answer of every state and a controller, unfolded onto the parts' own states, that passes the
  // verifier. DP's philosophers sit at a round table (a swap of two is no symmetry): none found.
  const fs::path dir = fs::path(AMA_SHARED_DIR) / "corpus/mtsa/dcs";
  const std::map<std::string, std::string> expected{
      {"AT", "3 interchangeable parts (requestLand[0] ... requestLand[2])"},
      {"BW", "3 interchangeable parts (assign[0] ... assign[2])"},
      {"CM",
       "3 interchangeable parts (cat[0].move[0] ... cat[2].move[0]), 3 interchangeable parts (mouse[0].move[0] ... "
       "mouse[2].move[0])"},
      {"DP", ""}};
  for (const auto& [family, classes] : expected) {
    SCOPED_TRACE(family);
    auto model = lts::compile_model_file(dir / (family + "-3-3.fsp"));
    ASSERT_TRUE(model.ok());
    SynthesisOptions options;
    options.strategy = Strategy::on_the_fly;
    auto sym = synthesise_in_model(model, "DirectedController", options);
    options.symmetry = false;
    auto every = synthesise_in_model(model, "DirectedController", options);
    ASSERT_TRUE(sym.ok() && every.ok());
    EXPECT_EQ(sym.value().symmetry, classes);
    EXPECT_TRUE(sym.value().realizable);
    EXPECT_TRUE(every.value().realizable);
    ASSERT_TRUE(sym.value().controller);
    EXPECT_TRUE(verified(sym.value().verification)) << describe(sym.value().verification);
    if (classes.empty()) {
      EXPECT_EQ(sym.value().game_states, every.value().game_states);
    } else {
      EXPECT_LT(sym.value().game_states, every.value().game_states);
      EXPECT_LT(sym.value().symmetric_controller_states, sym.value().controller_states);
    }
    if (family == "CM") {
      EXPECT_LT(8 * sym.value().game_states, every.value().game_states);
    }
  }
}

TEST(OnTheFly, TheEstimateSeesTheGoalThroughThePartsAMonitorWaitsFor) {
  // The goal action (batch) is in the trackers only; each tracker waits for its machine's done,
  // which the machine offers only after its start and its ticks, and every machine but the one at
  // work is a tracker away from the goal at once. The estimate reads the machines through the
  // trackers' waits and their sum tells how many are left: without them the search explores the
  // whole reachable game.
  auto model = lts::compile_model_text(R"(
const N = 8
const K = 4
const C = 2
range M = 0..N-1
Machine(I=0) = Idle,
  Idle = (start[I] -> Work[K]),
  Work[k:0..K] = if (k == 0) then (done[I] -> Cool) else (tick[I] -> Work[k-1]),
  Cool = (stop[I] -> Idle).
Power = Level[0],
  Level[l:0..C] = (when (l < C) start[M] -> Level[l+1] | when (l > 0) stop[M] -> Level[l-1]).
Tracker(I=0) = (done[I] -> Seen),
  Seen = (done[I] -> Seen | batch -> Tracker).
||Plant = (Power || forall [i:M] (Machine(i) || Tracker(i))).
set All = {start[M], tick[M], done[M], stop[M], batch}
fluent B = <batch, All\{batch}>
assert Batch = B
controllerSpec Goal = {
  controllable = {start[M]}
  liveness = {Batch}
}
controller ||Mono = Plant~{Goal}.
heuristic ||Directed = Plant~{Goal}.
)",
                                       "line.lts");
  ASSERT_TRUE(model.ok());
  auto [guided, breadth, mono] = three_ways(model, "Directed", "Mono");
  ASSERT_TRUE(guided.ok() && breadth.ok() && mono.ok());
  EXPECT_EQ(guided.value().strategy, "on-the-fly");
  EXPECT_TRUE(guided.value().realizable);
  EXPECT_TRUE(mono.value().realizable);
  EXPECT_TRUE(verified(guided.value().verification)) << describe(guided.value().verification);
  EXPECT_EQ(breadth.value().states_expanded, mono.value().game_states);  // breadth first: everything
  EXPECT_LT(10 * guided.value().states_expanded, mono.value().game_states);
}

/// A random deterministic part over labels of `pool` (its alphabet a random subset), sometimes with ERROR.
Lts random_part(std::mt19937& rng, std::size_t pool) {
  const auto states = 1 + rng() % 4;
  const bool error = rng() % 4 == 0;
  LtsBuilder b(states + (error ? 1 : 0));
  std::vector<LabelId> alphabet;
  for (LabelId l = 0; l < pool; ++l)
    if (rng() % 2 == 0) alphabet.push_back(l);
  if (alphabet.empty()) alphabet.push_back(static_cast<LabelId>(rng() % pool));
  for (LabelId l : alphabet) b.add_label(l);
  for (StateId s = 0; s < states; ++s)
    for (LabelId l : alphabet)
      if (rng() % 100 < 60) b.add_transition(s, l, static_cast<StateId>(rng() % (states + (error ? 1 : 0))));
  if (error) b.set_error_state(static_cast<StateId>(states));
  return std::move(b).build();
}

/// Fewer than `assumptions` assumptions and fewer than 3 guarantees, random over `fluents` fluents.
void add_random_goals(GameSpec& spec, std::mt19937& rng, std::uint32_t fluents, unsigned assumptions) {
  for (unsigned i = 0, na = rng() % assumptions; i < na; ++i)
    spec.assumptions.push_back({"A" + std::to_string(i), test::random_formula(rng, fluents, 2)});
  for (unsigned j = 0, ng = rng() % 3; j < ng; ++j)
    spec.guarantees.push_back({"G" + std::to_string(j), test::random_formula(rng, fluents, 2)});
}

/// The same game over the composition of its parts (`tau`: the composition's hidden label).
Result<GameSpec> with_composed_plant(const GameSpec& parts, LabelId tau) {
  GameSpec whole = parts;
  whole.plant_parts.clear();
  std::vector<const Lts*> list;
  for (const auto& p : parts.plant_parts) list.push_back(&p);
  auto composed = lts::compose(list, tau);
  if (!composed) return Failure{composed.reason()};
  whole.plant = std::move(composed).value();
  return whole;
}

TEST(OnTheFly, RandomCompositionsHaveTheMonolithicAnswer) {
  std::mt19937 rng(20261217);
  int realizable = 0, unrealizable = 0, early = 0, diagnosed = 0;
  for (int round = 0; round < 1500; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    GameSpec parts;
    parts.name = "R";
    const std::size_t pool = 2 + rng() % 4;
    for (std::size_t l = 0; l < pool; ++l) parts.alphabet.intern(std::string(1, static_cast<char>('a' + l)));
    parts.controllable.assign(pool, false);
    for (std::size_t l = 0; l < pool; ++l) parts.controllable[l] = rng() % 2 == 0;
    const auto n = 1 + rng() % 3;
    for (std::size_t i = 0; i < n; ++i) parts.plant_parts.push_back(random_part(rng, pool));
    if (rng() % 4 == 0) {
      parts.monitors.push_back(
          test::alternation_monitor(rng() % 2 ? Monitor::Kind::safety : Monitor::Kind::constraint));
    }
    const auto fluents = static_cast<std::uint32_t>(rng() % 4);
    for (std::uint32_t f = 0; f < fluents; ++f) {
      logic::Fluent fl{"F" + std::to_string(f), {}, {}, rng() % 3 == 0};
      for (LabelId l = 0; l < pool; ++l) {
        const auto r = rng() % 4;
        if (r == 0) fl.initiating.push_back(l);
        if (r == 1) fl.terminating.push_back(l);
      }
      parts.fluents.push_back(std::move(fl));
    }
    add_random_goals(parts, rng, fluents, 3);
    auto composed = with_composed_plant(parts, static_cast<LabelId>(pool));  // a tau no part uses
    ASSERT_TRUE(composed.ok()) << composed.reason();
    const GameSpec& whole = composed.value();

    auto fly = synthesise_on_the_fly(parts);
    ASSERT_TRUE(fly.ok()) << fly.reason();
    auto mono = synthesise(whole);
    ASSERT_TRUE(mono.ok()) << mono.reason();
    ASSERT_EQ(fly.value().realizable, mono.value().realizable)
        << fly.value().reason() << " / " << mono.value().reason();
    EXPECT_EQ(fly.value().strategy, "on-the-fly");
    if (fly.value().game_states < mono.value().game_states) ++early;
    if (fly.value().realizable) {
      ++realizable;
      ASSERT_TRUE(fly.value().controller);
      EXPECT_TRUE(verified(fly.value().verification)) << describe(fly.value().verification);
      // The same controller on the composed plant, by the verifier's other environment form.
      const auto report = verify(whole, *fly.value().controller);
      EXPECT_TRUE(report.ok()) << to_string(report.failed) << ": " << report.message;
    } else {
      ++unrealizable;
      ASSERT_TRUE(fly.value().explanation);
      EXPECT_NE(fly.value().explanation->kind, LossKind::none);
      // The requirements to blame: the same findings from the smaller games on the fly.
      ASSERT_TRUE(mono.value().explanation);
      EXPECT_EQ(fly.value().explanation->culprits, mono.value().explanation->culprits);
      if (!fly.value().explanation->culprits.empty()) ++diagnosed;
    }
  }
  std::printf("realizable %d, unrealizable %d (%d with requirements named), early %d\n", realizable, unrealizable,
              diagnosed, early);
  EXPECT_GT(diagnosed, 50);
  EXPECT_GT(realizable, 200);
  EXPECT_GT(unrealizable, 200);
  EXPECT_GT(early, 50);
}

/// `templ` (over labels 0..shared-1 shared, then one per role) with copy `c`'s own label for each
/// role (shared + c * roles + role); `fair`: each role's move for every copy (an observer that
/// treats the copies alike), else for copy `c` only.
Lts instance(const Lts& templ, std::size_t shared, std::size_t roles, std::size_t copies, std::size_t c, bool fair) {
  LtsBuilder b(templ.num_states());
  auto own = [&](std::size_t copy, LabelId a) { return static_cast<LabelId>(shared + copy * roles + (a - shared)); };
  for (LabelId a : templ.alphabet()) {
    if (a < shared) {
      b.add_label(a);
    } else {
      for (std::size_t k = 0; k < copies; ++k)
        if (fair || k == c) b.add_label(own(k, a));
    }
  }
  for (StateId s = 0; s < templ.num_states(); ++s)
    for (const auto& e : templ.out(s)) {
      if (e.label < shared) {
        b.add_transition(s, e.label, e.target);
      } else {
        for (std::size_t k = 0; k < copies; ++k)
          if (fair || k == c) b.add_transition(s, own(k, e.label), e.target);
      }
    }
  b.set_initial(templ.initial());
  if (templ.error_state()) b.set_error_state(*templ.error_state());
  return std::move(b).build();
}

/// Whether `trace`, then `cycle`, is a play of the (deterministic) plant, the cycle back where it
/// began on the plant's states.
bool plays(const Lts& plant, const Alphabet& names, const std::vector<std::string>& trace,
           const std::vector<std::string>& cycle) {
  StateId s = plant.initial();
  auto walk = [&](const std::vector<std::string>& actions) {
    for (const auto& a : actions) {
      const auto l = names.find(a);
      const auto t = l ? plant.successor(s, *l) : std::nullopt;
      if (!t) return false;
      s = *t;
    }
    return true;
  };
  if (!walk(trace)) return false;
  const StateId start = s;
  return walk(cycle) && (cycle.empty() || s == start);
}

TEST(OnTheFly, RandomCompositionsOfCopiesHaveTheMonolithicAnswerOverTheirSymmetry) {
  // Copies of a random process, each with its own actions, beside observers that treat them alike
  // or single one out, fluents and controllable actions alike for the copies or not: explored over
  // the classes of symmetric states the answer is the monolithic one, and the controller unfolded
  // onto the parts' own states passes the verifier on the parts and on the composed plant.
  std::mt19937 rng(20261224);
  int symmetric = 0, realizable = 0, unrealizable = 0, smaller = 0, replayed = 0;
  for (int round = 0; round < 800; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const std::size_t shared = 1 + rng() % 3, roles = 1 + rng() % 2, copies = 2 + rng() % 2;
    const std::size_t pool = shared + copies * roles;
    GameSpec parts;
    parts.name = "S";
    for (std::size_t l = 0; l < pool; ++l)
      parts.alphabet.intern(l < shared ? "s" + std::to_string(l)
                                       : "c" + std::to_string((l - shared) / roles) + "." +
                                             std::to_string((l - shared) % roles));
    const bool alike = rng() % 4 != 0;  // controllable actions alike for the copies
    std::vector<bool> role_controllable(roles);
    for (std::size_t r = 0; r < roles; ++r) role_controllable[r] = rng() % 2 == 0;
    parts.controllable.assign(pool, false);
    for (std::size_t l = 0; l < pool; ++l)
      parts.controllable[l] = l >= shared && alike ? role_controllable[(l - shared) % roles] : rng() % 2 == 0;
    const Lts templ = random_part(rng, shared + roles);
    for (std::size_t c = 0; c < copies; ++c)
      parts.plant_parts.push_back(instance(templ, shared, roles, copies, c, false));
    for (unsigned i = 0, n = rng() % 3; i < n; ++i) {
      const Lts observer = random_part(rng, shared + roles);
      parts.plant_parts.push_back(instance(observer, shared, roles, copies, rng() % copies, rng() % 3 != 0));
    }
    const auto fluents = static_cast<std::uint32_t>(rng() % 3);
    for (std::uint32_t f = 0; f < fluents; ++f) {
      logic::Fluent fl{"F" + std::to_string(f), {}, {}, rng() % 3 == 0};
      const bool fair = rng() % 3 != 0;
      for (LabelId a = 0; a < shared + roles; ++a) {
        const auto r = rng() % 4;
        if (r > 1) continue;
        auto& set = r == 0 ? fl.initiating : fl.terminating;
        if (a < shared) {
          set.push_back(a);
        } else {
          const std::size_t one = rng() % copies;
          for (std::size_t k = 0; k < copies; ++k)
            if (fair || k == one) set.push_back(static_cast<LabelId>(shared + k * roles + (a - shared)));
        }
      }
      parts.fluents.push_back(std::move(fl));
    }
    add_random_goals(parts, rng, fluents, 2);
    auto composed = with_composed_plant(parts, static_cast<LabelId>(pool));
    ASSERT_TRUE(composed.ok()) << composed.reason();
    const GameSpec& whole = composed.value();

    auto fly = synthesise_on_the_fly(parts);
    ASSERT_TRUE(fly.ok()) << fly.reason();
    auto mono = synthesise(whole);
    ASSERT_TRUE(mono.ok()) << mono.reason();
    const auto& f = fly.value();
    ASSERT_EQ(f.realizable, mono.value().realizable) << f.symmetry << ": " << f.reason();
    SynthesisOptions every_state;
    every_state.symmetry = false;
    auto plain = synthesise_on_the_fly(parts, every_state);
    ASSERT_TRUE(plain.ok()) << plain.reason();
    EXPECT_TRUE(plain.value().symmetry.empty());
    if (!f.symmetry.empty()) {
      ++symmetric;
      if (f.realizable && f.game_states < plain.value().game_states) ++smaller;
    }
    if (f.realizable) {
      ++realizable;
      ASSERT_TRUE(f.controller);
      EXPECT_TRUE(verified(f.verification)) << describe(f.verification);
      const auto report = verify(whole, *f.controller);
      EXPECT_TRUE(report.ok()) << to_string(report.failed) << ": " << report.message;
    } else {
      ++unrealizable;
      ASSERT_TRUE(f.explanation);  // explained on the parts' own states
      EXPECT_NE(f.explanation->kind, LossKind::none);
      EXPECT_TRUE(plays(whole.plant, whole.alphabet, f.explanation->trace, f.explanation->cycle))
          << f.explanation->summary();
      if (!f.symmetry.empty() && !f.explanation->trace.empty()) ++replayed;
    }
  }
  std::printf("symmetric %d (%d realizable over fewer states, %d plays replayed), realizable %d, unrealizable %d\n",
              symmetric, smaller, replayed, realizable, unrealizable);
  EXPECT_GT(replayed, 50);
  EXPECT_GT(symmetric, 200);
  EXPECT_GT(smaller, 30);
  EXPECT_GT(realizable, 100);
  EXPECT_GT(unrealizable, 100);
}

TEST(OnTheFly, APartThatSinglesOutACopyKeepsItOutOfTheSymmetry) {
  // Three copies of a worker; the trap makes the first one's done fatal, so the controller must
  // never start it. Only the other two are interchangeable: taking the first for one of them
  // would let the controller start it (its class's state looks safe).
  auto model = lts::compile_model_text(R"(
range R = 0..2
W(I=0) = (go[I] -> done[I] -> W).
Trap = (done[0] -> ERROR).
||Plant = (forall [i:R] W(i) || Trap).
fluent D = <done[R], go[R]>
assert Done = D
controllerSpec Goal = {
  controllable = {go[R]}
  liveness = {Done}
}
heuristic ||Directed = Plant~{Goal}.
controller ||Mono = Plant~{Goal}.
)",
                                       "trap.lts");
  ASSERT_TRUE(model.ok());
  SynthesisOptions options;
  auto fly = synthesise_in_model(model, "Directed", options);
  ASSERT_TRUE(fly.ok()) << fly.reason();
  const auto& f = fly.value();
  EXPECT_EQ(f.strategy, "on-the-fly") << f.note;
  EXPECT_EQ(f.symmetry, "2 interchangeable parts (done[1] ... done[2])");
  EXPECT_TRUE(f.realizable);
  ASSERT_TRUE(f.controller);
  EXPECT_TRUE(verified(f.verification)) << describe(f.verification);
  const auto& actions = f.controller->alphabet();
  for (StateId s = 0; s < f.controller->lts().num_states(); ++s)
    for (const auto& e : f.controller->lts().out(s)) EXPECT_NE(actions.name(e.label), "go[0]");
  // Past the unfolding's limit: the answer, and the controller's size over the classes only.
  options.max_controller_states = 2;
  auto capped = synthesise_in_model(model, "Directed", options);
  ASSERT_TRUE(capped.ok()) << capped.reason();
  EXPECT_TRUE(capped.value().realizable);
  EXPECT_FALSE(capped.value().controller);
  EXPECT_GT(capped.value().symmetric_controller_states, 0U);
  EXPECT_NE(capped.value().note.find("not built"), std::string::npos) << capped.value().note;
}

TEST(OnTheFly, CopiesWithTwoActionsBetweenTheSameStatesAreInterchangeable) {
  // A worker's done and fail both lead back to its start: the copies' own actions between the
  // same two states are paired by their names without numbers (done[1] with done[2], not fail[2]).
  // A station serves one worker at a time; the environment may fail a job, but not forever.
  auto model = lts::compile_model_text(R"(
range R = 0..3
W(I=0) = (go[I] -> (done[I] -> W | fail[I] -> W)).
Station = (go[R] -> {done[R], fail[R]} -> Station).
||Plant = (forall [i:R] W(i) || Station).
fluent D = <done[R], go[R]>
fluent F = <fail[R], done[R]>
assert Done = D
assert NotFailed = !F
controllerSpec Goal = {
  assumption = {NotFailed}
  controllable = {go[R]}
  liveness = {Done}
}
heuristic ||Directed = Plant~{Goal}.
controller ||Mono = Plant~{Goal}.
)",
                                       "workers.lts");
  ASSERT_TRUE(model.ok());
  SynthesisOptions options;
  auto fly = synthesise_in_model(model, "Directed", options);
  options.strategy = Strategy::monolithic;
  auto mono = synthesise_in_model(model, "Mono", options);
  ASSERT_TRUE(fly.ok() && mono.ok());
  EXPECT_EQ(fly.value().strategy, "on-the-fly") << fly.value().note;
  EXPECT_EQ(fly.value().symmetry, "4 interchangeable parts (done[0] ... done[3])");
  EXPECT_EQ(fly.value().realizable, mono.value().realizable);
  EXPECT_TRUE(fly.value().realizable);
  ASSERT_TRUE(fly.value().controller);
  EXPECT_TRUE(verified(fly.value().verification)) << describe(fly.value().verification);
}

TEST(OnTheFly, NondeterministicCompositionFallsBackWithANote) {
  auto model = lts::compile_model_text(R"(
P = (a -> P | a -> STOP).
Q = (b -> Q).
||Plant = (P || Q).
fluent FA = <a, b>
controllerSpec G = { liveness = {FA} controllable = {a} }
heuristic ||C = Plant~{G}.
)",
                                       "nondet.lts");
  ASSERT_TRUE(model.ok());
  auto out = synthesise_in_model(model, "C");
  ASSERT_TRUE(out.ok()) << out.reason();
  EXPECT_EQ(out.value().strategy, "monolithic");
  EXPECT_NE(out.value().note.find("nondeterministic"), std::string::npos) << out.value().note;
  EXPECT_FALSE(out.value().realizable);  // the environment's b is always possible: FA can be kept false
  ASSERT_TRUE(out.value().explanation);
  EXPECT_EQ(out.value().explanation->kind, LossKind::liveness);
}

TEST(OnTheFly, RequirementsToBlameAreNamedOnTheFlyAndNotGuessedPastTheBudget) {
  auto model = lts::compile_model_text(R"(
range Dr = 0..1
Drone(I=0) = Fly,
  Fly = (low[I] -> Low | patrol[I] -> Fly),
  Low = (land[I] -> Charge | patrol[I] -> Fly),
  Charge = (charged[I] -> takeoff[I] -> Fly).
Pad = Free,
  Free = (land[i:Dr] -> Busy[i]),
  Busy[i:Dr] = (takeoff[i] -> Free | land[j:Dr] -> ERROR).
||Plant = (forall [i:Dr] Drone(i) || Pad).
fluent Patrolled[i:Dr] = <patrol[i], {low[i], land[i]}>
assert P0 = Patrolled[0]
assert P1 = Patrolled[1]
ltl_property NoPatrolTwo = [](!(Patrolled[0] && Patrolled[1]))
ltl_property Grounded1 = [](!patrol[1])
controllerSpec Goal = {
  safety = {NoPatrolTwo, Grounded1}
  controllable = {land[Dr], patrol[Dr], takeoff[Dr]}
  liveness = {P0, P1}
}
heuristic ||C = Plant~{Goal}.
)",
                                       "pads.lts");
  ASSERT_TRUE(model.ok());
  auto out = synthesise_in_model(model, "C");
  ASSERT_TRUE(out.ok()) << out.reason();
  EXPECT_EQ(out.value().strategy, "on-the-fly");
  ASSERT_FALSE(out.value().realizable);
  ASSERT_TRUE(out.value().explanation);
  EXPECT_EQ(out.value().explanation->culprits,
            "the liveness goal P1 (Patrolled[1]) cannot be met under safety Grounded1 (without it, it can)");
  auto parts = game_spec_from_model(model, "C", PlantForm::parts);
  ASSERT_TRUE(parts.ok()) << parts.reason();
  EXPECT_EQ(diagnose_unrealizable(parts.value()), out.value().explanation->culprits);
  // Smaller games that cannot be explored within the budget name nothing rather than a guess.
  EXPECT_EQ(diagnose_unrealizable(parts.value(), 64, 2), "");
  EXPECT_EQ(diagnose_unrealizable(parts.value(), 2), "");  // the whole game, then the budget of games ends
}

/// `drones` drones sharing a pad (ERROR on a second landing), with `safety` over drone 0 and
/// `controllable` as given, as `heuristic` C and `controller` M.
std::string drone_model(int drones, const std::string& safety, const std::string& controllable) {
  return "range Dr = 0.." + std::to_string(drones - 1) + R"(
Drone(I=0) = Fly,
  Fly = (low[I] -> Low | patrol[I] -> Fly),
  Low = (land[I] -> Charge | patrol[I] -> Fly),
  Charge = (charged[I] -> takeoff[I] -> Fly).
Pad = Free, Free = (land[i:Dr] -> Busy[i]), Busy[i:Dr] = (takeoff[i] -> Free | land[j:Dr] -> ERROR).
||Plant = (forall [i:Dr] Drone(i) || Pad).
ltl_property NoPatrol = [](!patrol[0])
ltl_property StayUp = [](!land[0])
ltl_property NoPatrolAgain = [](!patrol[0])
ltl_property StayUpAgain = [](!land[0])
controllerSpec Goal = { safety = {)" +
         safety + "} controllable = {" + controllable + R"(} }
heuristic ||C = Plant~{Goal}.
controller ||M = Plant~{Goal}.
)";
}

TEST(OnTheFly, SafetyFindingsNameThePropertiesNotThePlant) {
  struct Case {
    int drones;
    std::string safety, controllable, culprits;
  };
  const std::vector<Case> cases = {
      // Either property alone can be kept.
      {1, "NoPatrol, StayUp", "land[Dr], patrol[Dr], takeoff[Dr]",
       "safety NoPatrol or StayUp cannot be kept (without it a safe controller exists)"},
      // No one property's removal helps, removing them all does.
      {1, "NoPatrol, StayUp, NoPatrolAgain, StayUpAgain", "land[Dr], patrol[Dr], takeoff[Dr]",
       "the safety requirements cannot be kept together"},
      // Nothing to blame but the plant (the drones land when they will), whose ERROR the play shows.
      {2, "NoPatrol", "patrol[Dr], takeoff[Dr]", ""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.safety + " / " + c.controllable);
    auto model = lts::compile_model_text(drone_model(c.drones, c.safety, c.controllable), "drones.lts");
    ASSERT_TRUE(model.ok());
    for (const char* name : {"C", "M"}) {
      auto out = synthesise_in_model(model, name);
      ASSERT_TRUE(out.ok()) << out.reason();
      EXPECT_EQ(out.value().strategy, std::string(name) == "C" ? "on-the-fly" : "monolithic");
      ASSERT_FALSE(out.value().realizable);
      ASSERT_TRUE(out.value().explanation);
      EXPECT_EQ(out.value().explanation->kind, LossKind::safety);
      EXPECT_EQ(out.value().explanation->culprits, c.culprits) << name;
    }
  }
}

TEST(OnTheFly, PartsUnfoldNestedCompositesAndKeepHiddenOnesWhole) {
  auto model = lts::compile_model_text(R"(
A = (a -> b -> A).
B = (b -> c -> B).
C = (c -> x -> C | y -> C).
||AB = (A || B).
||All = (AB || C).
||Hidden = (AB || C)\{b}.
minimal ||Min = (A || B).
)",
                                       "parts.lts");
  ASSERT_TRUE(model.ok());
  auto all = model.parallel_parts("All");
  ASSERT_TRUE(all.ok()) << all.reason();
  EXPECT_EQ(all.value().size(), 3U);
  std::vector<const Lts*> list = all.value();
  auto composed = lts::compose(list, model.tau_label());
  ASSERT_TRUE(composed.ok());
  EXPECT_GT(composed.value().num_states(), 4U);
  EXPECT_EQ(composed.value().num_states(), model.lts("All").value()->num_states());
  EXPECT_EQ(composed.value().num_transitions(), model.lts("All").value()->num_transitions());
  auto hidden = model.parallel_parts("Hidden");
  ASSERT_TRUE(hidden.ok());
  EXPECT_EQ(hidden.value().size(), 1U);
  auto min = model.parallel_parts("Min");
  ASSERT_TRUE(min.ok());
  EXPECT_EQ(min.value().size(), 1U);
  auto prim = model.parallel_parts("A");
  ASSERT_TRUE(prim.ok());
  EXPECT_EQ(prim.value().size(), 1U);
}

}  // namespace
}  // namespace ama::synthesis
