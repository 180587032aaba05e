// Scenario S4 (patrol -> search and rescue) from the mission file alone, at the paper's size:
// deploy/missions/s4_search.json (an 8 x 6 grid of 10 m cells, 48 cells, surveyed at 20 m),
// discretized, both controllers synthesised, flown in lockstep on the in-process simulator with its
// camera and the OpenCV red-object detector (the red object lying in cell 27). The update,
// hot-swapped at several moments: between stopOldSpec and startNewSpec only the height changes
// (down to 4 m), no move before the reconfigure (it binds the low-height motion, the gimbal that
// points the camera down and the detector; the high-height motion leaves); then the image of every
// cell is processed before moving on, and on finding the red object the vehicle lands on it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "mission_flight.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using onboard::LogKind;

const std::string kMission = AMA_SOURCE_DIR "/deploy/missions/s4_search.json";
constexpr std::uint32_t kRedCell = 27;

struct SearchMission {
  discretizer::Mission mission;
  LockstepMission flight;
  onboard::GridGeometry grid;
};

const SearchMission& s4() {
  static const SearchMission s = [] {
    SearchMission out;
    out.mission = mission_file(kMission);
    out.flight = discretized_mission(out.mission, {"Rescue"}, "Patrol");
    out.grid = onboard::grid_geometry_from_json(out.flight.modules.find("motion")->parameters).value();
    return out;
  }();
  return s;
}

sim::WorldSpec red_world() {
  sim::WorldSpec w;
  sim::WorldObject red;
  red.id = "casualty";
  red.kind = sim::ObjectKind::red_object;
  const auto c = s4().grid.centre(kRedCell);
  red.position = Eigen::Vector3d(c[0], c[1], 0.0);
  red.radius = 1.5;
  w.objects.push_back(red);
  return w;
}

sim::VehicleSpec at_start() {
  sim::VehicleSpec spec;
  spec.home = Eigen::Vector3d(0.0, 0.0, 0.0);  // the centre of cell 0, the start cell
  return spec;
}

sim::Airframe with_camera() {
  sim::Airframe af = large_quad();
  af.camera.enabled = true;  // looking forward until the update's gimbal module points it down
  return af;
}

class Search : public LockstepFlight {
 public:
  explicit Search(const std::string& name)
      : LockstepFlight("s4m_" + name, s4().flight, red_world(), at_start(), with_camera(),
                       sim::SimulationOptions{240.0, 23, true}) {}

  [[nodiscard]] const std::vector<std::string>& bound_after() const { return bound_after_; }
  [[nodiscard]] const std::vector<int>& found_in() const { return found_in_; }
  [[nodiscard]] const std::set<std::uint32_t>& visited_high() const { return visited_high_; }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "old_stopped") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::reconfigured) {
        bound_after_ = core().status().bound_modules;
        reconfigured_ = true;
      }
      const auto cell = s4().grid.cell_at(e.position[0], e.position[1]);
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0) {
        processed_here_ = false;
        if (!stopped_old_ && cell) visited_high_.insert(*cell);
      }
      if (e.kind == LogKind::event && (e.label == "red_found" || e.label == "red_not_found")) {
        processed_here_ = true;
        if (e.label == "red_found") found_in_.push_back(cell ? static_cast<int>(*cell) : -1);
        if (e.label == "red_not_found" && cell == std::optional<std::uint32_t>(kRedCell))
          fail("the red object was not seen from above it");
      }
      if (e.kind != LogKind::action) continue;
      const bool go = e.label.rfind("go[", 0) == 0;
      if (stopped_old_ && !started_new_ && e.label.rfind("height[", 0) != 0 && e.label != "startNewSpec")
        fail(e.label + " between stopOldSpec and startNewSpec (only height changes)");
      if (stopped_old_ && !reconfigured_ && go) fail(e.label + " before the reconfigure");
      if (!stopped_old_ && go && e.position[2] < 15.0) fail("survey move below the high height");
      if (started_new_ && go) {
        if (!processed_here_) fail(e.label + " before the image of this cell was processed");
        if (e.position[2] > 6.0) fail(e.label + " not at the low height");
      }
      if (e.label == "process_image" && e.position[2] > 6.0) fail("image processed above the low height");
    }
  }

 private:
  bool stopped_old_ = false, started_new_ = false, reconfigured_ = false, processed_here_ = false;
  std::vector<std::string> bound_after_;
  std::vector<int> found_in_;
  std::set<std::uint32_t> visited_high_;
};

TEST(S4Mission, TheMissionFileIsThePapersSize) {
  const auto& m = s4();
  EXPECT_EQ(m.mission.free_cells(), 48u);
  EXPECT_EQ(m.mission.regions.at("Area").size(), 48u);
  EXPECT_EQ(m.flight.modules.update_bind, (std::vector<std::string>{"motion_low", "camera", "red"}));
  EXPECT_EQ(m.flight.modules.update_unbind, std::vector<std::string>{"motion"});
}

TEST(S4Mission, WithoutTheUpdateTheSurveyStaysHighAndVisitsEveryCell) {
  Search f("plain");
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.visited_high().size() == 48; }, 1200.0))
      << f.describe() << " visited " << f.visited_high().size();
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_EQ(f.count(LogKind::action, "process_image"), 0u);
  EXPECT_EQ(f.count(LogKind::action, "land"), 0u);
}

class S4MissionHotSwap : public ::testing::TestWithParam<double> {};

TEST_P(S4MissionHotSwap, OnlyHeightChangesThenEveryCellLookedAtUntilTheRedObjectAndLandsOnIt) {
  Search f("swap" + std::to_string(static_cast<int>(GetParam() * 10)));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam());
  const auto r = f.core().update(s4().flight.updates.at("Rescue"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.state().landed && !f.state().armed; }, 2400.0)) << f.describe();
  f.run_for(1.0);  // the landing reported
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_EQ(f.bound_after(), (std::vector<std::string>{"camera", "flight", "motion_low", "red"}));
  EXPECT_EQ(f.found_in(), std::vector<int>{static_cast<int>(kRedCell)});
  EXPECT_EQ(f.count(LogKind::event, "landed"), 1u);
  const auto c = s4().grid.centre(kRedCell);
  const auto s = f.state();
  EXPECT_LT(std::hypot(s.position[0] - c[0], s.position[1] - c[1]), 3.0) << "landed away from the red object";
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
  EXPECT_EQ(f.count(LogKind::phase, "reconfigured"), 1u);
}

// Before the takeoff ends, mid-survey, after most of a lap.
INSTANTIATE_TEST_SUITE_P(Moments, S4MissionHotSwap, ::testing::Values(0.5, 30.0, 95.0));

}  // namespace
}  // namespace ama::test
