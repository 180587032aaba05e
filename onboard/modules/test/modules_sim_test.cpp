// The built-in modules against the in-process simulator (lockstep, deterministic).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ama/onboard/builtin_modules.hpp"
#include "ama/onboard/red_detector.hpp"
#include "ama/sim/simulation.hpp"
#include "module_harness.hpp"

namespace ama::onboard {
namespace {

struct SimFixture {
  explicit SimFixture(sim::WorldSpec world = {}, bool camera = false)
      : simulation(std::move(world), sim::SimulationOptions{240.0, 7, camera}) {
    auto a = sim::load_airframe("large_quad");
    if (!a) throw std::runtime_error(a.reason());
    sim::Airframe af = a.value();
    af.camera.enabled = camera;
    sim::VehicleSpec spec;
    vehicle_index = simulation.add_vehicle(spec, af);
    link = std::make_unique<sim::SimVehicleLink>(simulation, vehicle_index);
    harness = std::make_unique<test::Harness>(*link, 0.05);
  }
  void take_off(double alt) {
    FlightModule f(alt, {});
    ASSERT_TRUE(f.start("takeoff", harness->context).ok);
    const auto o = harness->run(f, 60.0);
    ASSERT_EQ(o.events, std::vector<std::string>{"takeoff_done"}) << (o.faults.empty() ? "" : o.faults[0]);
  }
  sim::Simulation simulation;
  std::size_t vehicle_index = 0;
  std::unique_ptr<sim::SimVehicleLink> link;
  std::unique_ptr<test::Harness> harness;
};

TEST(ModulesOnSim, TakeoffGridMotionAndLand) {
  SimFixture f;
  f.take_off(5.0);
  EXPECT_NEAR(f.link->state().position[2], 5.0, 0.6);
  GridGeometry g;
  g.origin_x = -5.0;
  g.origin_y = -5.0;
  g.cell_size = 10.0;
  g.columns = 2;
  g.rows = 2;
  g.altitude = 5.0;
  GridMotionModule m(g, 0.0);
  ASSERT_TRUE(m.start("go[3]", f.harness->context).ok);
  const auto o = f.harness->run(m, 60.0);
  ASSERT_EQ(o.events, std::vector<std::string>{"arrived[3]"});
  const auto p = f.link->state().position;
  const auto c = g.centre(3);
  EXPECT_LT(std::hypot(p[0] - c[0], p[1] - c[1]), 2.0);  // the autopilot's waypoint radius
  EXPECT_EQ(g.cell_at(p[0], p[1]), std::optional<std::uint32_t>(3));
  FlightModule fl(5.0, {});
  ASSERT_TRUE(fl.start("land", f.harness->context).ok);
  EXPECT_EQ(f.harness->run(fl, 60.0).events, std::vector<std::string>{"landed"});
  EXPECT_TRUE(f.link->state().landed);
}

TEST(ModulesOnSim, SpinTurnsAndGimbalPointsDown) {
  SimFixture f;
  f.take_off(4.0);
  SpinModule s(90.0, 1.0);
  const double t0 = f.harness->context.time();
  ASSERT_TRUE(s.start("spin", f.harness->context).ok);
  EXPECT_EQ(f.harness->run(s, 30.0).events, std::vector<std::string>{"spin_done"});
  EXPECT_GT(f.harness->context.time() - t0, 3.5);  // 360 degrees at 90 degrees/s
  GimbalModule gm({});
  ASSERT_TRUE(gm.start("camera_down", f.harness->context).ok);
  EXPECT_EQ(f.harness->run(gm, 10.0).events, std::vector<std::string>{"camera_is_down"});
  EXPECT_NEAR(f.link->state().gimbal_pitch, -std::numbers::pi / 2, 0.01);
}

TEST(ModulesOnSim, GripperPicksThePayloadUnderneath) {
  sim::WorldSpec w;
  sim::WorldObject box;
  box.id = "p1";
  box.kind = sim::ObjectKind::payload;
  box.position = Eigen::Vector3d(0.0, 0.0, 0.0);
  box.size = Eigen::Vector3d(0.3, 0.3, 0.2);
  w.objects.push_back(box);
  SimFixture f(w);
  f.take_off(1.0);
  GripperModule g;
  ASSERT_TRUE(g.start("grab.p1", f.harness->context).ok);
  const auto o = f.harness->run(g, 2.0);
  ASSERT_EQ(o.events, std::vector<std::string>{"grabbed.p1"}) << (o.faults.empty() ? "" : o.faults[0]);
  EXPECT_TRUE(f.link->state().payload_held);
  ASSERT_TRUE(g.start("release.p1", f.harness->context).ok);
  EXPECT_EQ(f.harness->run(g, 2.0).events, std::vector<std::string>{"released.p1"});
  EXPECT_FALSE(f.link->state().payload_held);
}

/// A depot of typed payloads at the centre of cell 3 of a 2 x 2 grid of 10 m cells.
sim::WorldSpec depot_world() {
  sim::WorldSpec w;
  for (const char* type : {"letter", "parcel"}) {
    sim::WorldObject box;
    box.id = std::string(type) + "_1";
    box.type = type;
    box.kind = sim::ObjectKind::payload;
    box.position = Eigen::Vector3d(10.0, 10.0, 0.0);  // centre of cell 3
    box.size = Eigen::Vector3d(0.3, 0.3, 0.2);
    w.objects.push_back(box);
  }
  return w;
}

GridGeometry depot_grid() {
  GridGeometry g;
  g.origin_x = -5.0;
  g.origin_y = -5.0;
  g.cell_size = 10.0;
  g.columns = 2;
  g.rows = 2;
  g.altitude = 6.0;
  return g;
}

const sim::WorldObject& object(const sim::Simulation& s, const std::string& id) {
  for (const auto& o : s.objects())
    if (o.id == id) return o;
  throw std::runtime_error("no object " + id);
}

TEST(ModulesOnSim, GripperDescendsToTheCellCentrePicksTheTypeAskedForAndClimbsBack) {
  SimFixture f(depot_world());
  f.take_off(6.0);
  GridMotionModule m(depot_grid(), 0.0);
  ASSERT_TRUE(m.start("go[3]", f.harness->context).ok);
  ASSERT_EQ(f.harness->run(m, 60.0).events, std::vector<std::string>{"arrived[3]"});
  GripperOptions o;
  o.types = {{"2", "parcel"}};
  o.pick_height = 1.0;
  o.grid = depot_grid();
  GripperModule g(o);
  const auto started = g.start("grab[2]", f.harness->context);
  ASSERT_TRUE(started.ok) << started.fault;
  EXPECT_EQ(started.completions, std::vector<std::string>{"grabbed[2]"});
  double lowest = 100.0;
  ModuleOutput out;
  for (int i = 0; i < 1200 && out.events.empty() && out.faults.empty(); ++i) {
    f.harness->step();
    g.poll(f.harness->context, out);
    lowest = std::min(lowest, f.link->state().position[2]);
  }
  ASSERT_EQ(out.events, std::vector<std::string>{"grabbed[2]"}) << (out.faults.empty() ? "" : out.faults[0]);
  EXPECT_LT(lowest, f.link->state().home[2] + 1.0 + o.tolerance);  // it went down to the payload
  EXPECT_NEAR(f.link->state().position[2], 6.0, 2.0);              // and came back up
  EXPECT_TRUE(f.link->state().payload_held);
  EXPECT_GT(object(f.simulation, "parcel_1").position.z(), 2.0);  // carried
  EXPECT_EQ(object(f.simulation, "letter_1").position.z(), 0.0);  // the other type stayed
  // Released over cell 0: dropped on the ground at its centre.
  ASSERT_TRUE(m.start("go[0]", f.harness->context).ok);
  ASSERT_EQ(f.harness->run(m, 60.0).events, std::vector<std::string>{"arrived[0]"});
  ASSERT_TRUE(g.start("release[2]", f.harness->context).ok);
  ASSERT_EQ(f.harness->run(g, 60.0).events, std::vector<std::string>{"released[2]"});
  const auto& parcel = object(f.simulation, "parcel_1");
  EXPECT_EQ(parcel.position.z(), 0.0);
  EXPECT_LT(std::hypot(parcel.position.x(), parcel.position.y()), 0.5);  // centre of cell 0
  EXPECT_FALSE(f.link->state().payload_held);
}

TEST(ModulesOnSim, GripperFaultsWhenNoPayloadOfTheTypeIsThere) {
  SimFixture f(depot_world());
  f.take_off(6.0);
  GripperOptions o;
  o.types = {{"1", "medicine"}};
  o.pick_height = 1.0;
  GripperModule g(o);
  ASSERT_TRUE(g.start("grab[1]", f.harness->context).ok);
  const auto out = f.harness->run(g, 60.0);
  EXPECT_TRUE(out.events.empty());
  ASSERT_EQ(out.faults.size(), 1u);
  EXPECT_NE(out.faults[0].find("no payload of type 'medicine'"), std::string::npos) << out.faults[0];
  EXPECT_FALSE(f.link->state().payload_held);
}

TEST(ModulesOnSim, BatteryMonitorSeesTheSimulatedBattery) {
  SimFixture f;
  BatteryMonitorModule b(40.0);
  auto o = f.harness->run(b, 0.5);
  EXPECT_TRUE(o.events.empty());
  f.simulation.set_battery_pct(f.vehicle_index, 35.0);
  o = f.harness->run(b, 0.5);
  EXPECT_EQ(o.events, std::vector<std::string>{"battery_low"});
}

TEST(ModulesOnSim, RedDetectorSeesARedObjectBelow) {
  sim::WorldSpec w;
  sim::WorldObject red;
  red.id = "target";
  red.kind = sim::ObjectKind::red_object;
  red.position = Eigen::Vector3d(0.0, 0.0, 0.0);
  red.radius = 2.0;
  w.objects.push_back(red);
  SimFixture f(w, true);
  f.take_off(8.0);
  GimbalModule gm({});
  ASSERT_TRUE(gm.start("camera_down", f.harness->context).ok);
  ASSERT_EQ(f.harness->run(gm, 10.0).events.size(), 1u);
  RedDetectorModule d(RedDetectorParams{});
  ASSERT_TRUE(d.start("process_image", f.harness->context).ok);
  EXPECT_EQ(f.harness->run(d, 2.0).events, std::vector<std::string>{"red_found"});
  // Away from the object: nothing red in view.
  GridGeometry g;
  g.origin_x = 35.0;
  g.cell_size = 10.0;
  g.altitude = 8.0;
  GridMotionModule m(g, 0.0);
  ASSERT_TRUE(m.start("go[0]", f.harness->context).ok);
  ASSERT_EQ(f.harness->run(m, 60.0).events.size(), 1u);
  ASSERT_TRUE(d.start("process_image", f.harness->context).ok);
  EXPECT_EQ(f.harness->run(d, 2.0).events, std::vector<std::string>{"red_not_found"});
}

}  // namespace
}  // namespace ama::onboard
