#pragma once
/// GR(1) game solving: (/\_i []<> A_i) -> (/\_j []<> G_j), with safety (ERROR and dead ends lose).

#include <cstdint>
#include <limits>
#include <vector>

#include "ama/synthesis/game.hpp"

namespace ama::synthesis {

/// Why a state is not winning for the controller.
enum class LossKind : std::uint8_t {
  none,      ///< winning
  safety,    ///< the environment can force ERROR or a dead end
  liveness,  ///< the environment can avoid some guarantee forever while meeting the assumptions
};

/// The solution of a GR(1) game: the controller's winning region and, for each guarantee j, a
/// rank per state that orders the way to G_j. A memoryful strategy with one counter over the
/// guarantees is read off the ranks (see extract_controller).
struct Gr1Solution {
  static constexpr std::uint32_t kInfinite = std::numeric_limits<std::uint32_t>::max();

  StateSet winning;  ///< Z, the controller's winning region
  StateSet safe;     ///< states where the environment cannot force ERROR/dead end
  /// rank[j][s] for guarantee j (a single "true" guarantee when the game has none): 0 for
  /// G_j states whose moves can stay in Z; every other state of Z has a successor (controller
  /// states) or only successors (environment states) of smaller rank, or of equal rank inside
  /// a block: a set of states entered together where some assumption never holds, so that
  /// staying in the block forever violates it. kInfinite outside Z.
  std::vector<std::vector<std::uint32_t>> rank;
  /// The blocks of each guarantee's ranking: (rank, index of the assumption it avoids), by rank.
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> blocks;
  /// For states outside Z: which part fails. For liveness, failed_guarantee[s] is the guarantee
  /// the environment can avoid from s.
  std::vector<LossKind> loss;
  std::vector<std::uint32_t> failed_guarantee;
  /// Counters of the fixpoint computation (rounds of the outer loop, inner iterations).
  std::size_t outer_rounds = 0;
  std::size_t inner_iterations = 0;

  [[nodiscard]] bool realizable(const Game& g) const { return winning.test(g.initial()); }
  [[nodiscard]] std::size_t memory_bytes() const;
};

/// Solves the game. Complexity: the safe region is an attractor, O(n + m); each round of the
/// outer (greatest) fixpoint runs, per guarantee, an incremental attractor in O(n + m) plus,
/// per inner iteration and assumption, one linear pass over the states not yet won, so
/// O(|G| * (n + m) * (1 + k * |A|)) per round, where k is the number of inner iterations
/// (k <= n, small in practice). Rounds are at most n, typically 1-3.
[[nodiscard]] Gr1Solution solve_gr1(const Game& game, const ProgressFn& progress = {});

}  // namespace ama::synthesis
