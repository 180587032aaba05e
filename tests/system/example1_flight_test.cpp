// The paper's Example 1 (delivery service) flown in lockstep on the in-process simulator with the
// gripper: packages p1, p2, p3 wait in depots at their sources (A, C, B); the old mission takes
// p1 A->C, p3 B->C, p2 C->A; the update, hot-swapped at many moments, switches to p1 A->D,
// p3 B->D, p2 C->B. Locations A, B, C, D are cells 0, 1, 2, 3 of a 2 x 2 grid of 12 m cells.
// The checks read the simulator: where each package box lies, whether the vehicle carries one
// when it travels, how many it carries.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "ama/onboard/builtin_modules.hpp"
#include "lockstep_flight.hpp"

namespace ama::test {
namespace {

using ama::VehicleMode;
using onboard::LogKind;

// Package type -> cell, as the two specifications say.
const std::map<int, std::uint32_t> kSource{{1, 0}, {2, 2}, {3, 1}};
const std::map<int, std::uint32_t> kOldDestination{{1, 2}, {2, 0}, {3, 2}};
const std::map<int, std::uint32_t> kNewDestination{{1, 3}, {2, 1}, {3, 3}};

/// Upd: the new delivery relations; UpdLimit: also never all three packages at once.
const LockstepMission& mission() {
  static const LockstepMission m =
      make_lockstep_mission(AMA_SOURCE_DIR "/tests/dcu/models/example1_delivery.lts",
                            AMA_SOURCE_DIR "/tests/system/data/example1_modules.json", {"Upd", "UpdLimit"});
  return m;
}

onboard::GridGeometry grid() {
  onboard::GridGeometry g;
  g.origin_x = -6;
  g.origin_y = -6;
  g.cell_size = 12;
  g.columns = 2;
  g.rows = 2;
  g.altitude = 6;
  return g;
}

/// The world of the delivery: a depot of each package type at the centre of its source, the
/// launch point in cell A off the depot (the world file the demo flies too).
sim::WorldSpec depots() {
  auto w = sim::load_world(AMA_SOURCE_DIR "/sim/worlds/delivery_depots.json");
  if (!w) throw std::runtime_error(w.reason());
  return w.value();
}

enum class Phase : std::uint8_t { old_only, both, new_only };  // before startNew / until stopOld / after

struct Release {
  int type = 0;
  std::uint32_t cell = 0;
  Phase phase = Phase::old_only;
};

/// One vehicle (launched in cell A, off the depot) flying the delivery in lockstep.
class Delivery : public LockstepFlight {
 public:
  explicit Delivery(const std::string& name)
      : LockstepFlight("ex1_" + name, mission(), depots(), depots().vehicles.at(0), large_quad(),
                       sim::SimulationOptions{240.0, 5, false}) {}

  Phase phase() const { return stopped_old_ ? Phase::new_only : started_new_ ? Phase::both : Phase::old_only; }
  /// Releases of `type` in `phase`.
  int released(int type, Phase phase) const {
    int n = 0;
    for (const auto& r : releases_) n += r.type == type && r.phase == phase;
    return n;
  }
  /// Boxes of `type` lying on the ground in `cell`, away from their depot's place if that is the cell.
  int boxes_in(int type, std::uint32_t cell) const {
    int n = 0;
    for (const auto& o : simulation().objects()) {
      if (o.type != "p" + std::to_string(type) || o.position.z() != 0.0) continue;
      const auto c = grid().cell_at(o.position.x(), o.position.y());
      n += c && *c == cell;
    }
    return n;
  }
  int held() const {
    int n = 0;
    const auto p = simulation().truth(vehicle()).position;
    for (const auto& o : simulation().objects())
      n += o.kind == sim::ObjectKind::payload && o.position.z() > 0.0 &&
           std::hypot(o.position.x() - p.x(), o.position.y() - p.y()) < 1e-6;
    return n;
  }

  const std::vector<Release>& releases() const { return releases_; }
  bool new_started() const { return started_new_; }
  int grabs() const { return grabs_; }
  int max_held_new() const { return max_held_new_; }

 protected:
  void on_step() override {
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "old_stopped") stopped_old_ = true;
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::action && e.label.rfind("go[", 0) == 0) moving_ = true;
      if (e.kind == LogKind::event && e.label.rfind("arrived[", 0) == 0) moving_ = false;
      if (e.kind != LogKind::completed) continue;
      const auto cell = grid().cell_at(e.position[0], e.position[1]);
      const int type = std::stoi(e.label.substr(e.label.find('[') + 1));
      if (!cell) {
        fail("a gripper action outside the grid: " + e.label);
      } else if (e.label.rfind("grabbed[", 0) == 0) {
        if (*cell != kSource.at(type)) fail(e.label + " in cell " + std::to_string(*cell));
        ++grabs_;
      } else if (e.label.rfind("released[", 0) == 0) {
        releases_.push_back({type, *cell, phase()});
      }
    }
    const auto s = state();
    if (moving_ && !s.payload_held) fail("flying empty at t=" + std::to_string(s.time));
    if (started_new_) max_held_new_ = std::max(max_held_new_, held());
  }

 private:
  bool stopped_old_ = false;
  bool started_new_ = false;
  bool moving_ = false;
  int grabs_ = 0;
  int max_held_new_ = 0;
  std::vector<Release> releases_;
};

/// Every release was at the destination of the specification in force: the old one before
/// startNewSpec, both between startNewSpec and stopOldSpec, the new one after stopOldSpec.
void expect_destinations_respected(const Delivery& d) {
  for (const auto& r : d.releases()) {
    if (r.phase != Phase::new_only) {
      EXPECT_EQ(r.cell, kOldDestination.at(r.type)) << "p" << r.type << " (old mission)";
    }
    if (r.phase != Phase::old_only) {
      EXPECT_EQ(r.cell, kNewDestination.at(r.type)) << "p" << r.type << " (new mission)";
    }
  }
}

TEST(Example1Flight, TheWorldHasADepotOfEachPackageAtItsSource) {
  const auto w = depots();
  for (const auto& [type, cell] : kSource) {
    int n = 0;
    for (const auto& o : w.objects)
      n += o.type == "p" + std::to_string(type) && grid().cell_at(o.position.x(), o.position.y()) == cell;
    EXPECT_GE(n, 10) << "p" << type;
  }
  ASSERT_FALSE(w.vehicles.empty());
  EXPECT_EQ(grid().cell_at(w.vehicles[0].home.x(), w.vehicles[0].home.y()), std::optional<std::uint32_t>(0));
}

TEST(Example1Flight, OldDeliveriesWithTheGripperLandEachPackageAtItsDestination) {
  Delivery d("old");
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(d.run_until(
      [&] {
        return d.released(1, Phase::old_only) >= 2 && d.released(2, Phase::old_only) >= 2 &&
               d.released(3, Phase::old_only) >= 2;
      },
      900.0))
      << "deliveries: p1 " << d.released(1, Phase::old_only) << ", p2 " << d.released(2, Phase::old_only) << ", p3 "
      << d.released(3, Phase::old_only) << "; " << d.describe();
  EXPECT_TRUE(d.failures().empty()) << d.describe();
  expect_destinations_respected(d);
  // The boxes themselves: each delivered one lies in its destination cell, picked from its depot.
  for (int type = 1; type <= 3; ++type)
    EXPECT_EQ(d.boxes_in(type, kOldDestination.at(type)), d.released(type, Phase::old_only)) << "p" << type;
  EXPECT_GE(d.grabs(), 6);
  EXPECT_EQ(d.count(LogKind::fallback), 0u);
  EXPECT_EQ(d.count(LogKind::module_fault), 0u);
  EXPECT_EQ(d.core().status().mode, VehicleMode::running);
  // grab/release have no completion event in the model: the runtime waited for each.
  EXPECT_EQ(d.count(LogKind::completed), static_cast<std::size_t>(d.grabs()) + d.releases().size());
}

/// Hot-swap moments [s] after the old controller started, spread over the first delivery rounds.
std::vector<double> moments() {
  std::vector<double> v;
  for (int k = 0; k < 14; ++k) v.push_back(0.05 + 9.3 * k);
  return v;
}

class Example1HotSwap : public ::testing::TestWithParam<double> {};

TEST_P(Example1HotSwap, NewDeliveryRelationsRespectedAndEachPackageDeliveredRepeatedly) {
  const LockstepMission& m = mission();
  Delivery d("swap" + std::to_string(static_cast<int>(GetParam() * 100)));
  ASSERT_TRUE(d.start());
  d.run_for(GetParam());
  const auto r = d.core().update(m.updates.at("Upd"));
  ASSERT_TRUE(r.accepted) << r.reason;
  const auto new_deliveries = [&] {
    return d.released(1, Phase::new_only) >= 2 && d.released(2, Phase::new_only) >= 2 &&
           d.released(3, Phase::new_only) >= 2;
  };
  ASSERT_TRUE(d.run_until(new_deliveries, 900.0))
      << "new deliveries: p1 " << d.released(1, Phase::new_only) << ", p2 " << d.released(2, Phase::new_only) << ", p3 "
      << d.released(3, Phase::new_only) << "; " << d.describe();
  EXPECT_TRUE(d.failures().empty()) << d.describe();
  expect_destinations_respected(d);
  for (int type = 1; type <= 3; ++type) {
    EXPECT_EQ(d.boxes_in(type, kOldDestination.at(type)),
              d.released(type, Phase::old_only) + d.released(type, Phase::both))
        << "p" << type;
    EXPECT_EQ(d.boxes_in(type, kNewDestination.at(type)),
              d.released(type, Phase::new_only) + d.released(type, Phase::both))
        << "p" << type;
  }
  const auto st = d.core().status();
  EXPECT_EQ(st.mode, VehicleMode::running);
  ASSERT_TRUE(st.update_phase.has_value());
  EXPECT_EQ(*st.update_phase, ama::UpdatePhase::new_started);
  EXPECT_EQ(d.count(LogKind::phase, "old_stopped"), 1u);
  EXPECT_EQ(d.count(LogKind::phase, "new_started"), 1u);
  EXPECT_EQ(d.count(LogKind::fallback), 0u);
  EXPECT_EQ(d.count(LogKind::module_fault), 0u);
  EXPECT_EQ(st.controller_id, m.updates.at("Upd").update_controller.id().value);
}

INSTANTIATE_TEST_SUITE_P(FourteenMoments, Example1HotSwap, ::testing::ValuesIn(moments()));

TEST(Example1Flight, HotSwapsFindTheOldControllerInManyStates) {
  const LockstepMission& m = mission();
  std::set<StateId> swapped_from;
  for (int k = 0; k < 16; ++k) {
    Delivery d("states" + std::to_string(k));
    ASSERT_TRUE(d.start());
    d.run_for(3.7 * k);
    const auto r = d.core().update(m.updates.at("Upd"));
    ASSERT_TRUE(r.accepted) << r.reason;
    swapped_from.insert(r.swap_old_state);
    ASSERT_TRUE(d.run_until([&] { return d.new_started(); }, 300.0)) << k;
  }
  // The old controller waits in a different state on every leg and every gripper action.
  EXPECT_GE(swapped_from.size(), 6u);
}

/// Flies the old mission until it leaves B for C carrying p1 and p3 (the go[2] after grab[3]
/// ended), plus `extra` seconds; returns false when that did not happen within 10 minutes.
bool fly_until_heading_to_c_with_p1_and_p3(Delivery& d, double extra) {
  std::size_t scanned = 0;
  bool grabbed3 = false, heading = false;
  const bool ok = d.run_until(
      [&] {
        const auto& log = d.core().runtime().log();
        for (; scanned < log.size() && !heading; ++scanned) {
          const auto& e = log[scanned];
          if (e.kind == LogKind::completed) grabbed3 = e.label == "grabbed[3]";
          heading = grabbed3 && e.kind == LogKind::action && e.label == "go[2]";
        }
        return heading;
      },
      600.0);
  d.run_for(extra);
  return ok;
}

// Hot-swapped while flying to C with p1 and p3: under the carry limit the switch must wait until
// both are dropped at C under the old mission (after the switch, p2 could not be taken at C with
// both still on board, and they may not be dropped at C). Without the limit either order is
// allowed (this strategy drops them at C first too), so only the limited update is checked.
TEST(Example1Flight, CarryLimitCompletesTheOldDropsAtCBeforeSwitching) {
  const LockstepMission& m = mission();
  Delivery d("delay");
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(fly_until_heading_to_c_with_p1_and_p3(d, 1.0));
  const std::size_t before = d.releases().size();
  ASSERT_TRUE(d.core().update(m.updates.at("UpdLimit")).accepted);
  ASSERT_TRUE(
      d.run_until([&] { return d.released(1, Phase::new_only) >= 1 && d.released(3, Phase::new_only) >= 1; }, 600.0))
      << d.describe();
  EXPECT_TRUE(d.failures().empty()) << d.describe();
  expect_destinations_respected(d);
  // The first drops of p1 and p3 after the hot swap: at C, before startNewSpec.
  std::map<int, Release> first;
  for (std::size_t i = before; i < d.releases().size(); ++i) first.emplace(d.releases()[i].type, d.releases()[i]);
  ASSERT_TRUE(first.count(1) && first.count(3));
  for (int type : {1, 3}) {
    EXPECT_EQ(first[type].cell, 2u) << "p" << type;
    EXPECT_EQ(first[type].phase, Phase::old_only) << "p" << type;
  }
  EXPECT_LE(d.max_held_new(), 2);
}

TEST(Example1Flight, UpdateWithTheCarryLimitNeverHoldsThreePackagesInTheNewMission) {
  const LockstepMission& m = mission();
  const auto fly = [&](const ControllerUpdate& u, double at, const std::string& name) {
    Delivery d(name + std::to_string(static_cast<int>(at)));
    EXPECT_TRUE(d.start());
    d.run_for(at);
    EXPECT_TRUE(d.core().update(u).accepted);
    EXPECT_TRUE(d.run_until(
        [&] {
          return d.released(1, Phase::new_only) >= 2 && d.released(2, Phase::new_only) >= 2 &&
                 d.released(3, Phase::new_only) >= 2;
        },
        900.0))
        << name << " at " << at << " s: " << d.describe();
    EXPECT_TRUE(d.failures().empty()) << d.describe();
    expect_destinations_respected(d);
    return d.max_held_new();
  };
  int most_without_limit = 0;
  for (const double at : {20.0, 46.55, 90.0}) {
    EXPECT_LE(fly(m.updates.at("UpdLimit"), at, "limit"), 2) << "swap at " << at << " s";
    most_without_limit = std::max(most_without_limit, fly(m.updates.at("Upd"), at, "nolimit"));
  }
  // Without the limit the new mission does carry all three at once (the gripper can).
  EXPECT_EQ(most_without_limit, 3);
}

}  // namespace
}  // namespace ama::test
