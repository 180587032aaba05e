// Full lockstep flights of hand-written controllers on the in-process simulator.
#include <gtest/gtest.h>

#include <cmath>

#include "ama/onboard/onboard_runtime.hpp"
#include "ama/onboard/red_detector.hpp"
#include "ama/sim/simulation.hpp"
#include "onboard_test_controllers.hpp"
#include "runtime_fixture.hpp"

namespace ama::onboard {
namespace {

using test::entries;
using test::go_targets;
using test::labels;

constexpr int kCells = 3;

struct SimFlight {
  sim::Simulation simulation{sim::WorldSpec{}, sim::SimulationOptions{240.0, 3, false}};
  std::size_t v = 0;
  std::unique_ptr<sim::SimVehicleLink> link;
  std::unique_ptr<OnboardRuntime> rt;
  SimFlight() {
    auto a = sim::load_airframe("large_quad");
    if (!a) throw std::runtime_error(a.reason());
    v = simulation.add_vehicle(sim::VehicleSpec{}, a.value());
    link = std::make_unique<sim::SimVehicleLink>(simulation, v);
    rt = std::make_unique<OnboardRuntime>(*link);
    test::store_patrol_modules(*rt);
    auto d = rt->deploy(test::flying_patrol(kCells));
    if (!d) throw std::runtime_error(d.reason());
  }
};

void expect_arrivals_in_their_cells(const OnboardRuntime& rt) {
  const GridGeometry g = grid_geometry_from_json(test::grid_params()).value();
  std::size_t n = 0;
  for (const auto* e : entries(rt, LogKind::event)) {
    if (e->label.rfind("arrived[", 0) != 0) continue;
    const auto cell = static_cast<std::uint32_t>(std::stoi(e->label.substr(8)));
    EXPECT_EQ(g.cell_at(e->position[0], e->position[1]), std::optional<std::uint32_t>(cell)) << e->label;
    EXPECT_NEAR(e->position[2], 6.0, 1.5);
    ++n;
  }
  EXPECT_GE(n, 4u);
}

TEST(RuntimeOnSim, PatrolFlight) {
  SimFlight f;
  f.rt->run_for(90.0);
  EXPECT_FALSE(f.rt->status().fallback.has_value());
  const auto gos = go_targets(*f.rt);
  ASSERT_GE(gos.size(), 6u);
  for (std::size_t i = 1; i < gos.size(); ++i) EXPECT_EQ(gos[i], (gos[i - 1] + 1) % kCells);
  expect_arrivals_in_their_cells(*f.rt);
  EXPECT_FALSE(f.link->state().landed);
}

TEST(RuntimeOnSim, SameFlightSameLog) {
  SimFlight a;
  SimFlight b;
  for (auto* f : {&a, &b}) {
    f->rt->run_for(10.0);
    ASSERT_TRUE(f->rt->submit_update(test::patrol_update(test::flying_patrol(kCells), kCells)).accepted());
    f->rt->run_for(30.0);
  }
  ASSERT_EQ(a.rt->log().size(), b.rt->log().size());
  for (std::size_t i = 0; i < a.rt->log().size(); ++i) EXPECT_EQ(to_json(a.rt->log()[i]), to_json(b.rt->log()[i]));
  ASSERT_EQ(a.rt->trajectory().size(), b.rt->trajectory().size());
  EXPECT_EQ(to_json(a.rt->trajectory().back()), to_json(b.rt->trajectory().back()));
}

class SimHotSwap : public ::testing::TestWithParam<double> {};

TEST_P(SimHotSwap, UpdateCompletesAndReversePatrolFlies) {
  SimFlight f;
  f.rt->run_for(GetParam());
  const auto d = f.rt->submit_update(test::patrol_update(test::flying_patrol(kCells), kCells, {.with_spin = true}));
  ASSERT_TRUE(d.accepted()) << d.reason;
  f.rt->run_for(120.0);
  const auto s = f.rt->status();
  ASSERT_FALSE(s.fallback.has_value()) << s.fallback->detail;
  ASSERT_TRUE(s.update.has_value());
  EXPECT_TRUE(s.update->complete());
  EXPECT_EQ(s.bound_modules, (std::vector<std::string>{"flight", "motion", "spin"}));
  const auto gos = go_targets(*f.rt, test::index_of(*f.rt, LogKind::phase, "new_started"));
  ASSERT_GE(gos.size(), 3u);
  for (std::size_t i = 1; i < gos.size(); ++i) EXPECT_EQ(gos[i], (gos[i - 1] + kCells - 1) % kCells);
  expect_arrivals_in_their_cells(*f.rt);
}

INSTANTIATE_TEST_SUITE_P(Moments, SimHotSwap, ::testing::Values(0.0, 4.0, 9.5, 17.0));

TEST(RuntimeOnSim, AbortFallsBackAndLandsAtHome) {
  SimFlight f;
  f.rt->run_for(15.0);
  ASSERT_FALSE(f.link->state().landed);
  f.rt->abort("operator");
  ASSERT_TRUE(f.rt->run_until([&] { return f.rt->status().finished; }, 240.0));
  const auto st = f.link->state();
  EXPECT_TRUE(st.landed);
  EXPECT_FALSE(st.armed);
  EXPECT_LT(std::hypot(st.position[0] - st.home[0], st.position[1] - st.home[1]), 2.0);
  EXPECT_EQ(labels(*f.rt, LogKind::action).back(), "return_to_launch");
}

// The autopilot's critical-battery failsafe lands the vehicle by itself: the aborted waypoint is a
// module fault, the fallback takes over, and it ends on the ground even though the autopilot
// refuses its hold and return commands.
TEST(RuntimeOnSim, BatteryCriticalFailsafeEndsLanded) {
  SimFlight f;
  f.rt->run_for(12.0);
  f.simulation.set_battery_pct(f.v, 5.0);
  ASSERT_TRUE(f.rt->run_until([&] { return f.rt->status().finished; }, 240.0));
  const auto s = f.rt->status();
  ASSERT_TRUE(s.fallback.has_value());
  EXPECT_EQ(s.fallback->reason, FallbackReason::module_fault);
  EXPECT_EQ(labels(*f.rt, LogKind::vehicle_failsafe).front(), "battery_critical");
  EXPECT_EQ(labels(*f.rt, LogKind::event).back(), "landed");
  EXPECT_TRUE(f.link->state().landed);
}

// Search: camera down, visit cells 0, 1, 2, ... processing an image at each; land on the red object
// (placed at the centre of cell 2). Uses the gimbal and the red-object detector in flight.
TEST(RuntimeOnSim, SearchLandsOnTheRedObject) {
  sim::WorldSpec world;
  sim::WorldObject red;
  red.id = "casualty";
  red.kind = sim::ObjectKind::red_object;
  red.position = Eigen::Vector3d(25.0, 5.0, 0.0);
  red.radius = 1.5;
  world.objects.push_back(red);
  sim::Simulation simulation(world, sim::SimulationOptions{240.0, 5, true});
  auto airframe = sim::load_airframe("large_quad").value();
  airframe.camera.enabled = true;
  const auto v = simulation.add_vehicle(sim::VehicleSpec{}, airframe);
  sim::SimVehicleLink link(simulation, v);
  ModuleRegistry registry = builtin_module_registry();
  register_vision_modules(registry);
  OnboardRuntime rt(link, std::move(registry));
  test::store_patrol_modules(rt, 6.0);  // at 6 m the camera sees about 6 m around: cell 2 only
  ASSERT_TRUE(rt.store_module(ModulePackage{"gimbal", "gimbal", nlohmann::json::object(), {}}));
  ASSERT_TRUE(rt.store_module(ModulePackage{"red", "red_detector", nlohmann::json::object(), {}}));

  std::vector<test::ActionSpec> actions{{"takeoff", true},         {"takeoff_done", false}, {"camera_down", true},
                                        {"camera_is_down", false}, {"process_image", true}, {"red_found", false},
                                        {"red_not_found", false},  {"land", true},          {"landed", false}};
  std::vector<ActionBinding> b{{"takeoff", "flight"},    {"takeoff_done", "flight"}, {"land", "flight"},
                               {"landed", "flight"},     {"camera_down", "gimbal"},  {"camera_is_down", "gimbal"},
                               {"process_image", "red"}, {"red_found", "red"},       {"red_not_found", "red"}};
  std::vector<test::TransitionSpec> ts{
      {0, "takeoff", 1}, {1, "takeoff_done", 2}, {2, "camera_down", 3}, {3, "camera_is_down", 4}};
  const StateId land_state = 4 + 4 * kCells;
  for (int k = 0; k < kCells; ++k) {
    const std::string i = "[" + std::to_string(k) + "]";
    actions.push_back({"go" + i, true});
    actions.push_back({"arrived" + i, false});
    b.push_back({"go" + i, "motion"});
    b.push_back({"arrived" + i, "motion"});
    const auto a = static_cast<StateId>(4 + 4 * k);
    ts.push_back({a, "go" + i, a + 1});
    ts.push_back({a + 1, "arrived" + i, a + 2});
    ts.push_back({a + 2, "process_image", a + 3});
    ts.push_back({a + 3, "red_found", land_state});
    ts.push_back({a + 3, "red_not_found", static_cast<StateId>(4 + 4 * ((k + 1) % kCells))});
  }
  ts.push_back({land_state, "land", land_state + 1});
  ts.push_back({land_state + 1, "landed", land_state + 2});
  ASSERT_TRUE(rt.deploy(test::make_controller("Search", actions, land_state + 3, 0, ts, b)));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 240.0));
  EXPECT_FALSE(rt.status().fallback.has_value());
  std::vector<std::string> seen;
  for (const auto& e : labels(rt, LogKind::event))
    if (e.rfind("red_", 0) == 0) seen.push_back(e);
  EXPECT_EQ(seen, (std::vector<std::string>{"red_not_found", "red_not_found", "red_found"}));
  const auto st = link.state();
  EXPECT_TRUE(st.landed);
  EXPECT_LT(std::hypot(st.position[0] - 25.0, st.position[1] - 5.0), 2.5);
}

}  // namespace
}  // namespace ama::onboard
