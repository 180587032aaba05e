// The onboard's admission of packages and commands: trusted signature, fresh sequence number kept
// across restarts, rate limit per participant.
#include "package_guard.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "ama/common/controller_file.hpp"
#include "ama/wire/adapter.hpp"
#include "test_controllers.hpp"

namespace ama::onboard {
namespace {

namespace fs = std::filesystem;

class Guard : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ama_guard_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    key_ = signing::PrivateKey::generate().value();
    ASSERT_TRUE(key_.save(dir_ / "ground.pem").ok());
    ASSERT_TRUE(signing::TrustedKeys::install(dir_ / "ground.pem.pub", PackageGuard::keys_dir(dir_ / "state")).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  signing::PrivateKey key_;
};

TEST_F(Guard, ReplayedSignedPackageRefusedAlsoAfterRestart) {
  const auto c = test::patrol_controller(2);
  wire::OutgoingControllerPackage pkg(c, "uav1", 1000);
  ama_wire_ControllerPackage m = pkg.message();
  wire::SignatureStorage s;
  wire::sign_message(m, key_, s);
  {
    PackageGuard g(dir_ / "state");
    EXPECT_EQ(g.last_sequence(), 0u);
    auto first = g.admit(m, m.sequence_number);
    EXPECT_TRUE(first.ok()) << first.reason();
    EXPECT_EQ(g.last_sequence(), 1000u);
    auto again = g.admit(m, m.sequence_number);
    ASSERT_FALSE(again.ok());
    EXPECT_NE(again.reason().find("replayed"), std::string::npos) << again.reason();
  }
  PackageGuard restarted(dir_ / "state");
  EXPECT_EQ(restarted.last_sequence(), 1000u);
  EXPECT_FALSE(restarted.admit(m, m.sequence_number).ok());
  // An older package, validly signed, is refused too.
  wire::OutgoingControllerPackage old(c, "uav1", 999);
  ama_wire_ControllerPackage o = old.message();
  wire::SignatureStorage so;
  wire::sign_message(o, key_, so);
  EXPECT_FALSE(restarted.admit(o, o.sequence_number).ok());
  // A newer one goes through.
  wire::OutgoingControllerPackage next(c, "uav1", 1001);
  ama_wire_ControllerPackage n = next.message();
  wire::SignatureStorage sn;
  wire::sign_message(n, key_, sn);
  EXPECT_TRUE(restarted.admit(n, n.sequence_number).ok());
}

TEST_F(Guard, UnsignedAndUntrustedRefusedWithoutConsumingTheSequence) {
  PackageGuard g(dir_ / "state");
  const auto c = test::patrol_controller(2);
  wire::OutgoingControllerPackage pkg(c, "uav1", 5000);
  auto unsigned_result = g.admit(pkg.message(), 5000);
  ASSERT_FALSE(unsigned_result.ok());
  EXPECT_NE(unsigned_result.reason().find("unsigned"), std::string::npos);
  auto other = signing::PrivateKey::generate().value();
  ama_wire_ControllerPackage m = pkg.message();
  wire::SignatureStorage s;
  wire::sign_message(m, other, s);
  auto untrusted = g.admit(m, 5000);
  ASSERT_FALSE(untrusted.ok());
  EXPECT_NE(untrusted.reason().find("not a trusted ground key"), std::string::npos);
  EXPECT_EQ(g.last_sequence(), 0u);
  EXPECT_FALSE(fs::exists(dir_ / "state" / "sequence"));
}

TEST_F(Guard, CorruptSequenceFileStopsTheStart) {
  fs::create_directories(dir_ / "state");
  ASSERT_TRUE(write_file_atomic(dir_ / "state" / "sequence", "12x\n").ok());
  EXPECT_THROW(PackageGuard(dir_ / "state"), std::runtime_error);
}

TEST_F(Guard, RateLimitIsPerParticipant) {
  PackageGuard g(dir_ / "state", RateLimit{4, 2});
  int flooder = 0;
  for (int i = 0; i < 100; ++i) flooder += g.within_rate("flooder", 10.0) ? 1 : 0;
  EXPECT_EQ(flooder, 4);
  EXPECT_TRUE(g.within_rate("ground", 10.0));  // another participant keeps its budget
  EXPECT_FALSE(g.within_rate("flooder", 10.1));
  EXPECT_TRUE(g.within_rate("flooder", 10.6));  // refilled at 2 per second
}

}  // namespace
}  // namespace ama::onboard
