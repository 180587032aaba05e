// The compiled model's state and the operations on it, shared by the translation units that
// implement CompiledModel: model_expr.cpp (expressions, ranges, sets, labels), model_process.cpp
// (primitive processes), model_composite.cpp (suffixes and composites), model_formula.cpp
// (fluents, asserts, properties), model_tables.cpp (the definition tables) and model.cpp (the
// public interface, lookup and build). Private to ama_lts.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/progress.hpp"
#include "ama/logic/automata.hpp"
#include "ama/lts/model.hpp"
#include "ama/spec/ast.hpp"

namespace ama::lts {

using spec::Diagnostic;
using spec::Severity;
using spec::SourceLocation;

struct CompileError {
  SourceLocation location;
  std::string message;
};
// A composite needs a controller that was neither define()d nor provided by the resolver.
struct UnresolvedController : CompileError {};

using Env = std::vector<std::pair<std::string, std::int64_t>>;

inline bool is_upper(const std::string& s) { return !s.empty() && std::isupper(static_cast<unsigned char>(s[0])); }

inline std::string args_key(const std::string& name, const std::vector<std::int64_t>& args) {
  std::string k = name;
  if (!args.empty()) {
    k += "(";
    for (std::size_t i = 0; i < args.size(); ++i) k += (i ? "," : "") + std::to_string(args[i]);
    k += ")";
  }
  return k;
}

inline constexpr std::size_t kMaxExpansion = 5'000'000;
// Nesting of expression evaluation (tree levels, constants through constants, function calls).
inline constexpr int kMaxEvalDepth = 5000;
// Sets defined through sets, asserts through asserts, processes through processes.
inline constexpr std::size_t kMaxDefinitionChain = 1000;

class ExprCode;

struct CompiledModel::Impl {
  std::string file;
  std::vector<std::string> lines;
  spec::Module module;
  Alphabet alphabet;
  LabelId tau = 0;
  std::vector<Diagnostic> diags;
  std::size_t max_states = 20'000'000;
  std::string state_limit_text() const {
    return "the limit of " + progress::grouped(max_states) + " states (--max-states N raises it)";
  }
  std::string limit_hint() const { return "--max-states N raises the limit"; }
  static std::string where(const SourceLocation& at) {
    return (at.file.empty() ? std::string() : at.file + ":") + std::to_string(at.line) + ":" +
           std::to_string(at.column);
  }
  CompileOptions options;

  std::map<std::string, const spec::ConstDef*> consts;
  std::map<std::string, std::int64_t> const_values;
  std::set<std::string> consts_in_progress;
  std::map<std::string, CompileError> const_failed, set_failed;
  std::map<std::string, const spec::RangeDef*> ranges;
  std::map<std::string, const spec::SetDef*> sets;
  std::map<std::string, std::vector<std::string>> set_cache;
  std::set<std::string> sets_in_progress;
  std::map<std::string, const spec::FunctionDef*> functions;
  std::map<std::string, const spec::ProcessDef*> processes;
  std::map<std::string, const spec::CompositeDef*> composites;
  std::vector<std::shared_ptr<spec::CompositeDef>> synthetic_composites;
  std::map<std::string, const spec::FormulaDef*> formula_defs;  // ltl_property and constraint
  std::map<std::string, const spec::FormulaDef*> assert_defs;   // assert (a namespace of its own)
  std::deque<NamedFormula> fluent_goals;                        // fluents named as goals
  std::map<std::string, logic::FormulaPtr> resolved_named;      // named formula + arguments -> formula

  std::vector<DefinitionInfo> definitions;
  std::vector<logic::Fluent> fluents;
  std::map<std::string, std::uint32_t> fluent_index;
  std::vector<NamedFormula> asserts;
  std::vector<SafetyProperty> safety;
  std::vector<ControllerSpec> controller_specs;
  std::vector<ControllerDefinition> controllers;
  std::vector<UpdatingControllerDefinition> updating;

  std::map<std::string, std::unique_ptr<Lts>> cache;
  std::map<std::string, std::vector<std::unique_ptr<Lts>>> conjunct_cache;  // safety_monitors()
  std::map<std::string, std::unique_ptr<Lts>> defined;
  std::vector<std::unique_ptr<Lts>> retired;  // replaced entries, kept so earlier pointers stay valid
  std::set<std::string> building;
  Resolver resolver;
  std::shared_ptr<ExprCode> code;  // compiled expressions and memoised functions (model_code.hpp)
  int call_depth = 0;
  int eval_depth = 0;

  template <class Def>
  static std::vector<std::pair<std::string, const Def*>> in_source_order(
      const std::map<std::string, const Def*>& defs) {
    std::vector<std::pair<std::string, const Def*>> v(defs.begin(), defs.end());
    std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
      return std::pair(a.second->location.line, a.second->location.column) <
             std::pair(b.second->location.line, b.second->location.column);
    });
    return v;
  }

  // ------------------------------------------------------------------ diagnostics
  std::string excerpt(int line) const {
    return line >= 1 && static_cast<std::size_t>(line) <= lines.size() ? lines[line - 1] : std::string{};
  }
  void report(Severity s, const SourceLocation& l, const std::string& msg) {
    for (const auto& d : diags)
      if (d.severity == s && d.message == msg && d.location.line == l.line && d.location.column == l.column) return;
    diags.push_back({s, l, msg, excerpt(l.line)});
  }
  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const CompileError& e) {
      report(Severity::error, e.location, e.message);
    }
  }

  // ------------------------------------------------------------------ expressions, ranges, sets, labels
  // (model_expr.cpp)
  struct Expanded {
    std::string text;
    Env env;
  };
  std::optional<std::int64_t> lookup_var(const Env& env, const std::string& name) const;
  std::int64_t const_value(const std::string& name, const SourceLocation& at);
  static std::int64_t apply_binary(const std::string& op, std::int64_t a, std::int64_t b, const SourceLocation& at);
  // Expression evaluation recurses over the tree (at most spec::kMaxTreeHeight high), through
  // constants defined by other constants and through function calls; all of it together is
  // bounded by kMaxEvalDepth.
  std::int64_t eval(const spec::Expr& e, const Env& env);
  std::int64_t eval_node(const spec::Expr& e, const Env& env);
  // Values of an index: `[lo..hi]`, `[R]` (a range name), or a single expression.
  // Returns nothing for a set name (handled by the caller as labels).
  std::vector<std::int64_t> range_values(std::int64_t lo, std::int64_t hi, const SourceLocation& at);
  bool names_range(const spec::ExprPtr& e, const Env& env) const;
  bool names_set(const spec::ExprPtr& e, const Env& env) const;
  std::vector<std::int64_t> index_values(const spec::IndexSpec& s, const Env& env);
  // Every combination of the values of `bindings` (`[i:R][j:0..i]`, later ones may use earlier
  // variables), each as `env` extended with the bound variables.
  std::vector<Env> bind_all(const std::vector<spec::IndexSpec>& bindings, const Env& env);
  void expand_parts(const spec::Label& l, std::size_t i, std::string prefix, const Env& env,
                    std::vector<Expanded>& out);
  std::vector<Expanded> expand_label(const spec::Label& l, const Env& env);
  const std::vector<std::string>& named_set(const std::string& name, const SourceLocation& at);
  std::vector<std::string> expand_set(const spec::SetExpr& s, const Env& env);
  std::vector<LabelId> intern_set(const spec::SetExpr& s, const Env& env);
  std::vector<LabelId> intern_set_named(const std::string& name, const SourceLocation& at);
  // Labels of `lts` matched by `names` with FSP prefix semantics: `a` matches `a`, `a.b`, `a[1]`.
  std::vector<LabelId> matching_labels(const Lts& lts, const std::vector<std::string>& names);
  Env bind_parameters(const std::vector<spec::Parameter>& params, const std::vector<std::int64_t>& args,
                      const std::string& name, const SourceLocation& at);

  // ------------------------------------------------------------------ primitive processes (model_process.cpp)
  Lts build_process(const spec::ProcessDef& def, const Env& params);

  /// Removes `key` from `set` when it goes out of scope (the definitions being built).
  struct Unmark {
    std::set<std::string>& set;
    std::string key;
    ~Unmark() { set.erase(key); }
  };

  // ------------------------------------------------------------------ suffixes and composites (model_composite.cpp)
  struct Parts {
    std::vector<const Lts*> list;
    std::vector<std::unique_ptr<Lts>> owned;
    const Lts* own(Lts l) {
      owned.push_back(std::make_unique<Lts>(std::move(l)));
      return owned.back().get();
    }
  };
  void relabel_pairs(const std::vector<spec::RelabelItem>& items, const Env& env,
                     std::vector<std::pair<std::string, std::string>>& out);
  Lts apply_suffixes(Lts lts, const spec::Suffixes& s, const Env& env);
  Lts apply_modifiers(Lts lts, const spec::Modifiers& m);
  Lts compose_or_throw(const std::vector<const Lts*>& parts, const SourceLocation& at, const std::string& what);
  // Relabelling distributes over the components (so relabelled actions synchronise, as in FSP's
  // `(a:BUFF || b:BUFF)/{a.out/b.in}`); hiding and priority apply to their composition.
  void apply_composite_suffixes(Parts& sub, const spec::Suffixes& s, const Env& env, const SourceLocation& at,
                                Parts& out);
  void collect(const spec::CompExpr& e, const Env& env, Parts& out);
  /// While set, collect() unfolds references to plain composites into their parts (parallel_parts).
  bool unfold_composites = false;
  /// The parts of parallel_parts(name), kept alive with the model.
  std::map<std::string, Parts> parts_cache;
  bool has_suffix(const spec::Suffixes& s) const {
    return !s.relabel.empty() || s.hide || s.priority || s.alphabet_extension;
  }

  // ------------------------------------------------------------------ formulas (model_formula.cpp)
  logic::FormulaPtr resolve_formula(const spec::FormulaAst& f, const Env& env, std::set<std::string>& active);
  logic::FormulaPtr resolve_node(const spec::FormulaAst& f, const Env& env, std::set<std::string>& active);
  logic::FormulaPtr resolve_atom(const spec::FormulaAst& f, const Env& env, std::set<std::string>& active);
  logic::FormulaPtr formula_of(const spec::FormulaDef& def, const std::vector<std::int64_t>& args,
                               const SourceLocation& at);
  // The fluents, indexed ones expanded.
  void build_fluents();
  // The asserts and safety properties, with their default arguments.
  void build_formulas();

  // ------------------------------------------------------------------ definition tables (model_tables.cpp)
  void build_tables();
  void register_definitions();
  void build_controllers();
  // The names an updatingController block refers to, each at its own location.
  void check_updating_controllers();
  // Evaluate constants and sets once so that their errors are reported even when unused.
  void evaluate_constants_and_sets();
  std::vector<std::string> names_of(const spec::SetExprPtr& s);
  /// Every reference inside a process body names the process itself or one of its local
  /// processes: otherwise an error (or, with undefined_as_stop, a warning) at the reference, for
  /// every process of the model whether it is built or not.
  void check_local_references();
  static std::string undefined_process_message(const std::string& ref, const std::string& process);

  // ------------------------------------------------------------------ lookup and build (model.cpp)
  const Lts* get(const std::string& name, const std::vector<std::int64_t>& args, const SourceLocation& at);
};

}  // namespace ama::lts
