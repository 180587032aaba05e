#pragma once
/// Explicit two-player games over LTSs (controller vs environment) and their construction.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "ama/common/lts.hpp"
#include "ama/common/result.hpp"
#include "ama/synthesis/game_spec.hpp"
#include "ama/synthesis/state_set.hpp"

namespace ama::synthesis {

/// Who moves in a game state. A state with at least one uncontrollable move belongs to the
/// environment (only its uncontrollable moves are kept); the others belong to the controller.
enum class Owner : std::uint8_t { controller, environment };

/// Progress reports of long computations: a stage name and a count (states so far).
using ProgressFn = std::function<void(const char* stage, std::size_t count)>;

struct BuiltGame;
class Game;
[[nodiscard]] Result<BuiltGame> build_game(const GameSpec& spec, const ProgressFn& progress);

/// An immutable explicit game: states 0..num_states()-1, labelled moves in CSR form (sorted by
/// label, target), predecessor lists, owners, the ERROR state, and one state set per
/// assumption and guarantee. A state without moves is a dead end; dead ends and ERROR lose.
class Game {
 public:
  Game() = default;

  [[nodiscard]] std::size_t num_states() const { return owner_.size(); }
  [[nodiscard]] std::size_t num_transitions() const { return edges_.size(); }
  [[nodiscard]] StateId initial() const { return initial_; }
  [[nodiscard]] Owner owner(StateId s) const { return static_cast<Owner>(owner_[s]); }
  [[nodiscard]] bool is_error(StateId s) const { return error_.test(s); }
  [[nodiscard]] bool is_dead_end(StateId s) const { return offsets_[s] == offsets_[s + 1]; }
  [[nodiscard]] std::span<const Edge> out(StateId s) const {
    return {edges_.data() + offsets_[s], edges_.data() + offsets_[s + 1]};
  }
  /// Sources of the moves into `s` (one entry per move, sorted).
  [[nodiscard]] std::span<const StateId> in(StateId s) const {
    return {pred_.data() + pred_offsets_[s], pred_.data() + pred_offsets_[s + 1]};
  }
  [[nodiscard]] const std::vector<StateSet>& assumptions() const { return assumptions_; }
  [[nodiscard]] const std::vector<StateSet>& guarantees() const { return guarantees_; }
  [[nodiscard]] const std::vector<std::string>& assumption_names() const { return assumption_names_; }
  [[nodiscard]] const std::vector<std::string>& guarantee_names() const { return guarantee_names_; }
  /// Label names and controllable flags (indexed by LabelId).
  [[nodiscard]] const Alphabet& alphabet() const { return alphabet_; }
  [[nodiscard]] bool controllable(LabelId l) const { return l < controllable_.size() && controllable_[l]; }
  /// Bytes held by the game's arrays.
  [[nodiscard]] std::size_t memory_bytes() const;

  /// A game from arrays already in CSR form: `offsets` has num_states + 1 entries, each row of
  /// `edges` is sorted by (label, target) without duplicates, ERROR states have no moves, one
  /// state set per assumption and guarantee. Throws std::invalid_argument when it is not so.
  [[nodiscard]] static Game from_csr(Alphabet alphabet, std::vector<bool> controllable, StateId initial,
                                     std::vector<std::uint8_t> owner, StateSet error,
                                     std::vector<std::uint32_t> offsets, std::vector<Edge> edges,
                                     std::vector<StateSet> assumptions, std::vector<std::string> assumption_names,
                                     std::vector<StateSet> guarantees, std::vector<std::string> guarantee_names);

 private:
  friend class GameBuilder;
  friend Result<BuiltGame> build_game(const GameSpec& spec, const ProgressFn& progress);
  StateId initial_ = 0;
  std::vector<std::uint8_t> owner_;
  StateSet error_;
  std::vector<std::uint32_t> offsets_;
  std::vector<Edge> edges_;
  std::vector<std::uint32_t> pred_offsets_;
  std::vector<StateId> pred_;
  std::vector<StateSet> assumptions_;
  std::vector<StateSet> guarantees_;
  std::vector<std::string> assumption_names_;
  std::vector<std::string> guarantee_names_;
  Alphabet alphabet_;
  std::vector<bool> controllable_;
};

/// Builds a Game state by state (used by build_game and by tests with hand-made games).
/// States must be added in order; the moves of a state are added after the state itself.
class GameBuilder {
 public:
  GameBuilder(Alphabet alphabet, std::vector<bool> controllable, std::vector<std::string> assumption_names,
              std::vector<std::string> guarantee_names);

  StateId add_state(Owner owner, bool error = false);
  void add_move(StateId from, LabelId label, StateId to);
  void set_initial(StateId s) { initial_ = s; }
  void mark_assumption(std::size_t i, StateId s);
  void mark_guarantee(std::size_t j, StateId s);
  [[nodiscard]] std::size_t num_states() const { return owner_.size(); }
  /// Sorts moves, builds predecessor lists. Throws std::invalid_argument on out-of-range ids.
  [[nodiscard]] Game build() &&;

 private:
  struct Move {
    StateId from;
    LabelId label;
    StateId to;
  };
  Alphabet alphabet_;
  std::vector<bool> controllable_;
  std::vector<std::string> assumption_names_;
  std::vector<std::string> guarantee_names_;
  StateId initial_ = 0;
  std::vector<std::uint8_t> owner_;
  std::vector<StateId> errors_;
  std::vector<Move> moves_;
  std::vector<std::vector<StateId>> assumption_marks_;
  std::vector<std::vector<StateId>> guarantee_marks_;
};

/// What each game state stands for: the plant state, the monitor states and the fluent values.
struct GameStateInfo {
  StateId plant = 0;           ///< for a composed plant (GameSpec::plant)
  std::vector<StateId> parts;  ///< for a plant of parts (GameSpec::plant_parts): each part's state
  std::vector<StateId> monitors;
  std::vector<bool> fluents;
};

/// A game together with the product tuple of each of its states (for explanations and traces).
struct BuiltGame {
  Game game;
  std::size_t tuple_width = 0;        ///< 32-bit words per state
  std::size_t plant_width = 1;        ///< words of the plant's state at the start of a tuple
  std::vector<std::uint32_t> tuples;  ///< num_states * tuple_width words; empty for ERROR
  StateId error_state = 0;            ///< the single ERROR state; num_states() when unreachable
  [[nodiscard]] GameStateInfo info(const GameSpec& spec, StateId s) const;
  [[nodiscard]] std::size_t memory_bytes() const;
};

/// Explores plant x monitors x fluent valuations from the initial state (reachable part only)
/// and classifies each state by owner. Fails on an inconsistent spec (label or fluent ids out
/// of range, fluents both initiated and terminated by one label).
/// Deterministic: states are numbered in breadth-first order over sorted labels.
[[nodiscard]] Result<BuiltGame> build_game(const GameSpec& spec, const ProgressFn& progress = {});

}  // namespace ama::synthesis
