// Chained updates (docs/dcu.md, "Chained updates"): an update of a running update, synthesised on
// the whole old run (the first mission, the first update hot-swapped at any moment, its C' in its
// mapping environment) and entered from the running C' through f once the first update completed.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <map>
#include <set>

#include "ama/dcu/model_update.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama::dcu {
namespace {

const std::string kModel = AMA_SOURCE_DIR "/tests/dcu/models/chain_corridor.lts";

/// States of `c` (an update controller) the vehicle can be in once the update completed:
/// reached from f's images after stopOldSpec, reconfigure and startNewSpec all happened.
std::set<StateId> completed_states(const ControllerUpdate& u) {
  const Controller& c = u.update_controller;
  std::set<std::pair<StateId, unsigned>> seen;
  std::deque<std::pair<StateId, unsigned>> q;
  for (StateId t : u.state_map.targets())
    if (seen.insert({t, 0U}).second) q.emplace_back(t, 0U);
  std::set<StateId> out;
  while (!q.empty()) {
    const auto [s, flags] = q.front();
    q.pop_front();
    if (flags == 7U) out.insert(s);
    for (const auto& e : c.lts().out(s)) {
      const auto& name = c.alphabet().name(e.label);
      const unsigned f2 = flags | (name == "stopOldSpec" ? 1U : 0U) | (name == "reconfigure" ? 2U : 0U) |
                          (name == "startNewSpec" ? 4U : 0U);
      if (seen.insert({e.target, f2}).second) q.emplace_back(e.target, f2);
    }
  }
  return out;
}

/// The cell the drone is over (or flying to) after the actions of `c` that lead to `s` from f's images.
std::map<StateId, std::string> last_arrival(const ControllerUpdate& u) {
  std::map<StateId, std::string> at;
  std::deque<StateId> q;
  for (StateId t : u.state_map.targets())
    if (at.emplace(t, "").second) q.push_back(t);
  while (!q.empty()) {
    const StateId s = q.front();
    q.pop_front();
    for (const auto& e : u.update_controller.lts().out(s)) {
      const auto& name = u.update_controller.alphabet().name(e.label);
      if (at.emplace(e.target, name.rfind("arrived", 0) == 0 ? name : at[s]).second) q.push_back(e.target);
    }
  }
  return at;
}

/// Follows `c` from `s` round-robin per state; the actions taken.
std::vector<std::string> walk(const Controller& c, StateId s, int steps) {
  std::vector<std::string> trace;
  std::map<StateId, std::size_t> turn;
  for (int i = 0; i < steps; ++i) {
    const auto out = c.lts().out(s);
    if (out.empty()) break;
    const auto& e = out[turn[s]++ % out.size()];
    trace.push_back(c.alphabet().name(e.label));
    s = e.target;
  }
  return trace;
}

struct Chain {
  lts::CompiledModel model;
  Controller first;
  ControllerUpdate update1;
};

Chain synthesise_chain() {
  Chain c{lts::compile_model_file(kModel), {}, {}};
  EXPECT_TRUE(c.model.ok());
  auto first = synthesis::synthesise_in_model(c.model, "Patrol");
  EXPECT_TRUE(first.ok() && first.value().controller);
  c.first = *first.value().controller;
  auto u1 = synthesise_update_in_model(c.model, "Update1");
  EXPECT_TRUE(u1.ok() && u1.value().outcome.update) << (u1.ok() ? u1.value().outcome.reason() : u1.reason());
  c.update1 = *u1.value().outcome.update;
  return c;
}

TEST(ChainedUpdate, SecondUpdateIsOverTheRunningUpdateControllersStates) {
  Chain chain = synthesise_chain();
  auto r = synthesise_update_in_model(chain.model, "Update2");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(o.verification.has_value());
  EXPECT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const Controller& running = chain.update1.update_controller;
  EXPECT_EQ(r.value().old_controller.hash(), running.hash());
  EXPECT_EQ(r.value().old_controller_name, "Update1");
  const auto& u = *o.update;
  EXPECT_EQ(u.old_controller_hash, running.hash());
  ASSERT_EQ(u.state_map.size(), running.lts().num_states());
  // Update1's transition states are states of C' where Update2 may not be hot-swapped.
  const auto done = completed_states(chain.update1);
  ASSERT_FALSE(done.empty());
  EXPECT_GT(o.not_swappable_states, 0u);
  EXPECT_LE(done.size() + o.not_swappable_states, running.lts().num_states() + 0u);
  // The verifier read the old goals from this update's hot swap on.
  bool old_safety_checked = false;
  for (const auto& line : o.verification->checked)
    old_safety_checked = old_safety_checked || line.find("(1) old safety NewSpec_NoFly_0") != std::string::npos;
  EXPECT_TRUE(old_safety_checked);
  // From every state of the running C' once Update1 completed: NewSpec (no 0) until stopOldSpec,
  // not 2 in the transition, not 3 from startNewSpec, and 0 and 1 visited.
  for (StateId c : done) {
    const auto t = walk(u.update_controller, u.state_map.at(c), 120);
    ASSERT_EQ(std::count(t.begin(), t.end(), "stopOldSpec"), 1) << "from " << c;
    ASSERT_EQ(std::count(t.begin(), t.end(), "startNewSpec"), 1) << "from " << c;
    EXPECT_EQ(std::count(t.begin(), t.end(), "reconfigure"), 1) << "from " << c;
    const auto stop = std::find(t.begin(), t.end(), "stopOldSpec");
    const auto start = std::find(t.begin(), t.end(), "startNewSpec");
    for (auto it = t.begin(); it != t.end(); ++it) {
      if (it < stop) {
        EXPECT_NE(*it, "arrived[0]") << "from " << c;
      }
      if (it > stop && it < start) {
        EXPECT_NE(*it, "arrived[2]") << "from " << c;
      }
      if (it > start) {
        EXPECT_NE(*it, "arrived[3]") << "from " << c;
      }
    }
    EXPECT_GE(std::count(start, t.end(), "arrived[0]"), 3) << "from " << c;
    EXPECT_GE(std::count(start, t.end(), "arrived[1]"), 3) << "from " << c;
  }
}

TEST(ChainedUpdate, TheChainTheVehicleFlewIsVerifiedAndGivesTheSameUpdate) {
  Chain chain = synthesise_chain();
  auto from_model = synthesise_update_in_model(chain.model, "Update2");
  ASSERT_TRUE(from_model.ok() && from_model.value().outcome.update) << from_model.reason();
  ModelUpdateOptions options;
  options.first = &chain.first;
  options.flown = {chain.update1};
  options.deployed = &chain.update1.update_controller;
  auto flown = synthesise_update_in_model(chain.model, "Update2", options);
  ASSERT_TRUE(flown.ok()) << flown.reason();
  ASSERT_TRUE(flown.value().outcome.update.has_value()) << flown.value().outcome.reason();
  EXPECT_EQ(flown.value().outcome.update->update_id, from_model.value().outcome.update->update_id);
  EXPECT_NE(flown.value().note.find("verified as Update1"), std::string::npos) << flown.value().note;

  // A flown update that is not the model's Update1 (another mission change of the same controller).
  auto other = synthesise_update_in_model(chain.model, "Update2Unchained");
  ASSERT_TRUE(other.ok() && other.value().outcome.update) << other.reason();
  ModelUpdateOptions wrong = options;
  wrong.flown = {*other.value().outcome.update};
  wrong.deployed = &wrong.flown[0].update_controller;
  auto refused = synthesise_update_in_model(chain.model, "Update2", wrong);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.reason().find("is not a correct update Update1"), std::string::npos) << refused.reason();
}

TEST(ChainedUpdate, VerifierRefusesAStateMapThatIgnoresWhereTheVehicleIs) {
  Chain chain = synthesise_chain();
  auto problem = update_problem_from_model(chain.model, "Update2");
  ASSERT_TRUE(problem.ok()) << problem.reason();
  ASSERT_EQ(problem.value().problem.earlier.size(), 1u);
  auto solved = solve_update(problem.value().problem);
  ASSERT_TRUE(solved.ok() && solved.value().update);
  const ControllerUpdate good = *solved.value().update;
  EXPECT_TRUE(verify_update(problem.value().problem, good).ok());
  // Every state mapped as the completed state whose drone is at another cell than most: C'' then
  // assumes a position the vehicle is not at.
  const auto done = completed_states(chain.update1);
  const auto at = last_arrival(chain.update1);
  std::map<std::string, StateId> by_cell;
  for (StateId c : done) by_cell.emplace(at.at(c), c);
  ASSERT_GE(by_cell.size(), 2u);
  ControllerUpdate bad = good;
  bad.state_map = StateMap(std::vector<StateId>(good.state_map.size(), good.state_map.at(by_cell.begin()->second)));
  const auto report = verify_update(problem.value().problem, bad);
  EXPECT_FALSE(report.ok());
  EXPECT_FALSE(report.trace.empty());
  // The trace runs through the first update (its actions named for it) before this update's hot swap.
  EXPECT_NE(std::find(report.trace.begin(), report.trace.end(), "beginUpdate#1"), report.trace.end());
  EXPECT_NE(std::find(report.trace.begin(), report.trace.end(), "beginUpdate"), report.trace.end());
}

TEST(ChainedUpdate, RefusedWithTheReason) {
  Chain chain = synthesise_chain();
  // The vehicle runs Update1's C': an update written for the first mission's controller is refused.
  ModelUpdateOptions options;
  options.deployed = &chain.update1.update_controller;
  auto unchained = synthesise_update_in_model(chain.model, "Update2Unchained", options);
  ASSERT_FALSE(unchained.ok());
  EXPECT_NE(unchained.reason().find("names that updatingController as its oldController"), std::string::npos)
      << unchained.reason();
  // A chained update without the chain the vehicle flew.
  auto unknown = synthesise_update_in_model(chain.model, "Update2", options);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.reason().find("the updates the vehicle flew are not known"), std::string::npos) << unknown.reason();
  // oldGoal must be the goal the running update achieves.
  auto goal = synthesise_update_in_model(chain.model, "WrongGoal");
  ASSERT_FALSE(goal.ok());
  EXPECT_NE(goal.reason().find("its oldGoal must be NewSpec (it is OldSpec)"), std::string::npos) << goal.reason();
}

}  // namespace
}  // namespace ama::dcu
