// Scenario S1 (unexpected goal change: patrol -> patrol) from the mission file alone, at the
// paper's size: deploy/missions/s1_patrol.json (13 x 13 cells of 10 m, 163 in the workspace),
// discretized, both controllers synthesised, flown in lockstep on the in-process simulator. The
// old patrol visits A1 and B1 and never enters NoF1 or NoF4; the update, hot-swapped at several
// moments, never enters NoF1 nor NoF2 between stopOldSpec and startNewSpec, then patrols C1 and
// D1 and never enters NoF2 or NoF3. Blocked cells are never entered.
#include <gtest/gtest.h>

#include <set>

#include "ama/onboard/builtin_modules.hpp"
#include "mission_flight.hpp"

namespace ama::test {
namespace {

using onboard::LogKind;

const std::string kMission = AMA_SOURCE_DIR "/deploy/missions/s1_patrol.json";

struct PatrolMission {
  discretizer::Mission mission;
  LockstepMission flight;
  onboard::GridGeometry grid;
  [[nodiscard]] std::set<std::uint32_t> cells(std::initializer_list<const char*> regions) const {
    std::set<std::uint32_t> out;
    for (const char* r : regions) out.insert(mission.regions.at(r).begin(), mission.regions.at(r).end());
    return out;
  }
};

const PatrolMission& s1() {
  static const PatrolMission p = [] {
    PatrolMission out;
    out.mission = mission_file(kMission);
    out.flight = discretized_mission(out.mission, {"Update"}, "Patrol");
    out.grid = onboard::grid_geometry_from_json(out.flight.modules.find("motion")->parameters).value();
    return out;
  }();
  return p;
}

sim::VehicleSpec at_start() {
  sim::VehicleSpec spec;
  const auto c = s1().grid.centre(s1().mission.start);
  spec.home = Eigen::Vector3d(c[0], c[1], 0.0);
  return spec;
}

class Patrol : public LockstepFlight {
 public:
  explicit Patrol(const std::string& name)
      : LockstepFlight("s1m_" + name, s1().flight, sim::WorldSpec{}, at_start(), large_quad(),
                       sim::SimulationOptions{240.0, 37, false}) {}

  /// Cells arrived at before startNewSpec / after it.
  [[nodiscard]] const std::set<std::uint32_t>& old_cells() const { return old_; }
  [[nodiscard]] const std::set<std::uint32_t>& new_cells() const { return new_; }

 protected:
  void on_step() override {
    static const auto old_no_fly = s1().cells({"NoF1", "NoF4"});
    static const auto new_no_fly = s1().cells({"NoF2", "NoF3"});
    static const auto transition_no_fly = s1().cells({"NoF1", "NoF2"});
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "old_stopped") stopped_ = true;
      if (e.kind == LogKind::phase && e.label == "new_started") started_ = true;
      if (e.kind != LogKind::event || e.label.rfind("arrived[", 0) != 0) continue;
      const auto c = static_cast<std::uint32_t>(std::stoul(e.label.substr(8)));
      if (!s1().mission.free[c]) fail("arrived in blocked cell " + std::to_string(c));
      if (!stopped_ && old_no_fly.count(c)) fail("old mission in its no-fly cell " + std::to_string(c));
      if (started_ && new_no_fly.count(c)) fail("new mission in its no-fly cell " + std::to_string(c));
      if (stopped_ && !started_ && transition_no_fly.count(c)) fail("transition in cell " + std::to_string(c));
      (started_ ? new_ : old_).insert(c);
    }
  }

 private:
  bool stopped_ = false, started_ = false;
  std::set<std::uint32_t> old_, new_;
};

TEST(S1Mission, TheMissionFileIsThePapersSize) { EXPECT_EQ(s1().mission.free_cells(), 163u); }

TEST(S1Mission, TheOldPatrolVisitsA1AndB1) {
  Patrol f("old");
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.old_cells().count(14) && f.old_cells().count(154); }, 900.0)) << f.describe();
  EXPECT_TRUE(f.failures().empty()) << f.describe();
}

class S1MissionHotSwap : public ::testing::TestWithParam<double> {};

TEST_P(S1MissionHotSwap, TheTransitionAvoidsNoF1AndNoF2ThenC1AndD1ArePatrolled) {
  Patrol f("swap" + std::to_string(static_cast<int>(GetParam())));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam());
  const auto r = f.core().update(s1().flight.updates.at("Update"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.new_cells().count(24) && f.new_cells().count(144); }, 1500.0)) << f.describe();
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_EQ(f.count(LogKind::phase, "new_started"), 1u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
}

// During the takeoff, on the way to B1, near B1, on the way back.
INSTANTIATE_TEST_SUITE_P(Moments, S1MissionHotSwap, ::testing::Values(1.0, 20.0, 45.0, 70.0));

}  // namespace
}  // namespace ama::test
