// A cover mission with a battery threshold, from a mission file, flown in lockstep on the
// in-process simulator: below the threshold (battery_low from the battery_monitor module, during a
// leg) no more location is flown to and the vehicle returns to launch and lands; without the
// threshold being reached the whole region is covered.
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
using onboard::LogKind;

/// A 6 x 4 grid of 30 m cells; cover A (its 16 middle cells), home below the threshold.
std::string mission_text(double threshold) {
  return R"({"name": "battery cover", "grid": {"columns": 6, "rows": 4, "cell_size": 30, "altitude": 30, "speed": 8},
    "regions": {"A": {"rows": [0, 3], "columns": [1, 4]}},
    "battery": {"return_below_pct": )" +
         std::to_string(threshold) + R"(},
    "mission": {"controller": "CoverA", "cover": "A"}})";
}

LockstepMission make_mission(double threshold) {
  return discretized_mission(discretizer::mission_from_json(mission_text(threshold)).value(), {}, "CoverA");
}

sim::VehicleSpec at_start() {
  sim::VehicleSpec spec;
  spec.home = Eigen::Vector3d(15.0, 15.0, 0.0);  // the centre of cell 0
  return spec;
}

class BatteryCover : public LockstepFlight {
 public:
  BatteryCover(const std::string& name, const LockstepMission& m)
      : LockstepFlight("battery_" + name, m, sim::WorldSpec{}, at_start(), large_quad(),
                       sim::SimulationOptions{240.0, 29, false}),
        grid_(onboard::grid_geometry_from_json(m.modules.find("motion")->parameters).value()) {}

  [[nodiscard]] const std::set<std::uint32_t>& reached() const { return reached_; }
  [[nodiscard]] bool low() const { return low_; }
  [[nodiscard]] bool landed_home() const { return landed_home_; }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::event && e.label == "battery_low") low_ = true;
      if (e.kind == LogKind::action && e.label == "go.next" && low_) fail("go.next after battery_low");
      if (e.kind == LogKind::event && e.label == "arrived.next")
        if (const auto c = grid_.cell_at(e.position[0], e.position[1])) reached_.insert(*c);
      if (e.kind == LogKind::event && e.label == "landed") {
        const auto s = state();
        landed_home_ = std::hypot(s.position[0] - 15.0, s.position[1] - 15.0) < 5.0;
      }
    }
  }

 private:
  onboard::GridGeometry grid_;
  std::set<std::uint32_t> reached_;
  bool low_ = false, landed_home_ = false;
};

TEST(BatteryCover, BelowTheThresholdTheVehicleReturnsBeforeCoveringAll) {
  const auto m = make_mission(98.0);
  ASSERT_NE(m.modules.find("battery"), nullptr);
  BatteryCover f("low", m);
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.landed_home(); }, 1200.0)) << f.describe();
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_TRUE(f.low());
  EXPECT_GT(f.reached().size(), 0u);
  EXPECT_LT(f.reached().size(), 16u) << "the whole region covered: the threshold came too late to test";
  EXPECT_EQ(f.count(LogKind::action, "return_to_launch"), 1u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
}

TEST(BatteryCover, AboveTheThresholdTheWholeRegionIsCovered) {
  const auto m = make_mission(5.0);
  BatteryCover f("high", m);
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.landed_home(); }, 1200.0)) << f.describe();
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_FALSE(f.low());
  EXPECT_EQ(f.reached().size(), 16u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
}

}  // namespace
}  // namespace ama::test
