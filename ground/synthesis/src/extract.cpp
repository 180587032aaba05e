#include "ama/synthesis/extract.hpp"

#include <algorithm>

#include "game_detail.hpp"
#include "huge_pages.hpp"

namespace ama::synthesis {

Result<detail::ControllerActions> detail::controller_actions(const Game& game,
                                                             const std::vector<LabelId>& plant_alphabet) {
  // The plant's labels in id order.
  std::vector<LabelId> labels(plant_alphabet);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  ControllerActions named;
  named.to_local.assign(game.alphabet().size(), kNotAnAction);
  for (LabelId l : labels) {
    if (l >= game.alphabet().size()) return Failure{"plant label outside the game's alphabet"};
    named.to_local[l] = named.actions.intern(game.alphabet().name(l));
    named.flags.push_back(game.controllable(l));
  }
  return named;
}

Result<ExtractedController> extract_controller(const Game& game, const Gr1Solution& solution, const std::string& name,
                                               const std::vector<LabelId>& plant_alphabet) {
  if (!solution.realizable(game)) return Failure{"the game is not realizable: no controller"};
  const std::size_t k = solution.rank.size();
  const auto& goals = game.guarantees();
  auto update = [&](StateId s, std::size_t m) -> std::size_t {
    if (goals.empty()) return 0;
    return goals[m].test(s) ? (m + 1) % k : m;
  };

  auto named = detail::controller_actions(game, plant_alphabet);
  if (!named) return Failure{named.reason()};
  auto& [actions, flags, to_local] = named.value();

  // (game state, memory) -> controller state, as one flat array of k * n entries.
  std::vector<StateId> index;
  detail::assign_huge(index, k * game.num_states(), StateId{0xFFFFFFFFU});
  std::vector<std::pair<StateId, std::uint32_t>> states;  // (game state, memory) by controller id
  auto intern = [&](StateId s, std::size_t m) -> StateId {
    StateId& slot = index[m * game.num_states() + s];
    if (slot == 0xFFFFFFFFU) {
      slot = static_cast<StateId>(states.size());
      states.emplace_back(s, static_cast<std::uint32_t>(m));
    }
    return slot;
  };
  const StateId s0 = game.initial();
  intern(s0, update(s0, 0));
  LtsBuilder builder;
  for (LabelId l = 0; l < actions.size(); ++l) builder.add_label(l);
  std::size_t transitions = 0;
  for (std::size_t c = 0; c < states.size(); ++c) {
    const auto [s, m] = states[c];
    const auto& rank = solution.rank[m];
    const auto out = game.out(s);
    auto emit = [&](const Edge& e) -> bool {
      if (!solution.winning.test(e.target) || to_local[e.label] == detail::kNotAnAction) return false;
      const StateId t = intern(e.target, update(e.target, m));
      builder.add_transition(static_cast<StateId>(c), to_local[e.label], t);
      ++transitions;
      return true;
    };
    if (game.owner(s) == Owner::environment) {
      for (const auto& e : out)
        if (!emit(e)) return Failure{"internal: the strategy leaves the winning region at an environment state"};
    } else {
      const Edge* best = nullptr;
      for (const auto& e : out)
        if (rank[e.target] != Gr1Solution::kInfinite && (!best || rank[e.target] < rank[best->target])) best = &e;
      if (!best || !emit(*best)) return Failure{"internal: no winning move at a controller state"};
    }
  }
  builder.ensure_states(states.size());
  builder.set_initial(0);
  ExtractedController result;
  result.states = states.size();
  result.transitions = transitions;
  auto made = Controller::make(name, std::move(actions), std::move(flags), std::move(builder).build());
  if (!made) return Failure{made.reason()};
  result.controller = std::move(made).value();
  return result;
}

}  // namespace ama::synthesis
