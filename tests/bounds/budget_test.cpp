// Budgets of `ama-ground check` and `synth` on models that grow without end: the state limit and
// the memory budget stop the work with a message naming what was being built, where, and the
// option that raises the budget; out of memory names the work; errors found by reading the model
// are reported before anything is built.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../synthesis/run_ground.hpp"

namespace {

namespace fs = std::filesystem;
using ama::test::run_ground;

fs::path write_model(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("ama_budget_" + name + ".lts");
  std::ofstream(p) << text;
  return p;
}

// A counter that never comes back: one state per value of a range of 10^9.
const char* kEndless =
    "range N = 0..1000000000\n"
    "P = P[0],\n"
    "P[i:N] = (a -> P[i+1]).\n";

// 16 independent 16-state cycles: 2^64 product states.
const char* kProduct =
    "range R = 0..15\n"
    "C(I=0) = C[0], C[i:R] = (t[I] -> C[(i+1)%16]).\n"
    "||SYS = (forall[k:0..15] C(k)).\n";

TEST(BudgetCli, TheStateLimitIsALocatedErrorNamingTheOption) {
  const auto model = write_model("endless", kEndless);
  const auto r = run_ground("check " + model.string() + " --max-states 50000 --quiet", "2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(model.string() +
                       ":3:10: error: process 'P' exceeds the limit of 50,000 states (--max-states N raises it)"),
            std::string::npos)
      << r.out;
  const auto game = write_model("endless_game", std::string(kEndless) +
                                                    "fluent A = <a, b>\n"
                                                    "assert Live = A\n"
                                                    "controllerSpec G = { liveness = {Live} controllable = {a} }\n"
                                                    "controller ||C = P~{G}.\n");
  const auto s = run_ground("synth " + game.string() + " --max-states 50000 --quiet", "2>&1");
  EXPECT_EQ(s.status, 1) << s.out;
  EXPECT_NE(s.out.find(game.string() + ":3:10: error: process 'P' exceeds the limit of 50,000 states"),
            std::string::npos)
      << s.out;
  fs::remove(model);
  fs::remove(game);
}

TEST(BudgetCli, TheMemoryBudgetStopsACompositionNamingItAndTheOption) {
  const auto model = write_model("product", kProduct);
  const auto r = run_ground("check " + model.string() + " --max-memory 160 --quiet", "2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("error: memory budget of 160 MB exceeded while composing 'SYS' (" + model.string() + ":3:1)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("raise it with --max-memory MB"), std::string::npos) << r.out;
  fs::remove(model);
}

TEST(BudgetCli, BadBudgetsAreUsageErrors) {
  const auto model = write_model("small", "P = (a -> P).\n");
  EXPECT_EQ(run_ground("check " + model.string() + " --max-memory 0", "2>&1").status, 2);
  EXPECT_EQ(run_ground("check " + model.string() + " --max-memory lots", "2>&1").status, 2);
  EXPECT_EQ(run_ground("synth " + model.string() + " --max-states 0", "2>&1").status, 2);
  const auto ok = run_ground("check " + model.string() + " --max-memory 4096 --max-states 10", "2>&1");
  EXPECT_EQ(ok.status, 0) << ok.out;
  fs::remove(model);
}

TEST(BudgetCli, OutOfMemoryNamesWhatWasBeingBuilt) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "an address-space limit (ulimit -v) and ASan's shadow memory do not mix; "
                  "Progress.OutOfMemoryNamesTheInnermostWorkThatWasGoingOn covers the report";
#else
  const auto model = write_model("oom", kProduct);
  // The address space, not the budget, runs out first: std::bad_alloc in the composition.
  const std::string cmd = "sh -c 'ulimit -v 400000; exec " + std::string(AMA_BINARY_DIR) + "/bin/ama-ground check " +
                          model.string() + " --quiet --max-memory 100000' 2>&1";
  ama::test::Run r;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << r.out;
  EXPECT_NE(r.out.find("error: out of memory while composing 'SYS' (" + model.string() + ":3:1) ("), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("states so far)"), std::string::npos) << r.out;
  fs::remove(model);
#endif
}

TEST(BudgetCli, ReadErrorsAreReportedBeforeAnythingIsBuilt) {
  // P alone would take seconds and 20,000,000 states; the missing '.' after Q is found first.
  const auto model = write_model("late_error",
                                 "range N = 0..1000000000\n"
                                 "P = P[0],\n"
                                 "P[i:N] = (a -> P[i+1]).\n"
                                 "Q = (b -> Q)\n"
                                 "R = (c -> R).\n");
  const auto r = run_ground("check " + model.string(), "2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(model.string() + ":5:1: error: expected '.'"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("P (process)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("building process"), std::string::npos) << r.out;
  const auto j = run_ground("check " + model.string() + " --json", "2>/dev/null");
  const auto doc = nlohmann::json::parse(j.out);
  ASSERT_FALSE(doc["processes"].empty());
  for (const auto& p : doc["processes"]) EXPECT_FALSE(p["built"].get<bool>()) << p.dump();
  fs::remove(model);
}

}  // namespace
