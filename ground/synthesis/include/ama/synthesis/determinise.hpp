#pragma once
/// Plants with nondeterministic moves, made deterministic for a game: the controller knows the set of
/// states the plant may be in (a knowledge-based subset construction).

#include <vector>

#include "ama/common/lts.hpp"
#include "ama/common/result.hpp"

namespace ama::synthesis {

struct DeterminisedPlant {
  Lts lts;                                    ///< deterministic; its error state is ERROR
  std::vector<std::vector<StateId>> members;  ///< plant states each state stands for (empty for ERROR)
};

/// Whether some state has two moves with one label to different targets.
[[nodiscard]] bool is_nondeterministic(const Lts& plant);

/// States are sets of plant states reached by the same labels. An uncontrollable label is possible
/// when some member offers it (the environment may take it); a controllable one only when every
/// member offers it (the controller must be able to issue it whatever the actual state). The
/// successor is the union of the members' targets, or ERROR when one of them is ERROR.
/// Fails beyond `max_states` sets.
[[nodiscard]] Result<DeterminisedPlant> determinise_plant(const Lts& plant, const std::vector<bool>& controllable,
                                                          std::size_t max_states = 20'000'000);

}  // namespace ama::synthesis
