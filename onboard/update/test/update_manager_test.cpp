#include "ama/onboard/update_manager.hpp"

#include <gtest/gtest.h>

#include "onboard_test_controllers.hpp"

namespace ama::onboard {
namespace {

constexpr int kCells = 4;

ControllerPtr old_patrol() { return std::make_shared<const Controller>(test::flying_patrol(kCells)); }

// The environment answers the last issued action: go[i] -> arrived[i], takeoff -> takeoff_done,
// spin -> spin_done. Runs the enactor for `steps` steps; records issued/taken names.
struct Driver {
  std::optional<std::string> pending;
  std::vector<std::string> trace;
  std::vector<UpdatePhase> phases;
  bool unexpected = false;

  void run(Enactor& e, UpdateManager* m, int steps) {
    for (int i = 0; i < steps; ++i) {
      auto s = e.step();
      if (m) {
        if (auto p = m->observe(e, s)) phases.push_back(*p);
      }
      if (s.kind == StepKind::waiting) {
        ASSERT_TRUE(pending.has_value()) << "waiting with nothing in flight in state " << e.state();
        e.post_event(*pending);
        pending.reset();
        continue;
      }
      if (s.kind == StepKind::unexpected_event) unexpected = true;
      ASSERT_TRUE(s.kind == StepKind::action_issued || s.kind == StepKind::event_taken) << to_string(s.kind);
      const std::string& name = e.controller().alphabet().name(*s.label);
      trace.push_back(name);
      if (s.kind == StepKind::action_issued) {
        if (name.rfind("go[", 0) == 0) pending = "arrived" + name.substr(2);
        if (name == "takeoff") pending = "takeoff_done";
        if (name == "spin") pending = "spin_done";
      }
    }
  }
};

TEST(UpdateManager, RejectsWrongId) {
  Enactor e(old_patrol());
  UpdateManager m;
  auto u = test::patrol_update(e.controller(), kCells);
  u.old_controller_id = ControllerId{"Other@000000000000"};
  const auto d = m.try_hot_swap(e, u);
  EXPECT_EQ(d.status, UpdateStatus::wrong_controller_id);
  EXPECT_NE(d.reason.find("Other@"), std::string::npos);
  EXPECT_EQ(e.controller().name(), "FlyingPatrol");
  EXPECT_FALSE(m.progress().has_value());
}

TEST(UpdateManager, RejectsWrongHash) {
  Enactor e(old_patrol());
  UpdateManager m;
  auto u = test::patrol_update(e.controller(), kCells);
  u.old_controller_hash = "sha256:" + std::string(64, '0');
  EXPECT_EQ(m.try_hot_swap(e, u).status, UpdateStatus::wrong_controller_hash);
  EXPECT_EQ(e.controller().name(), "FlyingPatrol");
}

TEST(UpdateManager, RejectsStateMapNotCovering) {
  Enactor e(old_patrol());
  UpdateManager m;
  auto u = test::patrol_update(e.controller(), kCells);
  auto f = u.state_map.targets();
  f.pop_back();
  u.state_map = StateMap(f);
  const auto d = m.try_hot_swap(e, u);
  EXPECT_EQ(d.status, UpdateStatus::state_map_size);
  EXPECT_EQ(e.controller().name(), "FlyingPatrol");
}

TEST(UpdateManager, RejectsStateMapOutOfRange) {
  Enactor e(old_patrol());
  UpdateManager m;
  auto u = test::patrol_update(e.controller(), kCells);
  auto f = u.state_map.targets();
  f[3] = static_cast<StateId>(u.update_controller.lts().num_states());
  u.state_map = StateMap(f);
  const auto d = m.try_hot_swap(e, u);
  EXPECT_EQ(d.status, UpdateStatus::state_map_out_of_range);
  ASSERT_TRUE(d.offending_state.has_value());
  EXPECT_EQ(*d.offending_state, 3u);
  EXPECT_EQ(e.state(), e.controller().lts().initial());
}

TEST(UpdateManager, RejectsBeginUpdateNotEnabled) {
  Enactor e(old_patrol());
  UpdateManager m;
  auto u = test::patrol_update(e.controller(), kCells);
  auto f = u.state_map.targets();
  const auto n = static_cast<StateId>(f.size());
  f[2] = n + 2;  // the update copy of state 2 has no beginUpdate
  u.state_map = StateMap(f);
  const auto d = m.try_hot_swap(e, u);
  EXPECT_EQ(d.status, UpdateStatus::begin_update_not_enabled);
  EXPECT_EQ(*d.offending_state, 2u);
}

TEST(UpdateManager, RejectsMapIntoErrorState) {
  auto old = old_patrol();
  auto u = test::patrol_update(*old, kCells, {.fire_begin_update = false});
  // Rebuild C_u with an error state and point f(1) at it.
  Alphabet a = u.update_controller.alphabet();
  LtsBuilder b(u.update_controller.lts().num_states() + 1);
  const Lts& l = u.update_controller.lts();
  for (StateId s = 0; s < l.num_states(); ++s)
    for (const Edge& e : l.out(s)) b.add_transition(s, e.label, e.target);
  b.set_initial(l.initial());
  const auto err = static_cast<StateId>(l.num_states());
  b.set_error_state(err);
  u.update_controller =
      Controller::make("WithError", std::move(a), u.update_controller.controllable_flags(), std::move(b).build())
          .value();
  auto f = u.state_map.targets();
  f[1] = err;
  u.state_map = StateMap(f);
  const auto d = validate_update(*old, u);
  EXPECT_EQ(d.status, UpdateStatus::state_map_into_error);
}

TEST(UpdateManager, AnInvalidStateMapIsRefusedAtAcceptanceAndTheRunningControllerIsKept) {
  Enactor e(old_patrol());
  (void)e.step();  // takeoff
  const ControllerPtr running = e.controller_ptr();
  const StateId state = e.state();
  UpdateManager m;
  auto u = test::patrol_update(e.controller(), kCells);
  auto f = u.state_map.targets();
  f[1] = static_cast<StateId>(u.update_controller.lts().num_states()) + 7;
  u.state_map = StateMap(f);
  const Acceptance a = m.accept(e, u);
  EXPECT_EQ(a.decision.status, UpdateStatus::state_map_out_of_range);
  EXPECT_NE(a.decision.reason.find("f(1)"), std::string::npos) << a.decision.reason;
  EXPECT_FALSE(a.update.has_value());
  EXPECT_EQ(e.controller_ptr(), running);
  EXPECT_EQ(e.state(), state);
  EXPECT_FALSE(m.progress().has_value());
}

TEST(UpdateManager, AcceptThenHotSwapIsTryHotSwap) {
  for (int steps = 0; steps < 6; ++steps) {
    Enactor a(old_patrol());
    Enactor b(old_patrol());
    Driver da;
    Driver db;
    da.run(a, nullptr, steps);
    db.run(b, nullptr, steps);
    ASSERT_EQ(a.state(), b.state());
    UpdateManager ma;
    UpdateManager mb;
    const auto u = test::patrol_update(a.controller(), kCells);
    const UpdateDecision one = ma.try_hot_swap(a, u);
    Acceptance accepted = mb.accept(b, u);
    ASSERT_TRUE(accepted.update.has_value()) << accepted.decision.reason;
    EXPECT_EQ(b.controller().name(), "FlyingPatrol");  // accepting changes nothing
    EXPECT_EQ(accepted.update->update_controller()->hash(), u.update_controller.hash());
    const UpdateDecision two = mb.hot_swap(b, std::move(*accepted.update));
    ASSERT_TRUE(one.accepted() && two.accepted()) << one.reason << two.reason;
    EXPECT_EQ(one.old_state, two.old_state);
    EXPECT_EQ(one.mapped_state, two.mapped_state);
    EXPECT_EQ(one.new_state, two.new_state);
    EXPECT_EQ(b.state(), a.state());
    EXPECT_EQ(b.controller().hash(), a.controller().hash());
    ASSERT_TRUE(mb.progress().has_value());
    EXPECT_EQ(mb.progress()->update_id, u.update_id);
    // The replaced controller is handed back, not freed in the swap.
    const ControllerPtr retired = mb.take_retired();
    ASSERT_NE(retired, nullptr);
    EXPECT_EQ(retired->name(), "FlyingPatrol");
  }
}

TEST(UpdateManager, AnAcceptedUpdateIsRefusedWhenTheRunningControllerChangedSince) {
  Enactor e(old_patrol());
  UpdateManager m;
  Acceptance a = m.accept(e, test::patrol_update(e.controller(), kCells));
  ASSERT_TRUE(a.update.has_value()) << a.decision.reason;
  // Another controller (same content, another deployment) starts before the swap.
  const ControllerPtr other = old_patrol();
  e.replace(other, other->lts().initial());
  const UpdateDecision d = m.hot_swap(e, std::move(*a.update));
  EXPECT_EQ(d.status, UpdateStatus::wrong_controller_id);
  EXPECT_NE(d.reason.find("was accepted for controller"), std::string::npos) << d.reason;
  EXPECT_EQ(e.controller_ptr(), other);
  EXPECT_FALSE(m.progress().has_value());
}

TEST(UpdateManager, AcceptsAndFiresBeginUpdate) {
  Enactor e(old_patrol());
  UpdateManager m;
  Driver drv;
  while (e.state() != 4u && drv.trace.size() < 10) drv.run(e, nullptr, 1);  // takeoff ... arrived[1]: at cell 1
  ASSERT_EQ(e.state(), 4u);
  EXPECT_EQ(drv.trace, (std::vector<std::string>{"takeoff", "takeoff_done", "go[1]", "arrived[1]"}));
  const auto n = static_cast<StateId>(e.controller().lts().num_states());
  const auto d = m.try_hot_swap(e, test::patrol_update(e.controller(), kCells));
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_EQ(d.mode, StateMapMode::fire_begin_update);
  EXPECT_EQ(d.old_state, 4u);
  EXPECT_EQ(d.mapped_state, 4u);
  EXPECT_EQ(d.new_state, n + 4);
  EXPECT_EQ(e.controller().name(), "PatrolReverse");
  ASSERT_TRUE(m.progress().has_value());
  EXPECT_EQ(m.progress()->old_controller_id, ControllerId{test::flying_patrol(kCells).id()});
  drv.run(e, &m, 6);
  EXPECT_EQ(drv.phases,
            (std::vector<UpdatePhase>{UpdatePhase::old_stopped, UpdatePhase::reconfigured, UpdatePhase::new_started}));
  EXPECT_TRUE(m.progress()->complete());
}

// An arrival reported just before the hot-swap is still queued: C_u takes it after beginUpdate.
TEST(UpdateManager, QueuedEventIsTakenByTheUpdateController) {
  Enactor e(old_patrol());
  UpdateManager m;
  Driver drv;
  while (e.state() != 3u) drv.run(e, nullptr, 1);  // flying to cell 1
  e.post_event("arrived[1]");
  const auto n = static_cast<StateId>(e.controller().lts().num_states());
  ASSERT_TRUE(m.try_hot_swap(e, test::patrol_update(e.controller(), kCells)).accepted());
  EXPECT_EQ(e.state(), n + 3);
  ASSERT_EQ(e.queued_events(), 1u);
  const auto s = e.step();
  ASSERT_EQ(s.kind, StepKind::event_taken);
  EXPECT_EQ(e.state(), n + 4);  // the update copy of "at cell 1"
  const auto next = e.step();
  ASSERT_EQ(next.kind, StepKind::action_issued);
  EXPECT_EQ(e.controller().alphabet().name(*next.label), "stopOldSpec");
}

TEST(UpdateManager, DirectStateMapContinuesFromImage) {
  Enactor e(old_patrol());
  UpdateManager m;
  const auto n = static_cast<StateId>(e.controller().lts().num_states());
  const auto d = m.try_hot_swap(e, test::patrol_update(e.controller(), kCells, {.fire_begin_update = false}));
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_EQ(d.mode, StateMapMode::direct);
  EXPECT_EQ(e.state(), n + 0);
}

// Hot-swap at every state of the old controller: the update then stops the old mission,
// reconfigures, starts the new one and patrols in reverse order, with no unexpected event.
class HotSwapEveryState : public ::testing::TestWithParam<std::tuple<StateId, bool>> {};

TEST_P(HotSwapEveryState, ContinuesCorrectly) {
  const auto [target, fire] = GetParam();
  Enactor e(old_patrol());
  UpdateManager m;
  Driver drv;
  // The old patrol visits states 0,1,2,3,4,...; drive it to `target`.
  for (int guard = 0; e.state() != target; ++guard) {
    ASSERT_LT(guard, 200);
    drv.run(e, nullptr, 1);
  }
  const std::size_t before = drv.trace.size();
  const auto d = m.try_hot_swap(e, test::patrol_update(e.controller(), kCells, {.fire_begin_update = fire}));
  ASSERT_TRUE(d.accepted()) << d.reason;
  drv.run(e, &m, 60);
  EXPECT_FALSE(drv.unexpected);
  ASSERT_EQ(drv.phases.size(), 3u);
  EXPECT_TRUE(m.progress()->complete());
  // After startNewSpec, consecutive go[] targets decrease by one (mod kCells).
  const auto start =
      std::find(drv.trace.begin() + static_cast<std::ptrdiff_t>(before), drv.trace.end(), "startNewSpec");
  ASSERT_NE(start, drv.trace.end());
  std::vector<int> gos;
  for (auto it = start; it != drv.trace.end(); ++it)
    if (it->rfind("go[", 0) == 0) gos.push_back(std::stoi(it->substr(3)));
  ASSERT_GE(gos.size(), 5u);
  for (std::size_t i = 1; i < gos.size(); ++i) EXPECT_EQ(gos[i], (gos[i - 1] + kCells - 1) % kCells);
  // Before stopOldSpec, go[] targets kept increasing (the old mission).
  const auto stop = std::find(drv.trace.begin() + static_cast<std::ptrdiff_t>(before), drv.trace.end(), "stopOldSpec");
  ASSERT_LT(stop, start);
}

std::vector<std::tuple<StateId, bool>> all_states() {
  std::vector<std::tuple<StateId, bool>> v;
  const auto n = static_cast<StateId>(test::flying_patrol(kCells).lts().num_states());
  for (StateId s = 0; s < n; ++s) {
    v.emplace_back(s, true);
    v.emplace_back(s, false);
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllStates, HotSwapEveryState, ::testing::ValuesIn(all_states()));

}  // namespace
}  // namespace ama::onboard
