#pragma once
/// Zero-time loops: a controller that can cycle forever through actions that take no time on
/// board (bookkeeping, iterator and region-sensor questions and answers) runs at full speed on
/// the vehicle without ever waiting for the physical world.
///
/// Which actions take no time:
/// - with a modules file: the actions bound to no module (logical or DCU actions), and those bound
///   only to modules of the zero-time kinds (kZeroTimeKinds: `iterator`, `region_sensor`, which
///   answer at once). Uncontrollable actions that no module reports never happen on board and
///   are not counted.
/// - without one (`synth` without --modules): the DCU actions and the vocabulary of the zero-time
///   built-in modules: has_next, yes_next, no_next, remove_next, reset_iterator, is_next_in_R,
///   yes_next_in_R, no_next_in_R.
/// A zero-time loop is a cycle of the controller's Lts (reachable, since every state of a
/// controller is) whose every transition is such an action.

#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/station/modules_file.hpp"

namespace ama::station {

/// The module kinds whose actions answer at once.
inline const std::vector<std::string> kZeroTimeKinds{"iterator", "region_sensor"};

/// Whether `action` takes no time by the vocabulary of the zero-time built-in modules and the DCU.
[[nodiscard]] bool zero_time_by_name(const std::string& action);

/// A zero-time loop of `c`: the actions along one cycle, in order, starting at the state of the
/// cycle closest to the initial state; nullopt when there is none. With `file`, the bindings of
/// `c` decide (bind `c` first: with_bindings / with_update_bindings); without, the vocabulary.
[[nodiscard]] std::optional<std::vector<std::string>> zero_time_loop(const Controller& c, const ModulesFile* file);

/// "controller X can cycle forever through actions that take no time on board: a, b, a"
[[nodiscard]] std::string zero_time_message(const std::string& what, const std::vector<std::string>& loop);

}  // namespace ama::station
