// Ed25519 keys and the signed fields of packages and commands.
#include "ama/common/signing.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "ama/wire/adapter.hpp"
#include "ama/wire/signing.hpp"
#include "test_controllers.hpp"

namespace ama {
namespace {

namespace fs = std::filesystem;

class Signing : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ama_signing_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    key_ = signing::PrivateKey::generate().value();
    ASSERT_TRUE(key_.save(dir_ / "ground.pem").ok());
    auto t = signing::TrustedKeys::install(dir_ / "ground.pem.pub", dir_ / "trusted");
    ASSERT_TRUE(t.ok()) << t.reason();
    EXPECT_EQ(t.value(), key_.key_id());
    trusted_ = signing::TrustedKeys::load_dir(dir_ / "trusted").value();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  signing::PrivateKey key_;
  signing::TrustedKeys trusted_;
};

TEST_F(Signing, KeysRoundTripThroughFiles) {
  auto loaded = signing::PrivateKey::load(dir_ / "ground.pem");
  ASSERT_TRUE(loaded.ok()) << loaded.reason();
  EXPECT_EQ(loaded.value().key_id(), key_.key_id());
  EXPECT_EQ(key_.key_id().rfind("ed25519:", 0), 0u);
  EXPECT_EQ(key_.key_id().size(), 8u + 16u);
  EXPECT_EQ(fs::status(dir_ / "ground.pem").permissions() & fs::perms::others_read, fs::perms::none);
  const auto sig = loaded.value().sign("hello");
  EXPECT_TRUE(key_.public_key().verify("hello", sig.data(), sig.size()));
  EXPECT_FALSE(key_.public_key().verify("hellO", sig.data(), sig.size()));
  EXPECT_FALSE(signing::PrivateKey::load(dir_ / "ground.pem.pub").ok());
  EXPECT_FALSE(signing::PublicKey::from_pem("not a key").ok());
  EXPECT_EQ(trusted_.size(), 1u);
  EXPECT_NE(trusted_.find(key_.key_id()), nullptr);
}

TEST_F(Signing, SignedControllerPackageVerifiesAndAnyChangeBreaksIt) {
  const auto c = test::patrol_controller(3);
  wire::OutgoingControllerPackage pkg(c, "uav1", 42, {"motion"});
  ama_wire_ControllerPackage m = pkg.message();
  EXPECT_NE(wire::signature_problem(m, trusted_), "");  // unsigned
  EXPECT_NE(wire::signature_problem(m, trusted_).find("unsigned"), std::string::npos);
  wire::SignatureStorage s;
  wire::sign_message(m, key_, s);
  EXPECT_EQ(wire::signature_problem(m, trusted_), "");

  auto altered = m;
  altered.sequence_number = 43;  // a replay with a new number
  EXPECT_NE(wire::signature_problem(altered, trusted_).find("bad signature"), std::string::npos);
  altered = m;
  std::string other = "uav2";
  altered.vehicle_id = wire::wire_str(other);
  EXPECT_NE(wire::signature_problem(altered, trusted_), "");
  altered = m;
  std::string hash = "sha256:" + std::string(64, '1');
  altered.controller.hash = wire::wire_str(hash);
  EXPECT_NE(wire::signature_problem(altered, trusted_), "");
  altered = m;
  altered.modules = {0, 0, nullptr, false};
  EXPECT_NE(wire::signature_problem(altered, trusted_), "");
  std::vector<std::uint8_t> flipped = s.signature;
  flipped[10] ^= 1;
  altered = m;
  altered.signature._buffer = flipped.data();
  EXPECT_NE(wire::signature_problem(altered, trusted_).find("bad signature"), std::string::npos);

  // Signed by a key the vehicle does not trust.
  auto stranger = signing::PrivateKey::generate().value();
  auto by_stranger = pkg.message();
  wire::SignatureStorage s2;
  wire::sign_message(by_stranger, stranger, s2);
  EXPECT_NE(wire::signature_problem(by_stranger, trusted_).find("not a trusted ground key"), std::string::npos);
  // ... even when it claims the trusted key's id.
  std::string claimed = key_.key_id();
  by_stranger.signer = wire::wire_str(claimed);
  EXPECT_NE(wire::signature_problem(by_stranger, trusted_).find("bad signature"), std::string::npos);
}

TEST_F(Signing, ModuleAndCommandPayloadsCoverTheirFields) {
  ama::ModuleContent mc{"cam", "red_detector", R"({"threshold":0.5})", {1, 2, 3}};
  wire::OutgoingModulePackage pkg(mc, "uav1", 7);
  ama_wire_ModulePackage m = pkg.message();
  wire::SignatureStorage s;
  wire::sign_message(m, key_, s);
  EXPECT_EQ(wire::signature_problem(m, trusted_), "");
  std::vector<std::uint8_t> payload = {1, 2, 4};
  auto altered = m;
  altered.payload._buffer = payload.data();
  EXPECT_NE(wire::signature_problem(altered, trusted_), "");

  std::string vid = "uav1", arg;
  ama_wire_Command c{};
  c.vehicle_id = wire::wire_str(vid);
  c.schema_version = wire::kSchemaVersion;
  c.command_id = 9;
  c.kind = ama_wire_CMD_RTL;
  c.argument = wire::wire_str(arg);
  wire::SignatureStorage cs;
  wire::sign_message(c, key_, cs);
  EXPECT_EQ(wire::signature_problem(c, trusted_), "");
  auto land = c;
  land.kind = ama_wire_CMD_LAND;  // the same signature on another command
  EXPECT_NE(wire::signature_problem(land, trusted_), "");
}

}  // namespace
}  // namespace ama
