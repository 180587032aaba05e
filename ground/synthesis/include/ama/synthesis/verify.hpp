#pragma once
/// Verification of a synthesised controller against its game specification, by the independent
/// verifier (ama/verify): the closed loop controller || plant with the monitors and fluents of the
/// specification, explored explicitly; it does not use the game, the solver or its ranks.

#include <optional>
#include <string>

#include "ama/common/controller.hpp"
#include "ama/synthesis/game_spec.hpp"
#include "ama/verify/closed_loop.hpp"

namespace ama::synthesis {

using VerifyCheck = verify::Check;
using VerifyReport = verify::Report;
using verify::to_string;

/// The closed loop of `controller` with `spec`'s plant, monitors, fluents, assumptions and guarantees.
[[nodiscard]] verify::ClosedLoop closed_loop(const GameSpec& spec, const Controller& controller);

/// Checks `controller` against `spec` with the independent verifier: no ERROR, no deadlock, no
/// blocked uncontrollable action, and every cycle meeting all assumptions meets every guarantee.
/// Actions of the plant the controller does not name are not restricted by it.
[[nodiscard]] VerifyReport verify(const GameSpec& spec, const Controller& controller);

/// Whether a verification was made and every check held.
[[nodiscard]] bool verified(const std::optional<VerifyReport>& report);
/// A verification's outcome in one line, safe on an empty one: "not verified", "all checks hold
/// (N states)" or "CHECK: what failed".
[[nodiscard]] std::string describe(const std::optional<VerifyReport>& report);

}  // namespace ama::synthesis
