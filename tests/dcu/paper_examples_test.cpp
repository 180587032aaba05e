// The paper's examples as models (tests/dcu/models/), their updates synthesised and checked by
// following the update controller from every state the old controller can be in.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "ama/dcu/model_update.hpp"
#include "ama/synthesis/model_spec.hpp"

namespace ama::dcu {
namespace {

const std::string kModels = AMA_SOURCE_DIR "/tests/dcu/models/";

/// Follows `c` from `s`: at each step one outgoing move, chosen round-robin by a per-state counter
/// (so that repeated visits explore the other branches). Returns the actions taken.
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

std::size_t count(const std::vector<std::string>& t, const std::string& a) {
  return static_cast<std::size_t>(std::count(t.begin(), t.end(), a));
}

TEST(PaperExample3, ThetaEmptyIsUnrealizableAndSaysWhy) {
  auto model = lts::compile_model_file(kModels + "example3_surveillance.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "UpdEmpty");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  EXPECT_FALSE(o.realizable);
  EXPECT_TRUE(o.theta_given);
  // The update can never complete: switching needs a cell allowed by both missions.
  EXPECT_NE(o.reason().find("(4) update completion"), std::string::npos) << o.reason();
  ASSERT_TRUE(o.explanation.has_value());
  EXPECT_FALSE(o.explanation->trace.empty() && o.explanation->cycle.empty());
}

TEST(PaperExample3, BottomRowTransitionIsRealizableFromEveryState) {
  auto model = lts::compile_model_file(kModels + "example3_surveillance.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "UpdBottom");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const auto& u = *o.update;
  const auto& old = r.value().old_controller;
  ASSERT_EQ(u.state_map.size(), old.lts().num_states());
  EXPECT_EQ(o.unreachable_old_states, 0u);
  for (StateId c = 0; c < old.lts().num_states(); ++c) {
    const auto t = walk(u.update_controller, u.state_map.at(c), 200);
    EXPECT_EQ(count(t, "stopOldSpec"), 1u) << "from " << c;
    EXPECT_EQ(count(t, "startNewSpec"), 1u) << "from " << c;
    EXPECT_EQ(count(t, "reconfigure"), 1u) << "from " << c;
    const auto stop = std::find(t.begin(), t.end(), "stopOldSpec");
    const auto start = std::find(t.begin(), t.end(), "startNewSpec");
    // Before stopOldSpec: old no-fly zone respected. Between: only the bottom row. After: new zone.
    for (auto it = t.begin(); it != t.end(); ++it) {
      if (it < stop) {
        EXPECT_TRUE(*it != "arrived[1]" && *it != "arrived[3]" && *it != "arrived[5]") << *it << " from " << c;
      }
      if (it > stop && it < start && it->rfind("arrived", 0) == 0) {
        EXPECT_TRUE(*it == "arrived[4]" || *it == "arrived[5]") << *it << " from " << c;
      }
      if (it > start) {
        EXPECT_TRUE(*it != "arrived[0]" && *it != "arrived[2]" && *it != "arrived[4]") << *it << " from " << c;
      }
    }
    // The new patrol goes on: both cells visited again and again.
    const std::vector<std::string> after(start, t.end());
    EXPECT_GE(count(after, "arrived[3]"), 3u) << "from " << c;
    EXPECT_GE(count(after, "arrived[5]"), 3u) << "from " << c;
  }
  for (const char* f : {"TEST_OLD", "TEST_NEW", "TEST_SWITCH"}) {
    auto check = lts::check_assert(model, f, "UPDATE_BOTTOM");
    EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds) << f << ": " << check.message;
  }
}

TEST(PaperExample3, SameModelSameBytes) {
  auto a = lts::compile_model_file(kModels + "example3_surveillance.lts");
  auto b = lts::compile_model_file(kModels + "example3_surveillance.lts");
  auto ra = synthesise_update_in_model(a, "UpdBottom");
  auto rb = synthesise_update_in_model(b, "UpdBottom");
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_EQ(ra.value().outcome.update->update_controller.hash(), rb.value().outcome.update->update_controller.hash());
  EXPECT_EQ(ra.value().outcome.update->state_map, rb.value().outcome.update->state_map);
  EXPECT_EQ(ra.value().outcome.update->update_id, rb.value().outcome.update->update_id);
}

TEST(PaperExample3, DeployedControllerPinsTheStateMap) {
  auto model = lts::compile_model_file(kModels + "example3_surveillance.lts");
  auto old = synthesis::synthesise_in_model(model, "OldController");
  ASSERT_TRUE(old.ok() && old.value().realizable);
  const Controller deployed = *old.value().controller;
  auto fresh = lts::compile_model_file(kModels + "example3_surveillance.lts");
  ModelUpdateOptions opt;
  opt.deployed = &deployed;
  auto r = synthesise_update_in_model(fresh, "UpdBottom", opt);
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_TRUE(r.value().deployed_identical);
  EXPECT_EQ(r.value().outcome.update->old_controller_hash, deployed.hash());
  // A controller of another mission is refused, with the failed check.
  auto other = synthesis::synthesise_in_model(model, "NewController");
  ASSERT_TRUE(other.ok() && other.value().realizable);
  const Controller wrong = *other.value().controller;
  auto fresh2 = lts::compile_model_file(kModels + "example3_surveillance.lts");
  opt.deployed = &wrong;
  auto refused = synthesise_update_in_model(fresh2, "UpdBottom", opt);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.reason().find("does not match"), std::string::npos) << refused.reason();
}

}  // namespace
}  // namespace ama::dcu

namespace ama::dcu {
namespace {

TEST(PaperExample3, VerifierAcceptsTheUpdateAndCatchesATamperedStateMap) {
  auto model = lts::compile_model_file(kModels + "example3_surveillance.lts");
  auto problem = update_problem_from_model(model, "UpdBottom");
  ASSERT_TRUE(problem.ok()) << problem.reason();
  auto solved = solve_update(problem.value().problem);
  ASSERT_TRUE(solved.ok() && solved.value().realizable);
  const ControllerUpdate good = *solved.value().update;
  EXPECT_TRUE(verify_update(problem.value().problem, good).ok())
      << verify_update(problem.value().problem, good).message;
  // Map some old state where another one goes: the verifier must notice that this breaks a requirement.
  bool any_failure = false;
  for (StateId c = 0; c < good.state_map.size() && !any_failure; ++c) {
    ControllerUpdate one = good;
    std::vector<StateId> g = good.state_map.targets();
    for (StateId other = 0; other < g.size() && !any_failure; ++other) {
      if (g[other] == g[c]) continue;
      auto h = g;
      h[c] = g[other];
      one.state_map = StateMap(h);
      any_failure = !verify_update(problem.value().problem, one).ok();
    }
  }
  EXPECT_TRUE(any_failure) << "no wrong state map was caught";
  ControllerUpdate stale = good;
  stale.old_controller_hash = "sha256:" + std::string(64, '0');
  EXPECT_FALSE(verify_update(problem.value().problem, stale).ok());
}

}  // namespace
}  // namespace ama::dcu

namespace ama::dcu {
namespace {

TEST(PaperExample2, ReconfigureOnlyInASharedCellThenTheNewModuleDelivers) {
  auto model = lts::compile_model_file(kModels + "example2_reconfiguring_delivery.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "Upd");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  // Old cell 2 is split into 10 and 11: where the drone lands is the environment's choice.
  EXPECT_FALSE(o.warnings.empty());
  const auto& u = *o.update;
  int located = 0;
  for (StateId c = 0; c < r.value().old_controller.lts().num_states(); ++c) {
    const auto t = walk(u.update_controller, u.state_map.at(c), 200);
    const auto reconf = std::find(t.begin(), t.end(), "reconfigure");
    ASSERT_NE(reconf, t.end()) << "from " << c;
    EXPECT_EQ(count(t, "reconfigure"), 1u);
    // The last arrival before reconfigure is a shared cell.
    for (auto it = std::make_reverse_iterator(reconf); it != t.rend(); ++it)
      if (it->rfind("arrived[", 0) == 0) {
        EXPECT_TRUE(*it == "arrived[2]" || *it == "arrived[5]") << *it << " before reconfigure, from " << c;
        ++located;
        break;
      }
    // Afterwards: only new cells, and p4 delivered again and again from D (9) to 6.
    const std::vector<std::string> after(reconf, t.end());
    for (const auto& a : after)
      for (const char* old_only : {"arrived[0]", "arrived[1]", "arrived[3]", "arrived[4]"})
        EXPECT_NE(a, old_only) << "from " << c;
    EXPECT_GE(count(after, "grab[4]"), 2u) << "from " << c;
    EXPECT_GE(count(after, "release[4]"), 2u) << "from " << c;
    EXPECT_GE(count(after, "arrived[9]"), 2u) << "from " << c;
  }
  EXPECT_GT(located, 0);
  for (const char* f : {"TEST_SWITCH", "TEST_NEW", "TEST_RECONF_SHARED"}) {
    auto check = lts::check_assert(model, f, "UPDATE_CONTROLLER");
    EXPECT_EQ(check.verdict, lts::AssertCheck::Verdict::holds) << f << ": " << check.message;
  }
}

}  // namespace
}  // namespace ama::dcu

namespace ama::dcu {
namespace {

/// Runs the old controller from its initial state and returns the state reached right after the
/// first `action` that follows `after` (e.g. the go[2] after grab[3]: flying to C with p1 and p3).
StateId old_state_after(const Controller& c, const std::string& after, const std::string& action) {
  StateId s = c.lts().initial();
  bool armed = false;
  for (int i = 0; i < 200; ++i) {
    const auto out = c.lts().out(s);
    if (out.empty()) break;
    const std::string name = c.alphabet().name(out[0].label);
    s = out[0].target;
    if (armed && name == action) return s;
    if (name == after) armed = true;
  }
  ADD_FAILURE() << "the old controller never does " << action << " after " << after;
  return c.lts().initial();
}

/// Checks the new delivery rules on the part of `t` after startNewSpec: p1 and p3 released at D
/// (3), p2 at B (1); returns how many deliveries were seen.
int check_new_deliveries(const std::vector<std::string>& t) {
  const auto start = std::find(t.begin(), t.end(), "startNewSpec");
  if (start == t.end()) return -1;
  std::string at = "?";
  for (auto it = t.begin(); it != t.end(); ++it) {
    if (it->rfind("arrived[", 0) == 0) at = it->substr(8, 1);
    if (it <= start) continue;
    if (*it == "release[1]" || *it == "release[3]") {
      EXPECT_EQ(at, "3") << *it;
    }
    if (*it == "release[2]") {
      EXPECT_EQ(at, "1") << *it;
    }
  }
  return static_cast<int>(count({start, t.end()}, "release[1]") + count({start, t.end()}, "release[2]") +
                          count({start, t.end()}, "release[3]"));
}

TEST(PaperExample1, OneUpdateWorksBeforeAndAfterReachingC) {
  auto model = lts::compile_model_file(kModels + "example1_delivery.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "Upd");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const Controller& old = r.value().old_controller;
  const StateId before_c = old_state_after(old, "grab[3]", "go[2]");  // flying to C with p1 and p3
  const StateId after_c = old_state_after(old, "grab[2]", "go[0]");   // left C with p2, flying to A
  const auto& u = *o.update;
  EXPECT_NE(u.state_map.at(before_c), u.state_map.at(after_c));
  for (StateId s : {before_c, after_c}) {
    const auto t = walk(u.update_controller, u.state_map.at(s), 120);
    EXPECT_GE(check_new_deliveries(t), 6) << "from old state " << s;
  }
}

TEST(PaperExample1, CarryLimitDelaysTheSwitch) {
  auto model = lts::compile_model_file(kModels + "example1_delivery.lts");
  ASSERT_TRUE(model.ok());
  auto r = synthesise_update_in_model(model, "UpdLimit");
  ASSERT_TRUE(r.ok()) << r.reason();
  const auto& o = r.value().outcome;
  ASSERT_TRUE(o.realizable) << o.reason();
  ASSERT_TRUE(ama::synthesis::verified(o.verification)) << ama::synthesis::describe(o.verification);
  const Controller& old = r.value().old_controller;
  const StateId before_c = old_state_after(old, "grab[3]", "go[2]");
  const auto t = walk(o.update->update_controller, o.update->state_map.at(before_c), 160);
  const auto start = std::find(t.begin(), t.end(), "startNewSpec");
  ASSERT_NE(start, t.end());
  // At C it must first complete the old deliveries of p1 and p3 (under the new mission alone it could
  // neither drop them at C nor take p2 as well), and only then switch.
  const std::vector<std::string> before(t.begin(), start);
  EXPECT_EQ(count(before, "release[1]"), 1u);
  EXPECT_EQ(count(before, "release[3]"), 1u);
  EXPECT_NE(std::find(t.begin(), start, "arrived[2]"), start);
  EXPECT_GE(check_new_deliveries(t), 6);
  // Never three packages at once after the switch.
  int held = 0;
  for (auto it = t.begin(); it != t.end(); ++it) {
    if (it->rfind("grab", 0) == 0) ++held;
    if (it->rfind("release", 0) == 0) --held;
    if (it > start) {
      EXPECT_LE(held, 2);
    }
  }
}

}  // namespace
}  // namespace ama::dcu
