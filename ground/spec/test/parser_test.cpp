#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ama/spec/ast.hpp"

namespace {

using namespace ama::spec;

ParseResult parse_text(const std::string& s) { return parse(s, "t.lts"); }

std::string errors_of(const ParseResult& r) {
  std::string out;
  for (const auto& d : r.diagnostics) out += format(d) + "\n";
  return out;
}

TEST(Parser, ConstRangeSetDef) {
  auto r = parse_text("const N = 3\nrange R = 0..N-1\nset S = {a, b[i:R], c.d}\nset T = S\\{a}\ndef F(x) = (x+1)%N\n");
  ASSERT_FALSE(has_errors(r.diagnostics)) << errors_of(r);
  ASSERT_EQ(r.module.definitions.size(), 5u);
  EXPECT_EQ(as<ConstDef>(r.module.definitions[0])->name, "N");
  EXPECT_EQ(as<RangeDef>(r.module.definitions[1])->name, "R");
  EXPECT_EQ(as<SetDef>(r.module.definitions[2])->value->elements.size(), 3u);
  ASSERT_TRUE(as<SetDef>(r.module.definitions[3])->value->minus);
  EXPECT_EQ(as<FunctionDef>(r.module.definitions[4])->parameters.size(), 1u);
}

TEST(Parser, ProcessWithLocalsGuardsAndSuffixes) {
  auto r = parse_text(
      "P(N=2) = Q[0],\n"
      "  Q[i:0..N] = (when (i<N) up -> Q[i+1] | when (i>0) down -> Q[i-1] | {a,b}.c -> STOP)\n"
      "  +{extra}/{new/old}\\{hidden}.\n");
  ASSERT_FALSE(has_errors(r.diagnostics)) << errors_of(r);
  const auto& p = *as<ProcessDef>(r.module.definitions.at(0));
  EXPECT_EQ(p.name, "P");
  ASSERT_EQ(p.parameters.size(), 1u);
  ASSERT_EQ(p.locals.size(), 1u);
  EXPECT_EQ(p.locals[0].body->branches.size(), 3u);
  EXPECT_TRUE(p.locals[0].body->branches[0].guard);
  EXPECT_TRUE(p.suffixes.alphabet_extension);
  EXPECT_EQ(p.suffixes.relabel.size(), 1u);
  EXPECT_TRUE(p.suffixes.hide);
}

TEST(Parser, ForeachExtendsToEndOfChoice) {
  auto r = parse_text("P = (foreach [o:0..1] when (o==0) a[o] -> P | b[o] -> P).\n");
  ASSERT_FALSE(has_errors(r.diagnostics)) << errors_of(r);
  const auto& body = *as<ProcessDef>(r.module.definitions.at(0))->body;
  ASSERT_EQ(body.branches.size(), 1u);
  EXPECT_EQ(body.branches[0].foreach_branches.size(), 2u);
}

TEST(Parser, CompositeForallPrefixPriority) {
  auto r = parse_text("||C(K=2) = (forall [i:0..K] p[i]:P || {x,y}::Q || R(1))/{z/w} << {a}.\n");
  ASSERT_FALSE(has_errors(r.diagnostics)) << errors_of(r);
  const auto& c = *as<CompositeDef>(r.module.definitions.at(0));
  EXPECT_EQ(c.name, "C");
  ASSERT_TRUE(c.body);
}

TEST(Parser, FluentsFormulasAndControllers) {
  auto r = parse_text(
      "fluent F[i:0..2] = <a[i], {b, c}> initially (i==0)\n"
      "assert A(S=1) = [](F[S] -> X(!F[S] W b)) && <>{a[0..1]}\n"
      "ltl_property P = []!(a[0] && F[1])\n"
      "constraint C = [](b -> !c)\n"
      "controllerSpec G = {\n safety = {P}\n liveness = {A}\n controllable = {a[0..2]}\n nonblocking\n}\n"
      "heuristic ||D = (Plant)~{G}.\n"
      "updatingController U = { oldController = O, mapping = M, oldGoal = G, newGoal = G, nonblocking }\n");
  ASSERT_FALSE(has_errors(r.diagnostics)) << errors_of(r);
  ASSERT_EQ(r.module.definitions.size(), 7u);
  EXPECT_EQ(as<ControllerSpecDef>(r.module.definitions[4])->fields.size(), 4u);
  EXPECT_TRUE(as<ControllerDef>(r.module.definitions[5])->heuristic);
  EXPECT_EQ(as<UpdatingControllerDef>(r.module.definitions[6])->fields.size(), 5u);
}

TEST(Parser, ErrorsAreLocatedAndRecovered) {
  auto r = parse_text("P = (a -> ).\nQ = (b -> Q).\nR = (c -> $).\n");
  ASSERT_TRUE(has_errors(r.diagnostics));
  int errors = 0;
  for (const auto& d : r.diagnostics)
    if (d.severity == Severity::error) ++errors;
  EXPECT_EQ(errors, 2) << errors_of(r);
  EXPECT_EQ(r.diagnostics[0].location.line, 1);
  EXPECT_EQ(r.diagnostics[0].location.column, 11);
  // Q still parsed.
  bool found_q = false;
  for (const auto& d : r.module.definitions)
    if (const auto* p = as<ProcessDef>(d); p && p->name == "Q") found_q = true;
  EXPECT_TRUE(found_q);
  EXPECT_NE(format(r.diagnostics[0]).find("t.lts:1:11: error:"), std::string::npos);
}

TEST(Parser, DeepNestingIsAnErrorNotACrash) {
  std::string s = "P = ";
  for (int i = 0; i < 100000; ++i) s += "(";
  auto r = parse_text(s);
  EXPECT_TRUE(has_errors(r.diagnostics));
}

TEST(Parser, EveryCorpusFileParses) {
  const std::filesystem::path root = AMA_SHARED_DIR "/corpus/mtsa";
  ASSERT_TRUE(std::filesystem::exists(root));
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    const auto ext = e.path().extension();
    if (!e.is_regular_file() || (ext != ".lts" && ext != ".fsp")) continue;
    ++files;
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    auto r = parse(ss.str(), e.path().string());
    const bool tmpl = e.path().filename().string().find("emplate") != std::string::npos;
    if (tmpl) continue;  // templates hold `$placeholders` (see tests/spec for their located errors)
    EXPECT_FALSE(has_errors(r.diagnostics)) << errors_of(r);
    EXPECT_FALSE(r.module.definitions.empty()) << e.path();
  }
  EXPECT_GE(files, 90);
}

}  // namespace
