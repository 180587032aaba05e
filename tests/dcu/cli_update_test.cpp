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
