#include <algorithm>

#include "ama/logic/automata.hpp"

namespace ama::logic {

FluentTracker::FluentTracker(const std::vector<Fluent>& fluents, std::vector<std::uint32_t> tracked,
                             std::vector<std::vector<LabelId>> action_sets, const std::vector<LabelId>& universe) {
  const std::size_t slots = tracked.size() + action_sets.size();
  initially_.assign(slots, false);
  fluent_slots_ = tracked.size();
  LabelId max_label = 0;
  for (auto l : universe) max_label = std::max(max_label, l);
  for (auto fi : tracked) {
    for (auto l : fluents[fi].initiating) max_label = std::max(max_label, l);
    for (auto l : fluents[fi].terminating) max_label = std::max(max_label, l);
  }
  for (const auto& set : action_sets)
    for (auto l : set) max_label = std::max(max_label, l);
  effects_.assign(static_cast<std::size_t>(max_label) + 1, {});
  auto set_effect = [&](LabelId l, std::uint32_t slot, bool value) {
    auto& v = effects_[l];
    for (auto& p : v)
      if (p.first == slot) {
        p.second = p.second || value;  // initiating wins over terminating
        return;
      }
    v.emplace_back(slot, value);
  };
  for (std::uint32_t s = 0; s < tracked.size(); ++s) {
    const Fluent& f = fluents[tracked[s]];
    initially_[s] = f.initially;
    for (auto l : f.terminating) set_effect(l, s, false);
    for (auto l : f.initiating) set_effect(l, s, true);
  }
  for (std::uint32_t k = 0; k < action_sets.size(); ++k) {
    const auto slot = static_cast<std::uint32_t>(tracked.size() + k);
    for (auto l : universe) set_effect(l, slot, false);
    for (auto l : action_sets[k]) set_effect(l, slot, true);
  }
}

void FluentTracker::stutter(std::vector<bool>& values) const {
  for (std::size_t i = fluent_slots_; i < values.size(); ++i) values[i] = false;
}

void FluentTracker::step(std::vector<bool>& values, LabelId label) const {
  if (label >= effects_.size()) return;
  for (const auto& [slot, v] : effects_[label]) values[slot] = v;
}

}  // namespace ama::logic
