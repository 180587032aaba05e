// End to end over Cyclone DDS on loopback: ama-ground upload -> ama-onboard, validated, stored, acknowledged.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "process.hpp"
#include "test_controllers.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = AMA_BINARY_DIR "/bin/";
const std::string kTools = AMA_BINARY_DIR "/tests/";

class DdsSlice : public ::testing::Test {
 protected:
  void SetUp() override {
    static int counter = 0;
    domain_ = std::to_string(1 + (::getpid() * 13 + counter++) % 200);
    dir_ = fs::temp_directory_path() / ("ama_slice_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // The station's signing key (ama-ground keygen); vehicles trust its public half.
    ASSERT_EQ(run_command({kBin + "ama-ground", "keygen", (dir_ / "ground.pem").string()}, dir_ / "keygen.log").first,
              0);
    env_ = {"CYCLONEDDS_URI=file://" AMA_SOURCE_DIR "/deploy/cyclonedds/local.xml",
            "AMA_SIGNING_KEY=" + (dir_ / "ground.pem").string()};
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::unique_ptr<ChildProcess> start_onboard(const std::string& id, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv{kBin + "ama-onboard",
                                  "--vehicle",
                                  id,
                                  "--state-dir",
                                  (dir_ / id).string(),
                                  "--domain",
                                  domain_,
                                  "--trust-key",
                                  (dir_ / "ground.pem.pub").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto p = std::make_unique<ChildProcess>(argv, dir_ / (id + ".log"), env_);
    EXPECT_TRUE(p->wait_for_output("on DDS domain", 10s)) << p->output();
    return p;
  }
  fs::path write_controller(const Controller& c, const std::string& file) {
    const auto path = dir_ / file;
    EXPECT_TRUE(write_file_atomic(path, controller_to_json(c)).ok());
    return path;
  }
  std::pair<int, std::string> upload(const fs::path& file, const std::string& vehicle,
                                     const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {kBin + "ama-ground", "upload", file.string(), "--vehicle", vehicle,
                                     "--domain",          domain_,  "--timeout",   "20"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run_command(argv, dir_ / ("upload_" + std::to_string(uploads_++) + ".log"), env_);
  }
  std::optional<Controller> stored(const std::string& vehicle) {
    if (!fs::exists(dir_ / vehicle / "controller.bin")) return std::nullopt;
    auto c = load_controller_file(dir_ / vehicle / "controller.bin");
    EXPECT_TRUE(c.ok()) << c.reason();
    if (!c) return std::nullopt;
    return c.value();
  }

  std::string domain_;
  fs::path dir_;
  std::vector<std::string> env_;
  int uploads_ = 0;
};

TEST_F(DdsSlice, AcceptedStoredAndOnlyByItsVehicle) {
  auto uav1 = start_onboard("uav1");
  auto uav2 = start_onboard("uav2");
  const Controller c = patrol_controller(6);
  auto [rc, out] = upload(write_controller(c, "c.json"), "uav1");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("accepted " + c.id().value), std::string::npos) << out;
  auto s = stored("uav1");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->hash(), c.hash());
  EXPECT_FALSE(fs::exists(dir_ / "uav2" / "controller.bin"));
  EXPECT_EQ(uav2->output().find("accepted"), std::string::npos) << uav2->output();
  EXPECT_EQ(uav1->terminate(), 0);
  EXPECT_EQ(uav2->terminate(), 0);
  EXPECT_NE(uav1->output().find("shutting down"), std::string::npos);
}

TEST_F(DdsSlice, CorruptedControllerRejectedWithReasonAndFirstKept) {
  auto uav1 = start_onboard("uav1");
  const Controller good = patrol_controller(4);
  ASSERT_EQ(upload(write_controller(good, "good.json"), "uav1").first, 0);
  // Change the content after hashing: the ground refuses it unless told to send it unchecked.
  auto text = controller_to_json(patrol_controller(4));
  text.replace(text.find("\"initial\": 0"), 12, "\"initial\": 2");
  const auto bad = dir_ / "bad.json";
  ASSERT_TRUE(write_file_atomic(bad, text).ok());
  auto [rc_local, out_local] = upload(bad, "uav1");
  EXPECT_EQ(rc_local, 1) << out_local;
  EXPECT_NE(out_local.find("hash mismatch"), std::string::npos) << out_local;
  auto [rc, out] = upload(bad, "uav1", {"--unchecked"});
  EXPECT_EQ(rc, 3) << out;
  EXPECT_NE(out.find("rejected by uav1: hash mismatch"), std::string::npos) << out;
  EXPECT_TRUE(uav1->running());
  auto s = stored("uav1");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->hash(), good.hash());
}

TEST_F(DdsSlice, SurvivesMalformedMessagesAndKeepsController) {
  auto uav1 = start_onboard("uav1");
  const Controller good = patrol_controller(5);
  ASSERT_EQ(upload(write_controller(good, "good.json"), "uav1").first, 0);
  const std::vector<std::pair<std::string, std::string>> kinds = {
      {"version", "unknown schema version 77"},
      {"huge-states", "more than the limit"},
      {"dangling", "dangling transition"},
      {"bad-initial", "initial state"},
      {"garbage", "rejected controller"},
      {"empty", "no states"},
      {"hash", "hash mismatch"},
      {"huge-actions", "listed twice"},
  };
  for (const auto& [kind, expect] : kinds) {
    // Only what the vehicle says after this message counts (an earlier refusal says "rejected" too).
    const std::size_t cursor = uav1->output().size();
    auto [rc, out] = run_command({kTools + "ama_test_publish_raw", kind, "--vehicle", "uav1", "--domain", domain_,
                                  "--signing-key", (dir_ / "ground.pem").string()},
                                 dir_ / ("raw_" + kind + ".log"), env_);
    ASSERT_EQ(rc, 0) << out;
    EXPECT_TRUE(uav1->wait_for_output(expect, 10s, cursor)) << kind << ":\n" << uav1->output().substr(cursor);
    ASSERT_TRUE(uav1->running()) << kind;
  }
  auto s = stored("uav1");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->hash(), good.hash());
  // Still takes a good one afterwards.
  const Controller next = patrol_controller(9);
  EXPECT_EQ(upload(write_controller(next, "next.json"), "uav1").first, 0);
  EXPECT_EQ(stored("uav1")->hash(), next.hash());
}

TEST_F(DdsSlice, DeeplyNestedModuleParametersRefusedOverDds) {
  auto uav1 = start_onboard("uav1");
  const Controller good = patrol_controller(5);
  ASSERT_EQ(upload(write_controller(good, "good.json"), "uav1").first, 0);
  auto [rc, out] = run_command({kTools + "ama_test_publish_raw", "deep-module", "--vehicle", "uav1", "--domain",
                                domain_, "--signing-key", (dir_ / "ground.pem").string()},
                               dir_ / "raw_deep.log", env_);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(uav1->wait_for_output("JSON nested deeper than 256 levels", 10s)) << uav1->output();
  ASSERT_TRUE(uav1->running());
  EXPECT_FALSE(fs::exists(dir_ / "uav1" / "modules" / "deep.json"));
  EXPECT_EQ(stored("uav1")->hash(), good.hash());
}

TEST_F(DdsSlice, OneMegabyteControllerGoesThrough) {
  auto uav1 = start_onboard("uav1");
  const Controller big = patrol_controller(50000);  // 100k transitions: 1.2 MB of transitions on the wire
  ASSERT_GE(big.lts().num_transitions() * 12, 1'000'000u);
  const auto file = write_controller(big, "big.json");
  ASSERT_GE(fs::file_size(file), 1'000'000u);
  auto [rc, out] = upload(file, "uav1");
  EXPECT_EQ(rc, 0) << out;
  auto s = stored("uav1");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->hash(), big.hash());
  EXPECT_EQ(s->lts().num_states(), 100000u);
}

TEST_F(DdsSlice, RestartResumesStoredController) {
  const Controller c = patrol_controller(3);
  {
    auto uav1 = start_onboard("uav1");
    ASSERT_EQ(upload(write_controller(c, "c.json"), "uav1").first, 0);
    ASSERT_EQ(uav1->terminate(), 0);
  }
  auto again = start_onboard("uav1");
  EXPECT_TRUE(again->wait_for_output("resumed with stored controller " + c.id().value, 10s)) << again->output();
}

TEST_F(DdsSlice, UnsignedTamperedForeignAndReplayedPackagesRefused) {
  auto uav1 = start_onboard("uav1");
  const Controller good = patrol_controller(4);
  ASSERT_EQ(upload(write_controller(good, "good.json"), "uav1").first, 0);
  const auto other = write_controller(patrol_controller(7), "other.json");
  auto [rc_unsigned, out_unsigned] = upload(other, "uav1", {"--unsigned"});
  EXPECT_EQ(rc_unsigned, 3) << out_unsigned;
  EXPECT_NE(out_unsigned.find("rejected by uav1: unsigned"), std::string::npos) << out_unsigned;
  ASSERT_EQ(run_command({kBin + "ama-ground", "keygen", (dir_ / "stranger.pem").string()}, dir_ / "k2.log").first, 0);
  auto [rc_foreign, out_foreign] = upload(other, "uav1", {"--signing-key", (dir_ / "stranger.pem").string()});
  EXPECT_EQ(rc_foreign, 3) << out_foreign;
  EXPECT_NE(out_foreign.find("not a trusted ground key"), std::string::npos) << out_foreign;
  const std::string key = (dir_ / "ground.pem").string();
  auto [rc_t, out_t] = run_command(
      {kTools + "ama_test_publish_raw", "tampered", "--vehicle", "uav1", "--domain", domain_, "--signing-key", key},
      dir_ / "tampered.log", env_);
  EXPECT_EQ(rc_t, 0) << out_t;
  EXPECT_NE(out_t.find("rejected: bad signature"), std::string::npos) << out_t;
  auto [rc_r, out_r] = run_command({kTools + "ama_test_publish_raw", "replay-controller", "--vehicle", "uav1",
                                    "--domain", domain_, "--signing-key", key},
                                   dir_ / "replay.log", env_);
  EXPECT_EQ(rc_r, 0) << out_r;
  EXPECT_NE(out_r.find("answer original seq"), std::string::npos) << out_r;
  EXPECT_NE(out_r.find(": accepted"), std::string::npos) << out_r;
  EXPECT_NE(out_r.find("rejected: replayed or stale"), std::string::npos) << out_r;
  // The replayed one was the last accepted; a fresh upload of the first controller goes through.
  ASSERT_EQ(stored("uav1")->name(), "Replayed");
  EXPECT_EQ(upload(write_controller(good, "good2.json"), "uav1").first, 0);
  EXPECT_EQ(stored("uav1")->hash(), good.hash());
  // Operator commands are signed too.
  auto [rc_c, out_c] =
      run_command({kBin + "ama-ground", "command", "land", "--vehicle", "uav1", "--domain", domain_, "--unsigned"},
                  dir_ / "land.log", env_);
  EXPECT_EQ(rc_c, 3) << out_c;
  EXPECT_NE(out_c.find("unsigned"), std::string::npos) << out_c;
  EXPECT_TRUE(uav1->running());
}

TEST_F(DdsSlice, FloodFromOneParticipantDoesNotStarveAnother) {
  auto uav1 = start_onboard("uav1");
  ChildProcess flood(
      {kTools + "ama_test_publish_raw", "flood", "--vehicle", "uav1", "--domain", domain_, "--count", "3000"},
      dir_ / "flood.log", env_);
  ASSERT_TRUE(uav1->wait_for_output("rate limit: refusing messages", 30s)) << uav1->output();
  const Controller c = patrol_controller(5);
  auto [rc, out] = upload(write_controller(c, "c.json"), "uav1");
  EXPECT_EQ(rc, 0) << out << uav1->output();
  ASSERT_TRUE(stored("uav1").has_value());
  EXPECT_EQ(stored("uav1")->hash(), c.hash());
  EXPECT_EQ(flood.wait(60s), 0) << flood.output();
}

// A package claiming 2^26 states with two transitions: refused from what it claims, before anything
// is built, and the flight loop ticks on (the vehicle's simulated time goes on advancing).
TEST_F(DdsSlice, LyingPackageRefusedAndTheLoopTicksOn) {
  auto uav1 = start_onboard("uav1", {"--sim", "--no-camera"});
  auto [rc, out] = run_command({kTools + "ama_test_publish_raw", "lying", "--vehicle", "uav1", "--domain", domain_,
                                "--signing-key", (dir_ / "ground.pem").string(), "--timeout", "30"},
                               dir_ / "lying.log", env_);
  ASSERT_EQ(rc, 0) << out;
  std::cout << out;
  EXPECT_NE(out.find("rejected: controller claims 67108864 states but its"), std::string::npos) << out;
  double before = -1, after = -1;
  const auto at = out.find("vehicle time before ");
  ASSERT_NE(at, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at, "vehicle time before %lf after %lf", &before, &after), 2) << out;
  EXPECT_GE(before, 0.0) << out;
  EXPECT_GT(after, before) << out;
  EXPECT_TRUE(uav1->running());
}

// A burst from one writer: every package processed and answered exactly once, by sequence number.
TEST_F(DdsSlice, BurstOfPackagesEachAnsweredOnce) {
  auto uav1 = start_onboard("uav1");
  auto [rc, out] = run_command({kTools + "ama_test_publish_raw", "burst", "--vehicle", "uav1", "--domain", domain_,
                                "--signing-key", (dir_ / "ground.pem").string(), "--count", "24", "--timeout", "60"},
                               dir_ / "burst.log", env_);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("burst: 24 sent, 24 answered, 0 answered twice, 12 accepted"), std::string::npos)
      << out << uav1->output();
  // The last good one (the 23rd, 3 + 22 go actions) is the one stored.
  ASSERT_TRUE(stored("uav1").has_value());
  EXPECT_EQ(stored("uav1")->hash(), patrol_controller(3 + 22, "Burst").hash());
}

// Module ids that cannot be stored: answered (rejected, with the reason), nothing left behind, so a
// controller binding one is refused at once (not accepted and then lost at restart).
TEST_F(DdsSlice, UnstorableModuleIdsAnsweredAndLeaveNothing) {
  auto uav1 = start_onboard("uav1", {"--sim", "--no-camera"});
  auto [rc, out] = run_command({kTools + "ama_test_publish_raw", "module-ids", "--vehicle", "uav1", "--domain", domain_,
                                "--signing-key", (dir_ / "ground.pem").string(), "--timeout", "30"},
                               dir_ / "modules.log", env_);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("answer module-bad-utf8 seq"), std::string::npos) << out;
  EXPECT_EQ(out.find("no answer"), std::string::npos) << out << uav1->output();
  EXPECT_EQ(out.find(": accepted"), std::string::npos) << out;
  EXPECT_NE(out.find("is not a plain name"), std::string::npos) << out;
  EXPECT_NE(out.find("answer controller-binding-long-id seq"), std::string::npos) << out;
  EXPECT_NE(out.find("which is not stored"), std::string::npos) << out;
  std::error_code ec;
  EXPECT_TRUE(!fs::exists(dir_ / "uav1" / "modules") || fs::is_empty(dir_ / "uav1" / "modules", ec));
  EXPECT_TRUE(uav1->running());
}

TEST_F(DdsSlice, NoVehicleTimesOut) {
  auto [rc, out] =
      run_command({kBin + "ama-ground", "upload", write_controller(patrol_controller(2), "c.json").string(),
                   "--vehicle", "nobody", "--domain", domain_, "--timeout", "1"},
                  dir_ / "timeout.log", env_);
  EXPECT_EQ(rc, 4) << out;
  EXPECT_NE(out.find("no acknowledgement from vehicle 'nobody'"), std::string::npos) << out;
}

TEST_F(DdsSlice, UsageErrors) {
  EXPECT_EQ(run_command({kBin + "ama-onboard"}, dir_ / "u1.log").first, 2);
  EXPECT_EQ(run_command({kBin + "ama-onboard", "--help"}, dir_ / "u2.log").first, 0);
  EXPECT_EQ(run_command({kBin + "ama-ground", "upload"}, dir_ / "u3.log").first, 2);
  EXPECT_EQ(run_command({kBin + "ama-ground", "upload", "x.json", "--vehicle", "v", "--bogus"}, dir_ / "u4.log").first,
            2);
  EXPECT_EQ(run_command({kBin + "ama-ground", "upload", "/nonexistent.json", "--vehicle", "v"}, dir_ / "u5.log").first,
            1);
}

}  // namespace
}  // namespace ama::test
