#pragma once
// Checks of the built-in module kinds' parameters (internal to ama_station).
#include <string>
#include <vector>

#include "ama/common/json_input.hpp"

namespace ama::station {

/// The module kinds whose parameters the ground knows (onboard/modules' built-in registry).
const std::vector<std::string>& builtin_module_kinds();

/// Throws json_input::InputError, naming the path, when `parameters` of a module of a built-in
/// `kind` has an unknown key, a wrong type or a value out of range; refuses a kind one typo away
/// from a built-in one (at `kind_at`). Other kinds are not checked.
void check_module_parameters(const std::string& kind, const json_input::JsonAt& kind_at,
                             const json_input::JsonAt& parameters);

}  // namespace ama::station
