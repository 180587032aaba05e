#include "ama/common/controller_binary.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ama/common/controller_file.hpp"
#include "test_controllers.hpp"

namespace ama {
namespace {

Controller bound_patrol(int n) {
  const Controller c = test::patrol_controller(n);
  std::vector<ActionBinding> bindings;
  for (LabelId l = 0; l < c.alphabet().size(); ++l) bindings.push_back({c.alphabet().name(l), "motion"});
  bindings.push_back({"go[0]", "camera"});  // one action bound to two modules
  return Controller::make(c.name(), c.alphabet(), c.controllable_flags(), c.lts(), bindings).value();
}

ControllerUpdate small_update(const Controller& old) {
  ControllerUpdate u;
  u.update_id = "upd-1";
  u.old_controller_id = old.id();
  u.old_controller_hash = old.hash();
  u.update_controller = bound_patrol(3);
  std::vector<StateId> f(old.lts().num_states());
  for (std::size_t s = 0; s < f.size(); ++s) f[s] = static_cast<StateId>(s % 6);
  u.state_map = StateMap(std::move(f));
  u.modules_bind = {"camera"};
  u.modules_unbind = {"spin", "gimbal"};
  return u;
}

void put_u32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + static_cast<std::size_t>(i)] = static_cast<char>(v >> (8 * i));
}

/// Offset of the fixed counts (actions, states, initial, transitions, modules, bindings) of a
/// binary controller: after the header and the three strings.
std::size_t counts_offset(const Controller& c) {
  return 24 + 12 + c.id().value.size() + c.name().size() + c.hash().size();
}

TEST(ControllerBinary, RoundTripKeepsTheControllerAndItsHash) {
  const Controller c = bound_patrol(6);
  const std::string bytes = controller_to_binary(c);
  EXPECT_EQ(bytes.substr(0, 8), kBinaryControllerMagic);
  auto back = controller_from_binary(bytes);
  ASSERT_TRUE(back.ok()) << back.reason();
  EXPECT_EQ(back.value(), c);
  EXPECT_EQ(back.value().hash(), c.hash());
  EXPECT_EQ(back.value().bindings().to_vector(), c.bindings().to_vector());
  // JSON -> binary -> JSON gives the same document.
  auto from_json = controller_from_json(controller_to_json(c));
  ASSERT_TRUE(from_json.ok()) << from_json.reason();
  EXPECT_EQ(controller_to_binary(from_json.value()), bytes);
  EXPECT_EQ(controller_to_json(back.value()), controller_to_json(c));
}

TEST(ControllerBinary, UpdateRoundTrip) {
  const Controller old = bound_patrol(4);
  const ControllerUpdate u = small_update(old);
  const std::string bytes = update_to_binary(u);
  EXPECT_EQ(bytes.substr(0, 8), kBinaryUpdateMagic);
  auto back = update_from_binary(bytes);
  ASSERT_TRUE(back.ok()) << back.reason();
  EXPECT_EQ(back.value(), u);
  EXPECT_EQ(back.value().update_controller.hash(), u.update_controller.hash());
  auto via_json = update_from_json(update_to_json(back.value()));
  ASSERT_TRUE(via_json.ok()) << via_json.reason();
  EXPECT_EQ(update_to_binary(via_json.value()), bytes);
}

TEST(ControllerBinary, DocumentsOfEitherFormAreToldApartByContent) {
  const Controller c = bound_patrol(3);
  for (const std::string& doc : {controller_to_json(c), controller_to_binary(c)}) {
    auto r = controller_from_document(doc);
    ASSERT_TRUE(r.ok()) << r.reason();
    EXPECT_EQ(r.value().hash(), c.hash());
  }
  EXPECT_FALSE(is_binary_document(controller_to_json(c)));
  const ControllerUpdate u = small_update(c);
  for (const std::string& doc : {update_to_json(u), update_to_binary(u)}) {
    auto r = update_from_document(doc);
    ASSERT_TRUE(r.ok()) << r.reason();
    EXPECT_EQ(r.value(), u);
  }
}

TEST(ControllerBinary, EveryTruncationIsRefusedAsTruncated) {
  const Controller c = bound_patrol(3);
  const std::string bytes = controller_to_binary(c);
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = controller_from_binary(std::string_view(bytes).substr(0, n));
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_NE(r.reason().find("truncated"), std::string::npos) << n << ": " << r.reason();
  }
  const std::string upd = update_to_binary(small_update(c));
  for (std::size_t n = 0; n < upd.size(); ++n) {
    auto r = update_from_binary(std::string_view(upd).substr(0, n));
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_NE(r.reason().find("truncated"), std::string::npos) << n << ": " << r.reason();
  }
  auto longer = controller_from_binary(bytes + "x");
  ASSERT_FALSE(longer.ok());
  EXPECT_NE(longer.reason().find("1 bytes after the end"), std::string::npos) << longer.reason();
}

TEST(ControllerBinary, EveryFlippedByteIsRefused) {
  const Controller c = bound_patrol(3);
  const std::string bytes = controller_to_binary(c);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    auto r = controller_from_binary(bad);
    ASSERT_FALSE(r.ok()) << "byte " << i;
    EXPECT_FALSE(r.reason().empty());
  }
  std::string bad = bytes;
  bad[bytes.size() - 1] = static_cast<char>(bad[bytes.size() - 1] ^ 1);
  auto r = controller_from_binary(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.reason(), "digest mismatch: the file is corrupted");
}

TEST(ControllerBinary, RefusalsNameTheirReason) {
  const Controller c = bound_patrol(3);
  const std::string good = controller_to_binary(c);
  const std::size_t counts = counts_offset(c);
  struct Case {
    std::string bytes;
    std::string expect;
  };
  std::vector<Case> cases;
  {
    std::string b = good;
    b[0] = 'X';
    cases.push_back({b, "not a binary controller (unknown magic)"});
  }
  {
    std::string b = good;
    put_u32(b, 8, 7);
    cases.push_back({b, "unknown binary format version 7 (this build reads 1)"});
  }
  cases.push_back({update_to_binary(small_update(c)), "a binary update, not an controller"});
  {
    std::string b = good;
    put_u32(b, counts + 4, 1u << 30);  // states
    cases.push_back({b, "more than the limit"});
  }
  {
    std::string b = good;
    put_u32(b, counts + 12, 1u << 26);  // transitions: claimed, not present
    cases.push_back({b, "truncated: controller sections claims"});
  }
  {
    std::string b = good;
    put_u32(b, counts + 8, 99);  // initial state
    cases.push_back({b, "initial state 99 is not a state"});
  }
  {
    std::string b = good;
    put_u32(b, counts + 8, 1);  // another initial state: the hash (checked before the digest) tells
    cases.push_back({b, "hash mismatch: file says " + c.hash()});
  }
  {
    std::string b = good;
    // The transitions end before the module ids ("motion", "camera": 2 x (4 + 6) bytes), the
    // bindings and the digest; the third one from the end gets another (valid) action.
    const std::size_t transitions_end = b.size() - 32 - 8 * c.binding_index().size() - 2 * (4 + 6);
    const std::size_t at = transitions_end - 8 * 3;
    b[at] = static_cast<char>(b[at] ^ 1);
    cases.push_back({b, "hash mismatch"});
  }
  {
    std::string b = good;
    const auto at = b.rfind("camera");  // a module id: covered by the digest only
    ASSERT_NE(at, std::string::npos);
    b[at] = 'k';
    cases.push_back({b, "digest mismatch: the file is corrupted"});
  }
  {
    std::string b = good;
    b[counts + 24] = 2;  // first controllable flag
    cases.push_back({b, "controllable flag of action 0 is 2"});
  }
  {
    // The third name ("go[1]") made the first ("go[0]"): the label table's ends stay as they are.
    std::string b = good;
    const std::size_t names = counts + 24 + c.alphabet().size() * 5;
    const std::size_t third = names + c.alphabet().name(0).size() + c.alphabet().name(1).size();
    ASSERT_EQ(b.substr(third, 5), "go[1]");
    b[third + 3] = '0';
    cases.push_back({b, "action 2 is listed twice"});
  }
  for (const auto& k : cases) {
    auto r = controller_from_binary(k.bytes);
    ASSERT_FALSE(r.ok()) << k.expect;
    EXPECT_NE(r.reason().find(k.expect), std::string::npos) << r.reason();
  }
  const ControllerUpdate u = small_update(c);
  auto as_update = update_from_binary(good);
  ASSERT_FALSE(as_update.ok());
  EXPECT_EQ(as_update.reason(), "a binary controller, not an update");
}

TEST(ControllerBinary, UpdateStateMapOutOfRangeIsRefused) {
  const Controller old = bound_patrol(4);
  ControllerUpdate u = small_update(old);
  std::vector<StateId> f = u.state_map.targets();
  f[2] = 6;  // C_u has 6 states
  u.state_map = StateMap(f);
  auto r = update_from_binary(update_to_binary(u));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.reason(), "state_map target 6 of old state 2 out of range (< 6)");
}

class ControllerBinaryFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("ama_binary_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ControllerBinaryFile, LoadsEitherFormAndRefusesATruncatedFile) {
  const Controller c = bound_patrol(5);
  ASSERT_TRUE(write_controller_binary(dir_ / "c.bin", c).ok());
  ASSERT_TRUE(write_file_atomic(dir_ / "c.json", controller_to_json(c)).ok());
  for (const char* name : {"c.bin", "c.json"}) {
    auto r = load_controller_file(dir_ / name);
    ASSERT_TRUE(r.ok()) << name << ": " << r.reason();
    EXPECT_EQ(r.value(), c);
  }
  const ControllerUpdate u = small_update(c);
  ASSERT_TRUE(write_update_binary(dir_ / "u.bin", u).ok());
  auto ru = load_update_file(dir_ / "u.bin");
  ASSERT_TRUE(ru.ok()) << ru.reason();
  EXPECT_EQ(ru.value(), u);

  const std::string bytes = controller_to_binary(c);
  std::ofstream(dir_ / "cut.bin", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  auto cut = load_controller_file(dir_ / "cut.bin");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.reason().find("cut.bin: truncated"), std::string::npos) << cut.reason();
  auto missing = load_controller_file(dir_ / "none.bin");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.reason().find("cannot open"), std::string::npos) << missing.reason();
}

}  // namespace
}  // namespace ama
