#pragma once
// Checks of the built-in module kinds' parameters (onboard/modules reads them when a module is
// bound): the ground runs them when it reads a modules file, the vehicle when a module package
// arrives, so that a bad value is refused with its JSON path before anything is stored.
#include <cstdint>
#include <string>
#include <vector>

#include "ama/common/json_input.hpp"

namespace ama {

/// The most cells a grid may have (columns x rows; cell numbers below it), as for a mission's grid:
/// cell numbers stay far from 32-bit overflow.
inline constexpr std::uint32_t kMaxGridCells = 4'000'000;

/// The module kinds whose parameters the ground knows (onboard/modules' built-in registry).
const std::vector<std::string>& builtin_module_kinds();

/// Throws json_input::InputError, naming the path, when `parameters` of a module of a built-in
/// `kind` has an unknown key, a wrong type or a value out of range; refuses a kind one typo away
/// from a built-in one (at `kind_at`). Other kinds are not checked.
void check_module_parameters(const std::string& kind, const json_input::JsonAt& kind_at,
                             const json_input::JsonAt& parameters);

}  // namespace ama
