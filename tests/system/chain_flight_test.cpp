// Two mission changes in one flight, from one mission file (tests/system/data/chain_mission.json,
// discretized): the patrol of the top corners (bottom row forbidden), then ToBottom (the bottom
// corners, top row forbidden, not the centre in its transition), then ToLeft, an update of the
// running ToBottom (cells 0 and 6, right column forbidden, not the centre in its transition).
// Flown in lockstep with ToBottom hot-swapped at three moments and, for each, ToLeft at two
// moments after ToBottom completed; every no-fly zone in force is checked at every tick.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "lockstep_flight.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using ama::VehicleMode;
using onboard::LogKind;

const std::string kMission = AMA_SOURCE_DIR "/tests/system/data/chain_mission.json";

struct ChainMission {
  discretizer::Mission mission;
  LockstepMission flight;    ///< the mission's controller and ToBottom, bound
  ControllerUpdate to_left;  ///< synthesised against ToBottom's C' as the vehicle flew it, bound
};

/// The mission file discretized, the first controller and both updates synthesised (the second
/// against the first as flown: the controller first deployed and ToBottom), once.
const ChainMission& chain() {
  static const ChainMission c = [] {
    ChainMission out;
    out.mission = discretizer::mission_from_json(read_file(kMission).value()).value();
    const auto dir = fs::temp_directory_path() / ("ama_chain_model_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto model_path = (dir / "model.lts").string(), modules_path = (dir / "modules.json").string();
    if (!write_file_atomic(model_path, discretizer::mission_model(out.mission)) ||
        !write_file_atomic(modules_path, discretizer::mission_modules(out.mission)))
      throw std::runtime_error("cannot write the model");
    out.flight = make_lockstep_mission(model_path, modules_path, {"ToBottom"}, "Patrol");
    auto model = lts::compile_model_file(model_path);
    if (!model.ok()) throw std::runtime_error("the chain model does not compile");
    dcu::ModelUpdateOptions options;
    options.first = &out.flight.old_controller;
    options.flown = {out.flight.updates.at("ToBottom")};
    options.deployed = &options.flown.back().update_controller;
    auto upd = dcu::synthesise_update_in_model(model, "ToLeft", options);
    if (!upd) throw std::runtime_error(upd.reason());
    const auto& o = upd.value().outcome;
    if (!o.update || !o.verification || !o.verification->ok()) throw std::runtime_error("ToLeft: " + o.reason());
    out.to_left = *o.update;
    out.to_left.update_controller = station::with_update_bindings(out.to_left.update_controller, out.flight.modules);
    fs::remove_all(dir);
    return out;
  }();
  return c;
}

/// The cells of the named regions.
std::set<std::uint32_t> cells(const discretizer::Mission& m, const std::vector<std::string>& regions) {
  std::set<std::uint32_t> out;
  for (const auto& r : regions) out.insert(m.regions.at(r).begin(), m.regions.at(r).end());
  return out;
}

/// What is in force, from the vehicle's log: 0 the mission, then for update n (1, 2): its hot
/// swap keeps the mission before it until stopOldSpec, its transition, then its new mission.
class ChainFlight : public LockstepFlight {
 public:
  explicit ChainFlight(const std::string& name)
      : LockstepFlight(name, chain().flight, sim::WorldSpec{}, sim::VehicleSpec{}, large_quad(),
                       sim::SimulationOptions{240.0, 11, false}) {
    const auto& m = chain().mission;
    grid_.origin_x = m.origin_x;
    grid_.origin_y = m.origin_y;
    grid_.cell_size = m.cell_size;
    grid_.columns = m.columns;
    grid_.rows = m.rows;
    no_fly_ = {cells(m, m.mission.no_fly)};
    for (const auto& u : m.updates) {
      no_fly_.push_back(cells(m, u.transition_no_fly));
      no_fly_.push_back(cells(m, u.goals.no_fly));
    }
  }
  /// Index into no_fly_ of the mission in force once update n completed (2n; 0 before any update).
  [[nodiscard]] std::size_t in_force() const { return in_force_; }
  [[nodiscard]] std::size_t swaps() const { return swaps_; }
  [[nodiscard]] int arrivals_in_force(std::uint32_t cell) const {
    const auto it = arrivals_.find(cell);
    return it == arrivals_.end() ? 0 : it->second;
  }
  [[nodiscard]] int violations() const { return violations_; }
  [[nodiscard]] int outside() const { return outside_; }
  [[nodiscard]] const std::string& first_violation() const { return first_violation_; }
  /// The phases logged, in order ("hot_swap", "old_stopped", "reconfigured", "new_started").
  [[nodiscard]] const std::vector<std::string>& phases() const { return phases_; }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::hot_swap) {
        ++swaps_;
        stopped_ = started_ = false;
        phases_.push_back("hot_swap");
        arrivals_.clear();
      } else if (e.kind == LogKind::phase) {
        phases_.push_back(e.label);
        stopped_ = stopped_ || e.label == "old_stopped";
        if (e.label == "new_started") {
          started_ = true;
          arrivals_.clear();
        }
        if (stopped_ && started_) in_force_ = 2 * swaps_;
      } else if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0) {
        ++arrivals_[static_cast<std::uint32_t>(std::stoul(e.label.substr(8)))];
      }
    }
    const auto s = state();
    const auto cell = grid_.cell_at(s.position[0], s.position[1]);
    if (!cell) {
      ++outside_;
      return;
    }
    // In force during update n: the mission before it until stopOldSpec, its Theta between
    // stopOldSpec and startNewSpec, its new mission from startNewSpec (both when it starts first).
    std::vector<std::size_t> zones{in_force_};
    if (swaps_ > 0 && in_force_ != 2 * swaps_) {
      zones = {};
      if (!stopped_) zones.push_back(2 * swaps_ - 2);
      if (stopped_ && !started_) zones.push_back(2 * swaps_ - 1);
      if (started_) zones.push_back(2 * swaps_);
    }
    bool violated = false;
    for (auto z : zones) violated = violated || no_fly_[z].count(*cell) > 0;
    if (violated) {
      if (++violations_ == 1)
        first_violation_ = "cell " + std::to_string(*cell) + " at t=" + std::to_string(s.time) +
                           " (in force: " + std::to_string(in_force_) + ")";
    }
  }

 private:
  onboard::GridGeometry grid_;
  std::vector<std::set<std::uint32_t>> no_fly_;
  std::size_t in_force_ = 0, swaps_ = 0;
  bool stopped_ = false, started_ = false;  ///< of the latest update
  std::map<std::uint32_t, int> arrivals_;
  std::vector<std::string> phases_;
  int violations_ = 0, outside_ = 0;
  std::string first_violation_;
};

struct Moments {
  double first;   ///< [s] after the mission started: ToBottom's hot swap
  double second;  ///< [s] after ToBottom completed: ToLeft's hot swap
};

class ChainedHotSwaps : public ::testing::TestWithParam<Moments> {};

TEST_P(ChainedHotSwaps, EveryNoFlyZoneInForceKeptAndTheFinalGoalsVisited) {
  const auto& c = chain();
  const auto& to_bottom = c.flight.updates.at("ToBottom");
  ChainFlight f("chain" + std::to_string(static_cast<int>(GetParam().first * 100)) + "_" +
                std::to_string(static_cast<int>(GetParam().second * 100)));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam().first);
  const auto r1 = f.core().update(to_bottom);
  ASSERT_TRUE(r1.accepted) << r1.reason;
  // ToLeft is refused while ToBottom is in its transition, and nothing changes.
  const auto early = f.core().update(c.to_left);
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.reason.find("update_in_transition"), std::string::npos) << early.reason;
  EXPECT_EQ(f.core().status().controller_id, to_bottom.update_controller.id().value);
  ASSERT_TRUE(f.run_until([&] { return f.in_force() == 2 && f.count(LogKind::phase, "reconfigured") == 1; }, 120.0))
      << "ToBottom never completed: " << ::testing::PrintToString(f.phases()) << ", "
      << ama::to_string(f.core().status().mode) << ", " << f.core().status().last_error;
  f.run_for(GetParam().second);
  const auto r2 = f.core().update(c.to_left);
  ASSERT_TRUE(r2.accepted) << r2.reason;
  // ToLeft's state map is over the states of ToBottom's C', the controller the vehicle ran.
  EXPECT_EQ(c.to_left.state_map.size(), to_bottom.update_controller.lts().num_states());
  EXPECT_EQ(c.to_left.old_controller_hash, to_bottom.update_controller.hash());
  ASSERT_TRUE(f.run_until(
      [&] { return f.in_force() == 4 && f.arrivals_in_force(0) >= 2 && f.arrivals_in_force(6) >= 2; }, 300.0))
      << "final mission: " << f.arrivals_in_force(0) << " arrivals at 0, " << f.arrivals_in_force(6) << " at 6; "
      << ::testing::PrintToString(f.phases()) << ", " << ama::to_string(f.core().status().mode) << ", "
      << f.core().status().last_error;
  EXPECT_EQ(f.violations(), 0) << f.first_violation();
  EXPECT_EQ(f.outside(), 0);
  // Both hot swaps and each update's phases, in order, in the vehicle's log.
  const auto& p = f.phases();
  ASSERT_EQ(std::count(p.begin(), p.end(), "hot_swap"), 2) << ::testing::PrintToString(p);
  const auto second = std::find(std::next(std::find(p.begin(), p.end(), "hot_swap")), p.end(), "hot_swap");
  for (const auto& [from, to] : {std::pair{p.begin(), second}, std::pair{second, p.end()}})
    for (const char* phase : {"old_stopped", "reconfigured", "new_started"})
      EXPECT_EQ(std::count(from, to, phase), 1) << phase << " in " << ::testing::PrintToString(p);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::update_rejected), 1u);
  const auto st = f.core().status();
  EXPECT_EQ(st.mode, VehicleMode::running);
  EXPECT_EQ(st.controller_id, c.to_left.update_controller.id().value);
  EXPECT_EQ(st.update_id, c.to_left.update_id);
}

INSTANTIATE_TEST_SUITE_P(ThreeByTwoMoments, ChainedHotSwaps,
                         ::testing::Values(Moments{0.5, 0.05}, Moments{0.5, 9.0}, Moments{7.0, 0.05}, Moments{7.0, 9.0},
                                           Moments{15.0, 0.05}, Moments{15.0, 9.0}));

}  // namespace
}  // namespace ama::test
