// MTSA's workflow of checking synthesised systems, through `ama-ground check --assert --on`: the
// composite names controller or updatingController definitions, which are synthesised (and
// verified) first. Check of every gr1/realizable model on Sys, TEST_FORMULA1..3 of every TSE case
// study on UPDATE_CONTROLLER; an unrealizable controller is reported instead of a verdict.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_ground.hpp"

namespace {

namespace fs = std::filesystem;

using ama::test::Run;
Run run(const std::string& args) { return ama::test::run_ground(args, "2>&1"); }

std::vector<fs::path> files(const std::string& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".lts") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool defines(const fs::path& file, const std::string& what) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str().find(what) != std::string::npos;
}

TEST(CheckSynthesised, CheckHoldsOnSysOfEveryRealizableModel) {
  const auto models = files(AMA_SHARED_DIR "/corpus/mtsa/gr1/realizable");
  ASSERT_GE(models.size(), 30u);
  for (const auto& m : models) {
    const auto r = run("check " + m.string() + " --assert Check --on Sys --undefined-as-stop");
    EXPECT_EQ(r.status, 0) << m.filename() << ": " << r.out;
    EXPECT_NE(r.out.find("Check on Sys: holds"), std::string::npos) << m.filename() << ": " << r.out;
  }
}

TEST(CheckSynthesised, UnrealizableControllersAreReportedNotChecked) {
  const auto models = files(AMA_SHARED_DIR "/corpus/mtsa/gr1/unrealizable");
  ASSERT_GE(models.size(), 20u);
  for (const auto& m : models) {
    if (!defines(m, "assert Check")) continue;
    const auto r = run("check " + m.string() + " --assert Check --on Sys --undefined-as-stop");
    EXPECT_EQ(r.status, 1) << m.filename() << ": " << r.out;
    EXPECT_NE(r.out.find("cannot check"), std::string::npos) << m.filename() << ": " << r.out;
    EXPECT_NE(r.out.find("unrealizable"), std::string::npos) << m.filename() << ": " << r.out;
  }
}

TEST(CheckSynthesised, TestFormulasOfEveryTseCaseStudyHoldOnTheUpdateController) {
  int checked = 0;
  for (const auto& m : files(AMA_SHARED_DIR "/corpus/mtsa/dcu")) {
    if (!defines(m, "assert TEST_FORMULA1") || !defines(m, "||UPDATE_CONTROLLER")) continue;
    for (const char* f : {"TEST_FORMULA1", "TEST_FORMULA2", "TEST_FORMULA3"}) {
      const auto r = run("check " + m.string() + " --assert " + f + " --on UPDATE_CONTROLLER");
      EXPECT_EQ(r.status, 0) << m.filename() << " " << f << ": " << r.out;
      EXPECT_NE(r.out.find(std::string(f) + " on UPDATE_CONTROLLER: holds"), std::string::npos)
          << m.filename() << " " << f << ": " << r.out;
      ++checked;
    }
  }
  EXPECT_GE(checked, 18);
}

TEST(CheckSynthesised, AViolatedFormulaOnTheUpdateControllerGivesATrace) {
  // The update controller does go (under the old mission, and after an `a` under the new one):
  // `[]!go` is violated, with a counterexample.
  const std::string model = AMA_SOURCE_DIR "/tests/dcu/models/untracked_fluent.lts";
  const auto ok = run("check " + model + " --assert NEW_SAFE --on U");
  EXPECT_EQ(ok.status, 0) << ok.out;
  const fs::path mutated = fs::temp_directory_path() / "ama_check_synthesised_go_always.lts";
  {
    std::ifstream in(model);
    std::stringstream ss;
    ss << in.rdbuf();
    std::ofstream out(mutated);
    out << ss.str() << "\nassert NEVER_GO = []!go\n";
  }
  const auto bad = run("check " + mutated.string() + " --assert NEVER_GO --on U");
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find("violated"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("counterexample"), std::string::npos) << bad.out;
  fs::remove(mutated);
}

}  // namespace
