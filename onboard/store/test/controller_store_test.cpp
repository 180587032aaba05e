#include "ama/onboard/controller_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "../../../common/test/test_controllers.hpp"
#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"

namespace ama::onboard {
namespace {

class ControllerStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("ama_store_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ControllerStoreTest, EmptyDirHasNothing) {
  ControllerStore s(dir_);
  auto r = s.load();
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.value().has_value());
}

TEST_F(ControllerStoreTest, StoreThenLoad) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(5);
  ASSERT_TRUE(s.store(c).ok());
  auto r = ControllerStore(dir_).load();
  ASSERT_TRUE(r.ok()) << r.reason();
  ASSERT_TRUE(r.value().has_value());
  EXPECT_EQ(*r.value(), c);
}

TEST_F(ControllerStoreTest, CorruptFileIsReportedNotUsed) {
  ControllerStore s(dir_);
  ASSERT_TRUE(s.store(test::patrol_controller(2)).ok());
  std::ofstream(s.controller_path()) << "{ truncated";
  auto r = s.load();
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("malformed"), std::string::npos) << r.reason();
}

Controller bound_patrol(int cells) {
  const Controller c = test::patrol_controller(cells);
  std::vector<ActionBinding> bindings;
  for (const auto& n : c.alphabet().names()) bindings.push_back({n, "motion"});
  return Controller::make(c.name(), c.alphabet(), c.controllable_flags(), c.lts(), bindings).value();
}

TEST_F(ControllerStoreTest, TheBinaryControllerIsReloadedAfterARestart) {
  const Controller c = bound_patrol(12);
  ASSERT_TRUE(ControllerStore(dir_).store(c).ok());
  auto bytes = read_file(dir_ / "controller.bin");
  ASSERT_TRUE(bytes.ok()) << bytes.reason();
  EXPECT_TRUE(is_binary_document(bytes.value()));
  EXPECT_EQ(bytes.value().substr(0, 8), kBinaryControllerMagic);
  // A new store over the same folder: what a restarted onboard does.
  auto r = ControllerStore(dir_).load();
  ASSERT_TRUE(r.ok()) << r.reason();
  ASSERT_TRUE(r.value().has_value());
  EXPECT_EQ(*r.value(), c);
  EXPECT_EQ(r.value()->hash(), c.hash());
  EXPECT_EQ(r.value()->bindings().to_vector(), c.bindings().to_vector());
}

TEST_F(ControllerStoreTest, ATruncatedBinaryControllerIsReportedWithItsReason) {
  ControllerStore s(dir_);
  ASSERT_TRUE(s.store(bound_patrol(6)).ok());
  const std::string bytes = read_file(s.controller_path()).value();
  std::ofstream(s.controller_path(), std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 40);
  auto r = ControllerStore(dir_).load();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason().find(s.controller_path().string() + ": truncated"), std::string::npos) << r.reason();
}

TEST_F(ControllerStoreTest, AStateFolderOfJsonFilesIsReadAndReplacedByBinaryOnes) {
  ControllerStore s(dir_);
  const Controller c = bound_patrol(3);
  std::filesystem::create_directories(dir_);
  ASSERT_TRUE(write_file_atomic(dir_ / "controller.json", controller_to_json(c)).ok());
  ControllerUpdate u;
  u.update_id = "U1";
  u.old_controller_id = c.id();
  u.old_controller_hash = c.hash();
  u.update_controller = test::patrol_controller(4, "Next");
  u.state_map = StateMap(std::vector<StateId>(c.lts().num_states(), 0));
  ASSERT_TRUE(write_file_atomic(dir_ / "update.json", update_to_json(u)).ok());
  auto loaded = s.load();
  ASSERT_TRUE(loaded.ok()) << loaded.reason();
  ASSERT_TRUE(loaded.value().has_value());
  EXPECT_EQ(*loaded.value(), c);
  auto chain = s.load_updates(c);
  EXPECT_TRUE(chain.errors.empty());
  ASSERT_EQ(chain.chain.size(), 1u);
  EXPECT_EQ(chain.chain[0], u);
  ASSERT_TRUE(s.store(c).ok());
  ASSERT_TRUE(s.store_update(u, 1).ok());
  EXPECT_FALSE(std::filesystem::exists(dir_ / "controller.json"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "update.json"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "controller.bin"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "update.bin"));
  EXPECT_EQ(s.load_updates(c).chain.size(), 1u);
}

/// An update replacing `old` by a patrol of `cells` cells named `name`, f mapping every state to 0.
ControllerUpdate update_of(const Controller& old, const std::string& id, int cells, const std::string& name) {
  ControllerUpdate u;
  u.update_id = id;
  u.old_controller_id = old.id();
  u.old_controller_hash = old.hash();
  u.update_controller = test::patrol_controller(cells, name);
  u.state_map = StateMap(std::vector<StateId>(old.lts().num_states(), 0));
  return u;
}

TEST_F(ControllerStoreTest, NoUpdatesStored) {
  ControllerStore s(dir_);
  const auto r = s.load_updates(test::patrol_controller(2));
  EXPECT_TRUE(r.chain.empty());
  EXPECT_TRUE(r.errors.empty());
}

TEST_F(ControllerStoreTest, UpdateChainStoredInOrderThenLoaded) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(2);
  const ControllerUpdate u1 = update_of(c, "U1", 3, "First");
  const ControllerUpdate u2 = update_of(u1.update_controller, "U2", 4, "Second");
  ASSERT_TRUE(s.store(c).ok());
  ASSERT_TRUE(s.store_update(u1, 1).ok());
  ASSERT_TRUE(s.store_update(u2, 2).ok());
  EXPECT_TRUE(std::filesystem::exists(dir_ / "update.bin"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "update-2.bin"));
  const auto r = ControllerStore(dir_).load_updates(c);
  EXPECT_TRUE(r.errors.empty()) << r.errors.front();
  ASSERT_EQ(r.chain.size(), 2u);
  EXPECT_EQ(r.chain[0], u1);
  EXPECT_EQ(r.chain[1], u2);
}

TEST_F(ControllerStoreTest, StoringAnUpdateDropsTheOnesAfterIt) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(2);
  const ControllerUpdate u1 = update_of(c, "U1", 3, "First");
  ASSERT_TRUE(s.store_update(u1, 1).ok());
  ASSERT_TRUE(s.store_update(update_of(u1.update_controller, "U2", 4, "Second"), 2).ok());
  const ControllerUpdate other = update_of(c, "U1b", 5, "Other");
  ASSERT_TRUE(s.store_update(other, 1).ok());
  EXPECT_FALSE(std::filesystem::exists(s.update_path(2)));
  const auto r = s.load_updates(c);
  EXPECT_TRUE(r.errors.empty());
  ASSERT_EQ(r.chain.size(), 1u);
  EXPECT_EQ(r.chain[0].update_id, "U1b");
}

TEST_F(ControllerStoreTest, ClearUpdatesRemovesTheChainAndKeepsTheController) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(2);
  const ControllerUpdate u1 = update_of(c, "U1", 3, "First");
  ASSERT_TRUE(s.store(c).ok());
  ASSERT_TRUE(s.store_update(u1, 1).ok());
  ASSERT_TRUE(s.store_update(update_of(u1.update_controller, "U2", 4, "Second"), 2).ok());
  ASSERT_TRUE(s.clear_updates().ok());
  EXPECT_TRUE(s.load_updates(c).chain.empty());
  EXPECT_FALSE(std::filesystem::exists(s.update_path(1)));
  EXPECT_FALSE(std::filesystem::exists(s.update_path(2)));
  ASSERT_TRUE(s.load().ok());
  EXPECT_TRUE(s.load().value().has_value());
  EXPECT_TRUE(s.clear_updates().ok());  // nothing left to remove
}

// update.bin of another controller is what a deploy interrupted after storing its controller
// leaves: the previous controller's chain, removed and reported, never used.
TEST_F(ControllerStoreTest, UpdatesOfAnotherControllerAreRemovedAndReported) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(2);
  const Controller other = test::patrol_controller(2, "Other");
  const ControllerUpdate u1 = update_of(other, "U1", 3, "First");
  ASSERT_TRUE(s.store_update(u1, 1).ok());
  ASSERT_TRUE(s.store_update(update_of(u1.update_controller, "U2", 3, "Second"), 2).ok());
  const auto r = s.load_updates(c);
  EXPECT_TRUE(r.chain.empty());
  EXPECT_TRUE(r.errors.empty());
  ASSERT_EQ(r.removed.size(), 3u);
  EXPECT_NE(r.removed[0].find(other.id().value), std::string::npos) << r.removed[0];
  EXPECT_NE(r.removed[0].find(c.id().value), std::string::npos) << r.removed[0];
  EXPECT_EQ(r.removed[1], "update.bin");
  EXPECT_EQ(r.removed[2], "update-2.bin");
  EXPECT_FALSE(std::filesystem::exists(s.update_path(1)));
  EXPECT_FALSE(std::filesystem::exists(s.update_path(2)));
}

TEST_F(ControllerStoreTest, InterruptedWritesAreRemovedAndNamed) {
  std::filesystem::create_directories(dir_ / "modules");
  for (const auto& name :
       {"controller.json.tmp.123", "update.json.tmp.9", "flight.json.link-tmp", "modules/motion.json.tmp.77"})
    std::ofstream(dir_ / name) << "{";
  for (const auto& name : {"controller.json", "notes.tmp.txt", "x.tmp.", "modules/motion.json"})
    std::ofstream(dir_ / name) << "{}";
  const auto removed = remove_interrupted_writes(dir_);
  EXPECT_EQ(removed, (std::vector<std::string>{"controller.json.tmp.123", "flight.json.link-tmp", "update.json.tmp.9",
                                               "modules/motion.json.tmp.77"}));
  for (const auto& name : {"controller.json", "notes.tmp.txt", "x.tmp.", "modules/motion.json"})
    EXPECT_TRUE(std::filesystem::exists(dir_ / name)) << name;
  EXPECT_TRUE(remove_interrupted_writes(dir_).empty());
}

TEST_F(ControllerStoreTest, UpdateChainStopsAtACorruptOrMismatchedLink) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(2);
  const ControllerUpdate u1 = update_of(c, "U1", 3, "First");
  const ControllerUpdate u2 = update_of(u1.update_controller, "U2", 4, "Second");
  ASSERT_TRUE(s.store_update(u1, 1).ok());
  ASSERT_TRUE(s.store_update(u2, 2).ok());
  ASSERT_TRUE(s.store_update(update_of(u2.update_controller, "U3", 5, "Third"), 3).ok());
  std::ofstream(s.update_path(2)) << "{ truncated";
  auto r = s.load_updates(c);
  ASSERT_EQ(r.chain.size(), 1u);
  EXPECT_EQ(r.chain[0], u1);
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_NE(r.errors[0].find("update-2.bin ignored: malformed"), std::string::npos) << r.errors[0];
  EXPECT_NE(r.errors[1].find("update-3.bin ignored"), std::string::npos) << r.errors[1];
  // A link naming the wrong controller stops the chain the same way.
  ASSERT_TRUE(s.store_update(update_of(c, "U2x", 4, "Second"), 2).ok());
  r = s.load_updates(c);
  ASSERT_EQ(r.chain.size(), 1u);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].find("update-2.bin ignored: update U2x replaces"), std::string::npos) << r.errors[0];
}

TEST_F(ControllerStoreTest, UpdateAfterAGapIsReportedNotUsed) {
  ControllerStore s(dir_);
  const Controller c = test::patrol_controller(2);
  const ControllerUpdate u1 = update_of(c, "U1", 3, "First");
  ASSERT_TRUE(s.store_update(u1, 1).ok());
  const ControllerUpdate u2 = update_of(u1.update_controller, "U2", 4, "Second");
  ASSERT_TRUE(s.store_update(u2, 2).ok());
  ASSERT_TRUE(s.store_update(update_of(u2.update_controller, "U3", 5, "Third"), 3).ok());
  std::filesystem::remove(s.update_path(2));
  const auto r = s.load_updates(c);
  ASSERT_EQ(r.chain.size(), 1u);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].find("update-3.bin ignored: update-2.bin is missing"), std::string::npos) << r.errors[0];
}

TEST_F(ControllerStoreTest, ModulesAreStoredAndLoadedInFileNameOrder) {
  ControllerStore s(dir_);
  EXPECT_TRUE(s.load_modules().modules.empty());
  ModulePackage b{"motion", "grid_motion", nlohmann::json{{"cell_size", 10}}, {}};
  ModulePackage a{"camera", "gimbal", nlohmann::json{{"angles_deg", {-90, 0}}}, {1, 2, 3}};
  ASSERT_TRUE(s.store_module(b).ok());
  ASSERT_TRUE(s.store_module(a).ok());
  b.parameters["cell_size"] = 20;  // the same id again replaces it
  ASSERT_TRUE(s.store_module(b).ok());
  const auto loaded = ControllerStore(dir_).load_modules();
  EXPECT_TRUE(loaded.errors.empty());
  ASSERT_EQ(loaded.modules.size(), 2U);
  EXPECT_EQ(loaded.modules[0].id, "camera");
  EXPECT_EQ(loaded.modules[0].payload, (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_EQ(loaded.modules[1].id, "motion");
  EXPECT_EQ(loaded.modules[1].parameters["cell_size"], 20);
}

TEST_F(ControllerStoreTest, AModuleIdThatIsNotAPlainNameIsNotStored) {
  ControllerStore s(dir_);
  for (const char* id : {"../escape", "", ".hidden", "a/b"}) {
    EXPECT_FALSE(s.store_module({id, "gimbal", nlohmann::json::object(), {}}).ok()) << id;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "escape.json"));
  EXPECT_TRUE(s.load_modules().modules.empty());
}

TEST_F(ControllerStoreTest, ACorruptModuleFileIsReportedAndTheOthersLoad) {
  ControllerStore s(dir_);
  ASSERT_TRUE(s.store_module({"good", "gimbal", nlohmann::json::object(), {}}).ok());
  std::ofstream(s.module_path("bad")) << "{ truncated";
  const auto loaded = s.load_modules();
  ASSERT_EQ(loaded.modules.size(), 1U);
  EXPECT_EQ(loaded.modules[0].id, "good");
  ASSERT_EQ(loaded.errors.size(), 1U);
  EXPECT_NE(loaded.errors[0].find("bad.json ignored"), std::string::npos) << loaded.errors[0];
}

}  // namespace
}  // namespace ama::onboard
