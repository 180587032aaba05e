// Scenario S4 (patrol -> search and rescue) flown in lockstep on the in-process simulator with its
// camera and the OpenCV red-object detector. Old mission: patrol the six cells of a
// 3 x 2 grid of 10 m cells at 20 m. The update, hot-swapped at many moments: between stopOldSpec
// and startNewSpec only the height changes (down to 4 m); the reconfigure binds the low-height
// motion module, the gimbal (which points the camera down) and the detector (which looks only at
// frames taken pointing down); the high-height motion module leaves; then every cell's image is
// processed before moving on, and on finding the red object (lying in cell 4) the vehicle lands.
#include <gtest/gtest.h>

#include "ama/onboard/builtin_modules.hpp"
#include "lockstep_flight.hpp"

namespace ama::test {
namespace {

using onboard::LogKind;

/// The 3 x 2 instance (red object in cell 4) and the paper's 8 x 6 = 48 cells (red object in 27).
struct Setup {
  std::string model;
  std::string modules;
  std::uint32_t red_cell = 0;
  std::uint32_t cells = 0;
};
const Setup kSmall{AMA_SOURCE_DIR "/tests/system/models/s4_search_and_rescue.lts",
                   AMA_SOURCE_DIR "/tests/system/data/s4_modules.json", 4, 6};
const Setup kPaper{AMA_SOURCE_DIR "/tests/system/models/s4_search_and_rescue_48.lts",
                   AMA_SOURCE_DIR "/tests/system/data/s4_48_modules.json", 27, 48};

struct Mission : LockstepMission {
  Setup setup;
  onboard::GridGeometry grid;
};

Mission make_mission(const Setup& setup) {
  Mission out;
  static_cast<LockstepMission&>(out) = make_lockstep_mission(setup.model, setup.modules, {"Upd"});
  out.setup = setup;
  out.grid = onboard::grid_geometry_from_json(out.modules.find("motion")->parameters).value();
  return out;
}

const Mission& mission(const Setup& setup) {
  static const Mission small = make_mission(kSmall);
  static const Mission paper = make_mission(kPaper);
  return setup.cells == kSmall.cells ? small : paper;
}

/// The world: the red object at the centre of the setup's red cell.
sim::WorldSpec red_world(const Mission& m) {
  sim::WorldSpec w;
  sim::WorldObject red;
  red.id = "casualty";
  red.kind = sim::ObjectKind::red_object;
  const auto c = m.grid.centre(m.setup.red_cell);
  red.position = Eigen::Vector3d(c[0], c[1], 0.0);
  red.radius = 1.5;
  w.objects.push_back(red);
  return w;
}

sim::VehicleSpec in_cell_0() {
  sim::VehicleSpec spec;
  spec.home = Eigen::Vector3d(-2.0, -2.0, 0.0);  // in cell 0, the initial cell
  return spec;
}

sim::Airframe with_camera() {
  sim::Airframe af = large_quad();
  af.camera.enabled = true;  // looking forward until the update's gimbal module points it down
  return af;
}

class Search : public LockstepFlight {
 public:
  Search(const std::string& name, const Setup& setup = kSmall)
      : LockstepFlight("s4_" + name, mission(setup), red_world(mission(setup)), in_cell_0(), with_camera(),
                       sim::SimulationOptions{240.0, 11, true}),
        m_(mission(setup)) {}

  const std::vector<std::string>& bound_after() const { return bound_after_; }
  const std::vector<int>& found_in() const { return found_in_; }
  int new_moves() const { return new_moves_; }

 protected:
  void on_step() override {
    const auto s = state();
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "old_stopped") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::reconfigured) bound_after_ = core().status().bound_modules;
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0) processed_here_ = false;
      if (e.kind == LogKind::event && (e.label == "red_found" || e.label == "red_not_found")) {
        processed_here_ = true;
        const auto cell = m_.grid.cell_at(e.position[0], e.position[1]);
        if (e.label == "red_found") found_in_.push_back(cell ? static_cast<int>(*cell) : -1);
        if (e.label == "red_not_found" && cell == std::optional<std::uint32_t>(m_.setup.red_cell))
          fail("the red object was not seen from above it");
      }
      if (e.kind != LogKind::action) continue;
      const bool go = e.label.rfind("go[", 0) == 0;
      if (stopped_old_ != started_new_ && e.label.rfind("height[", 0) != 0 && e.label != "stopOldSpec" &&
          e.label != "startNewSpec")
        fail(e.label + " between stopOldSpec and startNewSpec");
      if (!stopped_old_ && go && e.position[2] < 15.0) fail("old patrol move below the high height");
      if (started_new_ && go) {
        ++new_moves_;
        if (!processed_here_) fail(e.label + " before the image of this cell was processed");
        if (e.position[2] > 6.0) fail(e.label + " not at the low height");
      }
      if (started_new_ && e.label == "process_image" && e.position[2] > 6.0) {
        fail("image processed above the low height");
      }
    }
    if (!stopped_old_ && s.time > 15.0 && s.position[2] < 14.0 && !s.landed) fail("old patrol below 14 m");
  }

 private:
  const Mission& m_;
  bool stopped_old_ = false;
  bool started_new_ = false;
  bool processed_here_ = false;
  int new_moves_ = 0;
  std::vector<std::string> bound_after_;
  std::vector<int> found_in_;
};

TEST(S4Search, OldPatrolStaysHighAndVisitsEveryCell) {
  Search f("old");
  ASSERT_TRUE(f.start());
  f.run_for(120.0);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  for (int c = 0; c < 6; ++c) EXPECT_GE(f.count(LogKind::event, "arrived[" + std::to_string(c) + "]"), 1u) << c;
  EXPECT_EQ(f.count(LogKind::action, "process_image"), 0u);
  EXPECT_EQ(f.core().status().bound_modules, (std::vector<std::string>{"flight", "motion"}));
}

/// Flies the old patrol for `moment` seconds, hot-swaps the update and checks the search.
void swap_and_search(const Setup& setup, double moment) {
  const Mission& m = mission(setup);
  Search f("swap" + std::to_string(setup.cells) + "_" + std::to_string(static_cast<int>(moment * 100)), setup);
  ASSERT_TRUE(f.start());
  f.run_for(moment);
  const auto r = f.core().update(m.updates.at("Upd"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.state().landed && !f.state().armed; }, 1800.0)) << f.describe();
  f.run_for(1.0);  // the landing reported
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_EQ(f.bound_after(), (std::vector<std::string>{"camera", "flight", "motion_low", "red"}));
  EXPECT_EQ(f.found_in(), std::vector<int>{static_cast<int>(setup.red_cell)});
  EXPECT_EQ(f.count(LogKind::event, "landed"), 1u);
  const auto c = m.grid.centre(setup.red_cell);
  const auto s = f.state();
  EXPECT_LT(std::hypot(s.position[0] - c[0], s.position[1] - c[1]), 3.0) << "landed away from the red object";
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
  EXPECT_EQ(f.count(LogKind::phase, "reconfigured"), 1u);
}

std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.05 + 3.1 * k);
  return v;
}

class S4HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(S4HotSwap, OnlyHeightChangesInTheTransitionThenEveryCellLookedAtAndLandsOnTheRedObject) {
  swap_and_search(kSmall, GetParam());
}

INSTANTIATE_TEST_SUITE_P(TenMoments, S4HotSwap, ::testing::ValuesIn(moments()));

// The paper's size: 48 cells, the red object in cell 27, swaps at three moments.
class S4PaperSize : public ::testing::TestWithParam<double> {};

TEST_P(S4PaperSize, FortyEightCellsSearchedUntilTheRedObjectIsFound) { swap_and_search(kPaper, GetParam()); }

INSTANTIATE_TEST_SUITE_P(ThreeMoments, S4PaperSize, ::testing::Values(0.05, 23.5, 61.0));

}  // namespace
}  // namespace ama::test
