#include "ama/sim/plan.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace ama::sim::test {
namespace {

TEST(Plan, ParsesEveryCommand) {
  auto p = parse_plan(R"({"airframe": "small_quad", "commands": [
    {"cmd": "arm"}, {"cmd": "takeoff", "altitude": 1}, {"cmd": "goto", "x": 1, "y": 2, "z": 1, "speed": 0.5},
    {"cmd": "set_yaw", "yaw_deg": 90}, {"cmd": "set_yaw", "rate_deg_s": 45, "turns": 2}, {"cmd": "hold"},
    {"cmd": "gimbal", "pitch_deg": -90}, {"cmd": "grab"}, {"cmd": "release"}, {"cmd": "wait", "seconds": 2},
    {"cmd": "set_consumption", "factor": 3}, {"cmd": "set_battery", "pct": 50}, {"cmd": "rtl"}, {"cmd": "land"},
    {"cmd": "disarm"}]})");
  ASSERT_TRUE(p.ok()) << p.reason();
  const auto& s = p.value().steps;
  ASSERT_EQ(s.size(), 15U);
  EXPECT_EQ(s[2].command.kind, vehicle::CommandKind::go_to);
  EXPECT_EQ(s[2].command.target[1], 2.0);
  EXPECT_EQ(s[2].command.speed, 0.5);
  EXPECT_NEAR(s[3].command.yaw, 1.5707963, 1e-6);
  EXPECT_NEAR(s[4].command.yaw_rate, 0.7853981, 1e-6);
  EXPECT_EQ(s[4].command.turns, 2.0);
  EXPECT_EQ(s[9].kind, PlanStepKind::wait);
  EXPECT_EQ(s[10].value, 3.0);
  EXPECT_EQ(s[0].command.id, 1U);
  EXPECT_EQ(s[14].command.id, 15U);
}

TEST(Plan, ReportsErrors) {
  EXPECT_FALSE(parse_plan(R"({"commands": [{"cmd": "loop"}]})").ok());
  EXPECT_FALSE(parse_plan(R"({"commands": [{"cmd": "takeoff"}]})").ok());
  EXPECT_FALSE(parse_plan(R"({"airframe": "large_quad"})").ok());
  EXPECT_FALSE(parse_plan("{").ok());
  auto p = parse_plan(R"({"airframe": "no_such_frame", "commands": []})");
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(fly_plan(p.value(), WorldSpec{}, FlyOptions{}).ok());
}

TEST(Plan, FliesTheDemoPlanAndReports) {
  auto p = load_plan(AMA_SOURCE_DIR "/sim/plans/demo_large.json");
  ASSERT_TRUE(p.ok()) << p.reason();
  auto r = fly_plan(p.value(), WorldSpec{}, FlyOptions{});
  ASSERT_TRUE(r.ok());
  const auto& rep = r.value();
  EXPECT_TRUE(rep.plan_finished);
  EXPECT_EQ(rep.commands_completed, rep.commands_total);
  EXPECT_TRUE(rep.landed);
  EXPECT_LT(rep.max_tracking_error_m, 1.5);
  EXPECT_GT(rep.battery_used_pct, 1.0);
  EXPECT_GT(rep.flight_time_s, 60.0);
  const auto j = nlohmann::json::parse(report_json(rep));
  for (const char* key : {"final_position", "landed", "flight_time_s", "max_tracking_error_m", "battery_used_pct",
                          "real_time_factor", "commands_completed"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["final_position"].size(), 3U);
}

TEST(Plan, RejectedCommandStopsThePlan) {
  auto p = parse_plan(R"({"airframe": "large_quad", "commands": [{"cmd": "takeoff", "altitude": 5}, {"cmd": "arm"}]})");
  ASSERT_TRUE(p.ok());
  auto r = fly_plan(p.value(), WorldSpec{}, FlyOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.value().plan_finished);
  ASSERT_EQ(r.value().commands.size(), 1U);
  EXPECT_EQ(r.value().commands[0].outcome, "rejected");
  EXPECT_EQ(r.value().commands[0].reason, "not armed");
}

TEST(Plan, WorldFilesOfTheRepositoryLoad) {
  std::size_t worlds = 0;
  for (const auto& e : std::filesystem::directory_iterator(AMA_SOURCE_DIR "/sim/worlds")) {
    auto w = load_world(e.path().string());
    EXPECT_TRUE(w.ok()) << e.path() << ": " << w.reason();
    ++worlds;
  }
  EXPECT_GE(worlds, 6U);
  auto w = load_world(AMA_SOURCE_DIR "/sim/worlds/fleet.json");
  ASSERT_TRUE(w.ok());
  Simulation sim(w.value());
  EXPECT_TRUE(sim.load_errors().empty());
  EXPECT_GE(sim.vehicle_count(), 3U);
}

TEST(Plan, APayloadCountMakesADepot) {
  auto w = parse_world(R"({"objects": [
    {"kind": "payload", "id": "letter", "type": "mail", "count": 3, "position": [4, 5, 0]},
    {"kind": "payload", "id": "single", "position": [1, 1, 0]}]})");
  ASSERT_TRUE(w.ok()) << w.reason();
  ASSERT_EQ(w.value().objects.size(), 4U);
  EXPECT_EQ(w.value().objects[0].id, "letter_0");
  EXPECT_EQ(w.value().objects[2].id, "letter_2");
  EXPECT_EQ(w.value().objects[2].type, "mail");
  EXPECT_EQ(w.value().objects[2].position, Eigen::Vector3d(4, 5, 0));
  EXPECT_EQ(w.value().objects[3].id, "single");
  EXPECT_FALSE(parse_world(R"({"objects": [{"kind": "payload", "id": "x", "count": 0}]})").ok());
  const auto r = parse_world(R"({"objects": [{"kind": "obstacle", "id": "tower", "count": 2}]})");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason().find("only payloads"), std::string::npos) << r.reason();
}

TEST(Plan, AirframeOverridesApplyOnTopOfTheAirframe) {
  auto p = parse_plan(R"({"airframe": "large_quad",
    "airframe_overrides": {"flight_controller": {"battery_low_pct": 0, "battery_critical_pct": 0}, "body": {"mass": 2.4}},
    "battery_pct": 12,
    "commands": [{"cmd": "arm"}, {"cmd": "takeoff", "altitude": 5}, {"cmd": "wait", "seconds": 5}, {"cmd": "land"}]})");
  ASSERT_TRUE(p.ok()) << p.reason();
  auto r = fly_plan(p.value(), WorldSpec{}, FlyOptions{});
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_TRUE(r.value().plan_finished) << "no battery failsafe at 12 % with the thresholds at 0";
  EXPECT_TRUE(r.value().failsafes.empty());
  auto bad = parse_plan(R"({"airframe_overrides": {"body": {"mass": -1}}, "commands": []})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.reason().find("at $.airframe_overrides.body.mass"), std::string::npos) << bad.reason();
  // Fields in range that together cannot fly are refused when the plan is flown.
  auto heavy = parse_plan(R"({"airframe_overrides": {"body": {"mass": 50}}, "commands": []})");
  ASSERT_TRUE(heavy.ok()) << heavy.reason();
  const auto flown = fly_plan(heavy.value(), WorldSpec{}, FlyOptions{});
  ASSERT_FALSE(flown.ok());
  EXPECT_NE(flown.reason().find("cannot lift"), std::string::npos) << flown.reason();
}

TEST(Plan, PlanFilesOfTheRepositoryParse) {
  std::size_t plans = 0;
  for (const auto& e : std::filesystem::directory_iterator(AMA_SOURCE_DIR "/sim/plans")) {
    auto p = load_plan(e.path().string());
    EXPECT_TRUE(p.ok()) << e.path() << ": " << p.reason();
    ++plans;
  }
  EXPECT_GE(plans, 4U);
}

/// Each bad file gives an error containing `expected` (the message and the JSON path).
void expect_refused(const char* what, const std::string& reason, const std::string& expected) {
  EXPECT_NE(reason.find(expected), std::string::npos) << what << "\n  got: " << reason << "\n  expected: " << expected;
}

TEST(Plan, WorldFilesAreStrict) {
  const std::vector<std::pair<const char*, const char*>> cases{
      {R"({"grund": {}})", "unknown key \"grund\" at $; did you mean \"ground\"?"},
      {R"({"ground": {"size": [100, 100], "texture_sead": 3}})", "did you mean \"texture_seed\"?"},
      {R"({"ground": {"size": [-100, 100]}})", "out of range [1, 100000] at $.ground.size[0]"},
      {R"({"ground": {"size": [100, 1e9]}})", "at $.ground.size[1]"},
      {R"({"ground": {"size": [100, 1e999]}})", "malformed JSON: [json.exception.out_of_range.406] number overflow"},
      {R"({"ground": {"size": [100, "100"]}})", "expected a number, found a string at $.ground.size[1]"},
      {R"({"ground": {"min": [0, 0], "max": [0, 10]}})", "positive size (max > min) at $.ground"},
      {R"({"ground": {"size": [10, 10], "min": [0, 0]}})", "not both at $.ground"},
      {R"({"ground": {"texture_resolution": 0}})", "at $.ground.texture_resolution"},
      {R"({"wind": {"mean": [1, 0]}})", "expected an array of 3 elements, found 2 at $.wind.mean"},
      {R"({"wind": {"gust_std": -1}})", "at $.wind.gust_std"},
      {R"({"objects": [{"kind": "obstacel", "id": "t"}]})",
       "did you mean 'obstacle'? (red_object, obstacle, no_fly, payload) at $.objects[0].kind"},
      {R"({"objects": [{"kind": "obstacle", "id": "t", "radius": 2}]})",
       "objects of kind obstacle have no 'radius' at $.objects[0].radius"},
      {R"({"objects": [{"kind": "obstacle", "id": "t", "sise": [1, 1, 1]}]})", "did you mean \"size\"?"},
      {R"({"objects": [{"kind": "obstacle", "id": "t", "size": [1, 0, 1]}]})", "at $.objects[0].size[1]"},
      {R"({"objects": [{"kind": "red_object", "id": "r", "radius": -1}]})", "at $.objects[0].radius"},
      {R"({"objects": [{"kind": "red_object", "id": "r", "position": [0, 0, -5]}]})", "at $.objects[0].position[2]"},
      {R"({"objects": [{"kind": "no_fly", "id": "z", "polygon": [[0, 0], [1, 0]]}]})",
       "at least 3 corners at $.objects[0]"},
      {R"({"objects": [{"kind": "no_fly", "id": "z", "polygon": [[0, 0], [1, 0], [1]]}]})",
       "at $.objects[0].polygon[2]"},
      {R"({"objects": [{"kind": "payload", "id": "p", "count": 1.5}]})",
       "expected an integer, found a number at $.objects[0].count"},
      {R"({"objects": [{"kind": "payload", "id": "p", "mass": 0}]})", "at $.objects[0].mass"},
      {R"({"vehicles": [{"id": "a", "hom": [0, 0, 0]}]})", "did you mean \"home\"?"},
      {R"({"vehicles": [{"id": "a"}, {"id": "a"}]})", "vehicle 'a' listed twice at $.vehicles[1]"},
      {R"({"vehicles": [{"id": "a", "yaw_deg": 1000}]})", "at $.vehicles[0].yaw_deg"},
      {R"({"vehicles": {"id": "a"}})", "expected an array, found an object at $.vehicles"},
      {R"([1])", "expected an object, found an array at $"},
  };
  for (const auto& [text, expected] : cases) {
    const auto w = parse_world(text);
    ASSERT_FALSE(w.ok()) << text;
    expect_refused(text, w.reason(), expected);
  }
}

TEST(Plan, PlanFilesAreStrict) {
  const std::vector<std::pair<const char*, const char*>> cases{
      {R"({"comands": []})", "did you mean \"commands\"?"},
      {R"({"commands": [{"cmd": "goto", "x": 1, "y": 2, "z": 3, "sped": 4}]})", "did you mean \"speed\"?"},
      {R"({"commands": [{"cmd": "arm"}, {"cmd": "got", "x": 1}]})",
       "unknown command 'got'; did you mean 'goto'? at $.commands[1].cmd"},
      {R"({"commands": [{"cmd": "takeoff", "altitude": -5}]})", "at $.commands[0].altitude"},
      {R"({"commands": [{"cmd": "takeoff"}]})", "missing key \"altitude\" at $.commands[0]"},
      {R"({"commands": [{"cmd": "takeoff", "altitude": "10"}]})",
       "expected a number, found a string at $.commands[0].altitude"},
      {R"({"commands": [{"cmd": "goto", "x": 1e12, "y": 0, "z": 10}]})", "at $.commands[0].x"},
      {R"({"commands": [{"cmd": "set_yaw", "yaw_deg": 10, "rate_deg_s": 5}]})", "either yaw_deg or rate_deg_s"},
      {R"({"commands": [{"cmd": "set_yaw", "rate_deg_s": 0}]})", "a spin rate is not zero at $.commands[0].rate_deg_s"},
      {R"({"commands": [{"cmd": "gimbal", "pitch_deg": 45}]})", "at $.commands[0].pitch_deg"},
      {R"({"commands": [{"cmd": "wait", "seconds": -1}]})", "at $.commands[0].seconds"},
      {R"({"commands": [{"cmd": "land", "altitude": 3}]})", "unknown key \"altitude\" at $.commands[0]"},
      {R"({"commands": [{"cmd": "arm", "timeout": 0}]})", "at $.commands[0].timeout"},
      {R"({"battery_pct": 120, "commands": []})", "at $.battery_pct"},
      {R"({"physics_rate": 0, "commands": []})", "at $.physics_rate"},
      {R"({"home": [0, 0], "commands": []})", "at $.home"},
      {R"({"camera": {"widht": 320}, "commands": []})", "did you mean \"width\"?"},
      {R"({"camera": {"width": 4}, "commands": []})", "at $.camera.width"},
      {R"({"wind": {"mean": [0, 0, 0], "gust": 1}, "commands": []})", "at $.wind"},
      {R"({"airframe_overrides": {"flight_controler": {}}, "commands": []})", "did you mean \"flight_controller\"?"},
      {R"({"airframe_overrides": {"rotors": {"kf": "x"}}, "commands": []})", "at $.airframe_overrides.rotors.kf"},
  };
  for (const auto& [text, expected] : cases) {
    const auto p = parse_plan(text);
    ASSERT_FALSE(p.ok()) << text;
    expect_refused(text, p.reason(), expected);
  }
}

TEST(Plan, AirframeFilesAreStrict) {
  const auto typo = parse_airframe(R"({"body": {"mas": 2}})");
  ASSERT_FALSE(typo.ok());
  expect_refused("mas", typo.reason(), "unknown key \"mas\" at $.body; did you mean \"mass\"?");
  const auto nan = parse_airframe(R"({"battery": {"cells": 0}})");
  ASSERT_FALSE(nan.ok());
  expect_refused("cells", nan.reason(), "at $.battery.cells");
  for (const auto& name : builtin_airframes()) EXPECT_TRUE(load_airframe(name).ok()) << name;
}

}  // namespace
}  // namespace ama::sim::test
