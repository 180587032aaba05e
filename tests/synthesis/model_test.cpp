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
