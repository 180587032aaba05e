// Scenario S3 (fire lookout -> cover) flown in lockstep on the in-process simulator. Old mission:
// look out between A (cell 0) and B (cell 1) of a 3 x 2 grid, a 360-degree spin at each. The
// update, hot-swapped at many moments: no sensing or moving between stopOldSpec and startNewSpec
// (Theta_1), the reconfigure only after startNewSpec (Theta_2; it binds a gimbal module that points
// the camera down), startNewSpec only after the iterator was reset (Theta_3); then region C (cells
// 3, 4, 5) covered with the iterator and a return to launch.
#include <gtest/gtest.h>

#include <numbers>
#include <set>

#include "ama/onboard/builtin_modules.hpp"
#include "lockstep_flight.hpp"

namespace ama::test {
namespace {

using onboard::LogKind;

const std::set<std::uint32_t> kCover{3, 4, 5};

struct Mission : LockstepMission {
  onboard::GridGeometry grid;
};

const Mission& mission() {
  static const Mission m = [] {
    Mission out;
    static_cast<LockstepMission&>(out) =
        make_lockstep_mission(AMA_SOURCE_DIR "/tests/system/models/s3_lookout_to_cover.lts",
                              AMA_SOURCE_DIR "/tests/system/data/s3_modules.json", {"Upd"});
    out.grid = onboard::grid_geometry_from_json(out.modules.find("motion")->parameters).value();
    return out;
  }();
  return m;
}

sim::VehicleSpec in_cell_a() {
  sim::VehicleSpec spec;
  spec.home = Eigen::Vector3d(-2.0, -2.0, 0.0);  // in cell 0 (A), the initial cell
  return spec;
}

class Lookout : public LockstepFlight {
 public:
  explicit Lookout(const std::string& name)
      : LockstepFlight("s3_" + name, mission(), sim::WorldSpec{}, in_cell_a(), large_quad(),
                       sim::SimulationOptions{240.0, 13, false}) {}

  const std::vector<std::string>& phases() const { return phases_; }
  const std::set<std::uint32_t>& covered() const { return covered_; }
  bool reset_before_new() const { return reset_before_new_; }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase) phases_.push_back(e.label);
      if (e.kind == LogKind::phase && e.label == "old_stopped") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::action && e.label == "reset_iterator" && !started_new_) reset_before_new_ = true;
      const auto cell = mission().grid.cell_at(e.position[0], e.position[1]);
      if (e.kind == LogKind::event && e.label == "arrived.next") {
        if (!started_new_) fail("a location of C reached before startNewSpec");
        if (!cell || !kCover.count(*cell)) fail("arrived.next outside C");
        if (cell) covered_.insert(*cell);
      }
      if (e.kind == LogKind::action && e.label == "return_to_launch" && covered_ != kCover)
        fail("return to launch before C was covered");
      if (e.kind == LogKind::action && stopped_old_ != started_new_ &&
          (e.label.rfind("go", 0) == 0 || e.label == "spin" || e.label == "has_next" || e.label == "remove_next"))
        fail(e.label + " between stopOldSpec and startNewSpec");
    }
  }

 private:
  bool stopped_old_ = false;
  bool started_new_ = false;
  bool reset_before_new_ = false;
  std::vector<std::string> phases_;
  std::set<std::uint32_t> covered_;
};

TEST(S3Lookout, OldLookoutSpinsAtAAndB) {
  Lookout f("old");
  ASSERT_TRUE(f.start());
  f.run_for(90.0);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_GE(f.count(LogKind::event, "arrived[0]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "arrived[1]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "spin_done"), 4u);
  EXPECT_EQ(f.count(LogKind::action, "go.next"), 0u);
}

std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.05 + 2.9 * k);
  return v;
}

class S3HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(S3HotSwap, ThetasHoldThenRegionCCoveredAndBackHome) {
  const Mission& m = mission();
  Lookout f("swap" + std::to_string(static_cast<int>(GetParam() * 100)));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam());
  const auto r = f.core().update(m.updates.at("Upd"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.state().landed && !f.state().armed; }, 900.0)) << f.describe();
  f.run_for(1.0);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  // Theta_2 and Theta_3: startNew after the iterator reset, the reconfigure after startNew.
  ASSERT_EQ(f.phases().size(), 3u);
  EXPECT_EQ(f.phases().back(), "reconfigured");
  EXPECT_EQ(std::set<std::string>(f.phases().begin(), f.phases().end()),
            (std::set<std::string>{"old_stopped", "new_started", "reconfigured"}));
  EXPECT_TRUE(f.reset_before_new());
  EXPECT_EQ(f.covered(), kCover);
  EXPECT_NEAR(f.state().gimbal_pitch, -std::numbers::pi / 2, 0.02);  // pointed down at the reconfigure
  const auto s = f.state();
  EXPECT_LT(std::hypot(s.position[0] - s.home[0], s.position[1] - s.home[1]), 2.0);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
}

INSTANTIATE_TEST_SUITE_P(TenMoments, S3HotSwap, ::testing::ValuesIn(moments()));

}  // namespace
}  // namespace ama::test
