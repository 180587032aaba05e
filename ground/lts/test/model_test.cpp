#include "ama/lts/model.hpp"

#include <gtest/gtest.h>

#include "ama/lts/operators.hpp"
#include "diagnostics_text.hpp"

namespace {

using ama::lts::compile_model_text;
using ama::lts::CompiledModel;

using ama::lts::test::diags;

struct Size {
  std::size_t states, transitions, alphabet;
  bool error;
};

Size size_of(CompiledModel& m, const std::string& name) {
  auto r = m.lts(name);
  EXPECT_TRUE(r.ok()) << r.reason() << "\n" << diags(m);
  if (!r) return {0, 0, 0, false};
  const auto& l = *r.value();
  std::size_t alpha = 0;
  for (auto x : l.alphabet())
    if (x != m.tau_label()) ++alpha;
  return {l.num_states() - (l.error_state() ? 1 : 0), l.num_transitions(), alpha, ama::lts::error_reachable(l)};
}

const char* kModel = R"(
const N = 3
range R = 0..N
P = (a -> b -> P).
Q = (b -> c -> Q).
A = (a -> A).
B = (b -> B).
COUNT = C[0],
  C[i:R] = (when (i<N) inc -> C[i+1] | when (i>0) dec -> C[i-1]).
E = (a -> ERROR | b -> E).
property SAFE = (a -> b -> SAFE).
S(I=0) = (go[I] -> S).
X = (a -> X) + {z}.
Z = (z -> Z | a -> Z).
Chain = ({x, y} -> w -> Chain).
Bind = (pick[i:0..1] -> put[i] -> Bind).
||PQ = (P || Q).
||AB = (A || B).
minimal ||M = P\{b}.
||Rel = P/{x/a}.
||Two = (p:P || q:P).
||Shared = {p, q}::P.
||All = forall [i:0..2] S(i).
||Pr = (A || B) << {a}.
||Low = (A || B) >> {a}.
||XZ = (X || Z).
||Iface = (P || Q) @ {a}.
)";

TEST(Model, GoldenStateCounts) {
  auto m = compile_model_text(kModel, "golden.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  auto check = [&](const std::string& name, std::size_t s, std::size_t t, std::size_t a, bool e) {
    const auto z = size_of(m, name);
    EXPECT_EQ(z.states, s) << name;
    EXPECT_EQ(z.transitions, t) << name;
    EXPECT_EQ(z.alphabet, a) << name;
    EXPECT_EQ(z.error, e) << name;
  };
  check("P", 2, 2, 2, false);
  check("PQ", 4, 5, 3, false);
  check("AB", 1, 2, 2, false);
  check("COUNT", 4, 6, 2, false);
  check("E", 1, 2, 2, true);
  check("SAFE", 2, 4, 2, true);  // two states plus ERROR, every state complete
  check("All", 1, 3, 3, false);
  check("M", 1, 1, 1, false);  // a -> tau -> a ... is one state modulo weak bisimulation
  check("Rel", 2, 2, 2, false);
  check("Two", 4, 8, 4, false);
  check("Shared", 2, 4, 4, false);
  check("Pr", 1, 1, 2, false);
  check("Low", 1, 1, 2, false);
  check("XZ", 1, 1, 2, false);     // z is in X's alphabet but X never offers it
  check("Chain", 2, 3, 3, false);  // {x,y} share one successor state
  check("Bind", 3, 4, 4, false);   // the bound index keeps two successors apart
  check("Iface", 4, 5, 1, false);
}

TEST(Model, RelabelledAndInterfaceLabels) {
  auto m = compile_model_text(kModel, "golden.lts");
  auto rel = m.lts("Rel");
  ASSERT_TRUE(rel.ok());
  ASSERT_TRUE(m.alphabet().find("x").has_value());
  EXPECT_TRUE(rel.value()->has_label(*m.alphabet().find("x")));
  EXPECT_FALSE(rel.value()->has_label(*m.alphabet().find("a")));
  auto two = m.lts("Two");
  ASSERT_TRUE(two.ok());
  EXPECT_TRUE(two.value()->has_label(*m.alphabet().find("p.a")));
}

// A reference to an undefined local process: an error at the reference (LTSA's "definition not
// found"), or with undefined_as_stop a warning and STOP. Outside the defined indices: a warning.
TEST(Model, UndefinedLocalIsAnErrorUnlessReadAsStop) {
  const char* text =
      "const N = 2\nUndefined = (a -> Missing | b -> Undefined).\n"
      "Outside = B[0],\n  B[i:0..N] = (down -> B[i-1] | up -> B[i]).\n";
  auto strict = compile_model_text(text, "undefined.lts");
  const auto r = strict.lts("Undefined");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("undefined.lts:2:19: process 'Missing' is not defined in 'Undefined'"), std::string::npos)
      << r.reason();
  EXPECT_FALSE(strict.ok());
  const auto outside = strict.lts("Outside");
  ASSERT_TRUE(outside.ok()) << outside.reason();
  EXPECT_EQ(outside.value()->num_states(), 2u);  // B[0] (up stays there) and the STOP of B[-1]
  bool warned_outside = false;
  for (const auto& d : strict.diagnostics())
    warned_outside = warned_outside || (d.severity == ama::spec::Severity::warning &&
                                        d.message.find("'B[-1]' is outside the defined indices") != std::string::npos);
  EXPECT_TRUE(warned_outside) << diags(strict);

  ama::lts::CompileOptions options;
  options.undefined_as_stop = true;
  auto lenient = compile_model_text(text, "undefined.lts", options);
  const auto z = size_of(lenient, "Undefined");
  EXPECT_EQ(z.states, 2u);
  EXPECT_EQ(z.transitions, 2u);
  EXPECT_TRUE(lenient.ok()) << diags(lenient);
  bool warned = false;
  for (const auto& d : lenient.diagnostics())
    warned = warned || (d.severity == ama::spec::Severity::warning && d.message.find("Missing") != std::string::npos &&
                        d.message.find("treated as STOP") != std::string::npos);
  EXPECT_TRUE(warned) << diags(lenient);
}

// Every process is checked when the model is compiled, built or not, in every branch.
TEST(Model, UndefinedLocalsAreFoundWithoutBuildingTheProcess) {
  auto m = compile_model_text("const C = 1\nUsed = (a -> Used).\nUnused = (b -> if C > 0 then Unused else Nowhere).\n",
                              "eager.lts");
  EXPECT_FALSE(m.ok());
  bool located = false;
  for (const auto& d : m.diagnostics())
    located = located || (d.severity == ama::spec::Severity::error && d.location.line == 3 && d.location.column == 42 &&
                          d.message.find("'Nowhere' is not defined in 'Unused'") != std::string::npos);
  EXPECT_TRUE(located) << diags(m);
  ama::lts::CompileOptions options;
  options.undefined_as_stop = true;
  EXPECT_TRUE(compile_model_text("Unused = (b -> Nowhere).\n", "eager.lts", options).ok());
}

TEST(Model, SemanticErrorsAreLocated) {
  auto m = compile_model_text("const N = M + 1\nP = (a[N] -> P).\n||C = (Q || Nope).\nQ = (b -> Q).\n", "bad.lts");
  EXPECT_FALSE(m.ok());
  auto r = m.lts("C");
  EXPECT_FALSE(r.ok());
  bool undefined_m = false, undefined_nope = false;
  for (const auto& d : m.diagnostics()) {
    if (d.message.find("'M'") != std::string::npos && d.location.line == 1) undefined_m = true;
    if (d.message.find("Nope") != std::string::npos && d.location.line == 3) undefined_nope = true;
  }
  EXPECT_TRUE(undefined_m) << diags(m);
  EXPECT_TRUE(undefined_nope) << diags(m);
}

const char* kSpec = R"(
set All = {a, b, c}
Plant = (a -> b -> Plant | c -> Plant).
fluent FB = <b, All\{b}>
fluent FC[i:0..1] = <c, a> initially (i==1)
assert LiveB = FB
assert Check = []<>LiveB
assert NoC = []!c
ltl_property AfterAB = [](a -> X b)
constraint OnlyAB = [](a -> X b)
controllerSpec Goal = {
  safety = {AfterAB}
  liveness = {LiveB}
  controllable = {a, c}
  nonblocking
}
heuristic ||DirectedController = Plant~{Goal}.
controller ||Mono = (Plant || Plant)~{Goal}.
||Sys = (DirectedController || Plant).
updatingController U = { oldController = Sys, mapping = Plant, oldGoal = Goal, newGoal = Goal, transition = AfterAB, nonblocking }
)";

TEST(Model, FluentsFormulasAndControllerDefinitions) {
  auto m = compile_model_text(kSpec, "spec.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  ASSERT_EQ(m.fluents().size(), 3u);
  EXPECT_EQ(m.fluents()[1].name, "FC[0]");
  EXPECT_FALSE(m.fluents()[1].initially);
  EXPECT_TRUE(m.fluents()[2].initially);
  ASSERT_NE(m.find_assert("LiveB"), nullptr);
  EXPECT_TRUE(ama::logic::is_fluent_only(*m.find_assert("LiveB")->formula));
  EXPECT_FALSE(ama::logic::is_fluent_only(*m.find_assert("NoC")->formula));
  const auto* g = m.find_controller_spec("Goal");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->safety, std::vector<std::string>{"AfterAB"});
  EXPECT_EQ(g->liveness, std::vector<std::string>{"LiveB"});
  EXPECT_EQ(g->controllable.size(), 2u);
  EXPECT_TRUE(g->nonblocking);
  const auto* c = m.find_controller("DirectedController");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->environment, "Plant");
  EXPECT_EQ(c->spec, "Goal");
  const auto* mono = m.find_controller("Mono");
  ASSERT_NE(mono, nullptr);
  EXPECT_TRUE(m.lts(mono->environment).ok());
  const auto* u = m.find_updating_controller("U");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->old_controller, "Sys");
  EXPECT_EQ(u->mapping, "Plant");
  EXPECT_EQ(u->transition, std::vector<std::string>{"AfterAB"});
  EXPECT_TRUE(u->nonblocking);
}

TEST(Model, SafetyMonitorsAndConstraints) {
  auto m = compile_model_text(kSpec, "spec.lts");
  // [](a -> X b): after a the next action must be b. Monitor over {a, b}: 2 states + ERROR.
  const auto p = size_of(m, "AfterAB");
  EXPECT_EQ(p.states, 2u);
  EXPECT_EQ(p.transitions, 4u);
  EXPECT_TRUE(p.error);
  const auto c = size_of(m, "OnlyAB");
  EXPECT_EQ(c.states, 2u);
  EXPECT_EQ(c.transitions, 3u);
  EXPECT_FALSE(c.error);
}

TEST(Model, DefineResolvesControllers) {
  auto m = compile_model_text(kSpec, "spec.lts");
  EXPECT_FALSE(m.lts("Sys").ok());  // not synthesised yet
  auto plant = m.lts("Plant");
  ASSERT_TRUE(plant.ok());
  m.define("DirectedController", *plant.value());
  auto sys = m.lts("Sys");
  ASSERT_TRUE(sys.ok()) << sys.reason();
  EXPECT_EQ(sys.value()->num_states(), 2u);
}

TEST(Model, ResolverIsConsulted) {
  auto m = compile_model_text(kSpec, "spec.lts");
  int calls = 0;
  m.set_resolver([&](CompiledModel& model, const std::string& name) -> ama::Result<ama::Lts> {
    ++calls;
    EXPECT_EQ(name, "DirectedController");
    auto p = model.lts("Plant");
    if (!p) return ama::Failure{p.reason()};
    return *p.value();
  });
  EXPECT_TRUE(m.lts("Sys").ok());
  EXPECT_TRUE(m.lts("Sys").ok());
  EXPECT_EQ(calls, 1);
}

TEST(Model, CheckAssertHoldsAndViolated) {
  auto m = compile_model_text(kSpec, "spec.lts");
  m.define("DirectedController", *m.lts("Plant").value());
  // Plant may loop on c forever, so []<>FB fails; the counterexample cycles on c.
  auto r = ama::lts::check_assert(m, "Check", "Plant", /*fair_choice=*/false);
  ASSERT_EQ(r.verdict, ama::lts::AssertCheck::Verdict::violated) << r.message;
  ASSERT_LT(r.loop_start, r.trace.size());
  for (std::size_t i = r.loop_start; i < r.trace.size(); ++i) EXPECT_EQ(r.trace[i], "c");
  auto ok =
      compile_model_text("L = (a -> b -> L).\nfluent FB = <b, a>\nassert Check = []<>FB\nassert Bad = []FB\n", "x");
  EXPECT_EQ(ama::lts::check_assert(ok, "Check", "L").verdict, ama::lts::AssertCheck::Verdict::holds);
  auto bad = ama::lts::check_assert(ok, "Bad", "L");
  ASSERT_EQ(bad.verdict, ama::lts::AssertCheck::Verdict::violated);
  ASSERT_FALSE(bad.trace.empty());
  EXPECT_EQ(bad.trace[0], "a");
}

}  // namespace
