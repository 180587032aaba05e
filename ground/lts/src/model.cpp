#include "ama/lts/model.hpp"

#include <algorithm>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "ama/common/controller_file.hpp"
#include "ama/common/progress.hpp"
#include "ama/logic/automata.hpp"
#include "ama/lts/operators.hpp"
#include "ama/spec/ast.hpp"

namespace ama::lts {

using spec::Diagnostic;
using spec::Severity;
using spec::SourceLocation;

namespace {

struct CompileError {
  SourceLocation location;
  std::string message;
};
// A composite needs a controller that was neither define()d nor provided by the resolver.
struct UnresolvedController : CompileError {};

using Env = std::vector<std::pair<std::string, std::int64_t>>;

bool is_upper(const std::string& s) { return !s.empty() && std::isupper(static_cast<unsigned char>(s[0])); }

std::string args_key(const std::string& name, const std::vector<std::int64_t>& args) {
  std::string k = name;
  if (!args.empty()) {
    k += "(";
    for (std::size_t i = 0; i < args.size(); ++i) k += (i ? "," : "") + std::to_string(args[i]);
    k += ")";
  }
  return k;
}

constexpr std::size_t kMaxExpansion = 5'000'000;
// Nesting of expression evaluation (tree levels, constants through constants, function calls).
constexpr int kMaxEvalDepth = 5000;
// Sets defined through sets, asserts through asserts, processes through processes.
constexpr std::size_t kMaxDefinitionChain = 1000;

}  // namespace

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
    return (at.file.empty() ? std::string() : at.file + ":") + std::to_string(at.line) + ":" + std::to_string(at.column);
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
  std::deque<NamedFormula> fluent_goals;                         // fluents named as goals
  std::map<std::string, logic::FormulaPtr> resolved_named;       // named formula + arguments -> formula

  std::vector<DefinitionInfo> definitions;
  std::vector<logic::Fluent> fluents;
  std::map<std::string, std::uint32_t> fluent_index;
  std::vector<NamedFormula> asserts;
  std::vector<SafetyProperty> safety;
  std::vector<ControllerSpec> controller_specs;
  std::vector<ControllerDefinition> controllers;
  std::vector<UpdatingControllerDefinition> updating;

  std::map<std::string, std::unique_ptr<Lts>> cache;
  std::map<std::string, std::unique_ptr<Lts>> defined;
  std::vector<std::unique_ptr<Lts>> retired;  // replaced entries, kept so earlier pointers stay valid
  std::set<std::string> building;
  Resolver resolver;
  int call_depth = 0;
  int eval_depth = 0;

  template <class Def>
  static std::vector<std::pair<std::string, const Def*>> in_source_order(const std::map<std::string, const Def*>& defs) {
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

  // ------------------------------------------------------------------ expressions
  std::optional<std::int64_t> lookup_var(const Env& env, const std::string& name) const {
    for (auto it = env.rbegin(); it != env.rend(); ++it)
      if (it->first == name) return it->second;
    return std::nullopt;
  }
  std::int64_t const_value(const std::string& name, const SourceLocation& at) {
    auto cv = const_values.find(name);
    if (cv != const_values.end()) return cv->second;
    auto def = consts.find(name);
    if (def == consts.end()) throw CompileError{at, "undefined name '" + name + "'"};
    if (consts_in_progress.count(name)) throw CompileError{at, "constant '" + name + "' is defined in terms of itself"};
    if (auto f = const_failed.find(name); f != const_failed.end()) throw f->second;
    consts_in_progress.insert(name);
    std::int64_t v = 0;
    try {
      v = eval(*def->second->value, {});
    } catch (const CompileError& e) {
      // remembered, so that a long chain of constants fails once rather than once per constant
      const_failed.emplace(name, e);
      consts_in_progress.erase(name);
      throw;
    } catch (...) {
      consts_in_progress.erase(name);
      throw;
    }
    consts_in_progress.erase(name);
    const_values[name] = v;
    return v;
  }
  static std::int64_t apply_binary(const std::string& op, std::int64_t a, std::int64_t b, const SourceLocation& at) {
    std::int64_t r = 0;
    if (op == "+") {
      if (__builtin_add_overflow(a, b, &r)) throw CompileError{at, "integer overflow"};
      return r;
    }
    if (op == "-") {
      if (__builtin_sub_overflow(a, b, &r)) throw CompileError{at, "integer overflow"};
      return r;
    }
    if (op == "*") {
      if (__builtin_mul_overflow(a, b, &r)) throw CompileError{at, "integer overflow"};
      return r;
    }
    if (op == "/" || op == "\\" || op == "%") {
      if (b == 0) throw CompileError{at, "division by zero"};
      if (a == std::numeric_limits<std::int64_t>::min() && b == -1) throw CompileError{at, "integer overflow"};
      return op == "%" ? a % b : a / b;
    }
    if (op == "==") return a == b;
    if (op == "!=") return a != b;
    if (op == "<") return a < b;
    if (op == "<=") return a <= b;
    if (op == ">") return a > b;
    if (op == ">=") return a >= b;
    throw CompileError{at, "unknown operator '" + op + "'"};
  }
  // Expression evaluation recurses over the tree (at most spec::kMaxTreeHeight high), through
  // constants defined by other constants and through function calls; all of it together is
  // bounded by kMaxEvalDepth.
  std::int64_t eval(const spec::Expr& e, const Env& env) {
    struct Depth {
      int& d;
      ~Depth() { --d; }
    } depth{++eval_depth};
    if (eval_depth > kMaxEvalDepth)
      throw CompileError{e.location, "expression evaluation nests more than " + std::to_string(kMaxEvalDepth) +
                                         " levels (constants or functions defined through each other)"};
    return eval_node(e, env);
  }
  std::int64_t eval_node(const spec::Expr& e, const Env& env) {
    using K = spec::Expr::Kind;
    switch (e.kind) {
      case K::integer: return e.value;
      case K::name: {
        if (auto v = lookup_var(env, e.text)) return *v;
        if (!consts.count(e.text)) {
          if (e.text == "True" || e.text == "true" || e.text == "TRUE") return 1;
          if (e.text == "False" || e.text == "false" || e.text == "FALSE") return 0;
        }
        return const_value(e.text, e.location);
      }
      case K::unary: {
        const auto a = eval(*e.args[0], env);
        if (e.text == "-") {
          if (a == std::numeric_limits<std::int64_t>::min()) throw CompileError{e.location, "integer overflow"};
          return -a;
        }
        if (e.text == "!") return a == 0 ? 1 : 0;
        return a;
      }
      case K::binary: {
        // two or more operands of one operator, folded left to right
        const std::string& op = e.text;
        if (op == "&&") {
          for (const auto& a : e.args)
            if (eval(*a, env) == 0) return 0;
          return 1;
        }
        if (op == "||") {
          for (const auto& a : e.args)
            if (eval(*a, env) != 0) return 1;
          return 0;
        }
        std::int64_t acc = eval(*e.args[0], env);
        for (std::size_t i = 1; i < e.args.size(); ++i) acc = apply_binary(op, acc, eval(*e.args[i], env), e.location);
        return acc;
      }
      case K::ternary: return eval(*e.args[0], env) != 0 ? eval(*e.args[1], env) : eval(*e.args[2], env);      case K::call: {
        auto f = functions.find(e.text);
        if (f == functions.end()) throw CompileError{e.location, "undefined function '" + e.text + "'"};
        const auto& def = *f->second;
        if (def.parameters.size() != e.args.size())
          throw CompileError{e.location, "function '" + e.text + "' takes " + std::to_string(def.parameters.size()) +
                                             " arguments, " + std::to_string(e.args.size()) + " given"};
        Env fenv;
        for (std::size_t i = 0; i < e.args.size(); ++i) fenv.emplace_back(def.parameters[i], eval(*e.args[i], env));
        if (++call_depth > 200) {
          call_depth = 0;
          throw CompileError{e.location, "function calls nest too deeply (recursive definition?)"};
        }
        const auto v = eval(*def.body, fenv);
        --call_depth;
        return v;
      }
    }
    return 0;
  }

  // ------------------------------------------------------------------ ranges, labels, sets
  // Values of an index: `[lo..hi]`, `[R]` (a range name), or a single expression.
  // Returns nothing for a set name (handled by the caller as labels).
  std::vector<std::int64_t> range_values(std::int64_t lo, std::int64_t hi, const SourceLocation& at) {
    if (hi < lo) return {};
    if (hi - lo >= static_cast<std::int64_t>(kMaxExpansion)) throw CompileError{at, "range too large"};
    std::vector<std::int64_t> v;
    for (auto i = lo; i <= hi; ++i) v.push_back(i);
    return v;
  }
  bool names_range(const spec::ExprPtr& e, const Env& env) const {
    return e && e->kind == spec::Expr::Kind::name && !lookup_var(env, e->text) && !consts.count(e->text) &&
           ranges.count(e->text);
  }
  bool names_set(const spec::ExprPtr& e, const Env& env) const {
    return e && e->kind == spec::Expr::Kind::name && !lookup_var(env, e->text) && !consts.count(e->text) &&
           !ranges.count(e->text) && sets.count(e->text);
  }
  std::vector<std::int64_t> index_values(const spec::IndexSpec& s, const Env& env) {
    if (s.low) return range_values(eval(*s.low, env), eval(*s.high, env), s.location);
    if (names_range(s.expr, env)) {
      const auto* r = ranges.at(s.expr->text);
      return range_values(eval(*r->low, {}), eval(*r->high, {}), s.location);
    }
    if (!s.variable.empty() && s.expr && s.expr->kind == spec::Expr::Kind::name && !lookup_var(env, s.expr->text) &&
        !consts.count(s.expr->text))
      throw CompileError{s.expr->location, "undefined range '" + s.expr->text + "'"};
    return {eval(*s.expr, env)};
  }

  struct Expanded {
    std::string text;
    Env env;
  };
  void expand_parts(const spec::Label& l, std::size_t i, std::string prefix, const Env& env, std::vector<Expanded>& out) {
    if (out.size() > kMaxExpansion) throw CompileError{l.location, "label expands to too many actions"};
    if (i == l.parts.size()) {
      out.push_back({std::move(prefix), env});
      return;
    }
    const auto& p = l.parts[i];
    const std::string sep = i == 0 ? "" : ".";
    using K = spec::LabelPart::Kind;
    if (p.kind == K::name) {
      if (is_upper(p.name)) {
        if (!sets.count(p.name)) throw CompileError{l.location, "undefined set '" + p.name + "'"};
        for (const auto& s : named_set(p.name, l.location)) expand_parts(l, i + 1, prefix + sep + s, env, out);
        return;
      }
      expand_parts(l, i + 1, prefix + sep + p.name, env, out);
      return;
    }
    if (p.kind == K::set) {
      for (const auto& s : expand_set(*p.set, env)) expand_parts(l, i + 1, prefix + sep + s, env, out);
      return;
    }
    // index
    if (p.index.variable.empty() && names_set(p.index.expr, env)) {
      for (const auto& s : named_set(p.index.expr->text, l.location)) expand_parts(l, i + 1, prefix + "." + s, env, out);
      return;
    }
    for (auto v : index_values(p.index, env)) {
      if (p.index.variable.empty()) {
        expand_parts(l, i + 1, prefix + "[" + std::to_string(v) + "]", env, out);
      } else {
        Env e2 = env;
        e2.emplace_back(p.index.variable, v);
        expand_parts(l, i + 1, prefix + "[" + std::to_string(v) + "]", e2, out);
      }
    }
  }
  std::vector<Expanded> expand_label(const spec::Label& l, const Env& env) {
    std::vector<Expanded> out;
    expand_parts(l, 0, "", env, out);
    return out;
  }
  const std::vector<std::string>& named_set(const std::string& name, const SourceLocation& at) {
    auto c = set_cache.find(name);
    if (c != set_cache.end()) return c->second;
    auto d = sets.find(name);
    if (d == sets.end()) throw CompileError{at, "undefined set '" + name + "'"};
    if (sets_in_progress.count(name)) throw CompileError{at, "set '" + name + "' is defined in terms of itself"};
    if (sets_in_progress.size() >= kMaxDefinitionChain)
      throw CompileError{at, "set '" + name + "' is defined through more than " + std::to_string(kMaxDefinitionChain) +
                                 " other sets"};
    if (auto f = set_failed.find(name); f != set_failed.end()) throw f->second;
    sets_in_progress.insert(name);
    std::vector<std::string> v;
    try {
      v = expand_set(*d->second->value, {});
    } catch (const CompileError& e) {
      set_failed.emplace(name, e);
      sets_in_progress.erase(name);
      throw;
    } catch (...) {
      sets_in_progress.erase(name);
      throw;
    }
    sets_in_progress.erase(name);
    return set_cache[name] = std::move(v);
  }
  std::vector<std::string> expand_set(const spec::SetExpr& s, const Env& env) {
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (const auto& el : s.elements)
      for (auto& x : expand_label(el, env))
        if (seen.insert(x.text).second) out.push_back(std::move(x.text));
    if (s.minus) {
      const auto m = expand_set(*s.minus, env);
      const std::set<std::string> ms(m.begin(), m.end());
      out.erase(std::remove_if(out.begin(), out.end(), [&](const std::string& x) { return ms.count(x) > 0; }), out.end());
    }
    return out;
  }
  std::vector<LabelId> intern_set(const spec::SetExpr& s, const Env& env) {
    std::vector<LabelId> v;
    for (const auto& x : expand_set(s, env)) v.push_back(alphabet.intern(x));
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
  }
  // Labels of `lts` matched by `names` with FSP prefix semantics: `a` matches `a`, `a.b`, `a[1]`.
  std::vector<LabelId> matching_labels(const Lts& lts, const std::vector<std::string>& names) {
    std::vector<LabelId> out;
    for (auto l : lts.alphabet()) {
      const std::string& s = alphabet.name(l);
      for (const auto& n : names)
        if (s == n || (s.size() > n.size() && s.compare(0, n.size(), n) == 0 && (s[n.size()] == '.' || s[n.size()] == '['))) {
          out.push_back(l);
          break;
        }
    }
    return out;
  }
  void relabel_pairs(const std::vector<spec::RelabelItem>& items, const Env& env,
                     std::vector<std::pair<std::string, std::string>>& out) {
    for (const auto& it : items) {
      if (!it.nested.empty() || !it.forall.empty()) {
        std::vector<Env> envs{env};
        for (const auto& b : it.forall) {
          std::vector<Env> next;
          for (const auto& e : envs)
            for (auto v : index_values(b, e)) {
              Env e2 = e;
              if (!b.variable.empty()) e2.emplace_back(b.variable, v);
              next.push_back(std::move(e2));
            }
          envs = std::move(next);
        }
        for (const auto& e : envs) relabel_pairs(it.nested, e, out);
        continue;
      }
      for (const auto& nw : expand_label(it.new_label, env))
        for (const auto& old : expand_label(it.old_label, nw.env)) out.emplace_back(old.text, nw.text);
    }
  }
  Lts apply_suffixes(Lts lts, const spec::Suffixes& s, const Env& env) {
    if (s.alphabet_extension) lts = extend_alphabet(lts, intern_set(*s.alphabet_extension, env));
    if (!s.relabel.empty()) {
      std::vector<std::pair<std::string, std::string>> pairs;
      relabel_pairs(s.relabel, env, pairs);
      std::vector<std::pair<LabelId, LabelId>> mapping;
      for (auto l : lts.alphabet()) {
        const std::string name = alphabet.name(l);
        for (const auto& [old, nw] : pairs) {
          if (name == old) mapping.emplace_back(l, alphabet.intern(nw));
          else if (name.size() > old.size() && name.compare(0, old.size(), old) == 0 &&
                   (name[old.size()] == '.' || name[old.size()] == '['))
            mapping.emplace_back(l, alphabet.intern(nw + name.substr(old.size())));
        }
      }
      lts = relabel(lts, mapping);
    }
    if (s.hide) {
      const auto names = expand_set(*s.hide, env);
      const auto labels = matching_labels(lts, names);
      lts = s.interface_hide ? restrict_to(lts, labels, tau) : hide(lts, labels, tau);
    }
    if (s.priority) {
      const auto names = expand_set(*s.priority, env);
      lts = prioritise(lts, matching_labels(lts, names), s.priority_high);
    }
    return lts;
  }
  Lts apply_modifiers(Lts lts, const spec::Modifiers& m) {
    if (m.property) lts = make_property(lts, tau);
    if (m.deterministic) lts = determinise(lts, tau, false);
    if (m.minimal) lts = minimise(lts, tau);
    return lts;
  }

  Env bind_parameters(const std::vector<spec::Parameter>& params, const std::vector<std::int64_t>& args,
                      const std::string& name, const SourceLocation& at) {
    if (args.size() > params.size())
      throw CompileError{at, "'" + name + "' takes " + std::to_string(params.size()) + " parameters, " +
                                 std::to_string(args.size()) + " given"};
    Env env;
    for (std::size_t i = 0; i < params.size(); ++i)
      env.emplace_back(params[i].name, i < args.size() ? args[i] : eval(*params[i].default_value, env));
    return env;
  }

  // ------------------------------------------------------------------ primitive processes
  struct ProcessBuild {
    Impl& m;
    const spec::ProcessDef& def;
    Env params;
    LtsBuilder b;
    std::map<std::string, StateId> keyed;
    std::set<std::string> resolving;
    std::optional<StateId> stop, error, end;
    struct Work {
      StateId state;
      const spec::ProcExpr* choice;
      Env env;
    };
    std::deque<Work> work;

    StateId stop_state() {
      if (!stop) stop = b.add_state();
      return *stop;
    }
    StateId error_state() {
      if (!error) error = b.add_state();
      return *error;
    }
    StateId end_state() {
      if (!end) end = b.add_state();
      return *end;
    }
    void check_size(const SourceLocation& at) {
      if (b.num_states() > m.max_states)
        throw CompileError{at, "process '" + def.name + "' exceeds " + m.state_limit_text()};
    }
    bool index_matches(const spec::IndexSpec& s, std::int64_t v, Env& env) {
      if (s.low || m.names_range(s.expr, env) || !s.variable.empty()) {
        std::int64_t lo = 0, hi = 0;
        if (s.low) {
          lo = m.eval(*s.low, env);
          hi = m.eval(*s.high, env);
        } else if (m.names_range(s.expr, env)) {
          const auto* r = m.ranges.at(s.expr->text);
          lo = m.eval(*r->low, {});
          hi = m.eval(*r->high, {});
        } else {
          if (s.expr->kind == spec::Expr::Kind::name && !m.lookup_var(env, s.expr->text) && !m.consts.count(s.expr->text))
            throw CompileError{s.expr->location, "undefined range '" + s.expr->text + "'"};
          lo = hi = m.eval(*s.expr, env);
        }
        if (v < lo || v > hi) return false;
        if (!s.variable.empty()) env.emplace_back(s.variable, v);
        return true;
      }
      return m.eval(*s.expr, env) == v;
    }
    StateId state_for_key(const std::string& name, const std::vector<std::int64_t>& vals, const SourceLocation& at) {
      std::string key = name;
      for (auto v : vals) key += "[" + std::to_string(v) + "]";
      auto it = keyed.find(key);
      if (it != keyed.end()) return it->second;
      if (resolving.count(key))
        throw CompileError{at, "'" + key + "' is defined in terms of itself without an action"};
      const spec::ProcExpr* body = nullptr;
      Env env = params;
      if (name == def.name && vals.empty()) {
        body = def.body.get();
      } else {
        bool any = false;
        for (const auto& ld : def.locals) {
          if (ld.name != name) continue;
          any = true;
          if (ld.indices.size() != vals.size()) continue;
          Env e2 = params;
          bool ok = true;
          for (std::size_t i = 0; i < vals.size() && ok; ++i) ok = index_matches(ld.indices[i], vals[i], e2);
          if (ok) {
            body = ld.body.get();
            env = std::move(e2);
            break;
          }
        }
        if (!body) {
          if (!any && !m.options.undefined_as_stop)
            throw CompileError{at, Impl::undefined_process_message(key, def.name)};
          m.report(Severity::warning, at,
                   any ? "'" + key + "' is outside the defined indices of '" + name + "'; treated as STOP"
                       : "process '" + key + "' is not defined in '" + def.name + "'; treated as STOP");
          const StateId s = stop_state();
          keyed[key] = s;
          return s;
        }
      }
      resolving.insert(key);
      const StateId s = state_for_expr(*body, env, &key);
      resolving.erase(key);
      keyed[key] = s;
      return s;
    }
    StateId state_for_expr(const spec::ProcExpr& e, const Env& env, const std::string* key = nullptr) {
      using K = spec::ProcExpr::Kind;
      switch (e.kind) {
        case K::stop: return stop_state();
        case K::error: return error_state();
        case K::end: return end_state();
        case K::ref: {
          if (!e.args.empty())
            throw CompileError{e.location, "process arguments are only supported in compositions ('||')"};
          std::vector<std::int64_t> vals;
          for (const auto& ix : e.indices) vals.push_back(m.eval(*ix, env));
          return state_for_key(e.name, vals, e.location);
        }
        case K::conditional: {
          if (m.eval(*e.condition, env) != 0) return state_for_expr(*e.then_branch, env, key);
          if (e.else_branch) return state_for_expr(*e.else_branch, env, key);
          return stop_state();
        }
        case K::choice: {
          const StateId s = b.add_state();
          check_size(e.location);
          if (key) keyed[*key] = s;
          work.push_back({s, &e, env});
          return s;
        }
        case K::sequence:
          throw CompileError{e.location, "sequential composition ';' is not supported"};
      }
      return stop_state();
    }
    void compile_branches(StateId from, const std::vector<spec::Branch>& branches, const Env& env) {
      for (const auto& br : branches) {
        if (!br.foreach_branches.empty()) {
          if (br.foreach.variable.empty())
            throw CompileError{br.foreach.location, "foreach needs a variable, as in 'foreach [i:R]'"};
          for (auto v : m.index_values(br.foreach, env)) {
            Env e2 = env;
            e2.emplace_back(br.foreach.variable, v);
            compile_branches(from, br.foreach_branches, e2);
          }
          continue;
        }
        if (br.guard && m.eval(*br.guard, env) == 0) continue;
        if (br.actions.empty()) {
          // `(P)` as the only content of a choice is resolved by the parser; reaching here means a
          // nested process stands among actions.
          throw CompileError{br.next ? br.next->location : SourceLocation{}, "a choice branch must start with an action"};
        }
        chain(from, br, env);
      }
    }
    // The prefix `a -> b -> ... -> P`, one state after each action, depth first as written; an
    // explicit stack instead of recursion, so that a chain of any length compiles.
    struct ChainStep {
      StateId from;
      std::size_t action;
      std::vector<std::pair<Env, std::vector<std::string>>> groups;  // expansions by bound variables
      std::size_t next = 0;
    };
    void chain(StateId from, const spec::Branch& br, const Env& env) {
      std::vector<ChainStep> stack;
      auto open = [&](StateId f, std::size_t i, const Env& e) {
        ChainStep step{f, i, {}, 0};
        // Expansions binding the same variables share their continuation state.
        std::map<Env, std::size_t> index;
        for (auto& x : m.expand_label(br.actions[i], e)) {
          auto [it, inserted] = index.try_emplace(x.env, step.groups.size());
          if (inserted) step.groups.push_back({x.env, {}});
          step.groups[it->second].second.push_back(std::move(x.text));
        }
        stack.push_back(std::move(step));
      };
      open(from, 0, env);
      while (!stack.empty()) {
        ChainStep& step = stack.back();
        if (step.next == step.groups.size()) {
          stack.pop_back();
          continue;
        }
        const auto [e2, texts] = step.groups[step.next++];
        const std::size_t i = step.action;
        const StateId source = step.from;
        const bool last = i + 1 == br.actions.size();
        const StateId to = last ? state_for_expr(*br.next, e2) : b.add_state();
        check_size(br.actions[i].location);
        for (const auto& text : texts) b.add_transition(source, m.alphabet.intern(text), to);
        if (!last) open(to, i + 1, e2);
      }
    }
    Lts run() {
      progress::Activity activity("building process '" + def.name + "' (" + where(def.location) + ")");
      const StateId init = state_for_key(def.name, {}, def.location);
      while (!work.empty()) {
        Work w = std::move(work.front());
        work.pop_front();
        compile_branches(w.state, w.choice->branches, w.env);
        activity.update(b.num_states());
      }
      b.set_initial(init);
      if (error) b.set_error_state(*error);
      return reachable_part(std::move(b).build());
    }
  };

  // ------------------------------------------------------------------ composites
  struct Parts {
    std::vector<const Lts*> list;
    std::vector<std::unique_ptr<Lts>> owned;
    const Lts* own(Lts l) {
      owned.push_back(std::make_unique<Lts>(std::move(l)));
      return owned.back().get();
    }
  };
  Lts compose_or_throw(const std::vector<const Lts*>& parts, const SourceLocation& at, const std::string& what) {
    auto r = compose(parts, tau, max_states, "composing " + what + " (" + where(at) + ")");
    if (!r) throw CompileError{at, what + ": " + r.reason() + "; " + limit_hint()};
    return std::move(r).value();
  }
  // Relabelling distributes over the components (so relabelled actions synchronise, as in FSP's
  // `(a:BUFF || b:BUFF)/{a.out/b.in}`); hiding and priority apply to their composition.
  void apply_composite_suffixes(Parts& sub, const spec::Suffixes& s, const Env& env, const SourceLocation& at, Parts& out) {
    std::vector<const Lts*> parts = sub.list;
    if (!s.relabel.empty()) {
      spec::Suffixes only_relabel;
      only_relabel.relabel = s.relabel;
      for (auto& p : parts) p = sub.own(apply_suffixes(*p, only_relabel, env));
    }
    for (auto& o : sub.owned) out.owned.push_back(std::move(o));
    sub.owned.clear();
    if (!s.hide && !s.priority) {
      out.list.insert(out.list.end(), parts.begin(), parts.end());
      return;
    }
    spec::Suffixes rest;
    rest.hide = s.hide;
    rest.interface_hide = s.interface_hide;
    rest.priority = s.priority;
    rest.priority_high = s.priority_high;
    out.list.push_back(out.own(apply_suffixes(compose_or_throw(parts, at, "a hidden sub-composition"), rest, env)));
  }
  bool has_suffix(const spec::Suffixes& s) const { return !s.relabel.empty() || s.hide || s.priority || s.alphabet_extension; }
  void collect(const spec::CompExpr& e, const Env& env, Parts& out) {
    using K = spec::CompExpr::Kind;
    switch (e.kind) {
      case K::parallel: {
        if (!has_suffix(e.suffixes)) {
          for (const auto& p : e.parts) collect(*p, env, out);
          return;
        }
        Parts sub;
        for (const auto& p : e.parts) collect(*p, env, sub);
        apply_composite_suffixes(sub, e.suffixes, env, e.location, out);
        return;
      }
      case K::ref: {
        std::vector<std::int64_t> args;
        for (const auto& a : e.args) args.push_back(eval(*a, env));
        for (const auto& a : e.indices) args.push_back(eval(*a, env));
        const Lts* l = get(e.name, args, e.location);
        if (has_suffix(e.suffixes)) l = out.own(apply_suffixes(*l, e.suffixes, env));
        out.list.push_back(l);
        return;
      }
      case K::forall: {
        std::vector<Env> envs{env};
        for (const auto& b : e.bindings) {
          std::vector<Env> next;
          for (const auto& en : envs)
            for (auto v : index_values(b, en)) {
              Env e2 = en;
              if (!b.variable.empty()) e2.emplace_back(b.variable, v);
              next.push_back(std::move(e2));
            }
          envs = std::move(next);
        }
        for (const auto& en : envs) collect(*e.parts[0], en, out);
        return;
      }
      case K::prefix:
      case K::share: {
        Parts sub;
        collect(*e.parts[0], env, sub);
        const Lts child = compose_or_throw(sub.list, e.location, "a prefixed sub-composition");
        std::vector<std::string> prefixes;
        for (auto& x : expand_label(e.prefix, env)) prefixes.push_back(std::move(x.text));
        auto relabelled = [&](const std::vector<std::string>& ps) {
          std::vector<std::pair<LabelId, LabelId>> mapping;
          for (auto l : child.alphabet()) {
            if (l == tau) continue;
            for (const auto& p : ps) mapping.emplace_back(l, alphabet.intern(p + "." + alphabet.name(l)));
          }
          return relabel(child, mapping);
        };
        if (e.kind == K::prefix) {
          for (const auto& p : prefixes) out.list.push_back(out.own(relabelled({p})));
        } else {
          out.list.push_back(out.own(relabelled(prefixes)));
        }
        return;
      }
      case K::conditional: {
        if (eval(*e.condition, env) != 0) collect(*e.parts[0], env, out);
        else if (e.parts.size() > 1) collect(*e.parts[1], env, out);
        return;
      }
    }
  }

  // ------------------------------------------------------------------ formulas
  // `x0 op x1 op ...` of an associative operator: left to right when short, balanced when long, so
  // that a quantifier over a large range gives a shallow formula.
  static logic::FormulaPtr balanced(logic::Op op, const std::vector<logic::FormulaPtr>& xs, std::size_t lo,
                                    std::size_t hi) {
    if (hi - lo <= 32) {
      auto acc = xs[lo];
      for (std::size_t i = lo + 1; i < hi; ++i) acc = logic::make_binary(op, acc, xs[i]);
      return acc;
    }
    const std::size_t mid = lo + (hi - lo) / 2;
    return logic::make_binary(op, balanced(op, xs, lo, mid), balanced(op, xs, mid, hi));
  }
  logic::FormulaPtr resolve_formula(const spec::FormulaAst& f, const Env& env, std::set<std::string>& active) {
    auto r = resolve_node(f, env, active);
    if (r->height > logic::kMaxFormulaHeight)
      throw CompileError{f.location, "formula nested too deep (more than " + std::to_string(logic::kMaxFormulaHeight) +
                                         " levels once asserts are expanded)"};
    return r;
  }
  logic::FormulaPtr resolve_node(const spec::FormulaAst& f, const Env& env, std::set<std::string>& active) {
    using K = spec::FormulaAst::Kind;
    switch (f.kind) {
      case K::constant: return logic::make_constant(f.value);
      case K::set_atom: return logic::make_action(intern_set(*f.set, env));
      case K::atom: return resolve_atom(f, env, active);
      case K::unary: {
        auto a = resolve_formula(*f.lhs, env, active);
        const logic::Op op = f.op == "!" ? logic::Op::not_ : f.op == "X" ? logic::Op::next
                           : f.op == "[]" ? logic::Op::always : logic::Op::eventually;
        return logic::make_unary(op, a);
      }
      case K::binary: {
        auto a = resolve_formula(*f.lhs, env, active);
        auto b = resolve_formula(*f.rhs, env, active);
        logic::Op op = logic::Op::and_;
        if (f.op == "||") op = logic::Op::or_;
        else if (f.op == "->") op = logic::Op::implies;
        else if (f.op == "<->") op = logic::Op::iff;
        else if (f.op == "U") op = logic::Op::until;
        else if (f.op == "W") op = logic::Op::weak_until;
        else if (f.op == "R") op = logic::Op::release;
        return logic::make_binary(op, a, b);
      }
      case K::quantified: {
        std::vector<Env> envs{env};
        for (const auto& b : f.bindings) {
          std::vector<Env> next;
          for (const auto& en : envs)
            for (auto v : index_values(b, en)) {
              Env e2 = en;
              if (!b.variable.empty()) e2.emplace_back(b.variable, v);
              next.push_back(std::move(e2));
            }
          envs = std::move(next);
        }
        const bool all = f.op == "forall";
        std::vector<logic::FormulaPtr> xs;
        for (const auto& en : envs) xs.push_back(resolve_formula(*f.lhs, en, active));
        if (xs.empty()) return logic::make_constant(all);
        return balanced(all ? logic::Op::and_ : logic::Op::or_, xs, 0, xs.size());
      }
    }
    return logic::make_constant(true);
  }
  logic::FormulaPtr resolve_atom(const spec::FormulaAst& f, const Env& env, std::set<std::string>& active) {
    const auto& parts = f.atom.parts;
    const bool named = !parts.empty() && parts[0].kind == spec::LabelPart::Kind::name && is_upper(parts[0].name);
    if (!named) {
      std::vector<LabelId> labels;
      for (const auto& x : expand_label(f.atom, env)) labels.push_back(alphabet.intern(x.text));
      return logic::make_action(std::move(labels));
    }
    const std::string& head = parts[0].name;
    bool only_indices = true;
    for (std::size_t i = 1; i < parts.size(); ++i)
      only_indices = only_indices && parts[i].kind == spec::LabelPart::Kind::index && parts[i].index.variable.empty() &&
                     !parts[i].index.low;
    if (only_indices) {
      std::string full = head;
      std::vector<std::int64_t> idx;
      for (std::size_t i = 1; i < parts.size(); ++i) {
        const auto v = eval(*parts[i].index.expr, env);
        idx.push_back(v);
        full += "[" + std::to_string(v) + "]";
      }
      if (auto it = fluent_index.find(full); it != fluent_index.end()) return logic::make_fluent(it->second);
      const spec::FormulaDef* named_def = nullptr;
      if (auto a = assert_defs.find(head); a != assert_defs.end()) named_def = a->second;
      else if (auto p = formula_defs.find(head); p != formula_defs.end()) named_def = p->second;
      if (named_def) {
        std::vector<std::int64_t> args;
        for (const auto& a : f.args) args.push_back(eval(*a, env));
        args.insert(args.end(), idx.begin(), idx.end());
        const std::string key = args_key(head, args);
        if (active.count(key)) throw CompileError{f.location, "'" + head + "' is defined in terms of itself"};
        if (active.size() >= kMaxDefinitionChain)
          throw CompileError{f.location, "'" + head + "' is defined through more than " +
                                             std::to_string(kMaxDefinitionChain) + " other asserts"};
        const auto& def = *named_def;
        const std::string memo_key = (def.kind == spec::FormulaDef::Kind::assertion ? "a:" : "p:") + key;
        if (auto m = resolved_named.find(memo_key); m != resolved_named.end()) return m->second;
        Env fenv = bind_parameters(def.parameters, args, head, f.location);
        active.insert(key);
        logic::FormulaPtr r;
        try {
          r = resolve_formula(*def.formula, fenv, active);
        } catch (...) {
          active.erase(key);
          throw;
        }
        active.erase(key);
        resolved_named.emplace(memo_key, r);
        return r;
      }
      if (parts.size() == 1 && sets.count(head)) return logic::make_action(intern_set_named(head, f.location));
      if (parts.size() == 1 && (head == "True" || head == "TRUE")) return logic::make_constant(true);
      if (parts.size() == 1 && (head == "False" || head == "FALSE")) return logic::make_constant(false);
      // A fluent family used with an index out of its range.
      throw CompileError{f.location, "undefined fluent or assertion '" + full + "'"};
    }
    std::vector<LabelId> labels;
    for (const auto& x : expand_label(f.atom, env)) labels.push_back(alphabet.intern(x.text));
    return logic::make_action(std::move(labels));
  }
  std::vector<LabelId> intern_set_named(const std::string& name, const SourceLocation& at) {
    std::vector<LabelId> v;
    for (const auto& s : named_set(name, at)) v.push_back(alphabet.intern(s));
    std::sort(v.begin(), v.end());
    return v;
  }
  logic::FormulaPtr formula_of(const spec::FormulaDef& def, const std::vector<std::int64_t>& args, const SourceLocation& at) {
    Env env = bind_parameters(def.parameters, args, def.name, at);
    std::set<std::string> active{args_key(def.name, args)};
    return resolve_formula(*def.formula, env, active);
  }

  // ------------------------------------------------------------------ lookup and build
  const Lts* get(const std::string& name, const std::vector<std::int64_t>& args, const SourceLocation& at) {
    if (auto d = defined.find(name); d != defined.end()) return d->second.get();
    const DefinitionInfo* info = nullptr;
    for (const auto& di : definitions)
      if (di.name == name) info = &di;
    if (info && (info->kind == DefinitionKind::controller || info->kind == DefinitionKind::heuristic ||
                 info->kind == DefinitionKind::updating_controller)) {
      if (resolver) {
        // The resolver may call back into the model; guard against loops.
        if (building.count("resolve:" + name)) throw CompileError{at, "controller '" + name + "' depends on itself"};
        building.insert("resolve:" + name);
        CompiledModel outer{std::shared_ptr<Impl>(std::shared_ptr<Impl>{}, this)};
        auto r = resolver(outer, name);
        building.erase("resolve:" + name);
        if (!r) throw CompileError{at, "controller '" + name + "': " + r.reason()};
        auto& slot = defined[name];
        if (slot) retired.push_back(std::move(slot));  // a define() during resolution may still be referenced
        slot = std::make_unique<Lts>(std::move(r).value());
        return slot.get();
      }
      throw UnresolvedController{{at, "'" + name + "' is a controller definition that has not been synthesised"}};
    }
    const std::string key = args_key(name, args);
    if (auto c = cache.find(key); c != cache.end()) return c->second.get();
    if (building.count(key)) throw CompileError{at, "'" + name + "' is composed from itself"};
    if (building.size() >= kMaxDefinitionChain)
      throw CompileError{at, "'" + name + "' is built from a chain of more than " + std::to_string(kMaxDefinitionChain) +
                                 " definitions"};
    building.insert(key);
    struct Unmark {
      std::set<std::string>& s;
      std::string k;
      ~Unmark() { s.erase(k); }
    } unmark{building, key};
    Lts result;
    if (auto p = processes.find(name); p != processes.end()) {
      const auto& def = *p->second;
      ProcessBuild pb{*this, def, bind_parameters(def.parameters, args, name, at), LtsBuilder{}, {}, {}, {}, {}, {}, {}};
      Lts raw = pb.run();
      result = apply_modifiers(apply_suffixes(std::move(raw), def.suffixes, pb.params), def.modifiers);
    } else if (auto c2 = composites.find(name); c2 != composites.end()) {
      const auto& def = *c2->second;
      Env env = bind_parameters(def.parameters, args, name, at);
      Parts parts, top;
      collect(*def.body, env, parts);
      apply_composite_suffixes(parts, def.suffixes, env, def.location, top);
      result = apply_modifiers(compose_or_throw(top.list, def.location, "'" + name + "'"), def.modifiers);
    } else if (auto f = formula_defs.find(name); f != formula_defs.end()) {
      const auto formula = formula_of(*f->second, args, at);
      auto mon = logic::build_safety_monitor(*formula, fluents, f->second->kind == spec::FormulaDef::Kind::constraint,
                                             max_states);
      if (!mon) throw CompileError{f->second->location, mon.reason()};
      result = std::move(mon).value();
    } else if (assert_defs.count(name)) {
      throw CompileError{at, "'" + name + "' is an assert, not a process (use ltl_property or constraint)"};
    } else {
      throw CompileError{at, "undefined process or composite '" + name + "'"};
    }
    if (result.num_states() > max_states) throw CompileError{at, "'" + name + "' exceeds " + state_limit_text()};
    auto [it, inserted] = cache.emplace(key, std::make_unique<Lts>(std::move(result)));
    return it->second.get();
  }

  // ------------------------------------------------------------------ tables
  std::vector<std::string> names_of(const spec::SetExprPtr& s) {
    std::vector<std::string> out;
    if (!s) return out;
    for (const auto& el : s->elements) {
      if (el.parts.size() == 1 && el.parts[0].kind == spec::LabelPart::Kind::name) out.push_back(el.parts[0].name);
      else if (el.parts.size() == 1 && el.parts[0].kind == spec::LabelPart::Kind::set) {
        auto inner = names_of(el.parts[0].set);
        out.insert(out.end(), inner.begin(), inner.end());
      } else {
        for (auto& x : expand_label(el, {})) out.push_back(x.text);
      }
    }
    return out;
  }
  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const CompileError& e) {
      report(Severity::error, e.location, e.message);
    }
  }
  /// Every reference inside a process body names the process itself or one of its local
  /// processes: otherwise an error (or, with undefined_as_stop, a warning) at the reference, for
  /// every process of the model whether it is built or not.
  void check_local_references() {
    for (const auto& [name, def] : processes) {
      std::set<std::string> known{def->name};
      for (const auto& l : def->locals) known.insert(l.name);
      std::vector<const spec::ProcExpr*> todo;
      const auto push = [&](const spec::ProcExprPtr& e) {
        if (e) todo.push_back(e.get());
      };
      std::vector<const std::vector<spec::Branch>*> branch_lists;
      push(def->body);
      for (const auto& l : def->locals) push(l.body);
      while (!todo.empty() || !branch_lists.empty()) {
        if (!branch_lists.empty()) {
          const auto* bs = branch_lists.back();
          branch_lists.pop_back();
          for (const auto& b : *bs) {
            push(b.next);
            if (!b.foreach_branches.empty()) branch_lists.push_back(&b.foreach_branches);
          }
          continue;
        }
        const auto* e = todo.back();
        todo.pop_back();
        using K = spec::ProcExpr::Kind;
        if (e->kind == K::ref && !known.count(e->name)) {
          if (options.undefined_as_stop)
            report(Severity::warning, e->location,
                   "process '" + e->name + "' is not defined in '" + def->name + "'; treated as STOP");
          else
            report(Severity::error, e->location, undefined_process_message(e->name, def->name));
        }
        if (e->kind == K::choice) branch_lists.push_back(&e->branches);
        if (e->kind == K::conditional) {
          push(e->then_branch);
          push(e->else_branch);
        }
        // A sequence `P;Q` names top-level processes; it is refused where it is compiled.
      }
    }
  }
  static std::string undefined_process_message(const std::string& ref, const std::string& process) {
    return "process '" + ref + "' is not defined in '" + process +
           "' (define it, or use --undefined-as-stop to read it as STOP as older MTSA models expect)";
  }
  void build_tables() {
    auto add_def = [&](const std::string& name, DefinitionKind k, std::size_t params, const SourceLocation& l) {
      for (const auto& d : definitions)
        if (d.name == name) {
          report(Severity::error, l, "'" + name + "' is already defined (at line " + std::to_string(d.location.line) + ")");
          return false;
        }
      definitions.push_back({name, k, params, l});
      return true;
    };
    for (const auto& d : module.definitions) {
      if (d.constant) {
        if (consts.count(d.constant->name)) report(Severity::error, d.constant->location, "constant '" + d.constant->name + "' is already defined");
        consts[d.constant->name] = d.constant.get();
      } else if (d.range) {
        ranges[d.range->name] = d.range.get();
      } else if (d.set) {
        sets[d.set->name] = d.set.get();
      } else if (d.function) {
        functions[d.function->name] = d.function.get();
      } else if (d.process) {
        if (add_def(d.process->name, DefinitionKind::process, d.process->parameters.size(), d.process->location))
          processes[d.process->name] = d.process.get();
      } else if (d.composite) {
        if (add_def(d.composite->name, DefinitionKind::composite, d.composite->parameters.size(), d.composite->location))
          composites[d.composite->name] = d.composite.get();
      } else if (d.formula) {
        const auto k = d.formula->kind;
        if (k != spec::FormulaDef::Kind::assertion &&
            !add_def(d.formula->name, k == spec::FormulaDef::Kind::constraint ? DefinitionKind::constraint : DefinitionKind::ltl_property,
                     d.formula->parameters.size(), d.formula->location))
          continue;
        auto& table = k == spec::FormulaDef::Kind::assertion ? assert_defs : formula_defs;
        if (table.count(d.formula->name)) {
          report(Severity::error, d.formula->location, "'" + d.formula->name + "' is already defined");
          continue;
        }
        table[d.formula->name] = d.formula.get();
      } else if (d.controller) {
        add_def(d.controller->name, d.controller->heuristic ? DefinitionKind::heuristic : DefinitionKind::controller, 0,
                d.controller->location);
      } else if (d.updating_controller) {
        add_def(d.updating_controller->name, DefinitionKind::updating_controller, 0, d.updating_controller->location);
      }
    }
    // Fluents (indexed ones expanded).
    for (const auto& d : module.definitions) {
      if (!d.fluent) continue;
      const auto& fd = *d.fluent;
      guarded([&] {
        std::vector<std::pair<Env, std::string>> inst{{{}, fd.name}};
        for (const auto& ix : fd.indices) {
          std::vector<std::pair<Env, std::string>> next;
          for (const auto& [env, name] : inst)
            for (auto v : index_values(ix, env)) {
              Env e2 = env;
              if (!ix.variable.empty()) e2.emplace_back(ix.variable, v);
              next.emplace_back(std::move(e2), name + "[" + std::to_string(v) + "]");
            }
          inst = std::move(next);
        }
        for (const auto& [env, name] : inst) {
          logic::Fluent f;
          f.name = name;
          f.initiating = intern_set(*fd.initiating, env);
          f.terminating = intern_set(*fd.terminating, env);
          f.initially = fd.initially ? eval(*fd.initially, env) != 0 : false;
          if (fluent_index.count(name)) {
            report(Severity::error, fd.location, "fluent '" + name + "' is already defined");
            continue;
          }
          fluent_index[name] = static_cast<std::uint32_t>(fluents.size());
          fluents.push_back(std::move(f));
        }
      });
    }
    // Formulas with default arguments.
    for (const auto& d : module.definitions) {
      if (!d.formula) continue;
      const auto& fd = *d.formula;
      const auto& table = fd.kind == spec::FormulaDef::Kind::assertion ? assert_defs : formula_defs;
      if (auto t = table.find(fd.name); t == table.end() || t->second != &fd) continue;
      guarded([&] {
        auto f = formula_of(fd, {}, fd.location);
        if (fd.kind == spec::FormulaDef::Kind::assertion) asserts.push_back({fd.name, f, fd.location});
        else safety.push_back({fd.name, fd.kind == spec::FormulaDef::Kind::constraint, f, fd.location});
      });
    }
    // Controller specifications, controllers, updating controllers.
    for (const auto& d : module.definitions) {
      if (d.controller_spec) {
        const auto& cs = *d.controller_spec;
        guarded([&] {
          ControllerSpec s;
          s.name = cs.name;
          s.location = cs.location;
          for (const auto& f : cs.fields) {
            if (!f.value) {
              if (f.name == "nonblocking") s.nonblocking = true;
              else s.flags.push_back(f.name);
              continue;
            }
            if (f.name == "safety") s.safety = names_of(f.value);
            else if (f.name == "assumption") s.assumptions = names_of(f.value);
            else if (f.name == "liveness") s.liveness = names_of(f.value);
            else if (f.name == "failure") s.failures = names_of(f.value);
            else if (f.name == "controllable") s.controllable = intern_set(*f.value, {});
            else s.other_fields.emplace_back(f.name, names_of(f.value));
          }
          for (const auto& n : s.safety)
            if (!formula_defs.count(n))
              report(Severity::error, cs.location, "safety goal '" + n + "' of '" + cs.name + "' is not an ltl_property");
          for (const auto* list : {&s.assumptions, &s.liveness, &s.failures})
            for (const auto& n : *list)
              if (!assert_defs.count(n) && !fluent_index.count(n))
                report(Severity::error, cs.location, "goal '" + n + "' of '" + cs.name + "' is not an assert or a fluent");
          controller_specs.push_back(std::move(s));
        });
      } else if (d.controller) {
        const auto& c = *d.controller;
        ControllerDefinition cd;
        cd.name = c.name;
        cd.kind = c.heuristic ? DefinitionKind::heuristic : DefinitionKind::controller;
        cd.spec = c.spec;
        cd.location = c.location;
        const auto& env = *c.environment;
        if (env.kind == spec::CompExpr::Kind::ref && env.args.empty() && env.indices.empty() && !has_suffix(env.suffixes)) {
          cd.environment = env.name;
        } else {
          auto comp = std::make_shared<spec::CompositeDef>();
          comp->name = c.name + ".environment";
          comp->body = c.environment;
          comp->location = c.location;
          synthetic_composites.push_back(comp);
          composites[comp->name] = comp.get();
          cd.environment = comp->name;
        }
        controllers.push_back(std::move(cd));
      } else if (d.updating_controller) {
        const auto& u = *d.updating_controller;
        guarded([&] {
          UpdatingControllerDefinition ud;
          ud.name = u.name;
          ud.location = u.location;
          for (const auto& f : u.fields) {
            if (!f.value) {
              if (f.name == "nonblocking") ud.nonblocking = true;
              else ud.flags.push_back(f.name);
              continue;
            }
            auto names = names_of(f.value);
            const std::string one = names.empty() ? std::string{} : names[0];
            if (f.name == "oldController") ud.old_controller = one;
            else if (f.name == "mapping") ud.mapping = one;
            else if (f.name == "oldEnvironment") ud.old_environment = one;
            else if (f.name == "newEnvironment") ud.new_environment = one;
            else if (f.name == "oldGoal") ud.old_goal = one;
            else if (f.name == "newGoal") ud.new_goal = one;
            else if (f.name == "transition") ud.transition = names;
            else ud.other_fields.emplace_back(f.name, names);
          }
          updating.push_back(std::move(ud));
        });
      }
    }
    // The names an updatingController block refers to, each at its own location.
    for (const auto& d : module.definitions) {
      if (!d.updating_controller) continue;
      const auto& u = *d.updating_controller;
      auto kind_of = [&](const std::string& n) -> std::optional<DefinitionKind> {
        for (const auto& di : definitions)
          if (di.name == n) return di.kind;
        return std::nullopt;
      };
      auto is_spec = [&](const std::string& n) {
        return std::any_of(controller_specs.begin(), controller_specs.end(), [&](const ControllerSpec& cs) { return cs.name == n; });
      };
      std::set<std::string> given;
      for (const auto& f : u.fields) {
        given.insert(f.name);
        if (!f.value) {
          if (f.name != "nonblocking")
            report(Severity::warning, f.location, "'" + f.name + "' is not a field of an updatingController; it is ignored");
          continue;
        }
        static const std::set<std::string> known{"oldController", "mapping", "oldEnvironment", "newEnvironment",
                                                 "oldGoal",       "newGoal", "transition"};
        if (f.name == "oldPropositions" || f.name == "newPropositions") {
          report(Severity::warning, f.location,
                 "'" + f.name + "' (MTSA's earlier update syntax) is not used: the state map comes from the synthesis");
          continue;
        }
        if (!known.count(f.name)) {
          report(Severity::warning, f.location, "'" + f.name + "' is not a field of an updatingController; it is ignored");
          continue;
        }
        for (const auto& el : f.value->elements) {
          if (el.parts.size() != 1 || el.parts[0].kind != spec::LabelPart::Kind::name) continue;
          const std::string& n = el.parts[0].name;
          const auto at = el.location.line ? el.location : f.location;
          if (f.name == "oldGoal" || f.name == "newGoal") {
            if (!is_spec(n))
              report(Severity::error, at, f.name + " '" + n + "' of '" + u.name + "' is not a controllerSpec");
          } else if (f.name == "transition") {
            if (!formula_defs.count(n))
              report(Severity::error, at,
                     "transition requirement '" + n + "' of '" + u.name + "' is not an ltl_property or constraint");
          } else {
            const auto k = kind_of(n);
            if (!k)
              report(Severity::error, at, f.name + " '" + n + "' of '" + u.name + "' is not defined");
            else if (*k == DefinitionKind::ltl_property || *k == DefinitionKind::constraint ||
                     (*k == DefinitionKind::updating_controller && f.name != "oldController"))  // an update of an update
              report(Severity::error, at, f.name + " '" + n + "' of '" + u.name + "' is not a process or composite");
          }
        }
      }
      for (const char* required : {"oldController", "oldGoal", "newGoal"})
        if (!given.count(required)) report(Severity::error, u.location, "updatingController '" + u.name + "' has no " + required);
      if (!given.count("mapping") && !(given.count("oldEnvironment") && given.count("newEnvironment")))
        report(Severity::error, u.location,
               "updatingController '" + u.name + "' needs mapping = ... (or oldEnvironment and newEnvironment)");
    }
    // Evaluate constants and sets once so that their errors are reported even when unused.
    // In the order written, so that a constant defined by the one above it needs no recursion.
    for (const auto& entry : in_source_order(consts))
      guarded([&] { (void)const_value(entry.first, entry.second->location); });
    for (const auto& entry : ranges)
      guarded([&] {
        (void)eval(*entry.second->low, {});
        (void)eval(*entry.second->high, {});
      });
    for (const auto& entry : in_source_order(sets))
      guarded([&] { (void)named_set(entry.first, entry.second->location); });
  }
};

CompiledModel::CompiledModel() : impl_(std::make_shared<Impl>()) { impl_->tau = impl_->alphabet.intern("tau"); }
CompiledModel::CompiledModel(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

Alphabet& CompiledModel::alphabet() { return impl_->alphabet; }
const Alphabet& CompiledModel::alphabet() const { return impl_->alphabet; }
LabelId CompiledModel::tau_label() const { return impl_->tau; }
const std::vector<spec::Diagnostic>& CompiledModel::diagnostics() const { return impl_->diags; }
bool CompiledModel::ok() const { return !spec::has_errors(impl_->diags); }
const std::vector<DefinitionInfo>& CompiledModel::definitions() const { return impl_->definitions; }
const DefinitionInfo* CompiledModel::find_definition(std::string_view name) const {
  for (const auto& d : impl_->definitions)
    if (d.name == name) return &d;
  return nullptr;
}

Result<const Lts*> CompiledModel::lts(const std::string& name) { return lts(name, {}); }
Result<const Lts*> CompiledModel::lts(const std::string& name, const std::vector<std::int64_t>& args) {
  const DefinitionInfo* d = find_definition(name);
  const SourceLocation at = d ? d->location : SourceLocation{impl_->file, 1, 1};
  try {
    return impl_->get(name, args, at);
  } catch (const UnresolvedController& e) {
    impl_->report(Severity::note, e.location, e.message);
    return Failure{e.message};
  } catch (const CompileError& e) {
    impl_->report(Severity::error, e.location, e.message);
    return Failure{(e.location.file.empty() ? "<input>" : e.location.file) + ":" + std::to_string(e.location.line) + ":" +
                   std::to_string(e.location.column) + ": " + e.message};
  }
}

const std::vector<logic::Fluent>& CompiledModel::fluents() const { return impl_->fluents; }
std::optional<std::uint32_t> CompiledModel::find_fluent(std::string_view name) const {
  auto it = impl_->fluent_index.find(std::string(name));
  if (it == impl_->fluent_index.end()) return std::nullopt;
  return it->second;
}
const std::vector<NamedFormula>& CompiledModel::asserts() const { return impl_->asserts; }
const NamedFormula* CompiledModel::find_assert(std::string_view name) const {
  for (const auto& a : impl_->asserts)
    if (a.name == name) return &a;
  for (const auto& a : impl_->fluent_goals)
    if (a.name == name) return &a;
  if (auto f = find_fluent(name)) {
    const auto* def = find_definition(name);
    impl_->fluent_goals.push_back({std::string(name), logic::make_fluent(*f), def ? def->location : SourceLocation{}});
    return &impl_->fluent_goals.back();
  }
  return nullptr;
}
const std::vector<SafetyProperty>& CompiledModel::safety_properties() const { return impl_->safety; }
const SafetyProperty* CompiledModel::find_safety_property(std::string_view name) const {
  for (const auto& a : impl_->safety)
    if (a.name == name) return &a;
  return nullptr;
}
const std::vector<ControllerSpec>& CompiledModel::controller_specs() const { return impl_->controller_specs; }
const ControllerSpec* CompiledModel::find_controller_spec(std::string_view name) const {
  for (const auto& a : impl_->controller_specs)
    if (a.name == name) return &a;
  return nullptr;
}
const std::vector<ControllerDefinition>& CompiledModel::controllers() const { return impl_->controllers; }
const ControllerDefinition* CompiledModel::find_controller(std::string_view name) const {
  for (const auto& a : impl_->controllers)
    if (a.name == name) return &a;
  return nullptr;
}
const std::vector<UpdatingControllerDefinition>& CompiledModel::updating_controllers() const { return impl_->updating; }
const UpdatingControllerDefinition* CompiledModel::find_updating_controller(std::string_view name) const {
  for (const auto& a : impl_->updating)
    if (a.name == name) return &a;
  return nullptr;
}

void CompiledModel::define(const std::string& name, Lts lts) {
  auto& slot = impl_->defined[name];
  if (slot) impl_->retired.push_back(std::move(slot));
  slot = std::make_unique<Lts>(std::move(lts));
  // Composites may have used an earlier binding; drop them (processes do not depend on controllers).
  for (auto it = impl_->cache.begin(); it != impl_->cache.end();) {
    const std::string base = it->first.substr(0, it->first.find('('));
    if (impl_->composites.count(base)) {
      impl_->retired.push_back(std::move(it->second));
      it = impl_->cache.erase(it);
    } else {
      ++it;
    }
  }
}
void CompiledModel::set_resolver(Resolver resolver) { impl_->resolver = std::move(resolver); }
void CompiledModel::set_state_limit(std::size_t max_states) { impl_->max_states = max_states; }

CompiledModel compile_model_text(std::string_view text, const std::string& file_name, const CompileOptions& options) {
  auto impl = std::make_shared<CompiledModel::Impl>();
  impl->options = options;
  impl->tau = impl->alphabet.intern("tau");
  impl->file = file_name;
  {
    std::size_t start = 0;
    for (std::size_t i = 0; i <= text.size(); ++i)
      if (i == text.size() || text[i] == '\n') {
        std::string l(text.substr(start, i - start));
        if (!l.empty() && l.back() == '\r') l.pop_back();
        if (l.size() > 200) l.resize(200);
        impl->lines.push_back(std::move(l));
        start = i + 1;
      }
  }
  auto parsed = spec::parse(text, file_name);
  impl->module = std::move(parsed.module);
  impl->diags = std::move(parsed.diagnostics);
  impl->build_tables();
  impl->check_local_references();
  return CompiledModel(impl);
}

CompiledModel compile_model_file(const std::filesystem::path& path, const CompileOptions& options) {
  auto text = read_file(path);
  if (!text) {
    auto m = compile_model_text("", path.string(), options);
    m.impl_->diags.push_back({Severity::error, {path.string(), 1, 1}, text.reason(), {}});
    return m;
  }
  return compile_model_text(text.value(), path.string(), options);
}

AssertCheck check_assert(CompiledModel& model, const std::string& assert_name, const std::string& composite_name,
                         bool fair_choice) {
  AssertCheck out;
  const NamedFormula* a = model.find_assert(assert_name);
  logic::FormulaPtr formula = a ? a->formula : nullptr;
  if (!formula)
    if (const auto* sp = model.find_safety_property(assert_name)) formula = sp->formula;
  if (!formula) {
    out.verdict = AssertCheck::Verdict::error;
    out.message = "no assert named '" + assert_name + "'";
    return out;
  }
  auto sys = model.lts(composite_name);
  if (!sys) {
    out.verdict = AssertCheck::Verdict::error;
    out.message = sys.reason();
    return out;
  }
  auto r = logic::check_ltl(*sys.value(), *formula, model.fluents(), model.tau_label(), 20'000'000, fair_choice);
  if (!r) {
    out.verdict = AssertCheck::Verdict::error;
    out.message = r.reason();
    return out;
  }
  out.product_states = r.value().product_states;
  out.verdict = r.value().holds ? AssertCheck::Verdict::holds : AssertCheck::Verdict::violated;
  for (auto l : r.value().trace) out.trace.push_back(model.alphabet().name(l));
  out.loop_start = r.value().loop_start;
  return out;
}

}  // namespace ama::lts
