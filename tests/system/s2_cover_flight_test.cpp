// Scenario S2 (unexpected battery consumption: cover -> degraded cover) from the mission file alone,
// at the paper's size: deploy/missions/s2_cover.json (60 m cells at 100 m, 1,251 cells), discretized,
// both controllers synthesised, flown in lockstep on the in-process simulator. The mission covers
// region A with the iterator (every location of A reached, then home); the update, hot-swapped at
// several moments, covers B (half of A): a specification is always in force (Theta_empty), the
// reconfigure (sensor B bound, sensor A unbound) never while sensor A answers, after startNewSpec
// only locations of B are flown to, every cell of B is reached in the flight, and the vehicle lands
// at home.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "mission_flight.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using ama::VehicleMode;
using onboard::LogKind;

const std::string kMission = AMA_SOURCE_DIR "/deploy/missions/s2_cover.json";

struct CoverMission {
  discretizer::Mission mission;
  LockstepMission flight;
  std::set<std::uint32_t> a, b;
  onboard::GridGeometry grid;
};

const CoverMission& s2() {
  static const CoverMission c = [] {
    CoverMission out;
    out.mission = mission_file(kMission);
    out.flight = discretized_mission(out.mission, {"Degrade"}, "CoverA");
    out.a = {out.mission.regions.at("A").begin(), out.mission.regions.at("A").end()};
    out.b = {out.mission.regions.at("B").begin(), out.mission.regions.at("B").end()};
    out.grid = onboard::grid_geometry_from_json(out.flight.modules.find("motion")->parameters).value();
    return out;
  }();
  return c;
}

sim::VehicleSpec at_start() {
  sim::VehicleSpec spec;
  spec.home = Eigen::Vector3d(30.0, 30.0, 0.0);  // the centre of cell 0, the start cell
  return spec;
}

class Cover : public LockstepFlight {
 public:
  explicit Cover(const std::string& name)
      : LockstepFlight("s2_" + name, s2().flight, sim::WorldSpec{}, at_start(), large_quad(),
                       sim::SimulationOptions{240.0, 17, false}) {}

  [[nodiscard]] const std::vector<std::string>& phases() const { return phases_; }
  [[nodiscard]] const std::set<std::uint32_t>& reached() const { return reached_; }
  [[nodiscard]] std::size_t arrivals() const { return arrivals_; }
  [[nodiscard]] bool landed_home() const { return landed_home_; }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::hot_swap) phases_.push_back("hot_swap");
      if (e.kind == LogKind::phase) {
        phases_.push_back(e.label);
        if (e.label == "old_stopped" && !started_new_) fail("stopOldSpec before startNewSpec (Theta_empty)");
        if (e.label == "new_started") started_new_ = true;
        if (e.label == "reconfigured" && sensing_a_) fail("reconfigure while sensor A answers");
      }
      if (e.kind == LogKind::action && e.label == "is_next_in_A") sensing_a_ = true;
      if (e.kind == LogKind::event && (e.label == "yes_next_in_A" || e.label == "no_next_in_A")) sensing_a_ = false;
      if (e.kind == LogKind::event && e.label == "arrived.next") {
        const auto cell = s2().grid.cell_at(e.position[0], e.position[1]);
        if (!cell) {
          fail("arrived.next outside the grid");
          continue;
        }
        const auto& region = started_new_ ? s2().b : s2().a;
        if (!region.count(*cell))
          fail("arrived.next in cell " + std::to_string(*cell) + ", outside " + (started_new_ ? "B" : "A"));
        reached_.insert(*cell);
        ++arrivals_;
      }
      if (e.kind == LogKind::action && e.label == "return_to_launch") {
        const auto& goal = phases_.empty() ? s2().a : s2().b;
        for (auto c : goal)
          if (!reached_.count(c)) {
            fail("return to launch before cell " + std::to_string(c) + " was reached");
            break;
          }
      }
      if (e.kind == LogKind::event && e.label == "landed") {
        const auto s = state();
        landed_home_ = std::hypot(s.position[0] - 30.0, s.position[1] - 30.0) < 5.0;
      }
    }
  }

 private:
  std::vector<std::string> phases_;
  std::set<std::uint32_t> reached_;
  std::size_t arrivals_ = 0;
  bool started_new_ = false, sensing_a_ = false, landed_home_ = false;
};

TEST(S2Cover, TheMissionFileIsThePapersSize) {
  const auto& m = s2();
  EXPECT_EQ(m.mission.free_cells(), 1251u);               // the workspace: 36 x 35 cells less a 3 x 3 block
  EXPECT_EQ(m.mission.iterator_locations().size(), 48u);  // the cells covered: A, which holds B
  EXPECT_EQ(m.a.size(), 48u);
  EXPECT_EQ(m.b.size(), 24u);
  for (auto c : m.b) EXPECT_TRUE(m.a.count(c)) << "B is half of A";
  // Sensor B is bound and sensor A unbound at the reconfigure.
  EXPECT_EQ(m.flight.modules.update_bind, std::vector<std::string>{"sensor_B"});
  EXPECT_EQ(m.flight.modules.update_unbind, std::vector<std::string>{"sensor_A"});
}

TEST(S2Cover, WithoutTheUpdateEveryCellOfAIsReachedThenHome) {
  Cover f("plain");
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.landed_home(); }, 3000.0))
      << f.describe() << " reached " << f.reached().size();
  EXPECT_EQ(f.reached(), s2().a);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
}

/// The update hot-swapped `delay` seconds after the `arrivals`-th location of A was reached (the
/// vehicle flies on to the next one at once: a delay puts the swap between two locations).
struct Moment {
  std::size_t arrivals;
  double delay;
};

class S2HotSwap : public ::testing::TestWithParam<Moment> {};

TEST_P(S2HotSwap, AlwaysUnderAMissionSensorIdleAtReconfigureThenBCoveredAndHome) {
  const auto& m = GetParam();
  Cover f("swap" + std::to_string(m.arrivals) + "_" + std::to_string(static_cast<int>(m.delay * 10)));
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.arrivals() >= m.arrivals; }, 2000.0)) << f.describe();
  f.run_for(m.delay);
  ASSERT_FALSE(f.landed_home());
  const auto r = f.core().update(s2().flight.updates.at("Degrade"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.landed_home(); }, 3000.0))
      << f.describe() << ::testing::PrintToString(f.phases()) << ", " << ama::to_string(f.core().status().mode);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  for (auto c : s2().b) EXPECT_TRUE(f.reached().count(c)) << "cell " << c << " of B never reached";
  const auto& p = f.phases();
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.front(), "hot_swap");
  for (const char* phase : {"old_stopped", "reconfigured", "new_started"})
    EXPECT_EQ(std::count(p.begin(), p.end(), phase), 1) << phase << " in " << ::testing::PrintToString(p);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
  // Swapped before the last cell of B, the degraded mission flies to no location of A outside B
  // (the location it was flying to at the swap may be reached twice: the new controller asks again).
  if (m.arrivals < s2().b.size()) {
    EXPECT_GT(f.count(LogKind::action, "is_next_in_B"), 0u);
    EXPECT_EQ(f.reached(), s2().b);
    EXPECT_LE(f.arrivals(), s2().b.size() + 1);
  }
  const auto bound = f.core().status().bound_modules;
  EXPECT_EQ(std::count(bound.begin(), bound.end(), "sensor_A"), 0) << ::testing::PrintToString(bound);
}

INSTANTIATE_TEST_SUITE_P(Moments, S2HotSwap,
                         ::testing::Values(Moment{0, 0.0}, Moment{0, 20.0}, Moment{1, 0.0}, Moment{10, 4.0},
                                           Moment{17, 0.0}, Moment{23, 4.0}, Moment{30, 4.0}, Moment{47, 4.0}));

// Once the vehicle is back on the ground after the mission, an update is refused with the reason
// (the mission is over; the parked controller would never complete it), and nothing changes.
TEST(S2Cover, AnUpdateAfterTheMissionLandedIsRefused) {
  Cover f("parked");
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.landed_home(); }, 3000.0)) << f.describe();
  f.run_for(5.0);
  const auto before = f.core().status();
  const auto r = f.core().update(s2().flight.updates.at("Degrade"));
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("back on the ground after flying " + s2().flight.old_controller.id().value),
            std::string::npos)
      << r.reason;
  f.run_for(5.0);
  EXPECT_EQ(f.core().status().controller_id, before.controller_id);
  EXPECT_EQ(f.count(LogKind::hot_swap), 0u);
  EXPECT_TRUE(f.state().landed);
}

}  // namespace
}  // namespace ama::test
