#pragma once
/// Explanations of unrealizable games in model vocabulary.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ama/synthesis/gr1.hpp"

namespace ama::synthesis {

/// Why no controller exists, and a play of the environment's counter-strategy that shows it.
struct Unrealizability {
  LossKind kind = LossKind::none;
  std::string failed_part;         ///< "safety", or the name of the guarantee that fails
  std::vector<std::string> trace;  ///< action names from the initial state
  std::vector<std::string> cycle;  ///< for liveness: actions repeated forever after `trace`
  std::string ending;              ///< for safety: "ERROR (...)" or "dead end"
  /// For safety: the index in GameSpec::monitors of the property whose ERROR ends the play.
  std::optional<std::size_t> error_monitor;
  /// Which requirements are to blame, in model vocabulary (see diagnose_unrealizable), e.g.
  /// "the liveness goal Visit (At[5]) cannot be met under safety NoFly"; empty when not diagnosed.
  std::string culprits;
  /// One paragraph for people, e.g. "safety: the environment can force ERROR: a, b -> ERROR".
  [[nodiscard]] std::string summary() const;
};

/// Explains why `solution` does not contain the initial state. The play follows the
/// environment's winning strategy with controller choices taken in label order; for liveness,
/// environment choices prefer reaching the assumptions in turn, so the cycle meets them all
/// where the game allows. `spec` (optional) names the monitor behind an ERROR.
[[nodiscard]] Unrealizability explain_unrealizable(const BuiltGame& built, const Gr1Solution& solution,
                                                   const GameSpec* spec = nullptr);

/// Names the requirements of an unrealizable `spec` that are to blame, by solving smaller games:
/// each guarantee alone (with every safety property), then, for a guarantee that fails alone, the
/// game without each safety property in turn; without guarantees, each safety property's removal.
/// Guarantees are named with their formula over fluents. Empty when `spec` is realizable or no
/// single requirement can be named. Solves a few games per guarantee and safety property;
/// `max_games` bounds them. A spec given as parts (GameSpec::plant_parts) is diagnosed on the fly:
/// each smaller game explored from its initial state until decided, within `max_states` game
/// states (0: no bound); a game that passes it ends the diagnosis with what was found before.
[[nodiscard]] std::string diagnose_unrealizable(const GameSpec& spec, std::size_t max_games = 64,
                                                std::size_t max_states = 0);

/// diagnose_unrealizable's finding, with the requirements it names as indices.
struct Diagnosis {
  std::string text;                ///< as diagnose_unrealizable returns it
  std::vector<std::size_t> goals;  ///< the liveness goals (GameSpec::guarantees) that cannot be met
  /// The safety monitors (GameSpec::monitors) to blame, one list a finding, in the order named.
  std::vector<std::vector<std::size_t>> safety;
  bool goals_together = false;  ///< each goal can be met alone, but not all together
};
[[nodiscard]] Diagnosis diagnose(const GameSpec& spec, std::size_t max_games = 64, std::size_t max_states = 0);

}  // namespace ama::synthesis
