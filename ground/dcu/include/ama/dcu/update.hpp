#pragma once
/// Dynamic Controller Update for live missions: the reduction of an update problem to a
/// safety + GR(1) game, and the extraction of the update controller C' and the state map f.
///
/// The game (see docs/dcu.md): before the hot-swap the old controlled system C || E runs as it is
/// (every move is the environment's: the update controller commands nothing yet), and from each
/// of its states the uncontrollable `beginUpdate` leads into the mapping environment (E interrupted
/// by `reconfigure` into E') at the matching state. After it, the update controller plays, with
///  - the old safety goals read as [](!StopOldSpec -> phi)     (phi_S W stopOld),
///  - the transition requirement Theta as it is,
///  - the new safety goals read as [](StartNewSpec -> psi),
///  - GR(1): ([]<>HotSwapped && []<>(StartNewSpec -> A'_i)) ->
///           ([]<>(StopOldSpec && StartNewSpec && Reconfigure) && []<>G'_j),
/// where the fluents StopOldSpec, StartNewSpec, Reconfigure start false at beginUpdate and turn
/// on with their actions. Old liveness goals are dropped (Theta can keep them).

#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/logic/formula.hpp"
#include "ama/synthesis/synthesise.hpp"

namespace ama::dcu {

struct NamedSafety {
  std::string name;
  logic::FormulaPtr formula;  ///< as written in the ltl_property; a formula that is not [] is read as [] of it
  bool constraint = false;    ///< a `constraint`: violating behaviour is removed instead of losing
};

/// A controller the vehicle ran before the running one, in a chain of updates (docs/dcu.md,
/// "Chained updates").
struct EarlierController {
  Controller controller;  ///< as the vehicle ran it
  Lts environment;        ///< E for the first; then the mapping environment of the update that started it
  StateMap to_next;       ///< the state map of the update that replaced it (into the next controller's states)
};

/// An update problem over explicit LTSs (labels of `alphabet`, formulas over `fluents`).
struct UpdateProblem {
  std::string name;  ///< e.g. "UpdCont"
  Alphabet alphabet;
  std::vector<logic::Fluent> fluents;
  Controller old_controller;  ///< the running controller C (actions matched by name)
  Lts old_environment;        ///< E
  Lts mapping_environment;    ///< E ->reconfigure E'
  /// When non-empty, E (resp. the mapping environment) is the parallel composition of these parts
  /// (labels of `alphabet`; `tau` moves one part alone). The update is then synthesised on the fly
  /// (see solve_update) and verified on the parts, and the Lts above may be left empty: it is
  /// composed from the parts only when the monolithic path is taken.
  std::vector<Lts> old_environment_parts, mapping_parts;
  LabelId tau = 0xFFFFFFFFU;
  std::vector<LabelId> controllable;  ///< labels the update controller issues (old and new)
  std::vector<NamedSafety> old_safety;
  std::vector<NamedSafety> new_safety;
  std::vector<NamedSafety> transition;                   ///< Theta; empty means true
  std::vector<synthesis::NamedFormula> new_assumptions;  ///< over `fluents` (fluent-only)
  std::vector<synthesis::NamedFormula> new_guarantees;
  /// An update of a running update: the controllers run before `old_controller`, first one first.
  /// `old_controller` is then the last update's C' and `old_environment` that update's mapping
  /// environment. The old run is the whole chain (each update hot-swapped at any moment, the next
  /// one only once the one before completed), this update is hot-swapped only once the last one
  /// completed (stopOldSpec, reconfigure and startNewSpec done), and the old safety goals and the
  /// transition requirement are read from this update's beginUpdate on.
  std::vector<EarlierController> earlier;
};

struct UpdateOptions {
  bool verify = true;
  synthesis::ProgressFn progress;
  /// automatic and on_the_fly: on the fly when the problem gives E and the mapping environment as
  /// parts; monolithic: compose them and build the whole update game.
  synthesis::Strategy strategy = synthesis::Strategy::automatic;
  bool guided = true;  ///< on the fly: expand towards the goals first (else breadth first)
};

struct UpdateOutcome {
  bool realizable = false;
  std::optional<ControllerUpdate> update;  ///< C' and f when realizable
  /// The whole update controller C_u over `full_alphabet`: what MTSA's `||U = UpdCont.` denotes.
  /// When realizable, as the vehicle runs it (the old controller, beginUpdate from each of its states
  /// c to f(c), then C'); when `history_dependent`, the controller that knows the whole old run.
  std::optional<Lts> full_controller;
  Alphabet full_alphabet;
  std::vector<bool> full_controllable;
  std::optional<synthesis::Unrealizability> explanation;
  std::string failed_part;  ///< for unrealizable: which requirement fails
  /// Unrealizable from the old controller's state, but realizable for a controller that knows the
  /// whole old run (`full_controller` is then that controller, MTSA's C_u).
  bool history_dependent = false;
  std::string history_note;
  std::optional<synthesis::VerifyReport> verification;
  std::size_t game_states = 0, game_transitions = 0;
  /// "monolithic" (the whole update game, built from the composed E and mapping environment) or
  /// "on-the-fly" (explored from the parts until the answer is known; old_system_states is then 0).
  std::string strategy = "monolithic";
  std::size_t states_expanded = 0;         ///< on the fly: game states whose moves were generated
  std::size_t game_solves = 0;             ///< on the fly: games solved on the explored part
  std::string note;                        ///< e.g. why the monolithic path was taken instead
  std::size_t old_system_states = 0;       ///< states of C || E
  std::size_t unreachable_old_states = 0;  ///< states of C never reached with E (mapped like the initial one)
  /// For an update of a running update: states of the running C' where it may not be hot-swapped
  /// (the previous update's transition, or never reached once it completed); f maps them like the
  /// first state where it may.
  std::size_t not_swappable_states = 0;
  std::size_t controller_states = 0, controller_transitions = 0;  ///< of C'
  bool theta_given = false;
  std::vector<std::string> warnings;
  double seconds = 0;
  [[nodiscard]] std::string reason() const;
};

/// Solves the update problem. Fails only on inconsistent input (e.g. a mapping environment that
/// cannot follow the old system); an unrealizable update is a definite answer.
///
/// On the fly (E and the mapping environment given as parts, no earlier updates): the update game's
/// plant is left as parts (the old controller with the old run's moves as copies of the actions,
/// then a sink from its hot swap; a phase part for beginUpdate, stopOldSpec and startNewSpec; E's
/// parts on the copies; the mapping environment's parts on both) and synthesised on the fly
/// (synthesis::synthesise_on_the_fly), so the mapping environment is explored only where the update
/// strategy goes. That game gives the controller the whole old run; its strategy is the update only
/// when it enters the same state at every hot swap from one old controller state (then it wins
/// against every run that led there, which is what the vehicle's knowledge asks). Otherwise, for a
/// composition that is not deterministic, or when the update fails the verifier, the monolithic
/// path answers (UpdateOutcome::note says why).
[[nodiscard]] Result<UpdateOutcome> solve_update(const UpdateProblem& problem, const UpdateOptions& options = {});

/// The problem with E and the mapping environment composed from their parts where only the parts
/// are given (the monolithic path and chains of updates need them whole).
[[nodiscard]] Result<UpdateProblem> with_composed_environments(const UpdateProblem& problem);

/// Checks a given update (C' and f, e.g. read from a file) against the problem with the independent
/// verifier (ama/verify): the closed loop the vehicle runs (old controller with E until beginUpdate
/// at any of its states, then C' from f's state with the mapping environment), built from the
/// problem's parts, not from the update game; the four requirements read over the whole run.
[[nodiscard]] synthesis::VerifyReport verify_update(const UpdateProblem& problem, const ControllerUpdate& update);

/// Names used by the reduction.
inline constexpr const char* kBeginUpdate = "beginUpdate";
inline constexpr const char* kStopOldSpec = "stopOldSpec";
inline constexpr const char* kStartNewSpec = "startNewSpec";
inline constexpr const char* kReconfigure = "reconfigure";

}  // namespace ama::dcu
