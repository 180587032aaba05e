#include "ama/onboard/onboard_runtime.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fake_vehicle.hpp"
#include "onboard_test_controllers.hpp"
#include "runtime_fixture.hpp"

namespace ama::onboard {
namespace {

using test::entries;
using test::FakeVehicle;
using test::go_targets;
using test::labels;

constexpr int kCells = 3;

struct Flight {
  FakeVehicle vehicle;
  OnboardRuntime rt{vehicle};
  Flight() {
    test::store_patrol_modules(rt);
    auto d = rt.deploy(test::flying_patrol(kCells));
    if (!d) throw std::runtime_error(d.reason());
  }
  [[nodiscard]] std::size_t count_hot_swaps() const { return entries(rt, LogKind::hot_swap).size(); }
};

TEST(OnboardRuntime, FliesThePatrolAndLogsIt) {
  Flight f;
  f.rt.run_for(60.0);
  EXPECT_FALSE(f.rt.status().fallback.has_value());
  const auto ev = labels(f.rt, LogKind::event);
  ASSERT_GE(ev.size(), 7u);
  EXPECT_EQ(ev[0], "takeoff_done");
  EXPECT_EQ(ev[1], "arrived[1]");
  EXPECT_EQ(ev[2], "arrived[2]");
  EXPECT_EQ(ev[3], "arrived[0]");
  // Every arrival is logged inside its cell, at altitude.
  const GridGeometry g = grid_geometry_from_json(test::grid_params()).value();
  for (const auto* e : entries(f.rt, LogKind::event)) {
    if (e->label.rfind("arrived[", 0) != 0) continue;
    const auto cell = static_cast<std::uint32_t>(std::stoi(e->label.substr(8)));
    EXPECT_EQ(g.cell_at(e->position[0], e->position[1]), std::optional<std::uint32_t>(cell)) << e->label;
    EXPECT_NEAR(e->position[2], 6.0, 1e-6);
  }
  // The log records controller id and states; the trajectory is sampled.
  const auto& first = f.rt.log().front();
  EXPECT_EQ(first.kind, LogKind::deployed);
  EXPECT_EQ(first.controller_id, test::flying_patrol(kCells).id().value);
  EXPECT_GT(f.rt.trajectory().size(), 200u);
  EXPECT_GT(f.vehicle.heartbeats, 1000);
  const auto status = f.rt.status();
  EXPECT_EQ(status.bound_modules, (std::vector<std::string>{"flight", "motion"}));
  EXPECT_FALSE(format_log_entry(f.rt.log().back()).empty());
}

TEST(OnboardRuntime, DeterministicLogs) {
  Flight a;
  Flight b;
  a.rt.run_for(30.0);
  b.rt.run_for(30.0);
  ASSERT_EQ(a.rt.log().size(), b.rt.log().size());
  for (std::size_t i = 0; i < a.rt.log().size(); ++i) EXPECT_EQ(to_json(a.rt.log()[i]), to_json(b.rt.log()[i]));
}

TEST(OnboardRuntime, DeployNeedsStoredModules) {
  FakeVehicle v;
  OnboardRuntime rt(v);
  const auto r = rt.deploy(test::flying_patrol(2));
  ASSERT_FALSE(r);
  EXPECT_NE(r.reason().find("not stored"), std::string::npos);
  EXPECT_FALSE(rt.status().deployed);
  const auto d = rt.submit_update(test::patrol_update(test::flying_patrol(2), 2));
  EXPECT_EQ(d.status, UpdateStatus::no_running_controller);
}

// Hot-swap at many moments: the update always completes (stopOld, reconfigure binding the spin
// module, startNew), then the vehicle patrols in reverse order spinning at each cell.
class HotSwapMoment : public ::testing::TestWithParam<double> {};

TEST_P(HotSwapMoment, CompletesAndFliesTheNewPatrol) {
  Flight f;
  f.rt.run_for(GetParam());
  const auto old_id = f.rt.status().controller_id;
  const auto d = f.rt.submit_update(test::patrol_update(test::flying_patrol(kCells), kCells, {.with_spin = true}));
  ASSERT_TRUE(d.accepted()) << d.reason;
  const std::size_t swap_at = f.rt.log().size();
  EXPECT_EQ(f.rt.status().segment, Segment::update);
  f.rt.run_for(80.0);
  const auto s = f.rt.status();
  EXPECT_FALSE(s.fallback.has_value()) << s.fallback->detail;
  ASSERT_TRUE(s.update.has_value());
  EXPECT_TRUE(s.update->complete());
  EXPECT_EQ(s.update->old_controller_id, old_id);
  EXPECT_EQ(s.segment, Segment::new_mission);
  EXPECT_EQ(s.bound_modules, (std::vector<std::string>{"flight", "motion", "spin"}));
  EXPECT_EQ(labels(f.rt, LogKind::phase), (std::vector<std::string>{"old_stopped", "reconfigured", "new_started"}));
  const std::size_t start = test::index_of(f.rt, LogKind::phase, "new_started");
  ASSERT_GT(start, swap_at);
  const auto gos = go_targets(f.rt, start);
  ASSERT_GE(gos.size(), 4u);
  for (std::size_t i = 1; i < gos.size(); ++i) EXPECT_EQ(gos[i], (gos[i - 1] + kCells - 1) % kCells);
  std::size_t spins = 0;
  for (const auto* e : entries(f.rt, LogKind::event)) spins += e->label == "spin_done";
  EXPECT_GE(spins, 4u);
  EXPECT_TRUE(entries(f.rt, LogKind::unexpected_event).empty());
  // Segments in the trajectory: old, then update, then new, in that order.
  int phase = 0;
  for (const auto& t : f.rt.trajectory()) {
    const int p = t.segment == Segment::old_mission ? 0 : t.segment == Segment::update ? 1 : 2;
    EXPECT_GE(p, phase);
    phase = p;
  }
  EXPECT_EQ(phase, 2);
}

// The ground's DCU ships C' alone (no beginUpdate, f into C') and without the old bindings:
// the update keeps the running controller's modules for the actions it does not bind.
TEST(OnboardRuntime, DirectUpdateInheritsBindings) {
  Flight f;
  f.rt.run_for(5.5);
  auto u = test::patrol_update(test::flying_patrol(kCells), kCells,
                               {.fire_begin_update = false, .with_spin = true, .copy_bindings = false});
  u.modules_unbind = {"flight"};  // the new patrol neither takes off nor lands
  const auto d = f.rt.submit_update(std::move(u));
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_EQ(d.mode, StateMapMode::direct);
  f.rt.run_for(60.0);
  const auto s = f.rt.status();
  ASSERT_FALSE(s.fallback.has_value()) << s.fallback->detail;
  EXPECT_TRUE(s.update->complete());
  EXPECT_EQ(s.bound_modules, (std::vector<std::string>{"motion", "spin"}));
  const auto gos = go_targets(f.rt, test::index_of(f.rt, LogKind::phase, "new_started"));
  ASSERT_GE(gos.size(), 3u);
  for (std::size_t i = 1; i < gos.size(); ++i) EXPECT_EQ(gos[i], (gos[i - 1] + kCells - 1) % kCells);
  for (const auto* e : entries(f.rt, LogKind::action))
    if (e->label.rfind("go[", 0) == 0) {
      EXPECT_EQ(e->module, "motion");
    }
}

INSTANTIATE_TEST_SUITE_P(Moments, HotSwapMoment,
                         ::testing::Values(0.0, 0.05, 0.5, 1.0, 1.3, 2.2, 3.7, 4.1, 5.0, 6.6, 7.9, 9.4, 11.0, 13.3));

TEST(OnboardRuntime, StaleUpdateRejectedWhileFlyingOn) {
  Flight f;
  f.rt.run_for(10.0);
  auto stale = test::patrol_update(test::flying_patrol(kCells, "SomeOtherPatrol"), kCells);
  const auto d = f.rt.submit_update(stale);
  EXPECT_EQ(d.status, UpdateStatus::wrong_controller_id);
  ASSERT_EQ(entries(f.rt, LogKind::update_rejected).size(), 1u);
  EXPECT_EQ(f.rt.status().controller_id, test::flying_patrol(kCells).id());
  const std::size_t before = go_targets(f.rt).size();
  f.rt.run_for(20.0);
  EXPECT_GT(go_targets(f.rt).size(), before + 2);
  EXPECT_FALSE(f.rt.status().fallback.has_value());
}

TEST(OnboardRuntime, AnUpdateWithAnInvalidStateMapIsRefusedAtAcceptanceAndThePatrolFliesOn) {
  Flight f;
  f.rt.run_for(10.0);
  const Enactor* e = f.rt.enactor();
  const ControllerPtr running = e->controller_ptr();
  auto u = test::patrol_update(e->controller(), kCells);
  auto map = u.state_map.targets();
  map.pop_back();  // no image for the last state
  u.state_map = StateMap(map);
  const auto a = f.rt.accept_update(u);
  EXPECT_EQ(a.decision.status, UpdateStatus::state_map_size);
  EXPECT_FALSE(a.update.has_value());
  ASSERT_EQ(entries(f.rt, LogKind::update_rejected).size(), 1u);
  EXPECT_NE(entries(f.rt, LogKind::update_rejected)[0]->detail.find("state map has"), std::string::npos);
  EXPECT_EQ(f.rt.enactor()->controller_ptr(), running);
  const std::size_t before = go_targets(f.rt).size();
  f.rt.run_for(20.0);
  EXPECT_GT(go_targets(f.rt).size(), before + 2);
  EXPECT_EQ(f.rt.status().segment, Segment::old_mission);
}

TEST(OnboardRuntime, AnAcceptedUpdateIsSwappedInLaterUnlessTheControllerChanged) {
  Flight f;
  f.rt.run_for(8.0);
  auto a = f.rt.accept_update(test::patrol_update(f.rt.enactor()->controller(), kCells));
  ASSERT_TRUE(a.update.has_value()) << a.decision.reason;
  f.rt.run_for(2.0);  // the patrol flies on between acceptance and swap
  EXPECT_EQ(f.count_hot_swaps(), 0u);
  const StateId at = f.rt.enactor()->state();
  const auto d = f.rt.apply_update(std::move(*a.update));
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_EQ(d.old_state, at);
  EXPECT_EQ(f.rt.status().segment, Segment::update);
  EXPECT_EQ(f.count_hot_swaps(), 1u);
  ASSERT_TRUE(f.rt.run_until([&] { return f.rt.status().segment == Segment::new_mission; }, 120.0));

  // Accepted against the first patrol, applied after a redeploy: refused, the new one kept.
  Flight g;
  auto b = g.rt.accept_update(test::patrol_update(g.rt.enactor()->controller(), kCells));
  ASSERT_TRUE(b.update.has_value()) << b.decision.reason;
  ASSERT_TRUE(g.rt.deploy(test::flying_patrol(kCells)));
  const ControllerPtr redeployed = g.rt.enactor()->controller_ptr();
  const auto r = g.rt.apply_update(std::move(*b.update));
  EXPECT_EQ(r.status, UpdateStatus::wrong_controller_id);
  EXPECT_EQ(g.rt.enactor()->controller_ptr(), redeployed);
  EXPECT_EQ(entries(g.rt, LogKind::update_rejected).size(), 1u);
  EXPECT_EQ(g.count_hot_swaps(), 0u);
}

TEST(OnboardRuntime, UnexpectedEventFallsBackAndLandsSafely) {
  FakeVehicle v;
  v.drain_pct_per_s = 2.0;
  v.mutable_state().home = {0, 0, 0};
  OnboardRuntime rt(v);
  test::store_patrol_modules(rt);
  ASSERT_TRUE(rt.store_module(ModulePackage{"battery", "battery_monitor", {{"threshold_pct", 70.0}}, {}}));
  // The patrol's alphabet knows battery_low (bound to the monitor) but no state enables it.
  auto base = test::flying_patrol(kCells);
  std::vector<test::ActionSpec> actions;
  for (LabelId l = 0; l < base.alphabet().size(); ++l)
    actions.push_back({base.alphabet().name(l), base.controllable(l)});
  actions.push_back({"battery_low", false});
  std::vector<test::TransitionSpec> ts;
  for (StateId s = 0; s < base.lts().num_states(); ++s)
    for (const auto& e : base.lts().out(s)) ts.push_back({s, base.alphabet().name(e.label), e.target});
  std::vector<ActionBinding> bindings = base.bindings();
  bindings.push_back({"battery_low", "battery"});
  ASSERT_TRUE(rt.deploy(test::make_controller("PatrolBattery", actions, base.lts().num_states(), 0, ts, bindings)));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 200.0));
  const auto s = rt.status();
  ASSERT_TRUE(s.fallback.has_value());
  EXPECT_EQ(s.fallback->reason, FallbackReason::unexpected_event);
  EXPECT_NE(s.fallback->detail.find("battery_low"), std::string::npos);
  EXPECT_EQ(s.segment, Segment::fallback);
  EXPECT_EQ(labels(rt, LogKind::unexpected_event), std::vector<std::string>{"battery_low"});
  // Fallback: hold, held, return_to_launch, landed.
  const std::size_t fb = test::index_of(rt, LogKind::fallback, "unexpected_event");
  std::vector<std::string> after;
  for (std::size_t i = fb; i < rt.log().size(); ++i)
    if (rt.log()[i].kind == LogKind::action || rt.log()[i].kind == LogKind::event) after.push_back(rt.log()[i].label);
  EXPECT_EQ(after, (std::vector<std::string>{"hold", "held", "return_to_launch", "landed"}));
  EXPECT_TRUE(v.state().landed);
  EXPECT_NEAR(std::hypot(v.state().position[0], v.state().position[1]), 0.0, 1e-6);
  EXPECT_EQ(s.bound_modules, std::vector<std::string>{kSafetyModuleId});
  // Updates are refused while the fallback flies.
  EXPECT_EQ(rt.submit_update(test::patrol_update(base, kCells)).status, UpdateStatus::fallback_active);
}

TEST(OnboardRuntime, ModuleFaultFallsBack) {
  FakeVehicle v;
  OnboardRuntime rt(v);
  // The grid has only 2 cells: go[2] cannot be flown.
  ASSERT_TRUE(rt.store_module(ModulePackage{
      "motion", "grid_motion", {{"cell_size", 10.0}, {"columns", 2}, {"rows", 1}, {"altitude", 5.0}}, {}}));
  ASSERT_TRUE(rt.store_module(ModulePackage{"flight", "flight", {{"takeoff_altitude", 5.0}}, {}}));
  ASSERT_TRUE(rt.deploy(test::flying_patrol(3)));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 200.0));
  const auto s = rt.status();
  ASSERT_TRUE(s.fallback.has_value());
  EXPECT_EQ(s.fallback->reason, FallbackReason::module_fault);
  EXPECT_NE(s.fallback->detail.find("go[2]"), std::string::npos);
  EXPECT_TRUE(v.state().landed);
}

TEST(OnboardRuntime, ReconfigureWithMissingModuleFallsBack) {
  Flight f;
  f.rt.run_for(5.0);
  auto u = test::patrol_update(test::flying_patrol(kCells), kCells, {.with_spin = true});
  u.modules_bind = {"camera_never_uploaded"};
  ASSERT_TRUE(f.rt.submit_update(std::move(u)).accepted());
  ASSERT_TRUE(f.rt.run_until([&] { return f.rt.status().fallback.has_value(); }, 60.0));
  EXPECT_EQ(f.rt.status().fallback->reason, FallbackReason::module_fault);
  EXPECT_NE(f.rt.status().fallback->detail.find("camera_never_uploaded"), std::string::npos);
}

TEST(OnboardRuntime, OperatorAbortAndRedeploy) {
  Flight f;
  f.rt.run_for(8.0);
  f.rt.abort("operator");
  EXPECT_EQ(f.rt.status().fallback->reason, FallbackReason::operator_request);
  ASSERT_TRUE(f.rt.run_until([&] { return f.rt.status().finished; }, 200.0));
  EXPECT_TRUE(f.vehicle.state().landed);
  // A new deployment replaces the fallback and flies again.
  ASSERT_TRUE(f.rt.deploy(test::flying_patrol(kCells)));
  EXPECT_FALSE(f.rt.status().fallback.has_value());
  f.rt.run_for(20.0);
  EXPECT_FALSE(f.vehicle.state().landed);
  EXPECT_GE(go_targets(f.rt, test::index_of(f.rt, LogKind::finished, "")).size(), 1u);
}

TEST(OnboardRuntime, EventFromTheWrongModuleIsIgnored) {
  FakeVehicle v;
  OnboardRuntime rt(v);
  test::store_patrol_modules(rt);
  ASSERT_TRUE(rt.store_module(ModulePackage{"battery", "battery_monitor", {{"threshold_pct", 100.0}}, {}}));
  // battery_low is bound to the flight module, but the battery monitor reports it.
  auto c = test::make_controller("Odd", {{"battery_low", false}, {"noop", true}}, 2, 0, {{0, "battery_low", 1}},
                                 {{"battery_low", "flight"}, {"noop", "battery"}});
  ASSERT_TRUE(rt.deploy(std::move(c)));
  rt.run_for(1.0);
  ASSERT_EQ(labels(rt, LogKind::ignored_event), std::vector<std::string>{"battery_low"});
  EXPECT_EQ(rt.status().state, 0u);
  EXPECT_FALSE(rt.status().fallback.has_value());
}

TEST(OnboardRuntime, FinishedWhenLandedWithNothingLeft) {
  FakeVehicle v;
  OnboardRuntime rt(v);
  test::store_patrol_modules(rt);
  auto c = test::make_controller(
      "Hop", {{"takeoff", true}, {"takeoff_done", false}, {"land", true}, {"landed", false}}, 5, 0,
      {{0, "takeoff", 1}, {1, "takeoff_done", 2}, {2, "land", 3}, {3, "landed", 4}},
      {{"takeoff", "flight"}, {"takeoff_done", "flight"}, {"land", "flight"}, {"landed", "flight"}});
  ASSERT_TRUE(rt.deploy(std::move(c)));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 60.0));
  EXPECT_FALSE(rt.status().fallback.has_value());
  EXPECT_EQ(rt.status().state, 4u);
  EXPECT_TRUE(v.state().landed);
}

}  // namespace
}  // namespace ama::onboard

namespace ama::onboard {
namespace {

// Iterator-based cover of region A: for each location, ask the sensor, fly there if in A.
TEST(OnboardRuntime, IteratorCoverVisitsRegionCellsInOrderThenLands) {
  test::FakeVehicle v;
  OnboardRuntime rt(v);
  test::store_patrol_modules(rt);
  ASSERT_TRUE(rt.store_module(ModulePackage{"iter", "iterator", {{"locations", {0, 1, 2, 3, 4, 5}}}, {}}));
  ASSERT_TRUE(rt.store_module(ModulePackage{"sensor_a", "region_sensor", {{"region", "A"}, {"cells", {1, 4, 5}}}, {}}));
  const std::vector<test::ActionSpec> actions{{"takeoff", true},        {"takeoff_done", false}, {"has_next", true},
                                              {"yes_next", false},      {"no_next", false},      {"is_next_in_A", true},
                                              {"yes_next_in_A", false}, {"no_next_in_A", false}, {"go[next]", true},
                                              {"arrived[next]", false}, {"remove_next", true},   {"land", true},
                                              {"landed", false}};
  const std::vector<test::TransitionSpec> ts{{0, "takeoff", 1},       {1, "takeoff_done", 2}, {2, "has_next", 3},
                                             {3, "yes_next", 4},      {3, "no_next", 9},      {4, "is_next_in_A", 5},
                                             {5, "yes_next_in_A", 6}, {5, "no_next_in_A", 8}, {6, "go[next]", 7},
                                             {7, "arrived[next]", 8}, {8, "remove_next", 2},  {9, "land", 10},
                                             {10, "landed", 11}};
  std::vector<ActionBinding> b{
      {"takeoff", "flight"},         {"takeoff_done", "flight"},   {"land", "flight"},
      {"landed", "flight"},          {"has_next", "iter"},         {"yes_next", "iter"},
      {"no_next", "iter"},           {"remove_next", "iter"},      {"is_next_in_A", "sensor_a"},
      {"yes_next_in_A", "sensor_a"}, {"no_next_in_A", "sensor_a"}, {"go[next]", "motion"},
      {"arrived[next]", "motion"}};
  ASSERT_TRUE(rt.deploy(test::make_controller("CoverA", actions, 12, 0, ts, b)));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 300.0));
  EXPECT_FALSE(rt.status().fallback.has_value());
  const GridGeometry g = grid_geometry_from_json(test::grid_params()).value();
  std::vector<std::uint32_t> visited;
  for (const auto* e : test::entries(rt, LogKind::event))
    if (e->label == "arrived[next]") visited.push_back(*g.cell_at(e->position[0], e->position[1]));
  EXPECT_EQ(visited, (std::vector<std::uint32_t>{1, 4, 5}));
  EXPECT_EQ(test::labels(rt, LogKind::event).back(), "landed");
  EXPECT_TRUE(v.state().landed);
}

/// A controller that runs `actions` once, in order (state i -> i + 1), each bound to motion
/// (go / arrived), the gripper (grab / release and their events) or flight (the rest).
Controller run_once(const std::string& name, const std::vector<test::ActionSpec>& actions) {
  std::vector<test::TransitionSpec> ts;
  for (StateId s = 0; s < actions.size(); ++s) ts.push_back({s, actions[s].name, s + 1});
  std::vector<ActionBinding> b;
  for (const auto& a : actions) {
    const auto& n = a.name;
    const bool gripper = n.rfind("grab", 0) == 0 || n.rfind("release", 0) == 0;
    b.push_back({n, n.rfind("go", 0) == 0 || n.rfind("arrived", 0) == 0 ? "motion" : gripper ? "gripper" : "flight"});
  }
  return test::make_controller(name, actions, actions.size() + 1, 0, ts, b);
}

// Delivery (Example 1 in small): pick the package in cell 1, drop it in cell 2, land at cell 0.
TEST(OnboardRuntime, DeliveryWithTheGripper) {
  test::FakeVehicle v;
  v.payloads = {{15.0, 5.0, 0.0}};  // centre of cell 1
  OnboardRuntime rt(v);
  test::store_patrol_modules(rt, 1.0);
  ASSERT_TRUE(rt.store_module(ModulePackage{"gripper", "gripper", nlohmann::json::object(), {}}));
  const std::vector<test::ActionSpec> actions{{"takeoff", true},      {"takeoff_done", false}, {"go[1]", true},
                                              {"arrived[1]", false},  {"grab.p1", true},       {"grabbed.p1", false},
                                              {"go[2]", true},        {"arrived[2]", false},   {"release.p1", true},
                                              {"released.p1", false}, {"go[0]", true},         {"arrived[0]", false},
                                              {"land", true},         {"landed", false}};
  ASSERT_TRUE(rt.deploy(run_once("Delivery", actions)));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 200.0));
  EXPECT_FALSE(rt.status().fallback.has_value());
  EXPECT_EQ(rt.status().state, actions.size());
  EXPECT_NEAR(v.payloads[0][0], 25.0, 1e-6);  // dropped at the centre of cell 2
  EXPECT_NEAR(v.payloads[0][1], 5.0, 1e-6);
  EXPECT_FALSE(v.state().payload_held);
  EXPECT_TRUE(v.state().landed);
}

// As in the paper's Example 1, the model has no `grabbed` / `released` events: grab and release
// are single controllable actions. The runtime still waits for the gripper to finish before the
// controller's next action (a departure with the gripper still closing would lose the package).
TEST(OnboardRuntime, AnActionWhoseEndIsNotModelledHoldsTheNextAction) {
  test::FakeVehicle v;
  v.payloads = {{15.0, 5.0, 0.0}};  // centre of cell 1
  OnboardRuntime rt(v);
  test::store_patrol_modules(rt, 1.0);
  ASSERT_TRUE(rt.store_module(ModulePackage{"gripper", "gripper", nlohmann::json::object(), {}}));
  const std::vector<test::ActionSpec> actions{{"takeoff", true},     {"takeoff_done", false}, {"go[1]", true},
                                              {"arrived[1]", false}, {"grab[1]", true},       {"go[2]", true},
                                              {"arrived[2]", false}, {"release[1]", true},    {"go[0]", true},
                                              {"arrived[0]", false}, {"land", true},          {"landed", false}};
  ASSERT_TRUE(rt.deploy(run_once("BareDelivery", actions)));
  bool held_while_grabbing = false;
  ASSERT_TRUE(rt.run_until(
      [&] {
        held_while_grabbing |= rt.status().awaited_modules == std::vector<std::string>{"gripper"};
        return rt.status().finished;
      },
      200.0));
  EXPECT_TRUE(held_while_grabbing);
  EXPECT_FALSE(rt.status().fallback.has_value());
  EXPECT_EQ(test::labels(rt, LogKind::completed), (std::vector<std::string>{"grabbed[1]", "released[1]"}));
  EXPECT_TRUE(test::labels(rt, LogKind::ignored_event).empty());
  // Each gripper action ends before the next action starts.
  const auto& log = rt.log();
  for (const char* action : {"grab[1]", "release[1]"}) {
    std::size_t issued = log.size(), ended = log.size(), next = log.size();
    for (std::size_t i = 0; i < log.size(); ++i) {
      if (log[i].kind == LogKind::action && log[i].label == action) issued = i;
      if (issued < log.size() && ended == log.size() && log[i].kind == LogKind::completed) ended = i;
      if (ended < log.size() && next == log.size() && log[i].kind == LogKind::action) next = i;
    }
    ASSERT_LT(issued, ended) << action;
    ASSERT_LT(ended, next) << action;
    EXPECT_NE(log[issued].detail.find("not in the model"), std::string::npos) << log[issued].detail;
  }
  EXPECT_NEAR(v.payloads[0][0], 25.0, 1e-6);  // dropped at the centre of cell 2
  EXPECT_TRUE(v.state().landed);
}

}  // namespace
}  // namespace ama::onboard

namespace ama::onboard {
namespace {

TEST(OnboardRuntime, CustomFallbackLandsWhereItIs) {
  test::FakeVehicle v;
  auto land_now = test::make_controller("LandNow", {{"land", true}, {"landed", false}}, 3, 0,
                                        {{0, "land", 1}, {1, "landed", 2}}, {{"land", "lander"}, {"landed", "lander"}});
  OnboardRuntime rt(v, builtin_module_registry(), {}, land_now,
                    {ModulePackage{"lander", "flight", nlohmann::json::object(), {}}});
  test::store_patrol_modules(rt);
  ASSERT_TRUE(rt.deploy(test::flying_patrol(3)));
  rt.run_for(5.0);
  const auto where = v.state().position;
  rt.abort("operator");
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 60.0));
  EXPECT_EQ(rt.status().controller_id.value.rfind("LandNow@", 0), 0u);
  EXPECT_EQ(rt.status().bound_modules, std::vector<std::string>{"lander"});
  EXPECT_TRUE(v.state().landed);
  EXPECT_NEAR(v.state().position[0], where[0], 0.5);  // straight down, not home
  EXPECT_NEAR(v.state().position[1], where[1], 0.5);
}

// A controller that cycles through actions taking no time (here an unbound `ping` after the first
// arrival, answered by nothing physical) would spin at the tick's full rate: the guard hands over
// to the fallback, which lands the vehicle; a patrol of physical moves never trips it.
TEST(OnboardRuntime, ZeroTimeLoopHandsOverToTheFallback) {
  FakeVehicle vehicle;
  OnboardRuntime rt(vehicle);
  test::store_patrol_modules(rt);
  const Controller spin = test::make_controller(
      "Spinner", {{"takeoff", true}, {"takeoff_done", false}, {"go[1]", true}, {"arrived[1]", false}, {"ping", true}},
      5, 0, {{0, "takeoff", 1}, {1, "takeoff_done", 2}, {2, "go[1]", 3}, {3, "arrived[1]", 4}, {4, "ping", 4}},
      {{"takeoff", "flight"}, {"takeoff_done", "flight"}, {"go[1]", "motion"}, {"arrived[1]", "motion"}});
  ASSERT_TRUE(rt.deploy(spin));
  ASSERT_TRUE(rt.run_until([&] { return rt.status().fallback.has_value(); }, 120.0));
  const auto fb = *rt.status().fallback;
  EXPECT_EQ(fb.reason, FallbackReason::zero_time_loop);
  EXPECT_NE(fb.detail.find("ping"), std::string::npos) << fb.detail;
  // The burst was cut within a second of simulated time after the arrival.
  const std::size_t arrival = test::index_of(rt, LogKind::event, "arrived[1]");
  ASSERT_LT(arrival, rt.log().size());
  EXPECT_LE(rt.status().time - rt.log()[arrival].time, 1.5);
  const auto pings = labels(rt, LogKind::action);
  const auto n = std::count(pings.begin(), pings.end(), "ping");
  EXPECT_LE(n, 201);  // the bound (200 steps, the arrival included) and the step that crossed it
  EXPECT_GE(n, 195);
  ASSERT_TRUE(rt.run_until([&] { return rt.status().finished; }, 200.0));
  EXPECT_TRUE(vehicle.state().landed);

  // The guard can be configured: off, the loop runs on.
  FakeVehicle v2;
  RuntimeOptions o;
  o.max_steps_per_second = 0;
  OnboardRuntime free_rt(v2, builtin_module_registry(), o);
  test::store_patrol_modules(free_rt);
  ASSERT_TRUE(free_rt.deploy(spin));
  free_rt.run_for(30.0);
  EXPECT_FALSE(free_rt.status().fallback.has_value());
}

TEST(OnboardRuntime, PhysicalPatrolNeverTripsTheZeroTimeGuard) {
  FakeVehicle vehicle;
  RuntimeOptions o;
  o.max_steps_per_second = 3;  // even a tight bound: each move ends with the vehicle's completion
  OnboardRuntime rt(vehicle, builtin_module_registry(), o);
  test::store_patrol_modules(rt);
  ASSERT_TRUE(rt.deploy(test::flying_patrol(kCells)));
  rt.run_for(60.0);
  EXPECT_FALSE(rt.status().fallback.has_value());
  EXPECT_GE(labels(rt, LogKind::event).size(), 7u);
}

}  // namespace
}  // namespace ama::onboard
