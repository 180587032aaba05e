// ama-ground synth / verify on updating controllers, as a user runs them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "../system/process.hpp"
#include "ama/common/controller_file.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
const std::string kGround = AMA_BINARY_DIR "/bin/ama-ground";
const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/example3_surveillance.lts";

class CliUpdate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ama_cli_update_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::pair<int, std::string> ground(std::vector<std::string> args) {
    args.insert(args.begin(), kGround);
    return run_command(args, dir_ / ("run" + std::to_string(runs_++) + ".log"));
  }
  fs::path dir_;
  int runs_ = 0;
};

TEST_F(CliUpdate, SynthesiseAgainstTheDeployedControllerThenVerify) {
  const auto old_file = (dir_ / "old.json").string(), upd = (dir_ / "upd.json").string();
  ASSERT_EQ(ground({"synth", kModel, "--controller", "OldController", "-o", old_file}).first, 0);
  auto [rc, out] = ground({"synth", kModel, "--controller", "UpdBottom", "--old-controller", old_file, "-o", upd});
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("UpdBottom: realizable"), std::string::npos) << out;
  auto update = update_from_json(read_file(upd).value());
  ASSERT_TRUE(update.ok()) << update.reason();
  auto old = controller_from_json(read_file(old_file).value());
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(update.value().old_controller_hash, old.value().hash());
  EXPECT_EQ(update.value().state_map.size(), old.value().lts().num_states());
  auto [vrc, vout] = ground({"verify", kModel, "--controller", "UpdBottom", upd, "--old-controller", old_file});
  EXPECT_EQ(vrc, 0) << vout;
  // Byte for byte the same on a second run.
  const auto upd2 = (dir_ / "upd2.json").string();
  ASSERT_EQ(ground({"synth", kModel, "--controller", "UpdBottom", "--old-controller", old_file, "-o", upd2}).first, 0);
  EXPECT_EQ(read_file(upd).value(), read_file(upd2).value());
}

// An update of a `heuristic` old controller goes on the fly; --strategy forces either path, with the
// same answer; the update found on the fly verifies from the file, against the deployed controller.
TEST_F(CliUpdate, AnUpdateOfAHeuristicControllerIsSynthesisedOnTheFly) {
  const std::string fleet = AMA_SOURCE_DIR "/tests/dcu/models/fleet_update.lts";
  const auto old_file = (dir_ / "old.json").string(), upd = (dir_ / "upd.json").string();
  ASSERT_EQ(ground({"synth", fleet, "--controller", "OldC", "-o", old_file, "--quiet"}).first, 0);
  auto [rc, out] =
      ground({"synth", fleet, "--controller", "Upd", "--old-controller", old_file, "-o", upd, "--json", "--quiet"});
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("\"result\": \"realizable\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"strategy\": \"on-the-fly\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"states_expanded\""), std::string::npos) << out;
  auto [mrc, mono] = ground({"synth", fleet, "--controller", "Upd", "--strategy", "monolithic", "--quiet"});
  ASSERT_EQ(mrc, 0) << mono;
  EXPECT_NE(mono.find("Upd: realizable"), std::string::npos) << mono;
  EXPECT_NE(mono.find("(old system"), std::string::npos) << mono;
  auto [frc, fly] = ground({"synth", fleet, "--controller", "Upd", "--quiet"});
  ASSERT_EQ(frc, 0) << fly;
  EXPECT_NE(fly.find("game (on the fly):"), std::string::npos) << fly;
  auto [vrc, vout] = ground({"verify", fleet, "--controller", "Upd", upd, "--old-controller", old_file});
  EXPECT_EQ(vrc, 0) << vout;
}

TEST_F(CliUpdate, UnrealizableReportedAsADefiniteAnswer) {
  auto [rc, out] = ground({"synth", kModel, "--controller", "UpdEmpty", "--json"});
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("\"result\": \"unrealizable\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"theta_given\": true"), std::string::npos) << out;
}

TEST_F(CliUpdate, RefusesAnOldControllerThatDoesNotFit) {
  const auto wrong = (dir_ / "new.json").string();
  ASSERT_EQ(ground({"synth", kModel, "--controller", "NewController", "-o", wrong}).first, 0);
  auto [rc, out] = ground(
      {"synth", kModel, "--controller", "UpdBottom", "--old-controller", wrong, "-o", (dir_ / "x.json").string()});
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("does not match"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
}

}  // namespace
}  // namespace ama::test
