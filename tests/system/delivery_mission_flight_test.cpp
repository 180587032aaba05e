// A delivery from its mission file alone: deploy/missions/example1_delivery.json (the paper's
// Example 1 written as a mission: p1 A->C, p3 B->C, p2 C->A, then p1 A->D, p3 B->D, p2 C->B, never
// flying empty), discretized, both controllers synthesised, flown in lockstep on the in-process
// simulator with the gripper over the depots of sim/worlds/delivery_depots.json, the update
// hot-swapped at several moments. The checks read the simulator: which package type each release
// dropped and where its box lies.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/onboard/builtin_modules.hpp"
#include "ama/sim/world.hpp"
#include "mission_flight.hpp"

namespace ama::test {
namespace {

namespace fs = std::filesystem;
using onboard::LogKind;

const std::string kMission = AMA_SOURCE_DIR "/deploy/missions/example1_delivery.json";
// Payload type -> cell of its destination, in each mission.
const std::map<std::string, std::uint32_t> kOld{{"p1", 2}, {"p3", 2}, {"p2", 0}};
const std::map<std::string, std::uint32_t> kNew{{"p1", 3}, {"p3", 3}, {"p2", 1}};

struct DeliveryMission {
  discretizer::Mission mission;
  LockstepMission flight;
  onboard::GridGeometry grid;
};

const DeliveryMission& delivery() {
  static const DeliveryMission d = [] {
    DeliveryMission out;
    out.mission = mission_file(kMission);
    out.flight = discretized_mission(out.mission, {"Upd"}, "Delivery");
    out.grid = onboard::grid_geometry_from_json(out.flight.modules.find("motion")->parameters).value();
    return out;
  }();
  return d;
}

sim::WorldSpec depots() {
  auto w = sim::load_world(AMA_SOURCE_DIR "/sim/worlds/delivery_depots.json");
  if (!w) throw std::runtime_error(w.reason());
  return w.value();
}

class Deliveries : public LockstepFlight {
 public:
  explicit Deliveries(const std::string& name)
      : LockstepFlight("dm_" + name, delivery().flight, depots(), depots().vehicles.at(0), large_quad(),
                       sim::SimulationOptions{240.0, 31, false}) {}

  /// Releases of each payload type into each cell, before startNewSpec / after it.
  [[nodiscard]] int released(const std::string& type, std::uint32_t cell, bool after) const {
    const auto it = (after ? new_ : old_).find({type, cell});
    return it == (after ? new_ : old_).end() ? 0 : it->second;
  }
  [[nodiscard]] int releases(bool after) const {
    int n = 0;
    for (const auto& [k, v] : after ? new_ : old_) n += v;
    return n;
  }

 protected:
  void on_step() override {
    const auto payloads = delivery().mission.payloads();
    for (; scanned < log().size(); ++scanned) {
      const auto& e = log()[scanned];
      if (e.kind == LogKind::phase && e.label == "new_started") started_new_ = true;
      if (e.kind == LogKind::action && e.label.rfind("go[", 0) == 0 && !state().payload_held && took_off_)
        fail("flying empty: " + e.label);
      if (e.kind == LogKind::event && e.label == "takeoff_done") took_off_ = true;
      if (e.kind != LogKind::completed || e.label.rfind("released[", 0) != 0) continue;
      const auto k = std::stoul(e.label.substr(e.label.find('[') + 1));
      const auto cell = delivery().grid.cell_at(e.position[0], e.position[1]);
      if (!cell || k < 1 || k > payloads.size()) {
        fail("a release outside the grid or of no payload: " + e.label);
        continue;
      }
      const auto& type = payloads[k - 1];
      const auto& want = started_new_ ? kNew : kOld;
      if (want.at(type) != *cell) fail(type + " released in cell " + std::to_string(*cell));
      ++(started_new_ ? new_ : old_)[{type, *cell}];
    }
  }

 private:
  bool started_new_ = false, took_off_ = false;
  std::map<std::pair<std::string, std::uint32_t>, int> old_, new_;
};

TEST(DeliveryMission, TheOldDeliveriesDropEachTypeAtItsDestination) {
  Deliveries d("old");
  ASSERT_TRUE(d.start());
  ASSERT_TRUE(d.run_until([&] { return d.releases(false) >= 6; }, 900.0)) << d.describe();
  EXPECT_TRUE(d.failures().empty()) << d.describe();
  for (const auto& [type, cell] : kOld) EXPECT_GE(d.released(type, cell, false), 1) << type;
  EXPECT_EQ(d.count(LogKind::fallback), 0u);
}

class DeliveryMissionHotSwap : public ::testing::TestWithParam<double> {};

TEST_P(DeliveryMissionHotSwap, AfterTheSwapEachTypeGoesToItsNewDestination) {
  Deliveries d("swap" + std::to_string(static_cast<int>(GetParam() * 10)));
  ASSERT_TRUE(d.start());
  d.run_for(GetParam());
  const auto r = d.core().update(delivery().flight.updates.at("Upd"));
  ASSERT_TRUE(r.accepted) << r.reason;
  const auto each_new = [&] {
    for (const auto& [type, cell] : kNew)
      if (d.released(type, cell, true) < 1) return false;
    return true;
  };
  ASSERT_TRUE(d.run_until(each_new, 1200.0)) << d.describe();
  EXPECT_TRUE(d.failures().empty()) << d.describe();
  EXPECT_EQ(d.count(LogKind::phase, "new_started"), 1u);
  EXPECT_EQ(d.count(LogKind::fallback), 0u);
  EXPECT_EQ(d.count(LogKind::module_fault), 0u);
}

// On the ground, during the first deliveries, later.
INSTANTIATE_TEST_SUITE_P(Moments, DeliveryMissionHotSwap, ::testing::Values(0.5, 25.0, 60.0));

}  // namespace
}  // namespace ama::test
