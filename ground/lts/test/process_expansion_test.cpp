// Expanding primitive processes with compiled expressions: the states, labels, warnings and
// errors of a direct reading of the definitions (docs/spec-language.md, "Processes").
#include <gtest/gtest.h>

#include <algorithm>

#include "ama/lts/model.hpp"
#include "ama/lts/operators.hpp"
#include "diagnostics_text.hpp"

namespace {

using ama::lts::compile_model_text;
using ama::lts::CompiledModel;

using ama::lts::test::diags;

const ama::Lts& built(CompiledModel& m, const std::string& name) {
  auto r = m.lts(name);
  EXPECT_TRUE(r.ok()) << r.reason() << "\n" << diags(m);
  static const ama::Lts none;
  return r.ok() ? *r.value() : none;
}

std::string failure(const std::string& text, const std::string& name) {
  auto m = compile_model_text(text, "p.lts");
  EXPECT_TRUE(m.ok()) << diags(m);
  auto r = m.lts(name);
  EXPECT_FALSE(r.ok()) << name << " built";
  return r.ok() ? std::string() : r.reason();
}

bool has_label(CompiledModel& m, const ama::Lts& l, const std::string& label) {
  return std::any_of(l.alphabet().begin(), l.alphabet().end(),
                     [&](ama::LabelId id) { return m.alphabet().name(id) == label; });
}

TEST(ProcessExpansion, ErrorsOnlyInBranchesTaken) {
  // an undefined name and a division by zero in a branch never taken are no error
  auto m = compile_model_text("const Z = 0\nP = (a -> if (Z == 1) then P[Missing / Z] else STOP).\n", "p.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  EXPECT_EQ(built(m, "P").num_states(), 2u);
  // taken: located at the expression
  EXPECT_NE(failure("const Z = 0\nP = (a -> Q[4 / Z]),\nQ[i:0..3] = STOP.\n", "P").find("p.lts:2:15: division by zero"),
            std::string::npos);
  EXPECT_NE(failure("const Z = 0\nP = (when (1 / Z == 0) a -> P).\n", "P").find("p.lts:2:14: division by zero"),
            std::string::npos);
  EXPECT_NE(failure("P = (a -> P[Missing]).\n", "P").find("undefined name 'Missing'"), std::string::npos);
}

TEST(ProcessExpansion, FunctionsAreMemoisedAndBounded) {
  // without memoisation Fib(40) would take about 10^9 calls
  auto m = compile_model_text("def Fib(n) = n < 2 ? n : Fib(n - 1) + Fib(n - 2)\nP = (a[Fib(40)] -> STOP).\n", "p.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  EXPECT_TRUE(has_label(m, built(m, "P"), "a[102334155]"));
  EXPECT_NE(
      failure("def Down(n) = n == 0 ? 0 : Down(n - 1)\nP = (a[Down(500)] -> STOP).\n", "P").find("nest too deeply"),
      std::string::npos);
  EXPECT_NE(failure("def F(x) = x\nP = (a[F(1, 2)] -> STOP).\n", "P").find("takes 1 arguments, 2 given"),
            std::string::npos);
}

TEST(ProcessExpansion, IndicesOutsideTheDefinitionsAreStop) {
  auto m = compile_model_text("P = Q[0],\nQ[i:0..3] = (up -> Q[i + 1] | down -> Q[i - 1]).\n", "p.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  const auto& p = built(m, "P");
  EXPECT_EQ(p.num_states(), 5u);  // Q[0..3] and one STOP for Q[4] and Q[-1]
  EXPECT_NE(diags(m).find("'Q[4]' is outside the defined indices of 'Q'; treated as STOP"), std::string::npos);
  EXPECT_NE(diags(m).find("'Q[-1]' is outside the defined indices of 'Q'"), std::string::npos);
}

TEST(ProcessExpansion, SeveralDefinitionsOfOneNameAndHugeRanges) {
  auto m = compile_model_text(
      "P = S[0],\nS[0] = (a -> S[1]),\nS[i:1..2] = (b[i] -> S[i - 1]).\n"
      "R = Q[0],\nQ[i:0..100000000] = (when (i < 3) a -> Q[i + 1] | when (i >= 3) b -> STOP).\n",
      "p.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  const auto& p = built(m, "P");
  EXPECT_EQ(p.num_states(), 2u);  // S[0], S[1]; S[2] is never reached
  EXPECT_TRUE(has_label(m, p, "b[1]"));
  EXPECT_EQ(built(m, "R").num_states(), 5u);  // Q[0..3] and STOP
  EXPECT_NE(failure("P = Q[0],\nQ[i:0..1] = Q[1 - i].\n", "P").find("defined in terms of itself without an action"),
            std::string::npos);
}

TEST(ProcessExpansion, LabelsBindVariablesAndShareSuccessors) {
  auto m = compile_model_text(
      "set S = {x, y}\n"
      "P = (pick[i:0..2] -> put[i] -> P).\n"
      "Q = (S -> a -> Q | in[j:0..1].S -> out[j] -> Q | {c, d}[k:0..1] -> e[k] -> Q).\n",
      "p.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  const auto& p = built(m, "P");
  EXPECT_EQ(p.num_states(), 4u);  // P and one state per value of i
  EXPECT_TRUE(has_label(m, p, "put[2]"));
  EXPECT_FALSE(has_label(m, p, "put[3]"));
  const auto& q = built(m, "Q");
  // Q; after x or y; after in[0].* and in[1].*; after c[0]/d[0] and c[1]/d[1]
  EXPECT_EQ(q.num_states(), 6u);
  EXPECT_EQ(q.num_transitions(), 2u + 1u + 4u + 2u + 4u + 2u);
  EXPECT_TRUE(has_label(m, q, "in[1].y"));
  EXPECT_TRUE(has_label(m, q, "d[1]"));
}

TEST(ProcessExpansion, ForeachAndParameters) {
  auto m = compile_model_text(
      "const N = 3\nP(M=2) = Count[0],\nCount[c:0..M] = (foreach [k:0..N] when (k == c && c < M) tick[k] -> Count[c + "
      "1] "
      "| when (c == M) done -> STOP).\n||S = P(3).\n",
      "p.lts");
  ASSERT_TRUE(m.ok()) << diags(m);
  const auto& p2 = built(m, "P");
  EXPECT_EQ(p2.num_states(), 4u);  // Count[0..2], STOP
  EXPECT_TRUE(has_label(m, p2, "tick[1]"));
  EXPECT_FALSE(has_label(m, p2, "tick[2]"));
  const auto& s = built(m, "S");
  EXPECT_EQ(s.num_states(), 5u);
  EXPECT_TRUE(has_label(m, s, "tick[2]"));
}

}  // namespace
