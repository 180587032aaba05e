// Scenario S3 (fire lookout -> cover) from the mission file alone, at the paper's size:
// deploy/missions/s3_lookout.json (30 m cells at 70 m, 1,834 cells), discretized, both controllers
// synthesised, flown in lockstep on the in-process simulator. The mission looks out from the posts of
// A and B in turn with a 360-degree spin at each before leaving it; the update, hot-swapped at
// several moments (before the takeoff, flying to a post, spinning at it, leaving it, a lap later),
// covers C with the iterator and returns to launch: nothing moves nor senses between stopOldSpec
// and startNewSpec (Theta_1), the reconfigure (the camera pointed down) only after startNewSpec
// (Theta_2), startNewSpec only after the iterator was reset (Theta_3); every cell of C reached, no
// post nor spin after startNewSpec, home.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <numbers>
#include <set>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "mission_flight.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using onboard::LogKind;

const std::string kMission = AMA_SOURCE_DIR "/deploy/missions/s3_lookout.json";

struct LookoutMission {
  discretizer::Mission mission;
  LockstepMission flight;
  std::set<std::uint32_t> c;
  std::uint32_t post_a = 0, post_b = 0;
  onboard::GridGeometry grid;
};

const LookoutMission& s3() {
  static const LookoutMission l = [] {
    LookoutMission out;
    out.mission = mission_file(kMission);
    out.flight = discretized_mission(out.mission, {"Fire"}, "Lookout");
    out.c = {out.mission.regions.at("C").begin(), out.mission.regions.at("C").end()};
    out.post_a = out.mission.post_of("A");
    out.post_b = out.mission.post_of("B");
    out.grid = onboard::grid_geometry_from_json(out.flight.modules.find("motion")->parameters).value();
    return out;
  }();
  return l;
}

sim::VehicleSpec at_start() {
  sim::VehicleSpec spec;
  spec.home = Eigen::Vector3d(15.0, 15.0, 0.0);  // the centre of cell 0, the start cell
  return spec;
}

class Lookout : public LockstepFlight {
 public:
  explicit Lookout(const std::string& name)
      : LockstepFlight("s3m_" + name, s3().flight, sim::WorldSpec{}, at_start(), large_quad(),
                       sim::SimulationOptions{240.0, 19, false}) {}

  [[nodiscard]] const std::vector<std::string>& phases() const { return phases_; }
  [[nodiscard]] const std::set<std::uint32_t>& covered() const { return covered_; }
  [[nodiscard]] std::size_t post_arrivals() const { return post_arrivals_; }
  [[nodiscard]] std::size_t spins() const { return spins_; }
  [[nodiscard]] bool reset_before_new() const { return reset_before_new_; }
  [[nodiscard]] bool landed_home() const { return landed_home_; }

 protected:
  void on_step() override {
    const std::string go_a = "go[" + std::to_string(s3().post_a) + "]",
                      go_b = "go[" + std::to_string(s3().post_b) + "]";
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::hot_swap) phases_.push_back("hot_swap");
      if (e.kind == LogKind::phase) {
        phases_.push_back(e.label);
        if (e.label == "old_stopped") stopped_old_ = true;
        if (e.label == "new_started") started_new_ = true;
        if (e.label == "reconfigured" && !started_new_) fail("reconfigure before startNewSpec (Theta_2)");
      }
      const bool action = e.kind == LogKind::action;
      if (action && e.label == "reset_iterator" && !started_new_) reset_before_new_ = true;
      if (action && e.label == "has_next" && !started_new_) reset_before_new_ = false;  // reset, then asked again
      if (action && stopped_old_ && !started_new_ &&
          (e.label.rfind("go", 0) == 0 || e.label == "spin" || e.label == "has_next" || e.label == "remove_next" ||
           e.label == "is_next_in_C"))
        fail(e.label + " between stopOldSpec and startNewSpec (Theta_1)");
      if (action && started_new_ && (e.label == go_a || e.label == go_b || e.label == "spin"))
        fail(e.label + " after startNewSpec");
      // The lookout: a spin at each post before leaving it (the first leg starts off any post).
      if (action && (e.label == go_a || e.label == go_b)) {
        if (at_post_ && !spun_) fail(e.label + " before a spin at the post");
        at_post_ = false;
      }
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0) {
        at_post_ = true;
        spun_ = false;
        ++post_arrivals_;
      }
      if (e.kind == LogKind::event && e.label == "spin_done") {
        spun_ = true;
        ++spins_;
      }
      if (e.kind == LogKind::event && e.label == "arrived.next") {
        const auto cell = s3().grid.cell_at(e.position[0], e.position[1]);
        if (!started_new_) fail("a location of C reached before startNewSpec");
        if (!cell || !s3().c.count(*cell)) fail("arrived.next outside C");
        if (cell) covered_.insert(*cell);
      }
      if (action && e.label == "return_to_launch" && covered_ != s3().c) fail("return to launch before C was covered");
      if (e.kind == LogKind::event && e.label == "landed") {
        const auto s = state();
        landed_home_ = std::hypot(s.position[0] - 15.0, s.position[1] - 15.0) < 5.0;
      }
    }
  }

 private:
  std::vector<std::string> phases_;
  std::set<std::uint32_t> covered_;
  std::size_t post_arrivals_ = 0, spins_ = 0;
  bool stopped_old_ = false, started_new_ = false, reset_before_new_ = false, landed_home_ = false;
  bool at_post_ = false, spun_ = false;
};

TEST(S3Mission, TheMissionFileIsThePapersSize) {
  const auto& m = s3();
  EXPECT_EQ(m.mission.free_cells(), 1834u);  // 44 x 42 cells less a 2 x 7 lake
  EXPECT_EQ(m.mission.cell_size, 30.0);
  EXPECT_EQ(m.mission.altitude, 70.0);
  EXPECT_EQ(m.mission.iterator_locations().size(), m.c.size());
  EXPECT_EQ(m.flight.modules.update_bind, std::vector<std::string>{"camera"});  // pointed down at the reconfigure
  EXPECT_TRUE(m.flight.modules.update_unbind.empty());
}

TEST(S3Mission, WithoutTheUpdateItLooksOutFromAAndBSpinningAtEach) {
  Lookout f("plain");
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.post_arrivals() >= 4; }, 900.0)) << f.describe();
  // Flown, not jumped: the posts are 480 m apart (the first 382 m from the start) at 12 m/s.
  EXPECT_GT(f.core().status().time, 32.0 + 3 * 40.0);
  std::printf("four posts reached at %.1f s of vehicle time\n", f.core().status().time);
  f.run_for(10.0);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_GE(f.count(LogKind::event, "arrived[" + std::to_string(s3().post_a) + "]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "arrived[" + std::to_string(s3().post_b) + "]"), 2u);
  EXPECT_GE(f.spins(), 3u);
  EXPECT_EQ(f.count(LogKind::action, "go.next"), 0u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
}

/// The update hot-swapped `delay` seconds after the `arrivals`-th arrival at a post (0: after the
/// start; the flight to the first post takes about 40 s, each spin 8 s).
struct Moment {
  std::size_t arrivals;
  double delay;
};

class S3MissionHotSwap : public ::testing::TestWithParam<Moment> {};

TEST_P(S3MissionHotSwap, ThetasHoldThenCCoveredAndHome) {
  const auto& m = GetParam();
  Lookout f("swap" + std::to_string(m.arrivals) + "_" + std::to_string(static_cast<int>(m.delay * 10)));
  ASSERT_TRUE(f.start());
  ASSERT_TRUE(f.run_until([&] { return f.post_arrivals() >= m.arrivals; }, 900.0)) << f.describe();
  f.run_for(m.delay);
  const auto r = f.core().update(s3().flight.updates.at("Fire"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.landed_home(); }, 3000.0))
      << f.describe() << ::testing::PrintToString(f.phases());
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  const auto& p = f.phases();
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.front(), "hot_swap");
  for (const char* phase : {"old_stopped", "reconfigured", "new_started"})
    EXPECT_EQ(std::count(p.begin(), p.end(), phase), 1) << phase << " in " << ::testing::PrintToString(p);
  EXPECT_EQ(p.back(), "reconfigured");  // Theta_2
  EXPECT_TRUE(f.reset_before_new());    // Theta_3
  EXPECT_EQ(f.covered(), s3().c);
  EXPECT_NEAR(f.state().gimbal_pitch, -std::numbers::pi / 2, 0.02);  // the camera pointed down
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
}

INSTANTIATE_TEST_SUITE_P(Moments, S3MissionHotSwap,
                         ::testing::Values(Moment{0, 0.0}, Moment{0, 20.0}, Moment{1, 0.5}, Moment{1, 4.0},
                                           Moment{1, 12.0}, Moment{2, 4.0}, Moment{3, 25.0}));

}  // namespace
}  // namespace ama::test
