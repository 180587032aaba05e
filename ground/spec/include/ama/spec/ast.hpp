#pragma once
/// Abstract syntax of MTSA's FSP dialect, with source locations. Produced by parse().

#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "ama/spec/diagnostic.hpp"

namespace ama::spec {

/// Input limits (docs/spec-language.md, "Limits"). Past them the parser reports a located error.
/// Levels of the parser's grammar one construct may nest (each pair of parentheses in an
/// expression costs 3 levels, in a formula 6, a nested choice 3).
inline constexpr int kMaxNesting = 1000;
/// Height of an expression or formula tree. Chains of an associative operator (`+`, `*`, `&&`,
/// `||`) are built as balanced trees, so any length fits; a chain of another operator (`-`, `<->`,
/// `==`, ...) may be at most this long.
inline constexpr std::uint32_t kMaxTreeHeight = 1000;

struct Expr;
using ExprPtr = std::shared_ptr<const Expr>;
struct SetExpr;
using SetExprPtr = std::shared_ptr<const SetExpr>;

/// Integer expression: literal, name (constant, parameter, variable), operator, `c ? a : b`, `F(x)`.
struct Expr {
  enum class Kind { integer, name, unary, binary, ternary, call };
  Kind kind = Kind::integer;
  std::int64_t value = 0;
  std::string text;           ///< name, function name or operator
  std::vector<ExprPtr> args;  ///< operands / call arguments; binary: two or more, folded left to right
  SourceLocation location;
  std::uint32_t height = 1;  ///< levels of the tree from this node down (set by the parser)
};

/// `[e]`, `[lo..hi]`, `[R]` or `[v:R]`, `[v:lo..hi]` (also used for local process indices).
struct IndexSpec {
  std::string variable;  ///< bound variable, empty when none
  ExprPtr expr;          ///< single expression (may name a range or set: then it expands)
  ExprPtr low, high;     ///< explicit range when set
  SourceLocation location;
};

/// One part of an action label: `name`, `[index]` or `{set}`; parts are joined with '.'
/// except that index parts render as `[v]`.
struct LabelPart {
  enum class Kind { name, index, set };
  Kind kind = Kind::name;
  std::string name;
  IndexSpec index;
  SetExprPtr set;
};

/// An action label such as `a`, `go[i][j+1]`, `cat[0..N].move[b:Area]`, `{a,b}.c`, or a set name `S`.
struct Label {
  std::vector<LabelPart> parts;
  SourceLocation location;
};

/// A set: `{l1, l2, ...}` or a named set / single label, optionally minus another set (`S\{a}`).
struct SetExpr {
  std::vector<Label> elements;  ///< a set literal; a single element for `NAME` or `label`
  bool literal = false;
  SetExprPtr minus;  ///< `\` right operand, chained left to right
  SourceLocation location;
};

struct ProcExpr;
using ProcExprPtr = std::shared_ptr<const ProcExpr>;

/// One branch of a choice: `when (g) a -> b -> P`, or `foreach [v:R] branches...` (rest of the choice).
struct Branch {
  ExprPtr guard;
  std::vector<Label> actions;  ///< the prefix chain, at least one for a plain branch
  ProcExprPtr next;
  IndexSpec foreach;  ///< when foreach_branches is non-empty
  std::vector<Branch> foreach_branches;
};

/// A local process body: STOP, ERROR, END, a reference `P[i][j]`, a choice `(a -> P | ...)`,
/// `if c then P else Q`, or a sequential composition `P;Q` (parsed only).
struct ProcExpr {
  enum class Kind { stop, error, end, ref, choice, conditional, sequence };
  Kind kind = Kind::stop;
  std::string name;              ///< ref
  std::vector<ExprPtr> indices;  ///< ref `P[e1][e2]`
  std::vector<ExprPtr> args;     ///< ref `P(e1, e2)`
  std::vector<Branch> branches;  ///< choice
  ExprPtr condition;             ///< conditional
  ProcExprPtr then_branch, else_branch;
  std::vector<ProcExprPtr> sequence;
  SourceLocation location;
};

/// `NAME[i:R][e] = body` inside a process definition.
struct LocalDef {
  std::string name;
  std::vector<IndexSpec> indices;
  ProcExprPtr body;
  SourceLocation location;
};

/// `NAME = value` formal parameter with its default.
struct Parameter {
  std::string name;
  ExprPtr default_value;
};

/// `new/old` in a relabelling `/{...}`; `forall [i:R] {pairs}` repeats pairs.
struct RelabelItem {
  Label new_label;
  Label old_label;
  std::vector<IndexSpec> forall;
  std::vector<RelabelItem> nested;
};

/// Suffix operators common to process and composite definitions.
struct Suffixes {
  SetExprPtr alphabet_extension;     ///< `+{...}`
  std::vector<RelabelItem> relabel;  ///< `/{...}`
  SetExprPtr hide;                   ///< `\{...}`
  bool interface_hide = false;       ///< hide was `@{...}` (keep only these)
  SetExprPtr priority;               ///< `<<{...}` or `>>{...}`
  bool priority_high = true;         ///< `<<`
};

struct Modifiers {
  bool property = false;
  bool deterministic = false;
  bool minimal = false;
};

struct ProcessDef {
  std::string name;
  std::vector<Parameter> parameters;
  ProcExprPtr body;
  std::vector<LocalDef> locals;
  Suffixes suffixes;
  Modifiers modifiers;
  SourceLocation location;
};

struct CompExpr;
using CompExprPtr = std::shared_ptr<const CompExpr>;

/// Composite expressions: `(A || B)`, `forall [i:R] E`, `l:E` / `l::E`, `NAME(args)` / `NAME[i]`,
/// `if c then E else F`, and any of them followed by relabel / hide suffixes.
struct CompExpr {
  enum class Kind { parallel, ref, forall, prefix, share, conditional };
  Kind kind = Kind::ref;
  std::vector<CompExprPtr> parts;   ///< parallel; single child for forall / prefix / share / suffixed
  std::string name;                 ///< ref
  std::vector<ExprPtr> args;        ///< ref arguments `(a, b)`
  std::vector<ExprPtr> indices;     ///< ref indices `[a][b]`
  std::vector<IndexSpec> bindings;  ///< forall
  Label prefix;                     ///< prefix / share (may be a set or range of labels)
  ExprPtr condition;                ///< conditional: parts[0] then, parts[1] else (optional)
  Suffixes suffixes;
  SourceLocation location;
};

struct CompositeDef {
  std::string name;
  std::vector<Parameter> parameters;
  CompExprPtr body;
  Suffixes suffixes;
  Modifiers modifiers;
  SourceLocation location;
};

struct FormulaAst;
using FormulaAstPtr = std::shared_ptr<const FormulaAst>;

/// FLTL syntax. Atoms: fluent or assert names with `[i]` indices or `(args)`, action labels, sets.
struct FormulaAst {
  enum class Kind { constant, atom, set_atom, unary, binary, quantified };
  Kind kind = Kind::constant;
  bool value = false;         ///< constant
  Label atom;                 ///< atom (head uppercase: fluent / assert / set; else an action)
  std::vector<ExprPtr> args;  ///< atom `NAME(args)`
  SetExprPtr set;             ///< set_atom `{...}`
  std::string op;             ///< "!", "X", "[]", "<>", "&&", "||", "->", "<->", "U", "W", "R", "forall", "exists"
  FormulaAstPtr lhs, rhs;
  std::vector<IndexSpec> bindings;  ///< quantified
  SourceLocation location;
  std::uint32_t height = 1;  ///< levels of the tree from this node down (set by the parser)
};

struct ConstDef {
  std::string name;
  ExprPtr value;
  SourceLocation location;
};
struct RangeDef {
  std::string name;
  ExprPtr low, high;
  SourceLocation location;
};
struct SetDef {
  std::string name;
  SetExprPtr value;
  SourceLocation location;
};
struct FunctionDef {
  std::string name;
  std::vector<std::string> parameters;
  ExprPtr body;
  SourceLocation location;
};

struct FluentDef {
  std::string name;
  std::vector<IndexSpec> indices;
  SetExprPtr initiating, terminating;
  ExprPtr initially;  ///< may be null (false)
  SourceLocation location;
};

/// `assert`, `ltl_property` or `constraint`.
struct FormulaDef {
  enum class Kind { assertion, ltl_property, constraint };
  Kind kind = Kind::assertion;
  std::string name;
  std::vector<Parameter> parameters;
  FormulaAstPtr formula;
  SourceLocation location;
};

/// A `{ field = value ... flag }` block of controllerSpec / updatingController.
struct BlockField {
  std::string name;
  SetExprPtr value;  ///< null for a bare flag such as `nonblocking`
  SourceLocation location;
};

struct ControllerSpecDef {
  std::string name;
  std::vector<BlockField> fields;
  SourceLocation location;
};

/// `controller ||C = E~{G}.` or `heuristic ||C = E~{G}.`
struct ControllerDef {
  bool heuristic = false;
  std::string name;
  CompExprPtr environment;
  std::string spec;
  SourceLocation location;
};

struct UpdatingControllerDef {
  std::string name;
  std::vector<BlockField> fields;
  SourceLocation location;
};

/// One top-level definition of a specification: exactly one of the kinds below.
using Definition =
    std::variant<std::shared_ptr<const ConstDef>, std::shared_ptr<const RangeDef>, std::shared_ptr<const SetDef>,
                 std::shared_ptr<const FunctionDef>, std::shared_ptr<const ProcessDef>,
                 std::shared_ptr<const CompositeDef>, std::shared_ptr<const FluentDef>,
                 std::shared_ptr<const FormulaDef>, std::shared_ptr<const ControllerSpecDef>,
                 std::shared_ptr<const ControllerDef>, std::shared_ptr<const UpdatingControllerDef>>;

/// The definition as a `D` (ConstDef, ProcessDef, ...), or nullptr when it is of another kind.
template <class D>
[[nodiscard]] const D* as(const Definition& d) {
  const auto* p = std::get_if<std::shared_ptr<const D>>(&d);
  return p ? p->get() : nullptr;
}

struct Module {
  std::string file;
  std::vector<Definition> definitions;
};

struct ParseResult {
  Module module;
  std::vector<Diagnostic> diagnostics;
};

/// Parses a whole specification. Never throws on bad input; errors become diagnostics and the
/// parser resumes at the next definition (at most `max_errors` errors are reported).
[[nodiscard]] ParseResult parse(std::string_view text, const std::string& file_name, std::size_t max_errors = 50);

}  // namespace ama::spec
