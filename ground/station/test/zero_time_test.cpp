#include "ama/station/zero_time.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace ama::station {
namespace {

struct T {
  StateId from;
  std::string label;
  StateId to;
};

/// A controller over `labels` (name, controllable) with the transitions `ts`.
Controller make(const std::vector<std::pair<std::string, bool>>& labels, const std::vector<T>& ts, std::size_t states) {
  Alphabet alpha;
  std::vector<bool> ctrl;
  for (const auto& [n, c] : labels) {
    alpha.intern(n);
    ctrl.push_back(c);
  }
  LtsBuilder b(states);
  for (const auto& t : ts) b.add_transition(t.from, *alpha.find(t.label), t.to);
  return Controller::make("C", std::move(alpha), std::move(ctrl), std::move(b).build()).value();
}

const std::vector<std::pair<std::string, bool>> kLabels{
    {"has_next", true},    {"yes_next", false},      {"no_next", false}, {"go[1]", true},
    {"arrived[1]", false}, {"reset_iterator", true}, {"log", true}};

TEST(ZeroTime, AHasNextNoNextLoopIsFound) {
  // 0 -has_next-> 1 -no_next-> 0, 1 -yes_next-> 2 -go[1]-> 3 -arrived[1]-> 0
  const auto c = make(
      kLabels, {{0, "has_next", 1}, {1, "no_next", 0}, {1, "yes_next", 2}, {2, "go[1]", 3}, {3, "arrived[1]", 0}}, 4);
  const auto loop = zero_time_loop(c, nullptr);
  ASSERT_TRUE(loop.has_value());
  EXPECT_EQ(*loop, (std::vector<std::string>{"has_next", "no_next"}));
  const auto msg = zero_time_message("controller C", *loop);
  EXPECT_NE(msg.find("controller C can cycle forever through actions that take no time on board: has_next, no_next, "
                     "has_next, ..."),
            std::string::npos)
      << msg;
}

TEST(ZeroTime, AResetIteratorSelfLoopIsFound) {
  const auto c = make(kLabels, {{0, "go[1]", 1}, {1, "arrived[1]", 2}, {2, "reset_iterator", 2}, {2, "go[1]", 1}}, 3);
  const auto loop = zero_time_loop(c, nullptr);
  ASSERT_TRUE(loop.has_value());
  EXPECT_EQ(*loop, std::vector<std::string>{"reset_iterator"});
}

TEST(ZeroTime, ACycleThroughAPhysicalActionIsNot) {
  // no_next leads to a flight: every cycle has go[1] / arrived[1].
  const auto c = make(
      kLabels, {{0, "has_next", 1}, {1, "no_next", 2}, {1, "yes_next", 2}, {2, "go[1]", 3}, {3, "arrived[1]", 0}}, 4);
  EXPECT_FALSE(zero_time_loop(c, nullptr).has_value());
}

TEST(ZeroTime, WithAModulesFileTheBindingsDecide) {
  // log -> go[1] -> arrived[1] -> log ...: a real cycle; log -> log: a loop of a logical action.
  const auto c = make(kLabels, {{0, "log", 1}, {1, "go[1]", 2}, {2, "arrived[1]", 0}, {1, "log", 1}}, 3);
  EXPECT_FALSE(zero_time_loop(c, nullptr).has_value()) << "log is no built-in zero-time action by name";
  auto f = modules_file_from_json(R"({"modules": [
      {"id": "motion", "kind": "grid_motion", "parameters": {"cell_size": 10, "columns": 2, "rows": 1, "altitude": 5},
       "actions": ["go[*]", "arrived[*]"]},
      {"id": "it", "kind": "iterator", "parameters": {"locations": [1]}, "actions": ["has_next", "yes_next", "no_next"]}],
      "logical": ["log"]})")
               .value();
  const auto bound = with_bindings(c, f);
  const auto loop = zero_time_loop(bound, &f);
  ASSERT_TRUE(loop.has_value());
  EXPECT_EQ(*loop, std::vector<std::string>{"log"});
  // An iterator-bound has_next / no_next loop is zero time; the same actions bound to a flight
  // module (a module that takes time) are not.
  const auto it = make(kLabels, {{0, "has_next", 1}, {1, "no_next", 0}}, 2);
  EXPECT_TRUE(zero_time_loop(with_bindings(it, f), &f).has_value());
  auto g = modules_file_from_json(R"({"modules": [
      {"id": "slow", "kind": "safety", "actions": ["has_next", "no_next"]}]})")
               .value();
  EXPECT_FALSE(zero_time_loop(with_bindings(it, g), &g).has_value());
}

}  // namespace
}  // namespace ama::station
