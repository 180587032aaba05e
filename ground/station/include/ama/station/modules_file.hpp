#pragma once
/// The bindings / modules file (what the Discretizer writes as `modules.json`): the hybrid modules a
/// mission needs, which actions each performs or reports (patterns, `*` matching one index), and
/// which modules an update binds and unbinds at `reconfigure`.
///
/// {"modules": [{"id": "motion", "kind": "grid_motion", "parameters": {...}, "actions": ["go[*]", "arrived[*]"]}],
///  "update_modules": {"bind": ["camera"], "unbind": []}}

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/module_parameters.hpp"
#include "ama/common/result.hpp"
#include "ama/common/vehicle_messages.hpp"

namespace ama::station {

/// The most cells a grid of a modules file may have (ama::kMaxGridCells).
using ama::kMaxGridCells;

/// One hybrid module of the mission.
struct ModuleSpec {
  std::string id;
  std::string kind;
  nlohmann::json parameters = nlohmann::json::object();
  std::vector<std::string> actions;  ///< action name patterns
};

/// The DCU's own actions: logical (no module performs them) in every modules file.
inline const std::vector<std::string> kDcuLogicalActions{"beginUpdate", "stopOldSpec", "reconfigure", "startNewSpec"};

struct ModulesFile {
  std::vector<ModuleSpec> modules;
  /// Patterns of the controllable actions that no module performs (bookkeeping actions that
  /// complete at once on board); the DCU actions (kDcuLogicalActions) are logical in any case.
  std::vector<std::string> logical;
  std::vector<std::string> update_bind;    ///< bound at an update's reconfigure
  std::vector<std::string> update_unbind;  ///< unbound at an update's reconfigure
  /// The module with id `id`, or nullptr.
  [[nodiscard]] const ModuleSpec* find(const std::string& id) const;
};

/// Parses a modules file: every module has a unique non-empty id and a kind; update modules name
/// modules of the file; the parameters of the built-in kinds (grid_motion, flight, spin, gimbal,
/// gripper, iterator, region_sensor, battery_monitor, safety, red_detector) are checked (keys,
/// types, ranges; docs/onboard.md lists them). Errors name the JSON path.
[[nodiscard]] Result<ModulesFile> modules_file_from_json(std::string_view text);
[[nodiscard]] Result<ModulesFile> read_modules_file(const std::filesystem::path& path);

/// Whether `action` matches `pattern`: literal characters match themselves, `*` matches one index
/// (a non-empty run of characters other than `[`, `]` and `.`). "go[*]" matches "go[3]", not "go[3][4]".
[[nodiscard]] bool action_matches(std::string_view pattern, std::string_view action);

/// The bindings of a deployed controller `c`: each action goes to the first module (in file
/// order) with a matching pattern, leaving out the modules that join only at an update's
/// reconfigure (`update_modules.bind`): the deployed controller cannot use them. Actions no
/// module matches stay unbound (they complete at once onboard).
[[nodiscard]] std::vector<ActionBinding> bindings_for(const Controller& c, const ModulesFile& file);
/// The bindings of an update controller: each action goes to every module with a matching
/// pattern, in file order. Onboard an action is performed by the first of its modules that is
/// bound, so an action of both workspaces (go[5] in the paper's Example 2) is flown by the old
/// motion module before the reconfigure and by the new one after.
[[nodiscard]] std::vector<ActionBinding> update_bindings_for(const Controller& c, const ModulesFile& file);

/// `c` with its bindings replaced by bindings_for(c, file); same id and hash.
[[nodiscard]] Controller with_bindings(const Controller& c, const ModulesFile& file);
/// `c` with its bindings replaced by update_bindings_for(c, file); same id and hash.
[[nodiscard]] Controller with_update_bindings(const Controller& c, const ModulesFile& file);

/// The controllable actions that `c` takes (label a transition) but that no binding of `c`
/// names and that are not logical (kDcuLogicalActions, or a pattern of `file.logical`), in
/// alphabet order. On board such an action would "complete" at once with nothing done.
[[nodiscard]] std::vector<std::string> unperformed_actions(const Controller& c, const ModulesFile& file);

/// The refusal for unperformed actions: lists them and says how to fix the modules file
/// (`what` names the controller, e.g. "controller OldController").
[[nodiscard]] std::string unperformed_message(const std::string& what, const std::vector<std::string>& actions,
                                              bool have_modules_file);

/// The modules `bindings` name, sorted and unique.
[[nodiscard]] std::vector<std::string> bound_module_ids(const std::vector<ActionBinding>& bindings);

/// The wire content of a module.
[[nodiscard]] ama::ModuleContent module_content(const ModuleSpec& m);

}  // namespace ama::station
