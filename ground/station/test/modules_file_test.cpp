#include "ama/station/modules_file.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "test_controllers.hpp"

namespace ama::station {
namespace {

constexpr const char* kFile = R"({"modules": [
  {"id": "motion", "kind": "grid_motion", "parameters": {"cell_size": 10}, "actions": ["go[*]", "arrived[*]"]},
  {"id": "flight", "kind": "flight", "actions": ["takeoff", "takeoff_done", "land", "landed"]},
  {"id": "camera", "kind": "gimbal"}],
  "update_modules": {"bind": ["camera"], "unbind": []}})";

TEST(ModulesFile, ParsesModulesAndUpdateModules) {
  auto f = modules_file_from_json(kFile);
  ASSERT_TRUE(f.ok()) << f.reason();
  ASSERT_EQ(f.value().modules.size(), 3u);
  EXPECT_EQ(f.value().modules[0].parameters.at("cell_size"), 10);
  EXPECT_EQ(f.value().update_bind, std::vector<std::string>{"camera"});
  EXPECT_NE(f.value().find("flight"), nullptr);
  EXPECT_EQ(f.value().find("nope"), nullptr);
}

TEST(ModulesFile, RefusesDuplicatesAndUnknownUpdateModules) {
  EXPECT_FALSE(modules_file_from_json(R"({"modules": [{"id": "a", "kind": "k"}, {"id": "a", "kind": "k"}]})").ok());
  const auto r =
      modules_file_from_json(R"({"modules": [{"id": "a", "kind": "k"}], "update_modules": {"bind": ["b"]}})");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("'b'"), std::string::npos);
  EXPECT_FALSE(modules_file_from_json("[1, 2").ok());
  EXPECT_FALSE(modules_file_from_json(R"({"modules": [{"id": "a"}]})").ok());
}

TEST(ModulesFile, PatternsMatchOneIndex) {
  EXPECT_TRUE(action_matches("go[*]", "go[3]"));
  EXPECT_TRUE(action_matches("go[*]", "go[next]"));
  EXPECT_FALSE(action_matches("go[*]", "go[3][4]"));
  EXPECT_TRUE(action_matches("go[*][*]", "go[3][4]"));
  EXPECT_FALSE(action_matches("go[*]", "go[]"));
  EXPECT_FALSE(action_matches("go[*]", "arrived[3]"));
  EXPECT_TRUE(action_matches("takeoff", "takeoff"));
  EXPECT_FALSE(action_matches("takeoff", "takeoff_done"));
  EXPECT_TRUE(action_matches("grab.*", "grab.p1"));
}

TEST(ModulesFile, BindingsFollowTheFirstMatchingModuleAndKeepTheHash) {
  const Controller c = test::patrol_controller(3);
  auto f = modules_file_from_json(kFile).value();
  const Controller b = with_bindings(c, f);
  EXPECT_EQ(b.hash(), c.hash());
  EXPECT_EQ(b.id(), c.id());
  std::size_t bound = 0;
  for (const auto& x : b.bindings()) {
    if (x.action.rfind("go[", 0) == 0 || x.action.rfind("arrived[", 0) == 0) {
      EXPECT_EQ(x.module, "motion") << x.action;
      ++bound;
    }
  }
  EXPECT_EQ(bound, 6u);
  EXPECT_EQ(bound_module_ids(b.bindings()), std::vector<std::string>{"motion"});
}

TEST(ModulesFile, ModulesOfTheUpdateJoinOnlyTheUpdateControllersBindings) {
  // Two workspaces: go[*] matches both motion modules; motion_new joins at the reconfigure.
  auto f = modules_file_from_json(R"({"modules": [
    {"id": "motion_new", "kind": "grid_motion", "actions": ["go[*]", "arrived[*]"]},
    {"id": "motion", "kind": "grid_motion", "actions": ["go[*]", "arrived[*]"]}],
    "update_modules": {"bind": ["motion_new"], "unbind": ["motion"]}})").value();
  const Controller c = test::patrol_controller(2);
  for (const auto& b : bindings_for(c, f)) EXPECT_EQ(b.module, "motion") << b.action;
  const auto u = update_bindings_for(c, f);
  EXPECT_EQ(u.size(), 2 * bindings_for(c, f).size());
  EXPECT_EQ(bound_module_ids(u), (std::vector<std::string>{"motion", "motion_new"}));
  EXPECT_EQ(with_update_bindings(c, f).hash(), c.hash());
}

}  // namespace
}  // namespace ama::station

namespace ama::station {
namespace {

// Misspelt keys, wrong types and bad values are errors naming the JSON path (and the closest key).
TEST(ModulesFile, StrictKeysTypesAndValuesWithTheirPath) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"modules": [{"id": "m", "kind": "k"}], "update_modlues": {}})",
       "unknown key \"update_modlues\" at $; did you mean \"update_modules\"?"},
      {R"({"modules": [{"id": "m", "kind": "k", "acitons": ["go[*]"]}]})",
       "unknown key \"acitons\" at $.modules[0]; did you mean \"actions\"?"},
      {R"({"modules": [{"id": "m", "kind": "k"}, {"id": 3, "kind": "k"}]})", "expected a string, found an integer at $.modules[1].id"},
      {R"({"modules": [{"id": "m", "kind": "k", "actions": ["go[*]", 7]}]})", "at $.modules[0].actions[1]"},
      {R"({"modules": [{"id": "m", "kind": "k", "actions": [""]}]})", "an action pattern is empty at $.modules[0].actions[0]"},
      {R"({"modules": [{"id": "m", "kind": "k", "parameters": [1]}]})", "at $.modules[0].parameters"},
      {R"({"modules": [{"id": "m", "kind": "k"}], "update_modules": {"bind": ["x"]}})", "at $.update_modules.bind[0]"},
      {R"({"modules": [{"id": "m", "kind": "k"}], "update_modules": {"bnid": ["m"]}})", "did you mean \"bind\"?"},
      {R"({"modules": {"id": "m"}})", "expected an array, found an object at $.modules"},
  };
  for (const auto& [text, want] : cases) {
    const auto r = modules_file_from_json(text);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.reason().find(want), std::string::npos) << r.reason();
  }
}

}  // namespace
}  // namespace ama::station
