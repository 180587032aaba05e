// Expressions, ranges, sets and labels of the compiled model.
#include <limits>

#include "ama/common/stack_guard.hpp"
#include "model_impl.hpp"

namespace ama::lts {

std::optional<std::int64_t> CompiledModel::Impl::lookup_var(const Env& env, const std::string& name) const {
  for (auto it = env.rbegin(); it != env.rend(); ++it)
    if (it->first == name) return it->second;
  return std::nullopt;
}

std::int64_t CompiledModel::Impl::const_value(const std::string& name, const SourceLocation& at) {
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

std::int64_t CompiledModel::Impl::apply_binary(const std::string& op, std::int64_t a, std::int64_t b,
                                               const SourceLocation& at) {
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

std::int64_t CompiledModel::Impl::eval(const spec::Expr& e, const Env& env) {
  struct Depth {
    int& d;
    ~Depth() { --d; }
  } depth{++eval_depth};
  if (eval_depth > kMaxEvalDepth)
    throw CompileError{e.location, "expression evaluation nests more than " + std::to_string(kMaxEvalDepth) +
                                       " levels (constants or functions defined through each other)"};
  if (eval_depth % 16 == 0 && stack_nearly_exhausted())
    throw CompileError{e.location, "expression evaluation nests " + std::to_string(eval_depth) +
                                       " levels, more than the stack holds (constants or functions defined "
                                       "through each other)"};
  return eval_node(e, env);
}

std::int64_t CompiledModel::Impl::eval_node(const spec::Expr& e, const Env& env) {
  using K = spec::Expr::Kind;
  switch (e.kind) {
    case K::integer:
      return e.value;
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
    case K::ternary:
      return eval(*e.args[0], env) != 0 ? eval(*e.args[1], env) : eval(*e.args[2], env);
    case K::call: {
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

std::vector<std::int64_t> CompiledModel::Impl::range_values(std::int64_t lo, std::int64_t hi,
                                                            const SourceLocation& at) {
  if (hi < lo) return {};
  if (hi - lo >= static_cast<std::int64_t>(kMaxExpansion)) throw CompileError{at, "range too large"};
  std::vector<std::int64_t> v;
  for (auto i = lo; i <= hi; ++i) v.push_back(i);
  return v;
}

bool CompiledModel::Impl::names_range(const spec::ExprPtr& e, const Env& env) const {
  return e && e->kind == spec::Expr::Kind::name && !lookup_var(env, e->text) && !consts.count(e->text) &&
         ranges.count(e->text);
}

bool CompiledModel::Impl::names_set(const spec::ExprPtr& e, const Env& env) const {
  return e && e->kind == spec::Expr::Kind::name && !lookup_var(env, e->text) && !consts.count(e->text) &&
         !ranges.count(e->text) && sets.count(e->text);
}

std::vector<std::int64_t> CompiledModel::Impl::index_values(const spec::IndexSpec& s, const Env& env) {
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

std::vector<Env> CompiledModel::Impl::bind_all(const std::vector<spec::IndexSpec>& bindings, const Env& env) {
  std::vector<Env> envs{env};
  for (const auto& b : bindings) {
    std::vector<Env> next;
    for (const auto& en : envs)
      for (auto v : index_values(b, en)) {
        Env e2 = en;
        if (!b.variable.empty()) e2.emplace_back(b.variable, v);
        next.push_back(std::move(e2));
      }
    envs = std::move(next);
  }
  return envs;
}

void CompiledModel::Impl::expand_parts(const spec::Label& l, std::size_t i, std::string prefix, const Env& env,
                                       std::vector<Expanded>& out) {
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

std::vector<CompiledModel::Impl::Expanded> CompiledModel::Impl::expand_label(const spec::Label& l, const Env& env) {
  std::vector<Expanded> out;
  expand_parts(l, 0, "", env, out);
  return out;
}

const std::vector<std::string>& CompiledModel::Impl::named_set(const std::string& name, const SourceLocation& at) {
  auto c = set_cache.find(name);
  if (c != set_cache.end()) return c->second;
  auto d = sets.find(name);
  if (d == sets.end()) throw CompileError{at, "undefined set '" + name + "'"};
  if (sets_in_progress.count(name)) throw CompileError{at, "set '" + name + "' is defined in terms of itself"};
  if (sets_in_progress.size() >= kMaxDefinitionChain)
    throw CompileError{
        at, "set '" + name + "' is defined through more than " + std::to_string(kMaxDefinitionChain) + " other sets"};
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

std::vector<std::string> CompiledModel::Impl::expand_set(const spec::SetExpr& s, const Env& env) {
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

std::vector<LabelId> CompiledModel::Impl::intern_set(const spec::SetExpr& s, const Env& env) {
  std::vector<LabelId> v;
  for (const auto& x : expand_set(s, env)) v.push_back(alphabet.intern(x));
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

std::vector<LabelId> CompiledModel::Impl::intern_set_named(const std::string& name, const SourceLocation& at) {
  std::vector<LabelId> v;
  for (const auto& s : named_set(name, at)) v.push_back(alphabet.intern(s));
  std::sort(v.begin(), v.end());
  return v;
}

std::vector<LabelId> CompiledModel::Impl::matching_labels(const Lts& lts, const std::vector<std::string>& names) {
  std::vector<LabelId> out;
  for (auto l : lts.alphabet()) {
    const std::string& s = alphabet.name(l);
    for (const auto& n : names)
      if (s == n ||
          (s.size() > n.size() && s.compare(0, n.size(), n) == 0 && (s[n.size()] == '.' || s[n.size()] == '['))) {
        out.push_back(l);
        break;
      }
  }
  return out;
}

Env CompiledModel::Impl::bind_parameters(const std::vector<spec::Parameter>& params,
                                         const std::vector<std::int64_t>& args, const std::string& name,
                                         const SourceLocation& at) {
  if (args.size() > params.size())
    throw CompileError{at, "'" + name + "' takes " + std::to_string(params.size()) + " parameters, " +
                               std::to_string(args.size()) + " given"};
  Env env;
  for (std::size_t i = 0; i < params.size(); ++i)
    env.emplace_back(params[i].name, i < args.size() ? args[i] : eval(*params[i].default_value, env));
  return env;
}

}  // namespace ama::lts
