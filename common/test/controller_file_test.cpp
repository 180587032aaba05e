#include "ama/common/controller_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_controllers.hpp"

namespace ama {
namespace {

TEST(Controller, HashDependsOnContent) {
  const Controller a = test::patrol_controller(4);
  const Controller b = test::patrol_controller(4);
  const Controller c = test::patrol_controller(5);
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_NE(a.hash(), c.hash());
  EXPECT_EQ(a.hash().rfind("sha256:", 0), 0u);
  EXPECT_EQ(a.hash().size(), 7u + 64u);
  EXPECT_EQ(a.id().value, "Patrol@" + a.hash().substr(7, 12));
}

TEST(Controller, MakeRejectsInconsistentInput) {
  Alphabet alpha;
  alpha.intern("a");
  LtsBuilder b(1);
  b.add_transition(0, 3, 0);
  EXPECT_FALSE(Controller::make("X", alpha, {true}, std::move(b).build()).ok());
  LtsBuilder b2(1);
  EXPECT_FALSE(Controller::make("X", alpha, {true, false}, std::move(b2).build()).ok());
}

TEST(ControllerFile, RoundTrip) {
  const Controller c = test::patrol_controller(6);
  const std::string text = controller_to_json(c);
  auto back = controller_from_json(text);
  ASSERT_TRUE(back.ok()) << back.reason();
  EXPECT_EQ(back.value(), c);
}

TEST(ControllerFile, RejectsTamperedContent) {
  const Controller c = test::patrol_controller(3);
  std::string text = controller_to_json(c);
  const auto pos = text.find("\"initial\": 0");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 12, "\"initial\": 1");
  auto back = controller_from_json(text);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.reason().find("hash mismatch"), std::string::npos) << back.reason();
}

TEST(ControllerFile, RejectsMalformedDocuments) {
  const Controller c = test::patrol_controller(3);
  const std::string good = controller_to_json(c);
  struct Case {
    std::string text;
    std::string expect;
  };
  std::string wrong_version = good;
  wrong_version.replace(wrong_version.find("\"schema_version\": 1"), 19, "\"schema_version\": 9");
  std::string dangling = good;
  dangling.replace(dangling.find("\"states\": 6"), 11, "\"states\": 2");
  const std::vector<Case> cases = {
      {"", "malformed JSON"},
      {"{", "malformed JSON"},
      {"[1,2]", "object"},
      {R"({"format": "ama-controller", "schema_version": 1})", "missing field"},
      {wrong_version, "schema_version"},
      {dangling, "out of range"},
  };
  for (const auto& k : cases) {
    auto r = controller_from_json(k.text);
    ASSERT_FALSE(r.ok()) << k.text;
    EXPECT_NE(r.reason().find(k.expect), std::string::npos) << r.reason();
  }
}

TEST(ControllerFile, UpdateRoundTrip) {
  ControllerUpdate u;
  u.update_id = "upd-1";
  const Controller old = test::patrol_controller(3);
  u.old_controller_id = old.id();
  u.old_controller_hash = old.hash();
  u.update_controller = test::patrol_controller(5);
  u.state_map = StateMap({0, 2, 4, 1, 3, 0});
  u.modules_bind = {"region_b"};
  u.modules_unbind = {"region_a"};
  auto back = update_from_json(update_to_json(u));
  ASSERT_TRUE(back.ok()) << back.reason();
  EXPECT_EQ(back.value(), u);
}

TEST(ControllerFile, AtomicWriteReplacesWhole) {
  const auto dir = std::filesystem::temp_directory_path() / ("ama_atomic_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "c.json";
  ASSERT_TRUE(write_file_atomic(path, "first").ok());
  ASSERT_TRUE(write_file_atomic(path, "second").ok());
  auto text = read_file(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text.value(), "second");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  std::filesystem::remove_all(dir);
  EXPECT_FALSE(read_file(path).ok());
}

}  // namespace
}  // namespace ama
