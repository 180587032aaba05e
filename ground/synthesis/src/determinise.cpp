#include "ama/synthesis/determinise.hpp"

#include <algorithm>
#include <deque>
#include <map>

#include "ama/common/progress.hpp"

namespace ama::synthesis {

bool is_nondeterministic(const Lts& plant) {
  for (StateId s = 0; s < plant.num_states(); ++s) {
    const auto out = plant.out(s);
    for (std::size_t i = 1; i < out.size(); ++i)
      if (out[i].label == out[i - 1].label) return true;  // sorted and unique: same label, other target
  }
  return false;
}

Result<DeterminisedPlant> determinise_plant(const Lts& plant, const std::vector<bool>& controllable,
                                            std::size_t max_states) {
  using Set = std::vector<StateId>;
  std::map<Set, StateId> index;
  DeterminisedPlant out;
  std::deque<StateId> queue;
  std::vector<std::tuple<StateId, LabelId, StateId>> moves;
  constexpr StateId kError = 0xffffffffu;
  auto get = [&](Set s) -> StateId {
    auto [it, fresh] = index.emplace(s, static_cast<StateId>(out.members.size()));
    if (fresh) {
      out.members.push_back(std::move(s));
      queue.push_back(it->second);
    }
    return it->second;
  };
  get({plant.initial()});
  progress::Activity activity("building the controller's knowledge (subset construction)", "knowledge states");
  while (!queue.empty()) {
    activity.update(out.members.size());
    const StateId d = queue.front();
    queue.pop_front();
    if (out.members.size() > max_states)
      return Failure{"knowledge construction exceeds " + std::to_string(max_states) + " states"};
    const Set members = out.members[d];
    std::map<LabelId, std::pair<std::size_t, Set>> by_label;  // label -> (members offering it, targets)
    bool error = false;
    for (StateId s : members) {
      LabelId last = 0;
      bool any = false;
      for (const auto& e : plant.out(s)) {
        auto& entry = by_label[e.label];
        if (!any || e.label != last) ++entry.first;
        any = true;
        last = e.label;
        entry.second.push_back(e.target);
      }
    }
    (void)error;
    for (auto& [label, entry] : by_label) {
      const bool ctrl = label < controllable.size() && controllable[label];
      if (ctrl && entry.first != members.size()) continue;
      Set targets = std::move(entry.second);
      std::sort(targets.begin(), targets.end());
      targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
      const bool to_error = std::any_of(targets.begin(), targets.end(), [&](StateId t) { return plant.is_error(t); });
      moves.emplace_back(d, label, to_error ? kError : get(std::move(targets)));
    }
  }
  const bool has_error =
      std::any_of(moves.begin(), moves.end(), [](const auto& m) { return std::get<2>(m) == kError; });
  const auto n = out.members.size();
  LtsBuilder b(n + (has_error ? 1 : 0));
  b.set_initial(0);
  for (auto l : plant.alphabet()) b.add_label(l);
  if (has_error) {
    b.set_error_state(static_cast<StateId>(n));
    out.members.emplace_back();
  }
  for (auto& [from, label, to] : moves) b.add_transition(from, label, to == kError ? static_cast<StateId>(n) : to);
  out.lts = std::move(b).build();
  return out;
}

}  // namespace ama::synthesis
