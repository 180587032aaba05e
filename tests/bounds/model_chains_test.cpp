// Long chains and deep nesting in a model: a result when the chain is flat (any length), a located
// error past the documented limits (docs/spec-language.md, "Limits"); never a crash. The same four
// chains go through `ama-ground check`.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "ama/lts/model.hpp"
#include "ama/lts/operators.hpp"

namespace {

namespace fs = std::filesystem;
using ama::lts::compile_model_text;

std::string repeat(const std::string& s, std::size_t n, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += (i ? sep : "") + s;
  return out;
}

std::string errors(const ama::lts::CompiledModel& m) {
  std::string s;
  for (const auto& d : m.diagnostics())
    if (d.severity == ama::spec::Severity::error) s += ama::spec::format(d) + "\n";
  return s;
}

bool has_label(const ama::lts::CompiledModel& m, const ama::Lts& l, const std::string& name) {
  for (auto x : l.alphabet())
    if (m.alphabet().name(x) == name) return true;
  return false;
}

// 30,000 `&&` in a formula: a balanced tree, compiled and checked like a short one.
std::string and_chain() {
  return "fluent F = <a, b>\nP = (a -> b -> P).\nassert Long = (" + repeat("(F || !F)", 30000, " && ") +
         ")\nltl_property Safe = [](Long)\n||S = (P || Safe).\n";
}
// 30,000 `+` in an expression: one node with 30,000 operands.
std::string plus_chain() { return "const N = " + repeat("1", 30000, " + ") + "\nP = (a[N] -> P).\n"; }
// A prefix chain `a -> a -> ... -> P` of 30,000 actions: 30,000 states.
std::string prefix_chain() { return "P = (" + repeat("a", 30000, " -> ") + " -> P).\n"; }
// A chain of 12,000 hidings `\{x}\{y}...`: one subtraction from the first set.
std::string hiding_chain() {
  return "P = (a -> b -> c -> P)\\{a, b, c}" + repeat("\\{b}", 12000, "") + ".\n||C = (P)\\{a, b, c}" +
         repeat("\\{b}", 12000, "") + ".\n";
}

TEST(ModelChains, ThirtyThousandConjunctsCompileAndCheck) {
  auto m = compile_model_text(and_chain(), "and.lts");
  ASSERT_TRUE(m.ok()) << errors(m);
  auto s = m.lts("S");
  ASSERT_TRUE(s.ok()) << s.reason() << errors(m);
  EXPECT_FALSE(ama::lts::error_reachable(*s.value()));
}

TEST(ModelChains, ThirtyThousandAdditionsEvaluate) {
  auto m = compile_model_text(plus_chain(), "plus.lts");
  ASSERT_TRUE(m.ok()) << errors(m);
  auto p = m.lts("P");
  ASSERT_TRUE(p.ok()) << p.reason();
  EXPECT_TRUE(has_label(m, *p.value(), "a[30000]"));
}

TEST(ModelChains, SubtractionChainFoldsLeftToRight) {
  // 30001 - 1 - 1 - ... (30,000 times) = 1; as written, not 30001 - (1 - (1 - ...)).
  auto m = compile_model_text("const N = 30001 - " + repeat("1", 30000, " - ") + "\nP = (a[N] -> P).\n", "minus.lts");
  ASSERT_TRUE(m.ok()) << errors(m);
  auto p = m.lts("P");
  ASSERT_TRUE(p.ok()) << p.reason();
  EXPECT_TRUE(has_label(m, *p.value(), "a[1]"));
}

TEST(ModelChains, LongPrefixChainCompiles) {
  auto m = compile_model_text(prefix_chain(), "prefix.lts");
  ASSERT_TRUE(m.ok()) << errors(m);
  auto p = m.lts("P");
  ASSERT_TRUE(p.ok()) << p.reason();
  EXPECT_EQ(p.value()->num_states(), 30000u);
  EXPECT_EQ(p.value()->num_transitions(), 30000u);
}

TEST(ModelChains, HidingChainIsOneSubtraction) {
  // {a, b, c} \ {b} \ {b} ... hides a and c, keeps b (as the nested form did).
  auto m = compile_model_text(hiding_chain(), "hide.lts");
  ASSERT_TRUE(m.ok()) << errors(m);
  for (const char* name : {"P", "C"}) {
    auto p = m.lts(name);
    ASSERT_TRUE(p.ok()) << p.reason();
    EXPECT_TRUE(has_label(m, *p.value(), "b")) << name;
    EXPECT_FALSE(has_label(m, *p.value(), "a")) << name;
    EXPECT_FALSE(has_label(m, *p.value(), "c")) << name;
  }
  auto short_form = compile_model_text("P = (a -> b -> c -> P)\\{a, b, c}\\{b}\\{c}.\n", "short.lts");
  auto p = short_form.lts("P");
  ASSERT_TRUE(p.ok()) << p.reason();
  EXPECT_TRUE(has_label(short_form, *p.value(), "b"));
  EXPECT_TRUE(has_label(short_form, *p.value(), "c"));
  EXPECT_FALSE(has_label(short_form, *p.value(), "a"));
}

TEST(ModelChains, AlternatingOperatorsPastTheLimitAreALocatedError) {
  const std::string text = "const N = 1" + repeat(" - 1 + 1", 1500, "") + "\nP = (a -> P).\n";
  auto m = compile_model_text(text, "alt.lts");
  EXPECT_FALSE(m.ok());
  const std::string e = errors(m);
  EXPECT_NE(e.find("alt.lts:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("nested too deep (more than 1000 levels"), std::string::npos) << e;
}

TEST(ModelChains, DeepParenthesesAndOperatorsAreLocatedErrors) {
  struct Case {
    std::string text, what;
  };
  const std::array<Case, 5> cases{{
      {"const N = " + std::string(100000, '(') + "1" + std::string(100000, ')') + "\n", "nesting too deep"},
      {"const N = " + std::string(100000, '-') + "1\n", "nesting too deep"},
      {"fluent F = <a, b>\nassert A = " + repeat("!", 100000, "") + "F\n", "nesting too deep"},
      {"fluent F = <a, b>\nassert A = " + repeat("F U", 30000, " ") + " F\n", "nesting too deep"},
      {"P = " + repeat("(a -> ", 30000, "") + "P" + std::string(30000, ')') + ".\n", "nesting too deep"},
  }};
  for (const auto& c : cases) {
    auto m = compile_model_text(c.text, "deep.lts");
    EXPECT_FALSE(m.ok());
    const std::string e = errors(m);
    EXPECT_NE(e.find("deep.lts:"), std::string::npos) << e.substr(0, 300);
    EXPECT_NE(e.find(c.what), std::string::npos) << e.substr(0, 300);
  }
}

// Constants, sets, asserts and composites defined one by the one above: evaluated in the order
// written (or remembered once built), so any length works.
TEST(ModelChains, DefinitionChainsInOrderWork) {
  std::string consts = "const C0 = 1\n";
  for (int i = 1; i < 30000; ++i) consts += "const C" + std::to_string(i) + " = C" + std::to_string(i - 1) + " + 1\n";
  consts += "P = (a[C29999] -> P).\n";
  auto m = compile_model_text(consts, "chain.lts");
  ASSERT_TRUE(m.ok()) << errors(m).substr(0, 300);
  auto p = m.lts("P");
  ASSERT_TRUE(p.ok()) << p.reason();
  EXPECT_TRUE(has_label(m, *p.value(), "a[30000]"));
  std::string sets = "set S0 = {a}\n";
  for (int i = 1; i < 30000; ++i) sets += "set S" + std::to_string(i) + " = {S" + std::to_string(i - 1) + "}\n";
  sets += "P = (S29999 -> P).\n";
  auto ms = compile_model_text(sets, "chain.lts");
  ASSERT_TRUE(ms.ok()) << errors(ms).substr(0, 300);
  auto ps = ms.lts("P");
  ASSERT_TRUE(ps.ok()) << ps.reason();
  EXPECT_TRUE(has_label(ms, *ps.value(), "a"));
}

// The same chains written the other way round (each defined by the one below it) need recursion
// as deep as the chain: past the limits, a located error.
TEST(ModelChains, DefinitionChainsPastTheLimitAreLocatedErrors) {
  int n = 30000;  // past kMaxEvalDepth (5000)
  std::string consts;
  for (int i = 0; i + 1 < n; ++i) consts += "const C" + std::to_string(i) + " = C" + std::to_string(i + 1) + "\n";
  consts += "const C" + std::to_string(n - 1) + " = 1\nP = (a[C0] -> P).\n";
  n = 3000;  // past kMaxDefinitionChain (1000)
  std::string sets;
  for (int i = 0; i + 1 < n; ++i) sets += "set S" + std::to_string(i) + " = {S" + std::to_string(i + 1) + "}\n";
  sets += "set S" + std::to_string(n - 1) + " = {a}\nP = (S0 -> P).\n";
  std::string asserts = "fluent F = <a, b>\n";
  for (int i = 0; i + 1 < n; ++i) asserts += "assert A" + std::to_string(i) + " = A" + std::to_string(i + 1) + "\n";
  asserts += "assert A" + std::to_string(n - 1) +
             " = F\nP = (a -> b -> P).\nltl_property Safe = [](A0 || !A0)\n||S = (P || Safe).\n";
  std::string composites = "P0 = (a -> P0).\n";
  for (int i = 0; i + 1 < n; ++i) composites += "||C" + std::to_string(i) + " = (C" + std::to_string(i + 1) + ").\n";
  composites += "||C" + std::to_string(n - 1) + " = (P0).\n";
  struct Case {
    std::string text, name, what;
  };
  for (const auto& c :
       {// past kMaxEvalDepth, or, where frames are larger (sanitizers), past what the stack holds
        Case{consts, "P", "expression evaluation nests"}, Case{sets, "P", "defined through more than 1000"},
        Case{asserts, "S", "defined through more than 1000"},
        Case{composites, "C0", "chain of more than 1000 definitions"}}) {
    auto m = compile_model_text(c.text, "chain.lts");
    auto l = m.lts(c.name);
    EXPECT_FALSE(m.ok() && l.ok()) << c.what;
    const std::string e = errors(m) + l.reason();
    EXPECT_NE(e.find("chain.lts:"), std::string::npos) << e.substr(0, 300);
    EXPECT_NE(e.find(c.what), std::string::npos) << e.substr(0, 300);
  }
}

// Within kMaxEvalDepth but on a thread with a small stack: the stack guard stops the evaluation
// with a located error before the stack runs out.
TEST(ModelChains, OnASmallStackADeepChainIsALocatedErrorNotACrash) {
  const int n = 4999;
  std::string consts;
  for (int i = 0; i + 1 < n; ++i) consts += "const C" + std::to_string(i) + " = C" + std::to_string(i + 1) + "\n";
  consts += "const C" + std::to_string(n - 1) + " = 1\nP = (a[C0] -> P).\n";
  struct Job {
    const std::string* text;
    std::string errors;
    bool built = false;
  } job{&consts, {}, false};
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, std::size_t{512} * 1024), 0);
  pthread_t thread;
  ASSERT_EQ(pthread_create(
                &thread, &attr,
                [](void* arg) -> void* {
                  auto* j = static_cast<Job*>(arg);
                  auto m = compile_model_text(*j->text, "chain.lts");
                  auto l = m.lts("P");
                  j->built = m.ok() && l.ok();
                  j->errors = errors(m) + l.reason();
                  return nullptr;
                },
                &job),
            0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  EXPECT_FALSE(job.built);
  EXPECT_NE(job.errors.find("chain.lts:"), std::string::npos) << job.errors.substr(0, 300);
  EXPECT_NE(job.errors.find("more than the stack holds"), std::string::npos) << job.errors.substr(0, 300);
}

TEST(ModelChains, QuantifierOverALargeRangeIsShallow) {
  auto m = compile_model_text(
      "range R = 0..20000\nfluent F = <a, b>\nP = (a -> b -> P).\n"
      "ltl_property Safe = [](forall[i:R] (F || !F))\n||S = (P || Safe).\n",
      "forall.lts");
  ASSERT_TRUE(m.ok()) << errors(m);
  auto s = m.lts("S");
  ASSERT_TRUE(s.ok()) << s.reason() << errors(m);
  EXPECT_FALSE(ama::lts::error_reachable(*s.value()));
}

struct Run {
  int status;
  std::string out;
};
Run run(const std::string& cmd) {
  Run r{-1, {}};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

TEST(ModelChains, GroundCheckOnTheFourChains) {
  const fs::path dir = fs::temp_directory_path() / ("ama_chains_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bin = std::string(AMA_BINARY_DIR) + "/bin/ama-ground";
  struct Case {
    const char* file;
    std::string text;
    const char* expect;
  };
  for (const auto& c :
       {Case{"and.lts", and_chain(), "S (composite)"}, Case{"plus.lts", plus_chain(), "P (process)"},
        Case{"prefix.lts", prefix_chain(), "30000 states"}, Case{"hide.lts", hiding_chain(), "C (composite)"}}) {
    std::ofstream(dir / c.file) << c.text;
    const auto r = run(bin + " check " + (dir / c.file).string());
    EXPECT_EQ(r.status, 0) << c.file << ": " << r.out.substr(0, 400);
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.file << ": " << r.out.substr(0, 400);
  }
  std::ofstream(dir / "deep.lts") << "const N = " + std::string(50000, '(') + "1" + std::string(50000, ')') +
                                         "\nP = (a -> P).\n";
  const auto r = run(bin + " check " + (dir / "deep.lts").string());
  EXPECT_EQ(r.status, 1) << r.out.substr(0, 400);
  EXPECT_NE(r.out.find("deep.lts:1:"), std::string::npos) << r.out.substr(0, 400);
  EXPECT_NE(r.out.find("nesting too deep"), std::string::npos) << r.out.substr(0, 400);
  fs::remove_all(dir);
}

}  // namespace
