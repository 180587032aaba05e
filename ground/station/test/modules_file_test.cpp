#include "ama/station/modules_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "test_controllers.hpp"

namespace ama::station {
namespace {

constexpr const char* kFile = R"({"modules": [
  {"id": "motion", "kind": "grid_motion", "parameters": {"cell_size": 10, "columns": 3, "rows": 2, "altitude": 8}, "actions": ["go[*]", "arrived[*]"]},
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
    {"id": "motion_new", "kind": "grid_motion", "parameters": {"cell_size": 5, "cells": {"7": [1, 2]}, "altitude": 4},
     "actions": ["go[*]", "arrived[*]"]},
    {"id": "motion", "kind": "grid_motion", "parameters": {"cell_size": 10, "columns": 3, "rows": 2, "altitude": 8},
     "actions": ["go[*]", "arrived[*]"]}],
    "update_modules": {"bind": ["motion_new"], "unbind": ["motion"]}})")
               .value();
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
      {R"({"modules": [{"id": "m", "kind": "k"}, {"id": 3, "kind": "k"}]})",
       "expected a string, found an integer at $.modules[1].id"},
      {R"({"modules": [{"id": "m", "kind": "k", "actions": ["go[*]", 7]}]})", "at $.modules[0].actions[1]"},
      {R"({"modules": [{"id": "m", "kind": "k", "actions": [""]}]})",
       "an action pattern is empty at $.modules[0].actions[0]"},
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

/// A modules file with one module of `kind` and `parameters`.
std::string one_module(const std::string& kind, const std::string& parameters) {
  return R"({"modules": [{"id": "m", "kind": ")" + kind + R"(", "parameters": )" + parameters + "}]}";
}

TEST(ModulesFile, ParametersOfTheBuiltInKindsAreChecked) {
  const std::vector<std::tuple<const char*, const char*, const char*>> cases{
      {"grid_motion", R"({"cell_size": 0, "columns": 2, "rows": 2, "altitude": 5})",
       "cell_size must be positive at $.modules[0].parameters.cell_size"},
      {"grid_motion", R"({"cell_size": -3, "columns": 2, "rows": 2, "altitude": 5})",
       "at $.modules[0].parameters.cell_size"},
      {"grid_motion", R"({"cell_size": 10, "columns": 2, "rows": 2, "altitude": 0})",
       "altitude must be positive at $.modules[0].parameters.altitude"},
      {"grid_motion", R"({"cell_size": 10, "columns": 70000, "rows": 70000, "altitude": 5})",
       "a grid has at most 4000000 cells (columns x rows = 4900000000) at $.modules[0].parameters"},
      {"grid_motion", R"({"cell_size": 10, "columns": 4294967297, "rows": 1, "altitude": 5})",
       "at $.modules[0].parameters.columns"},
      {"grid_motion", R"({"cell_size": 10, "columns": 0, "rows": 2, "altitude": 5})",
       "at $.modules[0].parameters.columns"},
      {"grid_motion", R"({"cell_size": 10, "columns": 2.5, "rows": 2, "altitude": 5})",
       "expected an integer, found a number at $.modules[0].parameters.columns"},
      {"grid_motion", R"({"cell_size": 10, "columns": 2, "rows": 2, "altitude": 5, "speed": -1})",
       "at $.modules[0].parameters.speed"},
      {"grid_motion", R"({"cell_size": 10, "colums": 2, "rows": 2, "altitude": 5})", "did you mean \"columns\"?"},
      {"grid_motion", R"({"cell_size": 10, "rows": 2, "altitude": 5})",
       "missing key \"columns\" at $.modules[0].parameters"},
      {"grid_motion", R"({"cell_size": 10, "altitude": 5, "cells": {"x": [0, 0]}})",
       "'x' is not a cell number at $.modules[0].parameters.cells.x"},
      {"grid_motion", R"({"cell_size": 10, "altitude": 5, "cells": {"3": [0]}})", "at $.modules[0].parameters.cells.3"},
      {"grid_motion", R"({"cell_size": 10, "altitude": 5, "origin": [0, 1e300], "columns": 1, "rows": 1})",
       "at $.modules[0].parameters.origin[1]"},
      {"flight", R"({"heights": [4, 0]})", "a height must be positive at $.modules[0].parameters.heights[1]"},
      {"flight", R"({"takeoff_altitude": 0})", "at $.modules[0].parameters.takeoff_altitude"},
      {"flight", R"({"takeof_altitude": 10})", "did you mean \"takeoff_altitude\"?"},
      {"spin", R"({"rate_deg_s": 0})", "rate_deg_s must not be zero at $.modules[0].parameters.rate_deg_s"},
      {"spin", R"({"turns": -1})", "at $.modules[0].parameters.turns"},
      {"gimbal", R"({"angles_deg": [-90, 45]})", "at $.modules[0].parameters.angles_deg[1]"},
      {"gimbal", R"({"on_bind_deg": "down"})",
       "expected a number, found a string at $.modules[0].parameters.on_bind_deg"},
      {"gripper", R"({"types": {"1": 7}})", "at $.modules[0].parameters.types.1"},
      {"gripper", R"({"types": {"1": "a-type-name-longer-than-thirty-two-chars"}})", "at most 32 characters"},
      {"gripper", R"({"grid": {"cell_size": 10, "columns": 2, "rows": 2}})",
       "missing key \"altitude\" at $.modules[0].parameters.grid"},
      {"gripper", R"({"pick_height": 0})", "at $.modules[0].parameters.pick_height"},
      {"iterator", R"({"locations": [1, -2]})", "at $.modules[0].parameters.locations[1]"},
      {"iterator", R"({"location": [1]})", "did you mean \"locations\"?"},
      {"region_sensor", R"({"cells": [1]})", "missing key \"region\" at $.modules[0].parameters"},
      {"battery_monitor", R"({"threshold_pct": 130})", "at $.modules[0].parameters.threshold_pct"},
      {"safety", R"({"hold_time_s": -1})", "at $.modules[0].parameters.hold_time_s"},
      {"red_detector", R"({"saturation_min": 300})", "at $.modules[0].parameters.saturation_min"},
      {"grid_motoin", R"({})", "unknown module kind 'grid_motoin'; did you mean 'grid_motion'? at $.modules[0].kind"},
      {"spin", R"({"names": {"spin": 3}})", "at $.modules[0].parameters.names.spin"},
  };
  for (const auto& [kind, parameters, want] : cases) {
    const auto r = modules_file_from_json(one_module(kind, parameters));
    ASSERT_FALSE(r.ok()) << kind << " " << parameters;
    EXPECT_NE(r.reason().find(want), std::string::npos) << r.reason() << "\n  expected: " << want;
  }
  // A missing parameters object is an empty one: grid_motion needs its grid.
  const auto bare = modules_file_from_json(R"({"modules": [{"id": "m", "kind": "grid_motion"}]})");
  ASSERT_FALSE(bare.ok());
  EXPECT_NE(bare.reason().find("missing key \"cell_size\" at $.modules[0].parameters"), std::string::npos)
      << bare.reason();
  // Kinds the ground does not know keep whatever parameters they have.
  EXPECT_TRUE(modules_file_from_json(one_module("lidar", R"({"range": -1})")).ok());
}

TEST(ModulesFile, TheModulesFilesOfTheRepositoryAreValid) {
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(AMA_SOURCE_DIR "/tests/system/data")) {
    if (e.path().string().find("modules") == std::string::npos) continue;
    const auto f = read_modules_file(e.path());
    EXPECT_TRUE(f.ok()) << e.path() << ": " << f.reason();
    ++files;
  }
  EXPECT_GE(files, 6U);
}

/// A patrol over 2 cells that also takes `extra` (controllable) actions and a never-taken `idle`.
Controller patrol_with(const std::vector<std::string>& extra) {
  Alphabet alpha;
  std::vector<bool> ctrl;
  for (const char* n : {"go[0]", "arrived[0]", "go[1]", "arrived[1]", "idle"}) {
    alpha.intern(n);
    ctrl.push_back(std::string(n).rfind("arrived", 0) != 0);
  }
  for (const auto& e : extra) {
    alpha.intern(e);
    ctrl.push_back(true);
  }
  // 0 -go[1]-> 1 -arrived[1]-> 2 -go[0]-> 3 -arrived[0]-> 4 -extra...-> 0
  LtsBuilder b(5 + extra.size());
  b.add_transition(0, 2, 1);
  b.add_transition(1, 3, 2);
  b.add_transition(2, 0, 3);
  b.add_transition(3, 1, 4);
  StateId at = 4;
  for (std::size_t i = 0; i < extra.size(); ++i) {
    const StateId next = i + 1 == extra.size() ? 0 : static_cast<StateId>(5 + i);
    b.add_transition(at, static_cast<LabelId>(5 + i), next);
    at = next;
  }
  if (extra.empty()) b.add_transition(4, 2, 1);
  return Controller::make("P", std::move(alpha), std::move(ctrl), std::move(b).build()).value();
}

TEST(ModulesFile, EveryControllableActionIsPerformedOrLogical) {
  const Controller c = patrol_with({"beginUpdate", "reset_iterator", "log[1]"});
  const auto good = modules_file_from_json(R"({"modules": [
      {"id": "motion", "kind": "grid_motion", "parameters": {"cell_size": 10, "columns": 2, "rows": 1, "altitude": 5},
       "actions": ["go[*]", "arrived[*]"]}], "logical": ["reset_iterator", "log[*]"]})");
  ASSERT_TRUE(good.ok()) << good.reason();
  EXPECT_EQ(good.value().logical, (std::vector<std::string>{"reset_iterator", "log[*]"}));
  // go[*] bound, beginUpdate a DCU action, the others logical; `idle` is never taken.
  EXPECT_TRUE(unperformed_actions(with_bindings(c, good.value()), good.value()).empty());

  // The issue's typo: "goto[*]" binds nothing, so go[0] and go[1] are performed by nothing.
  const auto typo = modules_file_from_json(R"({"modules": [
      {"id": "motion", "kind": "grid_motion", "parameters": {"cell_size": 10, "columns": 2, "rows": 1, "altitude": 5},
       "actions": ["goto[*]", "arrived[*]"]}]})");
  ASSERT_TRUE(typo.ok()) << typo.reason();
  const auto missing = unperformed_actions(with_bindings(c, typo.value()), typo.value());
  EXPECT_EQ(missing, (std::vector<std::string>{"go[0]", "go[1]", "reset_iterator", "log[1]"}));
  const auto msg = unperformed_message("controller P", missing, true);
  EXPECT_NE(msg.find("controller P: no module performs the controllable actions go[0], go[1], reset_iterator, log[1]"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("\"logical\": [\"go[0]\", ...]"), std::string::npos) << msg;

  // No modules file: only the DCU actions are logical.
  EXPECT_EQ(unperformed_actions(c, ModulesFile{}),
            (std::vector<std::string>{"go[0]", "go[1]", "reset_iterator", "log[1]"}));
  EXPECT_NE(unperformed_message("controller P", {"go[0]"}, false).find("Give --modules"), std::string::npos);
  // Uncontrollable actions (arrived[i]) never need a module here.
  EXPECT_TRUE(unperformed_actions(patrol_with({}), ModulesFile{{}, {"go[*]"}, {}, {}}).empty());

  EXPECT_FALSE(modules_file_from_json(R"({"modules": [], "logical": [""]})").ok());
  const auto typo_key = modules_file_from_json(R"({"modules": [], "logicl": ["x"]})");
  ASSERT_FALSE(typo_key.ok());
  EXPECT_NE(typo_key.reason().find("did you mean \"logical\"?"), std::string::npos) << typo_key.reason();
}

}  // namespace
}  // namespace ama::station
