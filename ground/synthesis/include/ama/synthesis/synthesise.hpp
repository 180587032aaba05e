#pragma once
/// The whole pipeline: build the game, solve it, extract and verify a controller or explain why none exists.

#include <optional>
#include <string>

#include "ama/synthesis/explain.hpp"
#include "ama/synthesis/extract.hpp"
#include "ama/synthesis/game.hpp"
#include "ama/synthesis/gr1.hpp"
#include "ama/synthesis/verify.hpp"

namespace ama::synthesis {

struct SynthesisOutcome {
  bool realizable = false;
  std::size_t game_states = 0;
  std::size_t game_transitions = 0;
  std::size_t controller_states = 0;
  std::size_t controller_transitions = 0;
  std::optional<Controller> controller;        ///< when realizable
  std::optional<Unrealizability> explanation;  ///< when not
  std::optional<VerifyReport> verification;    ///< when realizable and verification was asked
  double build_seconds = 0;
  double solve_seconds = 0;
  double extract_seconds = 0;
  std::size_t game_bytes = 0;
  std::size_t solver_rounds = 0;      ///< rounds of the outer fixpoint
  std::size_t solver_iterations = 0;  ///< inner iterations, summed over rounds and guarantees
  /// How the game was built: "monolithic" (from the composed plant) or "on-the-fly" (from the
  /// plant's parts, explored from the initial state until its answer is known).
  std::string strategy = "monolithic";
  std::size_t states_expanded = 0;  ///< on the fly: game states whose moves were generated
  std::size_t game_solves = 0;      ///< on the fly: games solved on the explored part
  std::string note;                 ///< e.g. why the monolithic path was taken instead
  /// On the fly: the classes of interchangeable parts explored as one (empty: none; see
  /// SynthesisOptions::symmetry), and the controller's states over one state per class of
  /// symmetric states (controller_states counts it on the composition's own states).
  std::string symmetry;
  std::size_t symmetric_controller_states = 0;
  /// "realizable" or the explanation's summary.
  [[nodiscard]] std::string reason() const;
};

/// How a model's controller is synthesised (synthesise_in_model).
enum class Strategy {
  automatic,   ///< `heuristic` definitions on the fly, `controller` ones monolithic
  monolithic,  ///< compose the plant, build the whole game, solve it
  on_the_fly,  ///< explore the composition of the plant's parts from the initial state
};

struct SynthesisOptions {
  bool verify = true;  ///< run the independent verifier on the controller
  ProgressFn progress;
  Strategy strategy = Strategy::automatic;
  /// On the fly: expand first the frontier state closest to the liveness goals (by the parts'
  /// distances to the actions that make them true), else breadth-first.
  bool guided = true;
  std::size_t max_states = 0;  ///< on the fly: fail beyond this many game states (0: no limit but 2^32)
  /// On the fly: while the games solved so far sum to at most this many times the explored states,
  /// a round expands only the frontier states the strategy reaches; past that (and always when 0),
  /// it also grows the explored part by an eighth, best first. For games whose winning region is a
  /// small part of what the environment can reach (update games: docs/dcu.md), the strategy's
  /// frontier alone finds it in far fewer states; for the DCS families it costs more solves.
  std::size_t focus_work = 0;
  /// For an unrealizable answer, name the requirements to blame (Unrealizability::culprits) by
  /// solving smaller games (diagnose_unrealizable), when the game has at most a million states.
  bool diagnose = true;
  /// On the fly: where the composition has interchangeable parts (copies of one process, each
  /// with its own actions, that every other part, monitor, fluent and the controllable actions
  /// treat alike), explore one state per class of symmetric states (they win or lose together);
  /// the controller is then unfolded onto the composition's own states (and verified as any),
  /// unless it has more than max_controller_states (0: 2^22), when only its size over the classes
  /// is told (SynthesisOutcome::note). An unrealizable answer is explained without symmetry.
  bool symmetry = true;
  std::size_t max_controller_states = 0;
};

/// Fails only on an inconsistent spec; unrealizable is a definite answer. A spec with
/// plant_parts is synthesised on the fly.
[[nodiscard]] Result<SynthesisOutcome> synthesise(const GameSpec& spec, const SynthesisOptions& options = {});

/// Synthesis on the fly (spec.plant_parts non-empty, each part and monitor deterministic): the
/// game over the parts' composition, the monitors and fluents is generated state by state from its
/// initial state and solved, round by round, on the part explored so far. Each round solves it
/// with the unexplored states losing for the controller: when the initial state wins there, it
/// wins (the controller is extracted from that game; its strategy never leaves the explored part);
/// and with them winning: when the initial state loses there, it loses (the explanation is a play
/// of that game). Otherwise a strategy of the optimistic game, followed from the initial state
/// until it meets a state already won, reaches unexplored states: they are expanded, then more
/// frontier states, so that a round grows the explored part by at least an eighth. Guided
/// (options.guided), that strategy is the best partial solution of a greedy AND-OR search, where
/// an unexplored state is worth its distance estimate (per goal action, the largest of the parts'
/// own distances to a state offering it), a controller state its cheapest move and an environment
/// state its dearest; the growth goes depth first from the states it reaches (at controller states
/// the move of least estimate, at environment states every move), then least estimate first.
/// Without guidance: the rank-based strategy and breadth first. The answer is that of the monolithic game; the
/// controller may differ. Fails on a nondeterministic composition (the monolithic path then plays
/// it on the controller's knowledge).
[[nodiscard]] Result<SynthesisOutcome> synthesise_on_the_fly(const GameSpec& spec,
                                                             const SynthesisOptions& options = {});

}  // namespace ama::synthesis
