#pragma once
/// A compiled MTSA/FSP model: the entry point for synthesis and the `check` command.
///
/// Usage:
///   ama::lts::CompiledModel m = ama::lts::compile_model_file("GR1Test10.lts");
///   if (!m.ok()) { for (auto& d : m.diagnostics()) std::cerr << ama::spec::format(d) << '\n'; }
///   auto plant = m.lts("Plant");                  // Result<const Lts*>, composed on demand, cached
///   const ama::Alphabet& labels = m.alphabet();   // one Alphabet shared by every Lts of the model
///   const ControllerDefinition* c = m.find_controller("DirectedController");
///   const ControllerSpec* g = m.find_controller_spec(c->spec);
///   m.define("DirectedController", synthesised_lts);  // later composites such as Sys resolve it
///   auto sys = m.lts("Sys");
///
/// Conventions:
/// - Every Lts uses LabelIds of alphabet(); hidden actions become the label `tau` (tau_label()).
/// - ERROR is the Lts error state (Lts::error_state()); at most one per Lts, and only when reachable.
/// - Only the reachable part is built. Parameterised definitions are built with their default
///   arguments by lts(name) and with explicit ones by lts(name, args).
/// - Not thread safe: lts() interns labels and fills caches.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ama/common/alphabet.hpp"
#include "ama/common/lts.hpp"
#include "ama/common/result.hpp"
#include "ama/logic/formula.hpp"
#include "ama/spec/diagnostic.hpp"

namespace ama::lts {

/// What a top-level name of the model denotes.
enum class DefinitionKind {
  process,              ///< `P = (...)`: a primitive process (also `property P`, `deterministic P`, ...)
  composite,            ///< `||C = (...)`
  ltl_property,         ///< `ltl_property P = ...`: its safety monitor (with ERROR) is usable as a process
  constraint,           ///< `constraint C = ...`: its monitor without ERROR (violations removed)
  controller,           ///< `controller ||C = E~{G}.`: resolved by define() or the resolver
  heuristic,            ///< `heuristic ||C = E~{G}.`: resolved by define() or the resolver
  updating_controller,  ///< `updatingController U = {...}`: resolved by define() or the resolver
};

/// One top-level definition, in source order.
struct DefinitionInfo {
  std::string name;
  DefinitionKind kind = DefinitionKind::process;
  std::size_t parameters = 0;  ///< number of parameters (`Sensor(S=0)` has 1)
  spec::SourceLocation location;
};

/// `assert NAME = formula` (parameterised asserts are stored with their default arguments).
/// Asserts have their own namespace: an assert and an ltl_property may share a name.
struct NamedFormula {
  std::string name;
  logic::FormulaPtr formula;
  spec::SourceLocation location;
};

/// An `ltl_property` (is_constraint false) or a `constraint` (true) with its deterministic monitor.
/// Property monitor: reading a violating action leads to the error state. Constraint monitor: the
/// violating transition is absent, so composing removes the behaviour. The monitor's alphabet is the
/// set of labels the formula depends on (fluent initiating/terminating sets and action atoms).
struct SafetyProperty {
  std::string name;
  bool is_constraint = false;
  logic::FormulaPtr formula;
  spec::SourceLocation location;
};

/// `controllerSpec NAME = { safety = {...} assumption = {...} liveness = {...} controllable = {...} ... }`.
struct ControllerSpec {
  std::string name;
  std::vector<std::string> safety;       ///< ltl_property names (find_safety_property)
  std::vector<std::string> assumptions;  ///< assert names (find_assert), each read as []<>A
  std::vector<std::string> liveness;     ///< assert names (find_assert), each read as []<>G
  std::vector<std::string> failures;     ///< `failure = {...}` assert names
  std::vector<LabelId> controllable;     ///< expanded controllable labels (sorted, unique)
  bool nonblocking = false;
  /// Bare words other than `nonblocking` (e.g. `exceptionHandling`), kept for the solver to judge.
  std::vector<std::string> flags;
  /// Any other `field = {names}` entries, unexpanded.
  std::vector<std::pair<std::string, std::vector<std::string>>> other_fields;
  spec::SourceLocation location;
};

/// `controller ||NAME = ENV~{SPEC}.` (kind controller) or `heuristic ||NAME = ENV~{SPEC}.` (kind heuristic).
/// When ENV is an expression rather than a name, e.g. `(A || B)~{G}`, `environment` names a
/// synthetic composite `NAME.environment` that lts() can build.
struct ControllerDefinition {
  std::string name;
  DefinitionKind kind = DefinitionKind::controller;
  std::string environment;
  std::string spec;
  spec::SourceLocation location;
};

/// `updatingController NAME = { oldController = C, mapping = M, oldGoal = G, newGoal = G', transition = T,
/// nonblocking }`, or the older form with `oldEnvironment = E` and `newEnvironment = E'`. Only parsed here.
struct UpdatingControllerDefinition {
  std::string name;
  std::string old_controller;
  std::string mapping;
  std::string old_environment;
  std::string new_environment;
  std::string old_goal;
  std::string new_goal;
  std::vector<std::string> transition;  ///< ltl_property names (zero, one or a set)
  bool nonblocking = false;
  std::vector<std::string> flags;
  std::vector<std::pair<std::string, std::vector<std::string>>> other_fields;
  spec::SourceLocation location;
};

class CompiledModel;

/// Consulted when lts() meets a controller / heuristic / updatingController name that was not define()d.
/// Return the controller's Lts (labels in model.alphabet()), or why it cannot be provided (e.g. the
/// controller is unrealizable): lts() then fails with that reason at the reference.
using Resolver = std::function<Result<Lts>(CompiledModel& model, const std::string& name)>;

/// How the compiler reads what LTSA leaves to an option.
struct CompileOptions {
  /// A reference to a local process that is not defined (`b -> D` with no `D = ...`) is an error
  /// at the reference, as in LTSA with "warnings are errors". When true it is read as STOP with a
  /// warning instead, which older MTSA test models (GR1Test25 and others of the corpus) rely on.
  /// (MTSA itself warns "D defined to be ERROR".) A reference outside the defined indices of a
  /// local process (`BAT[-1]` with `BAT[i:0..N]`) is always a warning and STOP.
  bool undefined_as_stop = false;
};

/// The compiled model. Cheap to move; copies share state.
class CompiledModel {
 public:
  CompiledModel();

  /// The alphabet shared by every Lts of this model (grows as composites are built).
  [[nodiscard]] Alphabet& alphabet();
  [[nodiscard]] const Alphabet& alphabet() const;
  /// The label used for hidden actions, "tau".
  [[nodiscard]] LabelId tau_label() const;

  /// Parse and compile diagnostics (errors, warnings), and those of later lts() calls.
  [[nodiscard]] const std::vector<spec::Diagnostic>& diagnostics() const;
  /// No error diagnostics so far.
  [[nodiscard]] bool ok() const;

  /// Processes, composites, properties and controller definitions in source order.
  [[nodiscard]] const std::vector<DefinitionInfo>& definitions() const;
  [[nodiscard]] const DefinitionInfo* find_definition(std::string_view name) const;

  /// The explicit Lts of a process / composite / ltl_property / constraint / controller, built on
  /// demand and cached; the pointer stays valid as long as the model. Fails with a located reason.
  Result<const Lts*> lts(const std::string& name);
  /// The same with explicit integer arguments for a parameterised definition.
  Result<const Lts*> lts(const std::string& name, const std::vector<std::int64_t>& args);

  /// The components whose parallel composition lts(name) is, for synthesis on the fly: a composite
  /// without modifiers (minimal, deterministic, property) and without hiding or priority of its own
  /// gives the LTSs of its parallel parts, with composites they name unfolded the same way (a part
  /// with hiding or priority, a prefixed sub-composition or a composite with modifiers is composed
  /// whole and stays one part); anything else gives the single Lts lts(name). Composing the parts
  /// gives lts(name) (up to state numbering). The pointers stay valid as long as the model.
  Result<std::vector<const Lts*>> parallel_parts(const std::string& name);
  /// The safety monitors of a safety goal `name`: for an ltl_property or constraint whose formula
  /// is a conjunction (`forall [i:R] []P[i]`, `[]A && []B`), one monitor per conjunct (each
  /// small; their composition is lts(name), which can be exponentially larger); otherwise the
  /// single Lts lts(name). The pointers stay valid as long as the model.
  Result<std::vector<const Lts*>> safety_monitors(const std::string& name);
  /// All fluents (indexed ones expanded), in declaration order.
  [[nodiscard]] const std::vector<logic::Fluent>& fluents() const;
  [[nodiscard]] std::optional<std::uint32_t> find_fluent(std::string_view name) const;

  [[nodiscard]] const std::vector<NamedFormula>& asserts() const;
  /// An assert by name; a fluent name also resolves (to the formula `F`), as MTSA accepts fluents as goals.
  [[nodiscard]] const NamedFormula* find_assert(std::string_view name) const;
  [[nodiscard]] const std::vector<SafetyProperty>& safety_properties() const;
  [[nodiscard]] const SafetyProperty* find_safety_property(std::string_view name) const;

  [[nodiscard]] const std::vector<ControllerSpec>& controller_specs() const;
  [[nodiscard]] const ControllerSpec* find_controller_spec(std::string_view name) const;
  [[nodiscard]] const std::vector<ControllerDefinition>& controllers() const;
  [[nodiscard]] const ControllerDefinition* find_controller(std::string_view name) const;
  [[nodiscard]] const std::vector<UpdatingControllerDefinition>& updating_controllers() const;
  [[nodiscard]] const UpdatingControllerDefinition* find_updating_controller(std::string_view name) const;

  /// Binds `name` (usually a controller definition) to an Lts; composites built afterwards use it.
  /// Cached composites are rebuilt on their next lts() call; pointers returned earlier stay valid
  /// (they keep showing the old result).
  void define(const std::string& name, Lts lts);
  void set_resolver(Resolver resolver);

  /// Upper bound on the states of any one Lts built by lts() (default 20 million); beyond it lts() fails.
  void set_state_limit(std::size_t max_states);

  struct Impl;

 private:
  explicit CompiledModel(std::shared_ptr<Impl> impl);
  friend CompiledModel compile_model_text(std::string_view, const std::string&, const CompileOptions&);
  friend CompiledModel compile_model_file(const std::filesystem::path&, const CompileOptions&);
  std::shared_ptr<Impl> impl_;
};

/// Reads, parses and compiles a file; I/O and syntax problems are diagnostics, never exceptions.
CompiledModel compile_model_file(const std::filesystem::path& path, const CompileOptions& options = {});
/// The same for text; `file_name` appears in diagnostics.
CompiledModel compile_model_text(std::string_view text, const std::string& file_name = "<input>",
                                 const CompileOptions& options = {});

/// Outcome of model checking an FLTL assert on a composite.
struct AssertCheck {
  enum class Verdict { holds, violated, error };
  Verdict verdict = Verdict::error;
  /// For violated: a lasso counterexample; actions trace[0..loop_start) then trace[loop_start..) repeated.
  /// A trace ending in a deadlock has loop_start == trace.size() (the last state stutters).
  std::vector<std::string> trace;
  std::size_t loop_start = 0;
  std::string message;             ///< for error: why the check could not run
  std::size_t product_states = 0;  ///< states explored in system x fluents x automaton
};

/// Model-checks `assert_name` on `composite_name`, e.g. ("Check", "Sys"). Positions of a run are the
/// states reached after each action (FLTL); maximal finite runs stutter in their last state.
/// Runs are fair (`fair_choice`, LTSA's and MTSA's default): a state visited infinitely often takes
/// each of its transitions infinitely often; pass false for every run.
AssertCheck check_assert(CompiledModel& model, const std::string& assert_name, const std::string& composite_name,
                         bool fair_choice = true);

}  // namespace ama::lts
