#include <gtest/gtest.h>

#include <cmath>

#include "ama/onboard/builtin_modules.hpp"
#include "fake_vehicle.hpp"
#include "module_harness.hpp"

namespace ama::onboard {
namespace {

using test::FakeVehicle;
using test::Harness;

GridGeometry grid_3x2() {
  GridGeometry g;
  g.origin_x = -10.0;
  g.origin_y = 5.0;
  g.cell_size = 10.0;
  g.columns = 3;
  g.rows = 2;
  g.altitude = 8.0;
  return g;
}

void take_off(FakeVehicle& v, Harness& h, double alt = 8.0) {
  FlightModule f(alt, {});
  ASSERT_TRUE(f.start("takeoff", h.context).ok);
  const auto o = h.run(f, 30.0);
  ASSERT_EQ(o.events, std::vector<std::string>{"takeoff_done"});
  ASSERT_FALSE(v.state().landed);
}

TEST(IndexedNames, ParseAndFormat) {
  auto n = parse_indexed("go[2][5]");
  EXPECT_EQ(n.base, "go");
  EXPECT_EQ(n.indices, (std::vector<std::string>{"2", "5"}));
  EXPECT_FALSE(n.dotted);
  n = parse_indexed("grab.p1");
  EXPECT_EQ(n.base, "grab");
  EXPECT_EQ(n.indices, std::vector<std::string>{"p1"});
  EXPECT_TRUE(n.dotted);
  EXPECT_EQ(format_indexed("arrived", {"3"}, false), "arrived[3]");
  EXPECT_EQ(format_indexed("arrived", {"3"}, true), "arrived.3");
  EXPECT_TRUE(parse_indexed("spin").indices.empty());
}

TEST(GridGeometry, CentresAndCells) {
  const auto g = grid_3x2();
  EXPECT_EQ(g.cells(), 6u);
  const auto c4 = g.centre(4);  // row 1, column 1
  EXPECT_DOUBLE_EQ(c4[0], -10.0 + 15.0);
  EXPECT_DOUBLE_EQ(c4[1], 5.0 + 15.0);
  EXPECT_DOUBLE_EQ(c4[2], 8.0);
  EXPECT_EQ(g.cell_at(c4[0], c4[1]), std::optional<std::uint32_t>(4));
  EXPECT_FALSE(g.cell_at(-11.0, 6.0).has_value());
  EXPECT_FALSE(grid_geometry_from_json(nlohmann::json{{"cell_size", 0}, {"columns", 1}, {"rows", 1}, {"altitude", 5}}));
  auto parsed = grid_geometry_from_json(
      nlohmann::json{{"origin", {-10, 5}}, {"cell_size", 10}, {"columns", 3}, {"rows", 2}, {"altitude", 8}});
  ASSERT_TRUE(parsed) << parsed.reason();
  EXPECT_DOUBLE_EQ(parsed.value().centre(4)[0], c4[0]);
}

TEST(GridGeometry, ExplicitCellsOfAnUnevenWorkspace) {
  auto parsed = grid_geometry_from_json(
      nlohmann::json::parse(R"({"cells": {"5": [20, 10], "6": [30, 10], "10": [17.5, 0], "11": [22.5, 0]},
                                "cell_size": 5, "altitude": 6})"));
  ASSERT_TRUE(parsed) << parsed.reason();
  const auto& g = parsed.value();
  EXPECT_TRUE(g.has_cell(10));
  EXPECT_FALSE(g.has_cell(7));
  EXPECT_EQ(g.cells(), 12u);
  EXPECT_DOUBLE_EQ(g.centre(11)[0], 22.5);
  EXPECT_DOUBLE_EQ(g.centre(11)[2], 6.0);
  EXPECT_EQ(g.cell_at(18.0, 0.5), std::optional<std::uint32_t>(10));  // the nearer half
  EXPECT_EQ(g.cell_at(21.0, -1.0), std::optional<std::uint32_t>(11));
  EXPECT_EQ(g.cell_at(29.0, 11.0), std::optional<std::uint32_t>(6));
  EXPECT_FALSE(g.cell_at(0.0, 0.0).has_value());  // far from every centre
  EXPECT_FALSE(
      grid_geometry_from_json(nlohmann::json::parse(R"({"cells": {"x": [1, 2]}, "cell_size": 5, "altitude": 6})")));
  EXPECT_FALSE(
      grid_geometry_from_json(nlohmann::json::parse(R"({"cells": {"3": [1]}, "cell_size": 5, "altitude": 6})")));
  FakeVehicle v;
  Harness h(v);
  take_off(v, h);
  GridMotionModule m(g, 0.0);
  EXPECT_FALSE(m.start("go[7]", h.context).ok);  // not a cell of this workspace
  ASSERT_TRUE(m.start("go[11]", h.context).ok);
  EXPECT_EQ(h.run(m, 60.0).events, std::vector<std::string>{"arrived[11]"});
  EXPECT_NEAR(v.state().position[0], 22.5, 2.0);
}

TEST(GridMotion, FliesToCellCentreAndReportsArrival) {
  FakeVehicle v;
  Harness h(v);
  take_off(v, h);
  GridMotionModule m(grid_3x2(), 0.0);
  EXPECT_TRUE(m.performs("go[5]"));
  EXPECT_TRUE(m.performs("go[1][2]"));
  EXPECT_FALSE(m.performs("arrived[5]"));
  ASSERT_TRUE(m.start("go[5]", h.context).ok);
  auto o = h.run(m, 60.0);
  ASSERT_EQ(o.events, std::vector<std::string>{"arrived[5]"});
  const auto c5 = grid_3x2().centre(5);
  EXPECT_NEAR(v.state().position[0], c5[0], 1e-6);
  EXPECT_NEAR(v.state().position[1], c5[1], 1e-6);
  EXPECT_NEAR(v.state().position[2], 8.0, 1e-6);
  // Row/column form and the dotted form echo their notation.
  ASSERT_TRUE(m.start("go.0", h.context).ok);
  o = h.run(m, 60.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"arrived.0"});
  ASSERT_TRUE(m.start("go[1][0]", h.context).ok);
  o = h.run(m, 60.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"arrived[1][0]"});
  EXPECT_NEAR(v.state().position[0], grid_3x2().centre(3)[0], 1e-6);
}

TEST(GridMotion, OutOfGridAndGroundedAreFaults) {
  FakeVehicle v;
  Harness h(v);
  GridMotionModule m(grid_3x2(), 0.0);
  EXPECT_FALSE(m.start("go[6]", h.context).ok);
  EXPECT_FALSE(m.start("go[next]", h.context).ok);  // no iterator location
  ASSERT_TRUE(m.start("go[2]", h.context).ok);      // on the ground: the autopilot rejects it
  const auto o = h.run(m, 1.0);
  ASSERT_EQ(o.faults.size(), 1u);
  EXPECT_NE(o.faults[0].find("not flying"), std::string::npos);
}

TEST(GridMotion, GoNextUsesIteratorCursor) {
  FakeVehicle v;
  Harness h(v);
  take_off(v, h);
  GridMotionModule m(grid_3x2(), 0.0);
  h.cursor.next = 2;
  ASSERT_TRUE(m.start("go[next]", h.context).ok);
  const auto o = h.run(m, 60.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"arrived[next]"});
  EXPECT_NEAR(v.state().position[0], grid_3x2().centre(2)[0], 1e-6);
}

TEST(Flight, TakeoffHeightChangeAndLand) {
  FakeVehicle v;
  Harness h(v);
  FlightModule f(6.0, {3.0, 12.0});
  ASSERT_TRUE(f.start("takeoff", h.context).ok);
  auto o = h.run(f, 30.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"takeoff_done"});
  EXPECT_NEAR(v.state().position[2], 6.0, 1e-6);
  ASSERT_EQ(v.sent.front().kind, vehicle::CommandKind::arm);
  ASSERT_TRUE(f.start("height[1]", h.context).ok);
  o = h.run(f, 30.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"height_reached[1]"});
  EXPECT_NEAR(v.state().position[2], 12.0, 1e-6);
  EXPECT_FALSE(f.start("height[2]", h.context).ok);
  ASSERT_TRUE(f.start("land", h.context).ok);
  o = h.run(f, 30.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"landed"});
  EXPECT_TRUE(v.state().landed);
  EXPECT_FALSE(v.state().armed);
}

TEST(Spin, FullTurnTakesItsTime) {
  FakeVehicle v;
  Harness h(v);
  take_off(v, h);
  SpinModule s(90.0, 1.0);  // 4 s for 360 degrees
  const double t0 = h.context.time();
  ASSERT_TRUE(s.start("spin", h.context).ok);
  const auto o = h.run(s, 30.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"spin_done"});
  EXPECT_NEAR(h.context.time() - t0, 4.0, 0.11);
  ASSERT_EQ(v.sent.back().kind, vehicle::CommandKind::set_yaw);
  EXPECT_NEAR(v.sent.back().yaw_rate, std::numbers::pi / 2, 1e-12);
}

TEST(Gimbal, PointsDownAndTilts) {
  FakeVehicle v;
  Harness h(v);
  GimbalModule g({-45.0});
  ASSERT_TRUE(g.start("camera_down", h.context).ok);
  auto o = h.run(g, 10.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"camera_is_down"});
  EXPECT_NEAR(v.state().gimbal_pitch, -std::numbers::pi / 2, 1e-9);
  ASSERT_TRUE(g.start("tilt[0]", h.context).ok);
  o = h.run(g, 10.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"tilted[0]"});
  EXPECT_NEAR(v.state().gimbal_pitch, -std::numbers::pi / 4, 1e-9);
  EXPECT_FALSE(g.start("tilt[1]", h.context).ok);
}

TEST(Gripper, GrabsPayloadInReachOnly) {
  FakeVehicle v;
  v.payloads = {{20.0, 0.0, 0.0}};
  Harness h(v);
  GripperModule g;
  ASSERT_TRUE(g.start("grab.p1", h.context).ok);
  auto o = h.run(g, 1.0);
  ASSERT_EQ(o.faults.size(), 1u);  // nothing within reach at the origin
  v.mutable_state().position = {20.0, 0.5, 1.0};
  ASSERT_TRUE(g.start("grab.p1", h.context).ok);
  o = h.run(g, 1.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"grabbed.p1"});
  EXPECT_TRUE(v.state().payload_held);
  v.mutable_state().position = {30.0, 0.0, 1.0};
  ASSERT_TRUE(g.start("release.p1", h.context).ok);
  o = h.run(g, 1.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"released.p1"});
  EXPECT_FALSE(v.state().payload_held);
  EXPECT_DOUBLE_EQ(v.payloads[0][0], 30.0);
}

TEST(Iterator, HasNextRemoveAndReset) {
  FakeVehicle v;
  Harness h(v);
  IteratorModule it({4, 7});
  it.on_bind(h.context);
  EXPECT_EQ(h.cursor.next, std::optional<std::uint32_t>(4));
  EXPECT_EQ(it.start("has_next", h.context).events, std::vector<std::string>{"yes_next"});
  auto r = it.start("remove_next", h.context);
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.events.empty());
  EXPECT_EQ(h.cursor.next, std::optional<std::uint32_t>(7));
  (void)it.start("remove_next", h.context);
  EXPECT_FALSE(h.cursor.next.has_value());
  EXPECT_EQ(it.start("has_next", h.context).events, std::vector<std::string>{"no_next"});
  EXPECT_FALSE(it.start("remove_next", h.context).ok);
  (void)it.start("reset_iterator", h.context);
  EXPECT_EQ(it.remaining(), 2u);
  EXPECT_EQ(h.cursor.next, std::optional<std::uint32_t>(4));
  it.on_unbind(h.context);
  EXPECT_FALSE(h.cursor.next.has_value());
}

TEST(RegionSensor, AnswersForTheIteratorsNextLocation) {
  FakeVehicle v;
  Harness h(v);
  RegionSensorModule a("A", {1, 2, 9});
  EXPECT_TRUE(a.performs("is_next_in_A"));
  EXPECT_FALSE(a.performs("is_next_in_B"));
  EXPECT_FALSE(a.start("is_next_in_A", h.context).ok);  // no next location
  h.cursor.next = 9;
  EXPECT_EQ(a.start("is_next_in_A", h.context).events, std::vector<std::string>{"yes_next_in_A"});
  h.cursor.next = 3;
  EXPECT_EQ(a.start("is_next_in_A", h.context).events, std::vector<std::string>{"no_next_in_A"});
  h.cursor.next = 1000;
  EXPECT_EQ(a.start("is_next_in_A", h.context).events, std::vector<std::string>{"no_next_in_A"});
}

TEST(BatteryMonitor, ReportsOnceBelowThreshold) {
  FakeVehicle v;
  v.drain_pct_per_s = 10.0;
  Harness h(v, 0.5);
  BatteryMonitorModule b(50.0);
  auto o = h.run(b, 20.0);
  ASSERT_EQ(o.events, std::vector<std::string>{"battery_low"});
  EXPECT_LE(v.state().battery_pct, 50.0);
  EXPECT_GT(v.state().battery_pct, 44.0);
  o = h.run(b, 2.0);
  EXPECT_TRUE(o.events.empty());
}

TEST(Safety, HoldsThenReturnsAndLands) {
  FakeVehicle v;
  Harness h(v, 0.1);
  take_off(v, h);
  v.mutable_state().home = {0, 0, 0};
  GridMotionModule m(grid_3x2(), 0.0);
  ASSERT_TRUE(m.start("go[5]", h.context).ok);
  ASSERT_TRUE(h.run(m, 60.0).events.size() == 1);
  SafetyModule s(2.0);
  const double t0 = h.context.time();
  ASSERT_TRUE(s.start("hold", h.context).ok);
  auto o = h.run(s, 10.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"held"});
  EXPECT_NEAR(h.context.time() - t0, 2.0, 0.11);
  ASSERT_TRUE(s.start("return_to_launch", h.context).ok);
  o = h.run(s, 120.0);
  EXPECT_EQ(o.events, std::vector<std::string>{"landed"});
  EXPECT_TRUE(v.state().landed);
  EXPECT_NEAR(v.state().position[0], 0.0, 1e-6);
  // On the ground everything completes at once.
  EXPECT_EQ(s.start("return_to_launch", h.context).events, std::vector<std::string>{"landed"});
}

TEST(Registry, BuiltinKindsAndParameterErrors) {
  const auto r = builtin_module_registry();
  for (const char* k :
       {"grid_motion", "flight", "spin", "gimbal", "gripper", "iterator", "region_sensor", "battery_monitor", "safety"})
    EXPECT_TRUE(r.has(k)) << k;
  ModulePackage p{"motion", "grid_motion", {{"cell_size", 10}, {"columns", 3}, {"rows", 2}, {"altitude", 5}}, {}};
  EXPECT_TRUE(r.create(p));
  p.parameters.erase("rows");
  const auto bad = r.create(p);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.reason().find("rows"), std::string::npos);
  EXPECT_FALSE(r.create(ModulePackage{"x", "warp_drive", {}, {}}));
  EXPECT_FALSE(r.create(ModulePackage{"r", "region_sensor", nlohmann::json::object(), {}}));
}

}  // namespace
}  // namespace ama::onboard
