// The bridge from compiled models: action atoms, safety properties, constraints, controllers
// defined for later composites, and clear errors. Models of the kind of the GR(1) corpus.
#include "ama/lts/model.hpp"

#include <gtest/gtest.h>

#include "ama/synthesis/model_spec.hpp"
#include "ama/synthesis/synthesise.hpp"
#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

lts::CompiledModel compile(const std::string& text) {
  auto m = lts::compile_model_text(text, "test.lts");
  std::string diags;
  for (const auto& d : m.diagnostics()) diags += spec::format(d) + "\n";
  EXPECT_TRUE(m.ok()) << diags;
  return m;
}

SynthesisOutcome synth(lts::CompiledModel& m, const std::string& name) {
  auto r = synthesise_in_model(m, name);
  EXPECT_TRUE(r.ok()) << r.reason();
  if (!r.ok()) return {};
  auto out = std::move(r).value();
  if (out.realizable) {
    EXPECT_TRUE(ama::synthesis::verified(out.verification)) << ama::synthesis::describe(out.verification);
  }
  return out;
}

// A 2x2 patrol in the style of the paper: go[i] controllable, arrived[i] not, cell 3 is no-fly.
const char* kPatrol = R"(
const N = 4
range Cell = 0..N-1
Drone = At[0],
At[i:Cell] = (when (i == 0 || i == 3) go[1] -> Fly[1] | when (i == 0 || i == 3) go[2] -> Fly[2]
             | when (i == 1 || i == 2) go[0] -> Fly[0] | when (i == 1 || i == 2) go[3] -> Fly[3]),
Fly[j:Cell] = (arrived[j] -> At[j]).
||Plant = Drone.
fluent InCell[i:Cell] = <arrived[i], go[Cell]>
ltl_property NoFly = [](!InCell[3])
assert AtOne = InCell[1]
assert AtTwo = InCell[2]
controllerSpec Goal = {
  safety = {NoFly}
  liveness = {AtOne, AtTwo}
  controllable = {go[Cell]}
}
controller ||C = Plant~{Goal}.
assert Check = ([]<>AtOne && []<>AtTwo && [](!InCell[3]))
||Sys = (C || Plant).
)";

TEST(ModelBridge, PatrolInFspIsRealizableAndSysSatisfiesCheck) {
  auto m = compile(kPatrol);
  ASSERT_TRUE(m.ok());
  const auto out = synth(m, "C");
  ASSERT_TRUE(out.realizable) << out.reason();
  // The controller never flies to the no-fly cell.
  for (LabelId l = 0; l < out.controller->alphabet().size(); ++l) {
    if (out.controller->alphabet().name(l) != "go[3]") continue;
    for (const auto& e : out.controller->lts().edges()) EXPECT_NE(e.label, l);
  }
  const auto check = lts::check_assert(m, "Check", "Sys");
  EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds) << check.message;
}

TEST(ModelBridge, ActionAtomsInLivenessAndUncontrollableSafetyViolation) {
  auto m = compile(R"(
P = (a -> Q | b -> P), Q = (c -> P | d -> P).
||Plant = P.
assert AfterD = d
ltl_property NoC = [](!c)
controllerSpec Live = { liveness = {AfterD} controllable = {a, b} }
controllerSpec Safe = { safety = {NoC} controllable = {a, b} }
controller ||L = Plant~{Live}.
controller ||S = Plant~{Safe}.
)");
  ASSERT_TRUE(m.ok());
  const auto live = synth(m, "L");
  EXPECT_FALSE(live.realizable);  // after a, the environment picks c or d: it can avoid d forever
  ASSERT_TRUE(live.explanation);
  EXPECT_EQ(live.explanation->kind, LossKind::liveness);
  const auto safe = synth(m, "S");
  EXPECT_TRUE(safe.realizable);  // never play a
}

TEST(ModelBridge, ConstraintRestrictsTheEnvironment) {
  // Without the constraint the environment can avoid d; the constraint forbids c.
  auto m = compile(R"(
P = (a -> Q), Q = (c -> P | d -> P).
||Plant = P.
assert AfterD = d
constraint NoC = [](!c)
controllerSpec Live = { safety = {NoC} liveness = {AfterD} controllable = {a} }
controllerSpec LiveFree = { liveness = {AfterD} controllable = {a} }
controller ||L = Plant~{Live}.
controller ||F = Plant~{LiveFree}.
)");
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(synth(m, "L").realizable);
  EXPECT_FALSE(synth(m, "F").realizable);
}

TEST(ModelBridge, AConjunctionOfSafetyGoalsIsOneMonitorPerConjunctWithTheSameAnswer) {
  // `forall [i:R] [](Lapped[i] -> !baton[i])`: the monitor of the whole tracks every Lapped[i]
  // (2^N states); one monitor per conjunct tracks one each. Same answers both ways, with the
  // controller's relay kept safe (it never hands a runner the baton twice in a round) and, with
  // a runner that must run twice, unrealizable.
  const std::string relay = R"(
const N = 5
range R = 0..N-1
Runner(I=0) = Wait,
  Wait = (baton[I] -> Run[2]),
  Run[k:0..2] = if (k == 0) then (lap[I] -> Wait) else (step[I] -> Run[k-1]).
Gate = (baton[i:R] -> Busy[i]),
  Busy[i:R] = (lap[i] -> Gate).
Judge(I=0) = (lap[I] -> Seen),
  Seen = (lap[I] -> Seen | finish -> Judge).
Twice = (lap[0] -> lap[0] -> finish -> Twice).
||Plant = (Gate || forall [i:R] (Runner(i) || Judge(i))).
||TwicePlant = (Plant || Twice).
set All = {baton[R], step[R], lap[R], finish}
fluent Round = <finish, All\{finish}>
fluent Lapped[i:R] = <lap[i], finish>
assert Finish = Round
ltl_property Once = forall [i:R] [](Lapped[i] -> !baton[i])
controllerSpec Goal = { safety = {Once} controllable = {baton[R]} liveness = {Finish} }
controller ||C = Plant~{Goal}.
heuristic ||H = Plant~{Goal}.
controller ||T = TwicePlant~{Goal}.
)";
  auto m = compile(relay);
  ASSERT_TRUE(m.ok());
  auto split = m.safety_monitors("Once");
  ASSERT_TRUE(split.ok()) << split.reason();
  EXPECT_EQ(split.value().size(), 5U);
  auto whole = m.lts("Once");
  ASSERT_TRUE(whole.ok());
  EXPECT_GE(whole.value()->num_states(), 32U);  // every valuation of the five Lapped fluents
  for (const Lts* part : split.value()) EXPECT_LE(part->num_states(), 3U);
  for (const char* name : {"C", "H", "T"}) {
    SCOPED_TRACE(name);
    auto spec = game_spec_from_model(m, name);
    ASSERT_TRUE(spec.ok()) << spec.reason();
    EXPECT_EQ(spec.value().monitors.size(), 5U);
    for (const auto& mon : spec.value().monitors) EXPECT_EQ(mon.name, "Once");
    GameSpec one = spec.value();  // the same game with the monitor of the whole formula
    one.monitors.assign(1, Monitor{"Once", Monitor::Kind::safety, *whole.value()});
    auto a = synthesise(spec.value());
    auto b = synthesise(one);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a.value().realizable, b.value().realizable);
    EXPECT_EQ(a.value().realizable, std::string(name) != "T");
    if (a.value().realizable) {
      EXPECT_TRUE(verified(a.value().verification)) << describe(a.value().verification);
      EXPECT_TRUE(verified(b.value().verification)) << describe(b.value().verification);
    }
  }
  EXPECT_TRUE(synth(m, "C").realizable);  // and through the model, verified against it
  EXPECT_TRUE(synth(m, "H").realizable);
}

TEST(ModelBridge, ALivenessLossIsShownByAPlayThatKeepsTheSafetyGoals) {
  // The controller can stay safe (good) but then never reaches `goal`; its first move (bad) breaks
  // the safety goal. The sample play of the liveness loss takes the safe move and ends in a cycle.
  auto m = compile(R"(
P = (bad -> Q | good -> R), Q = (spin -> Q | goal -> P), R = (spin -> R).
||Plant = P.
fluent G = <goal, {bad, good, spin}>
assert Goal = G
ltl_property NoBad = [](!bad)
controllerSpec Spec = { safety = {NoBad} liveness = {Goal} controllable = {bad, good} }
controller ||C = Plant~{Spec}.
heuristic ||H = Plant~{Spec}.
)");
  ASSERT_TRUE(m.ok());
  for (const char* name : {"C", "H"}) {
    SCOPED_TRACE(name);
    const auto out = synth(m, name);
    EXPECT_FALSE(out.realizable);
    ASSERT_TRUE(out.explanation);
    EXPECT_EQ(out.explanation->kind, LossKind::liveness);
    EXPECT_EQ(out.explanation->trace, (std::vector<std::string>{"good"}));
    EXPECT_EQ(out.explanation->cycle, (std::vector<std::string>{"spin"}));
  }
}

TEST(ModelBridge, TemporalLivenessIsAClearError) {
  auto m = compile(R"(
P = (a -> P | b -> P).
||Plant = P.
fluent F = <a, b>
assert Bad = <>F
controllerSpec G = { liveness = {Bad} controllable = {a, b} }
controller ||C = Plant~{G}.
)");
  ASSERT_TRUE(m.ok());
  auto r = synthesise_in_model(m, "C");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("fluent-only"), std::string::npos) << r.reason();
  EXPECT_FALSE(synthesise_in_model(m, "Missing").ok());
}

// The moving-obstacle grid written as a user writes it (indexed local processes, `when`
// guards, `def`s) gives the game of the plant the benchmark builds directly, and the same answer;
// the controller from the model passes the independent verifier (synth above).
TEST(ModelBridge, ObstacleGridInFspIsTheDirectGame) {
  for (int cells : {12, 48, 70}) {
    const test::GridLayout grid(cells);
    auto m = compile(test::obstacle_grid_fsp(grid));
    const auto from_model = synth(m, "Controller");
    auto direct = synthesise(test::obstacle_grid(grid));
    ASSERT_TRUE(direct.ok()) << direct.reason();
    EXPECT_EQ(from_model.realizable, direct.value().realizable) << cells;
    EXPECT_EQ(from_model.game_states, direct.value().game_states) << cells;
    EXPECT_EQ(from_model.game_transitions, direct.value().game_transitions) << cells;
  }
}

}  // namespace
}  // namespace ama::synthesis
