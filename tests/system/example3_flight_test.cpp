// The paper's Example 3 flown in lockstep on the in-process simulator: the old patrol (cells 0 and
// 4, right column forbidden), the update UpdBottom hot-swapped at many different moments, the
// transition on the bottom row, the new patrol (cells 3 and 5, left column forbidden). Also a
// reconfiguration that binds a new module, a stale update refused while flying on, and an
// unexpected event that hands over to the fallback, which lands the vehicle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "ama/common/controller_binary.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/dcu/model_update.hpp"
#include "ama/lts/model.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "ama/sim/simulation.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/synthesis/model_spec.hpp"
#include "lockstep_flight.hpp"
#include "onboard_core.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using ama::VehicleMode;
using onboard::LogKind;
using onboard::OnboardCore;

const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/example3_surveillance.lts";
const std::string kModules = AMA_SOURCE_DIR "/tests/system/data/example3_modules.json";

/// The old controller (bound to the modules) and the update synthesised against it, once.
struct Mission : LockstepMission {
  ControllerUpdate update;  ///< UpdBottom
};

const Mission& mission() {
  static const Mission m = [] {
    Mission out;
    static_cast<LockstepMission&>(out) = make_lockstep_mission(kModel, kModules, {"UpdBottom"});
    out.update = out.updates.at("UpdBottom");
    return out;
  }();
  return m;
}

/// One vehicle in an empty world with the mission's modules stored, stepped in lockstep; every
/// step checks the vehicle's cell against the mission in force.
class Flight : public LockstepFlight {
 public:
  explicit Flight(const std::string& name)
      : LockstepFlight("ex3_" + name, mission(), sim::WorldSpec{}, sim::VehicleSpec{}, large_quad(),
                       sim::SimulationOptions{240.0, 7, false}) {
    grid_.origin_x = -5;
    grid_.origin_y = -5;
    grid_.cell_size = 10;
    grid_.columns = 2;
    grid_.rows = 3;
  }

  /// Stores the modules of `f` (replacing those of the same id).
  void store_modules(const station::ModulesFile& f) {
    for (const auto& m : f.modules) {
      const auto r = core().store_module(station::module_content(m));
      ASSERT_TRUE(r.accepted) << r.reason;
    }
  }

  int violations() const { return violations_; }
  int outside() const { return outside_; }
  const std::string& first_violation() const { return first_violation_; }
  bool new_started() const { return started_new_; }
  int new_arrivals(int cell) const {
    const auto it = new_arrivals_.find(cell);
    return it == new_arrivals_.end() ? 0 : it->second;
  }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "old_stopped") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::event && started_new_ && e.label.rfind("arrived[", 0) == 0)
        ++new_arrivals_[std::stoi(e.label.substr(8))];
    }
    const auto s = state();
    const auto cell = grid_.cell_at(s.position[0], s.position[1]);
    if (!cell) {
      ++outside_;
      return;
    }
    bool ok = true;
    if (started_new_)
      ok = *cell != 0 && *cell != 2 && *cell != 4;
    else if (stopped_old_)
      ok = *cell == 4 || *cell == 5;
    else
      ok = *cell != 1 && *cell != 3 && *cell != 5;
    if (!ok) {
      ++violations_;
      if (first_violation_.empty())
        first_violation_ = "cell " + std::to_string(*cell) + " at t=" + std::to_string(s.time) +
                           (started_new_   ? " (new mission)"
                            : stopped_old_ ? " (transition)"
                                           : " (old mission)");
    }
  }
  void on_restart() override {
    stopped_old_ = started_new_ = false;
    new_arrivals_.clear();
    violations_ = outside_ = 0;
    first_violation_.clear();
  }

 private:
  onboard::GridGeometry grid_;
  bool stopped_old_ = false;
  bool started_new_ = false;
  std::map<int, int> new_arrivals_;
  int violations_ = 0;
  int outside_ = 0;
  std::string first_violation_;
};

TEST(Example3Flight, OldPatrolVisitsZeroAndFourAndNeverTheRightColumn) {
  const Mission& m = mission();
  Flight f("old");
  ASSERT_TRUE(f.start(m.old_controller));
  EXPECT_FALSE(f.state().landed);
  f.run_for(60.0);
  std::set<std::string> arrived;
  for (const auto& e : f.core().runtime().log())
    if (e.kind == LogKind::event) arrived.insert(e.label);
  EXPECT_TRUE(arrived.count("arrived[0]") && arrived.count("arrived[4]"));
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  EXPECT_EQ(f.outside(), 0);
  EXPECT_EQ(f.core().status().mode, VehicleMode::running);
}

/// Hot-swap moments [s] after the old controller started: spread over three patrol cycles.
std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 20; ++k) v.push_back(0.05 + 2.15 * k);
  return v;
}

class Example3HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(Example3HotSwap, NeverInAForbiddenCellAndNewPatrolVisitedRepeatedly) {
  const Mission& m = mission();
  Flight f("swap" + std::to_string(static_cast<int>(GetParam() * 100)));
  ASSERT_TRUE(f.start(m.old_controller));
  f.run_for(GetParam());
  const auto r = f.core().update(m.update);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.swap_new_state, f.core().runtime().log().back().state_after);
  ASSERT_TRUE(f.run_until([&] { return f.new_arrivals(3) >= 3 && f.new_arrivals(5) >= 3; }, 240.0))
      << "new patrol: " << f.new_arrivals(3) << " arrivals at 3, " << f.new_arrivals(5) << " at 5";
  const auto st = f.core().status();
  EXPECT_EQ(st.mode, VehicleMode::running);
  ASSERT_TRUE(st.update_phase.has_value());
  EXPECT_EQ(*st.update_phase, ama::UpdatePhase::new_started);
  EXPECT_EQ(f.count(LogKind::phase, "old_stopped"), 1u);
  EXPECT_EQ(f.count(LogKind::phase, "reconfigured"), 1u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  EXPECT_EQ(f.outside(), 0);
  EXPECT_EQ(st.controller_id, m.update.update_controller.id().value);
}

INSTANTIATE_TEST_SUITE_P(TwentyMoments, Example3HotSwap, ::testing::ValuesIn(moments()));

/// States of `c` where the enactor waits for the environment (no controllable action enabled): the
/// states a hot-swap between two ticks can find it in (elsewhere it issues an action at once).
std::set<StateId> waiting_states(const Controller& c) {
  std::set<StateId> out;
  for (StateId s = 0; s < c.lts().num_states(); ++s) {
    bool issues = false;
    for (const auto& e : c.lts().out(s)) issues = issues || c.controllable(e.label);
    if (!issues) out.insert(s);
  }
  return out;
}

TEST(Example3Flight, HotSwapsFromEveryWaitingStateOfTheOldController) {
  const Mission& m = mission();
  const auto waiting = waiting_states(m.old_controller);
  ASSERT_GE(waiting.size(), 2u);
  std::set<StateId> swapped_from;
  for (int k = 0; k < 80 && swapped_from != waiting; ++k) {
    Flight f("every" + std::to_string(k));
    ASSERT_TRUE(f.start(m.old_controller));
    f.run_for(0.35 * k);
    const auto r = f.core().update(m.update);
    ASSERT_TRUE(r.accepted) << r.reason;
    swapped_from.insert(r.swap_old_state);
    ASSERT_TRUE(f.run_until([&] { return f.new_arrivals(3) >= 1 && f.new_arrivals(5) >= 1; }, 240.0)) << k;
    EXPECT_EQ(f.violations(), 0) << "swap at " << 0.35 * k << " s: " << f.first_violation();
  }
  EXPECT_EQ(swapped_from, waiting);
}

TEST(Example3Flight, ReconfigurationBindsTheCameraAtReconfigure) {
  const Mission& m = mission();
  Flight f("reconf");
  ASSERT_TRUE(f.start(m.old_controller));
  EXPECT_EQ(f.core().status().bound_modules, std::vector<std::string>{"motion"});
  f.run_for(5.0);
  ASSERT_TRUE(f.core().update(m.update).accepted);
  EXPECT_EQ(f.core().status().bound_modules, std::vector<std::string>{"motion"});
  ASSERT_TRUE(f.run_until([&] { return f.new_started(); }, 120.0));
  EXPECT_EQ(f.core().status().bound_modules, (std::vector<std::string>{"camera", "motion"}));
  // The camera was bound at the reconfigure step, and only then.
  const auto& log = f.core().runtime().log();
  std::size_t reconf = log.size(), swap = log.size();
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (log[i].kind == LogKind::hot_swap) swap = i;
    if (log[i].kind == LogKind::reconfigured) reconf = i;
  }
  ASSERT_LT(swap, reconf);
  EXPECT_NE(log[reconf].detail.find("bound [camera]"), std::string::npos) << log[reconf].detail;
  EXPECT_NE(f.core().runtime().loader().bound_module("camera"), nullptr);
}

TEST(Example3Flight, StaleUpdateRejectedWhileFlyingOn) {
  const Mission& m = mission();
  Flight f("stale");
  ASSERT_TRUE(f.start(m.old_controller));
  f.run_for(8.0);
  ControllerUpdate wrong_hash = m.update;
  wrong_hash.old_controller_hash = "sha256:" + std::string(64, '0');
  ControllerUpdate wrong_id = m.update;
  wrong_id.old_controller_id.value = "SomeOtherPatrol@000000000000";
  const auto before = f.count(LogKind::action);
  const auto r1 = f.core().update(wrong_hash);
  const auto r2 = f.core().update(wrong_id);
  EXPECT_FALSE(r1.accepted);
  EXPECT_NE(r1.reason.find("wrong_controller_hash"), std::string::npos) << r1.reason;
  EXPECT_FALSE(r2.accepted);
  EXPECT_NE(r2.reason.find("wrong_controller_id"), std::string::npos) << r2.reason;
  f.run_for(30.0);
  EXPECT_GT(f.count(LogKind::action), before + 3);
  const auto st = f.core().status();
  EXPECT_EQ(st.mode, VehicleMode::running);
  EXPECT_EQ(st.controller_id, m.old_controller.id().value);
  EXPECT_FALSE(st.update_phase.has_value());
  EXPECT_EQ(f.count(LogKind::update_rejected), 2u);
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  // The right update is still accepted afterwards.
  EXPECT_TRUE(f.core().update(m.update).accepted);
}

/// A patrol 0 <-> 4 over cell 2 whose alphabet has battery_low, enabled nowhere.
Controller patrol_with_battery_event() {
  Alphabet a;
  std::vector<bool> ctrl;
  for (const char* n : {"go[0]", "arrived[0]", "go[2]", "arrived[2]", "go[4]", "arrived[4]", "battery_low"}) {
    a.intern(n);
    ctrl.push_back(std::string(n).rfind("go[", 0) == 0);
  }
  // 0 -go2-> 1 -arr2-> 2 -go4-> 3 -arr4-> 4 -go2-> 5 -arr2-> 6 -go0-> 7 -arr0-> 0
  LtsBuilder b(8);
  const LabelId go0 = 0, ar0 = 1, go2 = 2, ar2 = 3, go4 = 4, ar4 = 5;
  b.add_transition(0, go2, 1);
  b.add_transition(1, ar2, 2);
  b.add_transition(2, go4, 3);
  b.add_transition(3, ar4, 4);
  b.add_transition(4, go2, 5);
  b.add_transition(5, ar2, 6);
  b.add_transition(6, go0, 7);
  b.add_transition(7, ar0, 0);
  std::vector<ActionBinding> bindings;
  for (const auto& n : a.names()) bindings.push_back({n, n == "battery_low" ? "battery" : "motion"});
  return Controller::make("BatteryPatrol", std::move(a), std::move(ctrl), std::move(b).build(), std::move(bindings))
      .value();
}

TEST(Example3Flight, UnexpectedEventFallsBackAndLandsSafely) {
  const Mission& m = mission();
  Flight f("fallback");
  station::ModuleSpec battery{"battery", "battery_monitor", nlohmann::json{{"threshold_pct", 99.5}}, {}};
  ASSERT_TRUE(f.core().store_module(station::module_content(battery)).accepted);
  ASSERT_TRUE(f.start(patrol_with_battery_event()));
  ASSERT_TRUE(f.run_until([&] { return f.core().status().mode == VehicleMode::fallback; }, 300.0));
  EXPECT_EQ(f.count(LogKind::unexpected_event, "battery_low"), 1u);
  EXPECT_NE(f.core().status().last_error.find("unexpected_event"), std::string::npos) << f.core().status().last_error;
  ASSERT_TRUE(f.run_until([&] { return f.core().status().mode == VehicleMode::done; }, 240.0));
  const auto s = f.state();
  EXPECT_TRUE(s.landed);
  EXPECT_FALSE(s.armed);
  EXPECT_LT(std::hypot(s.position[0] - s.home[0], s.position[1] - s.home[1]), 2.0);
  // An update is refused while the fallback flies.
  EXPECT_FALSE(f.core().update(m.update).accepted);
}

TEST(Example3Flight, StoredModulesSurviveARestartOfTheCore) {
  const Mission& m = mission();
  const auto dir = fs::temp_directory_path() / ("ama_ex3_restart_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::Simulation simulation(sim::WorldSpec{}, sim::SimulationOptions{240.0, 1, false});
  const auto v = simulation.add_vehicle(sim::VehicleSpec{}, sim::load_airframe("large_quad").value());
  sim::SimVehicleLink link(simulation, v);
  {
    OnboardCore core(link, dir);
    for (const auto& mod : m.modules.modules) ASSERT_TRUE(core.store_module(station::module_content(mod)).accepted);
    EXPECT_TRUE(core.deploy(m.old_controller).accepted);
  }
  OnboardCore again(link, dir);
  EXPECT_TRUE(again.load_errors().empty());
  ASSERT_TRUE(again.stored_controller().has_value());
  EXPECT_EQ(again.stored_controller()->hash(), m.old_controller.hash());
  EXPECT_TRUE(again.runtime().loader().is_stored("motion"));
  EXPECT_TRUE(again.runtime().loader().is_stored("camera"));
  // Refused without its module: a controller naming one that is not stored.
  OnboardCore empty(link, dir / "other");
  const auto r = empty.deploy(m.old_controller);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("'motion'"), std::string::npos) << r.reason;
  fs::remove_all(dir);
}

/// Flies the old patrol, hot-swaps UpdBottom after `swap_after` seconds, flies on a little, then
/// restarts the onboard on a fresh vehicle on the ground.
void fly_update_then_restart(Flight& f, double swap_after) {
  const Mission& m = mission();
  ASSERT_TRUE(f.start(m.old_controller));
  f.run_for(swap_after);
  const auto r = f.core().update(m.update);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.detail.find("not stored"), std::string::npos) << r.detail;
  EXPECT_TRUE(fs::exists(f.dir() / "update.bin"));
  f.run_for(5.0);
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  f.restart();
}

TEST(Example3Flight, RestartAfterAnInFlightUpdateResumesTheUpdatedMissionAtStart) {
  const Mission& m = mission();
  Flight f("resume");
  fly_update_then_restart(f, 7.0);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(f.core().load_errors().empty()) << f.core().load_errors().front();
  ASSERT_TRUE(f.core().stored_controller().has_value());
  EXPECT_EQ(f.core().stored_controller()->hash(), m.old_controller.hash());
  ASSERT_TRUE(f.core().stored_update().has_value());
  EXPECT_EQ(f.core().stored_update()->update_id, m.update.update_id);
  EXPECT_EQ(*f.core().stored_update(), m.update);
  EXPECT_EQ(f.core().status().mode, VehicleMode::idle);
  EXPECT_TRUE(f.state().landed);

  const auto r = f.core().command(ama::OperatorCommand::start);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_NE(r.detail.find("resuming update " + m.update.update_id), std::string::npos) << r.detail;
  // Launched, started, and the update hot-swapped from the old controller's initial state at once.
  ASSERT_TRUE(f.run_until([&] { return f.core().status().update_id == m.update.update_id; }, 60.0));
  EXPECT_EQ(f.count(LogKind::deployed), 1u);
  EXPECT_EQ(f.count(LogKind::hot_swap), 1u);
  const auto& log = f.core().runtime().log();
  std::size_t swap = 0;
  for (std::size_t i = 0; i < log.size(); ++i)
    if (log[i].kind == LogKind::hot_swap) swap = i;
  EXPECT_EQ(log[swap].state_before, m.old_controller.lts().initial());
  for (std::size_t i = 0; i < swap; ++i)  // the old controller issued nothing before the swap
    EXPECT_NE(log[i].kind, LogKind::action) << onboard::format_log_entry(log[i]);
  EXPECT_TRUE(f.core().status().last_error.empty()) << f.core().status().last_error;

  ASSERT_TRUE(f.run_until([&] { return f.new_arrivals(3) >= 2 && f.new_arrivals(5) >= 2; }, 300.0))
      << "new patrol: " << f.new_arrivals(3) << " arrivals at 3, " << f.new_arrivals(5) << " at 5";
  EXPECT_EQ(f.count(LogKind::phase, "old_stopped"), 1u);
  EXPECT_EQ(f.count(LogKind::phase, "reconfigured"), 1u);
  EXPECT_EQ(f.count(LogKind::phase, "new_started"), 1u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  EXPECT_EQ(f.outside(), 0);
  const auto st = f.core().status();
  EXPECT_EQ(st.mode, VehicleMode::running);
  EXPECT_EQ(st.controller_id, m.update.update_controller.id().value);
  ASSERT_TRUE(st.update_phase.has_value());
  EXPECT_EQ(*st.update_phase, ama::UpdatePhase::new_started);
  EXPECT_EQ(st.bound_modules, (std::vector<std::string>{"camera", "motion"}));
}

TEST(Example3Flight, DeployAfterAnUpdateRemovesTheStoredUpdate) {
  const Mission& m = mission();
  Flight f("redeploy");
  ASSERT_TRUE(f.start(m.old_controller));
  f.run_for(6.0);
  ASSERT_TRUE(f.core().update(m.update).accepted);
  ASSERT_TRUE(f.core().stored_update().has_value());
  // A deploy in flight is refused: the vehicle is not where the controller's initial state says.
  const auto refused = f.core().deploy(m.old_controller);
  EXPECT_FALSE(refused.accepted);
  EXPECT_NE(refused.reason.find("is flying " + m.update.update_controller.id().value), std::string::npos)
      << refused.reason;
  EXPECT_NE(refused.reason.find("use update, or deploy --replace"), std::string::npos) << refused.reason;
  EXPECT_TRUE(f.core().stored_update().has_value());
  EXPECT_EQ(f.core().status().controller_id, m.update.update_controller.id().value);
  // With replace (the old controller again) the vehicle goes home under the fallback, lands, and
  // only then starts the controller from its initial state.
  const auto r = f.core().deploy(m.old_controller, true);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_NE(r.detail.find("handing over to the fallback"), std::string::npos) << r.detail;
  EXPECT_EQ(f.core().status().mode, VehicleMode::fallback);
  EXPECT_FALSE(f.core().stored_update().has_value());
  EXPECT_FALSE(fs::exists(f.dir() / "update.bin"));
  const auto again = f.core().deploy(m.old_controller);
  EXPECT_FALSE(again.accepted);
  EXPECT_NE(again.reason.find("handing over to"), std::string::npos) << again.reason;
  ASSERT_TRUE(f.run_until(
      [&] {
        return f.core().status().mode == VehicleMode::running &&
               f.core().status().controller_id == m.old_controller.id().value;
      },
      200.0));
  // The new start came after the fallback had landed the vehicle at its launch point.
  const auto& log = f.core().runtime().log();
  std::size_t fallback = log.size(), finished = log.size(), deployed = log.size();
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (log[i].kind == LogKind::fallback && fallback == log.size()) fallback = i;
    if (log[i].kind == LogKind::finished && i > fallback && finished == log.size()) finished = i;
    if (log[i].kind == LogKind::deployed && i > finished) deployed = i;
  }
  ASSERT_LT(fallback, finished);
  ASSERT_LT(finished, deployed);
  EXPECT_NE(log[fallback].detail.find("replaced by " + m.old_controller.id().value), std::string::npos);
  EXPECT_LT(std::hypot(log[finished].position[0], log[finished].position[1]), 2.0);
  f.run_for(20.0);
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  f.restart();
  EXPECT_TRUE(f.core().load_errors().empty()) << f.core().load_errors().front();
  ASSERT_TRUE(f.core().stored_controller().has_value());
  EXPECT_EQ(f.core().stored_controller()->hash(), m.old_controller.hash());
  EXPECT_FALSE(f.core().stored_update().has_value());
  const auto s = f.core().command(ama::OperatorCommand::start);
  ASSERT_TRUE(s.accepted) << s.reason;
  EXPECT_EQ(s.detail.find("resum"), std::string::npos) << s.detail;
  ASSERT_TRUE(f.run_until([&] { return f.core().status().mode == VehicleMode::running; }, 60.0));
  f.run_for(30.0);
  EXPECT_EQ(f.count(LogKind::hot_swap), 0u);
  EXPECT_EQ(f.core().status().controller_id, m.old_controller.id().value);
  EXPECT_FALSE(f.core().status().update_phase.has_value());
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
}

// A launch point outside the controller's start cell (grid_motion start_cell) is refused, with
// where the vehicle is and where the controller starts; in the start cell it launches.
TEST(Example3Flight, LaunchPointOutsideTheStartCellIsRefused) {
  const Mission& m = mission();
  Flight f("launchpoint");
  station::ModulesFile modules = m.modules;
  for (auto& mod : modules.modules)
    if (mod.kind == "grid_motion") mod.parameters["start_cell"] = 3;
  f.store_modules(modules);
  const auto r = f.core().deploy(m.old_controller);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("launch point (0.0, 0.0) is in cell 0; " + m.old_controller.id().value +
                          " starts in cell 3 (module 'motion')"),
            std::string::npos)
      << r.reason;
  EXPECT_EQ(f.core().status().mode, VehicleMode::idle);
  EXPECT_FALSE(f.core().stored_controller().has_value());
  for (auto& mod : modules.modules)
    if (mod.kind == "grid_motion") mod.parameters["start_cell"] = 0;
  f.store_modules(modules);
  EXPECT_TRUE(f.start(m.old_controller));
}

/// After a restart with a bad update.bin: reported, ignored, and the old patrol still starts.
void expect_update_ignored_and_old_patrol_starts(Flight& f, const std::string& why) {
  const Mission& m = mission();
  ASSERT_EQ(f.core().load_errors().size(), 1u);
  EXPECT_NE(f.core().load_errors()[0].find("update.bin ignored: " + why), std::string::npos)
      << f.core().load_errors()[0];
  ASSERT_TRUE(f.core().stored_controller().has_value());
  EXPECT_EQ(f.core().stored_controller()->hash(), m.old_controller.hash());
  EXPECT_FALSE(f.core().stored_update().has_value());
  const auto r = f.core().command(ama::OperatorCommand::start);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.detail.find("resum"), std::string::npos) << r.detail;
  ASSERT_TRUE(f.run_until([&] { return f.core().status().mode == VehicleMode::running; }, 60.0));
  f.run_for(40.0);
  std::set<std::string> arrived;
  for (const auto& e : f.core().runtime().log())
    if (e.kind == LogKind::event) arrived.insert(e.label);
  EXPECT_TRUE(arrived.count("arrived[0]") && arrived.count("arrived[4]"));
  EXPECT_EQ(f.count(LogKind::hot_swap), 0u);
  EXPECT_EQ(f.core().status().controller_id, m.old_controller.id().value);
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
}

TEST(Example3Flight, CorruptOrMismatchedStoredUpdateIsReportedAndIgnored) {
  const Mission& m = mission();
  Flight f("badupdate");
  fly_update_then_restart(f, 4.0);
  if (HasFatalFailure()) return;
  ASSERT_TRUE(f.core().stored_update().has_value());
  // Corrupt: a truncated file.
  std::ofstream(f.dir() / "update.bin") << "{ truncated";
  f.restart();
  expect_update_ignored_and_old_patrol_starts(f, "malformed");
  if (HasFatalFailure()) return;
  // Mismatched: a well-formed update of another controller (what a deploy interrupted between
  // storing its controller and removing the previous updates leaves): removed, said, not an error.
  ControllerUpdate other = m.update;
  other.old_controller_hash = "sha256:" + std::string(64, '0');
  ASSERT_TRUE(write_update_binary(f.dir() / "update.bin", other).ok());
  std::ofstream(f.dir() / "controller.json.tmp.4242") << "{ half written";
  f.restart();
  EXPECT_TRUE(f.core().load_errors().empty()) << f.core().load_errors().front();
  ASSERT_EQ(f.core().load_notes().size(), 2u);
  EXPECT_NE(f.core().load_notes()[0].find("removed controller.json.tmp.4242"), std::string::npos)
      << f.core().load_notes()[0];
  EXPECT_NE(f.core().load_notes()[1].find("removed the stored update.bin (update " + m.update.update_id),
            std::string::npos)
      << f.core().load_notes()[1];
  EXPECT_FALSE(fs::exists(f.dir() / "update.bin"));
  EXPECT_FALSE(fs::exists(f.dir() / "controller.json.tmp.4242"));
  EXPECT_FALSE(f.core().stored_update().has_value());
  EXPECT_TRUE(f.start(m.old_controller));
}

/// A hand-made second update on top of UpdBottom, back to the old patrol: direct (the old
/// controller has no beginUpdate), every state of UpdBottom's controller mapped to the initial one.
ControllerUpdate back_to_old_patrol() {
  const Mission& m = mission();
  ControllerUpdate u;
  u.update_id = "BackToOld";
  u.old_controller_id = m.update.update_controller.id();
  u.old_controller_hash = m.update.update_controller.hash();
  u.update_controller = m.old_controller;
  u.state_map =
      StateMap(std::vector<StateId>(m.update.update_controller.lts().num_states(), m.old_controller.lts().initial()));
  return u;
}

TEST(Example3Flight, RestartResumesAChainOfUpdatesInOrder) {
  const Mission& m = mission();
  Flight f("chain");
  ASSERT_TRUE(f.start(m.old_controller));
  f.run_for(0.05);
  ASSERT_TRUE(f.core().update(m.update).accepted);
  // An update of the running update is refused until that one completed.
  const auto early = f.core().update(back_to_old_patrol());
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.reason.find("update_in_transition"), std::string::npos) << early.reason;
  ASSERT_TRUE(f.run_until([&] { return f.core().status().update_phase == ama::UpdatePhase::new_started; }, 120.0));
  f.run_for(0.5);
  const auto r2 = f.core().update(back_to_old_patrol());
  ASSERT_TRUE(r2.accepted) << r2.reason;
  EXPECT_EQ(r2.detail.find("not stored"), std::string::npos) << r2.detail;
  EXPECT_TRUE(fs::exists(f.dir() / "update-2.bin"));
  f.restart();
  EXPECT_TRUE(f.core().load_errors().empty()) << f.core().load_errors().front();
  ASSERT_EQ(f.core().stored_updates().size(), 2u);
  EXPECT_EQ(f.core().stored_updates()[0].update_id, m.update.update_id);
  EXPECT_EQ(f.core().stored_update()->update_id, "BackToOld");
  const auto r = f.core().command(ama::OperatorCommand::start);
  ASSERT_TRUE(r.accepted) << r.reason;
  // The second update of the chain is swapped in once the first completed, as in flight.
  ASSERT_TRUE(f.run_until([&] { return f.count(LogKind::hot_swap) == 2u; }, 120.0));
  EXPECT_EQ(f.count(LogKind::phase, "new_started"), 1u);
  EXPECT_EQ(f.count(LogKind::update_rejected), 0u);
  EXPECT_TRUE(f.core().status().last_error.empty()) << f.core().status().last_error;
  const auto st = f.core().status();
  EXPECT_EQ(st.update_id, "BackToOld");
  EXPECT_EQ(st.controller_id, m.old_controller.id().value);
  // A further update is stored after the chain.
  f.run_for(10.0);
  ControllerUpdate again = m.update;
  again.update_id = "UpdBottomAgain";
  ASSERT_TRUE(f.core().update(again).accepted);
  EXPECT_EQ(f.core().stored_updates().size(), 3u);
  EXPECT_TRUE(fs::exists(f.dir() / "update-3.bin"));
}

}  // namespace
}  // namespace ama::test
