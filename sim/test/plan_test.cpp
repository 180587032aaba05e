#include "ama/sim/plan.hpp"

#include <gtest/gtest.h>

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
  for (const char* f : {"/sim/worlds/default.json", "/sim/worlds/search_and_rescue.json", "/sim/worlds/fleet.json",
                        "/sim/worlds/delivery_depots.json"}) {
    auto w = load_world(std::string(AMA_SOURCE_DIR) + f);
    EXPECT_TRUE(w.ok()) << f << ": " << w.reason();
  }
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
  ASSERT_TRUE(bad.ok());
  EXPECT_FALSE(fly_plan(bad.value(), WorldSpec{}, FlyOptions{}).ok());
}

}  // namespace
}  // namespace ama::sim::test
