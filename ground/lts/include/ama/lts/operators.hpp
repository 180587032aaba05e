#pragma once
/// LTS operators as free functions over ama::Lts. Labels are ids of one shared Alphabet.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/alphabet.hpp"
#include "ama/common/lts.hpp"
#include "ama/common/result.hpp"

namespace ama::lts {

/// Parallel composition: shared labels (in both alphabets) synchronise, the others interleave;
/// `tau` never synchronises. Only reachable states are built; any ERROR component makes the
/// product state ERROR (a single error state). Fails when more than `max_states` states arise.
/// `what` names the work in progress lines and budget messages (ama/common/progress.hpp).
Result<Lts> compose(const std::vector<const Lts*>& parts, LabelId tau, std::size_t max_states = 20'000'000,
                    const std::string& what = "composing");

/// Hides `labels` (sorted or not): their transitions become `tau`, they leave the alphabet.
[[nodiscard]] Lts hide(const Lts& lts, const std::vector<LabelId>& labels, LabelId tau);
/// Keeps only `labels` visible (FSP interface `@{...}`); tau stays.
[[nodiscard]] Lts restrict_to(const Lts& lts, const std::vector<LabelId>& labels, LabelId tau);
/// Relabels: each (from, to) pair maps label `from` to `to`; a label may map to several (duplicating edges).
[[nodiscard]] Lts relabel(const Lts& lts, const std::vector<std::pair<LabelId, LabelId>>& mapping);
/// Adds labels to the alphabet without transitions (FSP `+{...}`).
[[nodiscard]] Lts extend_alphabet(const Lts& lts, const std::vector<LabelId>& labels);
/// Priority: `high` true is FSP `<<{S}` (where an S action is enabled, only S actions remain);
/// false is `>>{S}` (S actions are taken only where nothing else is enabled). Reachable part kept.
[[nodiscard]] Lts prioritise(const Lts& lts, const std::vector<LabelId>& labels, bool high);
/// Subset construction (tau as an ordinary label unless `tau_closure`); an ERROR state reached
/// in a subset makes that subset ERROR.
[[nodiscard]] Lts determinise(const Lts& lts, LabelId tau, bool tau_closure);
/// Minimisation modulo strong bisimulation, or weak bisimulation (observational equivalence, tau
/// abstracted) when the Lts has tau transitions, as LTSA's `minimal`. Reachable part only.
[[nodiscard]] Lts minimise(const Lts& lts, LabelId tau);
/// FSP `property P`: determinise, then every label of the alphabet not enabled in a state leads to ERROR.
[[nodiscard]] Lts make_property(const Lts& lts, LabelId tau);
/// The reachable part, states renumbered in BFS order from the initial state (ERROR kept if reachable).
[[nodiscard]] Lts reachable_part(const Lts& lts);
/// Whether the error state is reachable from the initial state.
[[nodiscard]] bool error_reachable(const Lts& lts);

}  // namespace ama::lts
