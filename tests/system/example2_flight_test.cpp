// The paper's Example 2 (reconfiguring delivery) flown in lockstep on the in-process simulator.
// Old mission: patrol cells 0 and 2 of a 3 x 2 grid of 10 m cells (0 1 2 / 3 4 5), flown by the
// module `motion`. New mission: p4 packages from D (cell 9) to cell 6, again and again, in a
// re-discretised workspace: cells 5 (shared), 6 7 8 9 towards D, and old cell 2 split into 10 and
// 11, flown by `motion_new` with the p4 gripper `gripper4`. Both join at the reconfigure, which may
// only happen in a shared cell (2 or 5); the old `motion` leaves then. The checks read the
// simulator: where the vehicle is, where each p4 box lies.
#include <gtest/gtest.h>

#include <set>

#include "ama/onboard/builtin_modules.hpp"
#include "lockstep_flight.hpp"

namespace ama::test {
namespace {

using ama::VehicleMode;
using onboard::LogKind;

struct Mission : LockstepMission {
  onboard::GridGeometry old_grid;
  onboard::GridGeometry new_grid;
};

onboard::GridGeometry geometry_of(const station::ModulesFile& f, const std::string& id) {
  const auto* m = f.find(id);
  if (!m) throw std::runtime_error("no module " + id);
  auto g = onboard::grid_geometry_from_json(m->parameters);
  if (!g) throw std::runtime_error(g.reason());
  return g.value();
}

const Mission& mission() {
  static const Mission m = [] {
    Mission out;
    static_cast<LockstepMission&>(out) =
        make_lockstep_mission(AMA_SOURCE_DIR "/tests/dcu/models/example2_reconfiguring_delivery.lts",
                              AMA_SOURCE_DIR "/tests/system/data/example2_modules.json", {"Upd"});
    out.old_grid = geometry_of(out.modules, "motion");
    out.new_grid = geometry_of(out.modules, "motion_new");
    return out;
  }();
  return m;
}

sim::WorldSpec world() {
  auto w = sim::load_world(AMA_SOURCE_DIR "/sim/worlds/reconfiguring_delivery.json");
  if (!w) throw std::runtime_error(w.reason());
  return w.value();
}

class Flight : public LockstepFlight {
 public:
  explicit Flight(const std::string& name)
      : LockstepFlight("ex2_" + name, mission(), world(), world().vehicles.at(0), large_quad(),
                       sim::SimulationOptions{240.0, 9, false}) {}

  /// p4 boxes lying on the ground in cell `cell` of the new workspace.
  int boxes_in(std::uint32_t cell) const {
    int n = 0;
    for (const auto& o : simulation().objects())
      n += o.type == "p4" && o.position.z() == 0.0 &&
           mission().new_grid.cell_at(o.position.x(), o.position.y()) == std::optional<std::uint32_t>(cell);
    return n;
  }
  bool reconfigured() const { return reconfigured_; }
  std::optional<std::uint32_t> reconfigured_in() const { return reconfigured_in_; }
  const std::vector<std::string>& bound_after() const { return bound_after_; }
  const std::set<int>& arrived_after() const { return arrived_after_; }
  int releases() const { return releases_; }

 protected:
  void on_step() override {
    const auto& m = mission();
    const auto s = state();
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::reconfigured) {
        reconfigured_ = true;
        reconfigured_in_ = m.old_grid.cell_at(e.position[0], e.position[1]);
        bound_after_ = core().status().bound_modules;
      }
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0 && reconfigured_)
        arrived_after_.insert(std::stoi(e.label.substr(8)));
      if (e.kind != LogKind::completed) continue;
      const auto cell = m.new_grid.cell_at(e.position[0], e.position[1]);
      if (e.label == "grabbed[4]" && cell != std::optional<std::uint32_t>(9)) fail("grab[4] away from D");
      if (e.label == "released[4]") {
        if (cell != std::optional<std::uint32_t>(6)) fail("release[4] away from cell 6");
        ++releases_;
      }
    }
    const auto old_cell = m.old_grid.cell_at(s.position[0], s.position[1]);
    if (!reconfigured_ && !old_cell)
      fail("outside the old workspace before the reconfigure at t=" + std::to_string(s.time));
    if (reconfigured_ && old_cell && *old_cell != 2 && *old_cell != 5)
      fail("in old-only cell " + std::to_string(*old_cell) + " after the reconfigure at t=" + std::to_string(s.time));
  }

 private:
  bool started_new_ = false;
  bool reconfigured_ = false;
  std::optional<std::uint32_t> reconfigured_in_;
  std::vector<std::string> bound_after_;
  std::set<int> arrived_after_;
  int releases_ = 0;
};

TEST(Example2Flight, OldPatrolFliesTheOldWorkspaceWithoutTheNewModules) {
  Flight f("old");
  ASSERT_TRUE(f.start());
  f.run_for(60.0);
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  EXPECT_GE(f.count(LogKind::event, "arrived[0]"), 2u);
  EXPECT_GE(f.count(LogKind::event, "arrived[2]"), 2u);
  EXPECT_EQ(f.core().status().bound_modules, std::vector<std::string>{"motion"});
}

std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.05 + 2.3 * k);
  return v;
}

class Example2HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(Example2HotSwap, ReconfiguresInASharedCellThenDeliversP4WithTheNewModules) {
  const Mission& m = mission();
  Flight f("swap" + std::to_string(static_cast<int>(GetParam() * 100)));
  ASSERT_TRUE(f.start());
  f.run_for(GetParam());
  const auto r = f.core().update(m.updates.at("Upd"));
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_TRUE(f.run_until([&] { return f.releases() >= 3; }, 900.0))
      << f.releases() << " p4 deliveries; " << f.describe();
  EXPECT_TRUE(f.failures().empty()) << f.describe();
  ASSERT_TRUE(f.reconfigured());
  ASSERT_TRUE(f.reconfigured_in().has_value());
  EXPECT_TRUE(*f.reconfigured_in() == 2 || *f.reconfigured_in() == 5)
      << "reconfigured in cell " << *f.reconfigured_in();
  EXPECT_EQ(f.bound_after(), (std::vector<std::string>{"gripper4", "motion_new"}));
  // D is reached through the new cells; every box dropped lies in cell 6.
  for (int c : {6, 7, 8, 9}) EXPECT_TRUE(f.arrived_after().count(c)) << "cell " << c;
  for (int c : {0, 1, 3, 4}) EXPECT_FALSE(f.arrived_after().count(c)) << "old-only cell " << c;
  EXPECT_EQ(f.boxes_in(6), f.releases());
  EXPECT_EQ(f.count(LogKind::reconfigured), 1u);
  EXPECT_EQ(f.count(LogKind::fallback), 0u);
  EXPECT_EQ(f.count(LogKind::module_fault), 0u);
  const auto st = f.core().status();
  EXPECT_EQ(st.mode, VehicleMode::running);
  ASSERT_TRUE(st.update_phase.has_value());
  EXPECT_EQ(*st.update_phase, ama::UpdatePhase::new_started);
}

INSTANTIATE_TEST_SUITE_P(TenMoments, Example2HotSwap, ::testing::ValuesIn(moments()));

}  // namespace
}  // namespace ama::test
