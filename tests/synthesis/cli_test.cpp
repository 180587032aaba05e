// ama-ground synth / verify on corpus models: exit codes, JSON keys, and verify on what synth wrote.
#include <gtest/gtest.h>

#include "run_ground.hpp"
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

using ama::test::Run;
Run run(const std::string& args) { return ama::test::run_ground(args, "2>/dev/null"); }

std::string corpus(const std::string& rel) { return std::string(AMA_SHARED_DIR) + "/corpus/mtsa/gr1/" + rel; }

TEST(SynthCli, RealizableJsonThenVerify) {
  const fs::path out = fs::temp_directory_path() / "ama_synth_cli_test_ctrl.json";
  fs::remove(out);
  const auto r = run("synth " + corpus("realizable/GR1Test45.lts") + " --json -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("result"), "realizable");
  EXPECT_GT(j.at("game_states").get<int>(), 0);
  EXPECT_GT(j.at("controller_states").get<int>(), 0);
  EXPECT_TRUE(j.contains("seconds"));
  EXPECT_TRUE(j.contains("peak_rss_mb"));
  EXPECT_TRUE(j.contains("reason"));
  ASSERT_TRUE(fs::exists(out));
  const auto v =
      run("verify " + corpus("realizable/GR1Test45.lts") + " --controller DirectedController " + out.string());
  EXPECT_EQ(v.status, 0) << v.out;
  // The same file against a model with other controllable actions fails a named check.
  const auto bad =
      run("verify " + corpus("unrealizable/GR1Test11.lts") + " --controller DirectedController " + out.string());
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find("failed"), std::string::npos);
  fs::remove(out);
}

TEST(SynthCli, UnrealizableIsADefiniteAnswer) {
  const auto r = run("synth " + corpus("unrealizable/GR1Test11.lts") + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("result"), "unrealizable");
  EXPECT_NE(j.at("reason").get<std::string>().find("liveness"), std::string::npos);
  const auto text = run("synth " + corpus("unrealizable/GR1Test11.lts"));
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("unrealizable"), std::string::npos);
}

TEST(SynthCli, ModelErrorsExitOne) {
  const fs::path bad = fs::temp_directory_path() / "ama_synth_cli_bad.lts";
  {
    FILE* f = std::fopen(bad.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("P = (a -> ", f);
    std::fclose(f);
  }
  EXPECT_EQ(run("synth " + bad.string()).status, 1);
  EXPECT_EQ(run("synth " + corpus("realizable/GR1Test45.lts") + " --controller NoSuch").status, 1);
  fs::remove(bad);
}

}  // namespace

namespace {

// Every subcommand listed by `ama-ground --help` prints its usage once, starting "usage: ama-ground SUB ".
TEST(GroundCli, EverySubcommandHelpPrintsUsageOnce) {
  const auto top = ama::test::run_ground("--help", "2>&1");
  ASSERT_EQ(top.status, 0) << top.out;
  const auto list_at = top.out.find("commands:\n");
  ASSERT_NE(list_at, std::string::npos) << top.out;
  std::vector<std::string> subs;
  std::size_t pos = list_at + 10;
  while (pos < top.out.size() && top.out.compare(pos, 2, "  ") == 0) {
    const auto start = pos + 2;
    const auto end = top.out.find(' ', start);
    subs.push_back(top.out.substr(start, end - start));
    pos = top.out.find('\n', pos) + 1;
  }
  ASSERT_GE(subs.size(), 10U) << top.out;
  for (const auto& sub : subs) {
    const auto r = ama::test::run_ground(sub + " --help", "2>&1");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.out;
    EXPECT_EQ(r.out.rfind("usage: ama-ground " + sub + " ", 0), 0U) << sub << ": " << r.out;
    EXPECT_EQ(r.out.find("usage:", 1), std::string::npos) << sub << " prints its usage twice: " << r.out;
  }
}

// `watch` of a vehicle nobody runs says so and exits 4 when its duration is over.
TEST(GroundCli, WatchWithNoVehicleHeardSaysSo) {
  const auto r = ama::test::run_ground("watch --vehicle nobody-here --duration 1 --domain 217", "2>&1");
  EXPECT_EQ(r.status, 4) << r.out;
  EXPECT_NE(r.out.find("no vehicle nobody-here heard in"), std::string::npos) << r.out;
}

}  // namespace
