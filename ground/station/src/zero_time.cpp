#include "ama/station/zero_time.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <set>

namespace ama::station {

bool zero_time_by_name(const std::string& action) {
  static const std::set<std::string> names{"has_next", "yes_next", "no_next", "remove_next", "reset_iterator"};
  if (names.count(action)) return true;
  if (std::find(kDcuLogicalActions.begin(), kDcuLogicalActions.end(), action) != kDcuLogicalActions.end()) return true;
  for (const char* prefix : {"is_next_in_", "yes_next_in_", "no_next_in_"}) {
    const std::string p(prefix);
    if (action.size() > p.size() && action.compare(0, p.size(), p) == 0) return true;
  }
  return false;
}

namespace {

/// The labels of `c` that take no time.
std::vector<bool> zero_time_labels(const Controller& c, const ModulesFile* file) {
  std::vector<bool> zero(c.alphabet().size(), false);
  if (!file) {
    for (LabelId l = 0; l < c.alphabet().size(); ++l) zero[l] = zero_time_by_name(c.alphabet().name(l));
    return zero;
  }
  std::map<std::string, std::vector<std::string>> kinds;  // action -> kinds of its modules
  for (const auto& b : c.bindings()) {
    const auto* m = file->find(b.module);
    kinds[b.action].push_back(m ? m->kind : std::string());
  }
  for (LabelId l = 0; l < c.alphabet().size(); ++l) {
    const auto it = kinds.find(c.alphabet().name(l));
    if (it == kinds.end()) {
      zero[l] = c.controllable(l);  // performed by nothing: completes at once; unreported events never happen
      continue;
    }
    zero[l] = std::all_of(it->second.begin(), it->second.end(), [](const std::string& k) {
      return std::find(kZeroTimeKinds.begin(), kZeroTimeKinds.end(), k) != kZeroTimeKinds.end();
    });
  }
  return zero;
}

}  // namespace

std::optional<std::vector<std::string>> zero_time_loop(const Controller& c, const ModulesFile* file) {
  const auto& lts = c.lts();
  const std::size_t n = lts.num_states();
  if (n == 0) return std::nullopt;
  const auto zero = zero_time_labels(c, file);
  // States in breadth-first order from the initial state, so that the loop reported is one close to it.
  std::vector<StateId> order;
  std::vector<bool> seen(n, false);
  std::deque<StateId> queue{lts.initial()};
  seen[lts.initial()] = true;
  while (!queue.empty()) {
    const StateId s = queue.front();
    queue.pop_front();
    order.push_back(s);
    for (const auto& e : lts.out(s))
      if (!seen[e.target]) {
        seen[e.target] = true;
        queue.push_back(e.target);
      }
  }
  // Depth-first search of the zero-time subgraph; a back edge closes a cycle.
  enum class Colour : unsigned char { unseen, on_path, done };
  std::vector<Colour> colour(n, Colour::unseen);
  struct Frame {
    StateId state;
    std::size_t next_edge;
    LabelId via;  // the label that entered this state
  };
  for (const StateId root : order) {
    if (colour[root] != Colour::unseen) continue;
    std::vector<Frame> path{{root, 0, 0}};
    colour[root] = Colour::on_path;
    while (!path.empty()) {
      auto& top = path.back();
      const auto edges = lts.out(top.state);
      if (top.next_edge == edges.size()) {
        colour[top.state] = Colour::done;
        path.pop_back();
        continue;
      }
      const Edge e = edges[top.next_edge++];
      if (!zero[e.label] || lts.is_error(e.target)) continue;
      if (colour[e.target] == Colour::on_path) {
        std::vector<std::string> loop;
        std::size_t i = 0;
        while (path[i].state != e.target) ++i;
        for (std::size_t k = i + 1; k < path.size(); ++k) loop.push_back(c.alphabet().name(path[k].via));
        loop.push_back(c.alphabet().name(e.label));
        return loop;
      }
      if (colour[e.target] == Colour::unseen) {
        colour[e.target] = Colour::on_path;
        path.push_back({e.target, 0, e.label});
      }
    }
  }
  return std::nullopt;
}

std::string zero_time_message(const std::string& what, const std::vector<std::string>& loop) {
  std::string cycle;
  for (std::size_t i = 0; i < loop.size() && i < 20; ++i) cycle += (i ? ", " : "") + loop[i];
  if (loop.size() > 20) cycle += ", ... (" + std::to_string(loop.size()) + " actions)";
  return what + " can cycle forever through actions that take no time on board: " + cycle + ", " + loop.front() +
         ", ... (no physical module completes anything on this cycle; the vehicle would run it at full speed)";
}

}  // namespace ama::station
