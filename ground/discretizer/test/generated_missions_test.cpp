// Property: every mission file the Discretizer accepts gives a model the front end compiles
// without an error. Missions are generated (seeded) with names drawn from identifiers, FSP
// keywords, the model's own names, reserved process names and non-identifiers, grids of several
// shapes, blocked cells, overlapping regions and updates.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>

#include "ama/discretizer/mission.hpp"
#include "ama/lts/model.hpp"

namespace ama::discretizer {
namespace {

using nlohmann::json;

const std::vector<std::string> kNames{"A",
                                      "Zone",
                                      "b_2",
                                      "Goal",
                                      "go",
                                      "arrived",
                                      "takeoff",
                                      "land",
                                      "const",
                                      "range",
                                      "set",
                                      "property",
                                      "fluent",
                                      "assert",
                                      "ltl_property",
                                      "controller",
                                      "when",
                                      "if",
                                      "then",
                                      "else",
                                      "forall",
                                      "exists",
                                      "initially",
                                      "STOP",
                                      "END",
                                      "ERROR",
                                      "Drone",
                                      "DRONE",
                                      "MAP",
                                      "GROUND",
                                      "AT0",
                                      "Mission",
                                      "NewMission",
                                      "OldSpec",
                                      "NewSpec",
                                      "MapEnvironment",
                                      "UPDATE",
                                      "Update",
                                      "UpdCont",
                                      "beginUpdate",
                                      "stopOldSpec",
                                      "startNewSpec",
                                      "reconfigure",
                                      "StopOldSpec",
                                      "StartNewSpec",
                                      "Reconfigure",
                                      "In_A",
                                      "OldSpec_NoFly_A",
                                      "Transition_Empty",
                                      "x",
                                      "X1",
                                      "tau",
                                      "..",
                                      "->",
                                      "a b",
                                      "",
                                      "é",
                                      "1a",
                                      "_a",
                                      "a-b",
                                      "True",
                                      "False",
                                      "true",
                                      "false",
                                      "S",
                                      "T",
                                      "R",
                                      "E",
                                      "G",
                                      "P",
                                      "Q",
                                      "Plant",
                                      "Environment",
                                      "System",
                                      "PatrolSystem",
                                      "heuristic",
                                      "nonblocking",
                                      "Env",
                                      "OffPost",
                                      "Spun",
                                      "AtPost_A",
                                      "SP",
                                      "MVP0",
                                      "RECONFIG",
                                      "Posts",
                                      "SENSOR_A",
                                      "ITERATOR",
                                      "AT0_1",
                                      "HC0_0",
                                      "CAMERA",
                                      "Found"};

json random_mission(std::mt19937& r) {
  auto n = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(r); };
  // Mostly plain names (so that many missions are accepted), a hostile one one time in four.
  auto pick = [&](const std::vector<std::string>& v) {
    if (n(0, 3) > 0) {
      static const char* stems[] = {"R", "Zone", "Goal", "Patrol", "Cover", "Base", "W"};
      return std::string(stems[n(0, 6)]) + std::to_string(n(0, 30));
    }
    return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(r)];
  };
  const int columns = n(1, 4), rows = n(1, 4), cells = columns * rows;
  json m{{"name", pick(kNames)}, {"grid", {{"cell_size", 10}, {"columns", columns}, {"rows", rows}}}};
  m["start"] = n(0, cells - 1);
  if (n(0, 3) == 0) m["blocked"] = json::array({n(0, cells - 1)});
  if (n(0, 3) == 0) m["takeoff"] = false;
  json regions = json::object();
  std::vector<std::string> region_names;
  for (int i = n(1, 4); i > 0; --i) {
    const std::string name = pick(kNames);
    json cs = json::array();
    for (int k = n(1, 2); k > 0; --k) cs.push_back(n(0, cells - 1));
    regions[name] = cs;
    region_names.push_back(name);
  }
  m["regions"] = regions;
  auto some_regions = [&](int most) {
    json a = json::array();
    for (int k = n(0, most); k > 0; --k)
      a.push_back(region_names[std::uniform_int_distribution<std::size_t>(0, region_names.size() - 1)(r)]);
    return a;
  };
  auto region = [&] { return region_names[std::uniform_int_distribution<std::size_t>(0, region_names.size() - 1)(r)]; };
  // One mission in three covers a region or looks out (its update, if any, a cover with options).
  if (n(0, 7) == 0) {  // a delivery of one or two payloads, with an update one time in two
    auto deliveries = [&] {
      json d = json::array();
      for (int k = n(1, 2); k > 0; --k)
        d.push_back({{"payload", "p" + std::to_string(k)}, {"from", region()}, {"to", region()}});
      return d;
    };
    m["mission"] = {{"controller", pick(kNames)}, {"deliver", deliveries()}, {"no_empty_trips", n(0, 1) == 1}};
    if (n(0, 1)) m["update"] = {{"controller", pick(kNames)}, {"deliver", deliveries()}};
    return m;
  }
  if (n(0, 7) == 0) {  // a survey, with a search one time in two
    m["mission"] = {{"controller", pick(kNames)}, {"survey", region()}};
    if (n(0, 1)) m["update"] = {{"controller", pick(kNames)}, {"search", region()}, {"altitude", n(1, 20)}};
    return m;
  }
  if (const int kind = n(0, 5); kind >= 4) {
    m["mission"] = {{"controller", pick(kNames)}};
    if (kind == 4) {
      m["mission"]["cover"] = region();
    } else {
      m["mission"]["lookout"] = some_regions(2);
      if (m["mission"]["lookout"].empty()) m["mission"]["lookout"].push_back(region());
      if (n(0, 2) == 0) m["mission"]["spin"] = false;
    }
    if (n(0, 2) > 0) {
      json u{{"controller", pick(kNames)}, {"cover", region()}};
      if (n(0, 1)) u["name"] = pick(kNames);
      for (const char* option : {"always_under_a_mission", "reset_iterator", "hold_in_transition", "prompt",
                                 "reconfigure_after_start", "camera_down"})
        if (n(0, 2) == 0) u[option] = n(0, 1) == 1;
      if (kind == 4 && n(0, 2) == 0) u["reconfigure_when_sensors_idle"] = n(0, 1) == 1;
      m["update"] = u;
    }
    return m;
  }
  m["mission"] = {{"controller", pick(kNames)}, {"patrol", some_regions(2)}, {"no_fly", some_regions(1)}};
  if (n(0, 5) > 0 && m["mission"]["patrol"].empty()) m["mission"]["patrol"].push_back(region_names[0]);
  const int updates = n(0, 2);
  if (updates > 0) {
    json us = json::array();
    for (int i = 0; i < updates; ++i) {
      json u{{"controller", pick(kNames)}, {"patrol", some_regions(2)}, {"no_fly", some_regions(1)}};
      if (n(0, 1)) u["name"] = pick(kNames);
      if (n(0, 5) > 0 && u["patrol"].empty()) u["patrol"].push_back(region_names.back());
      if (n(0, 2) == 0) u["transition_no_fly"] = some_regions(1);
      us.push_back(u);
    }
    m["updates"] = us;
  }
  return m;
}

TEST(GeneratedMissions, EveryAcceptedMissionGivesAModelTheFrontEndCompiles) {
  std::mt19937 r(20261216);
  int accepted = 0, refused = 0;
  for (int i = 0; i < 2000; ++i) {
    const json file = random_mission(r);
    auto m = mission_from_json(file.dump());
    if (!m) {
      ++refused;
      EXPECT_FALSE(m.reason().empty());
      if (std::getenv("AMA_SHOW_REFUSALS")) std::printf("refused: %s\n", m.reason().c_str());
      continue;
    }
    ++accepted;
    auto model = lts::compile_model_text(mission_model(m.value()), "generated.lts");
    std::string errors;
    for (const auto& d : model.diagnostics())
      if (d.severity == spec::Severity::error) errors += spec::format(d) + "\n";
    EXPECT_TRUE(model.ok() && errors.empty()) << "mission " << i << " " << file.dump() << "\n" << errors;
    if (HasFailure()) break;
  }
  // Both sides of the property were exercised.
  EXPECT_GT(accepted, 300);
  EXPECT_GT(refused, 300);
  std::printf("%d generated missions accepted (each model compiled), %d refused\n", accepted, refused);
}

}  // namespace
}  // namespace ama::discretizer
