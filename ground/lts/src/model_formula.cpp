// Fluents, asserts, safety properties and constraints: formulas resolved against the model.
#include "model_impl.hpp"

namespace ama::lts {

namespace {

// `x0 op x1 op ...` of an associative operator: left to right when short, balanced when long, so
// that a quantifier over a large range gives a shallow formula.
logic::FormulaPtr balanced(logic::Op op, const std::vector<logic::FormulaPtr>& xs, std::size_t lo, std::size_t hi) {
  if (hi - lo <= 32) {
    auto acc = xs[lo];
    for (std::size_t i = lo + 1; i < hi; ++i) acc = logic::make_binary(op, acc, xs[i]);
    return acc;
  }
  const std::size_t mid = lo + (hi - lo) / 2;
  return logic::make_binary(op, balanced(op, xs, lo, mid), balanced(op, xs, mid, hi));
}

}  // namespace

logic::FormulaPtr CompiledModel::Impl::resolve_formula(const spec::FormulaAst& f, const Env& env,
                                                       std::set<std::string>& active) {
  auto r = resolve_node(f, env, active);
  if (r->height > logic::kMaxFormulaHeight)
    throw CompileError{f.location, "formula nested too deep (more than " + std::to_string(logic::kMaxFormulaHeight) +
                                       " levels once asserts are expanded)"};
  return r;
}

logic::FormulaPtr CompiledModel::Impl::resolve_node(const spec::FormulaAst& f, const Env& env,
                                                    std::set<std::string>& active) {
  using K = spec::FormulaAst::Kind;
  switch (f.kind) {
    case K::constant:
      return logic::make_constant(f.value);
    case K::set_atom:
      return logic::make_action(intern_set(*f.set, env));
    case K::atom:
      return resolve_atom(f, env, active);
    case K::unary: {
      auto a = resolve_formula(*f.lhs, env, active);
      const logic::Op op = f.op == "!"    ? logic::Op::not_
                           : f.op == "X"  ? logic::Op::next
                           : f.op == "[]" ? logic::Op::always
                                          : logic::Op::eventually;
      return logic::make_unary(op, a);
    }
    case K::binary: {
      auto a = resolve_formula(*f.lhs, env, active);
      auto b = resolve_formula(*f.rhs, env, active);
      logic::Op op = logic::Op::and_;
      if (f.op == "||")
        op = logic::Op::or_;
      else if (f.op == "->")
        op = logic::Op::implies;
      else if (f.op == "<->")
        op = logic::Op::iff;
      else if (f.op == "U")
        op = logic::Op::until;
      else if (f.op == "W")
        op = logic::Op::weak_until;
      else if (f.op == "R")
        op = logic::Op::release;
      return logic::make_binary(op, a, b);
    }
    case K::quantified: {
      const std::vector<Env> envs = bind_all(f.bindings, env);
      const bool all = f.op == "forall";
      std::vector<logic::FormulaPtr> xs;
      for (const auto& en : envs) xs.push_back(resolve_formula(*f.lhs, en, active));
      if (xs.empty()) return logic::make_constant(all);
      return balanced(all ? logic::Op::and_ : logic::Op::or_, xs, 0, xs.size());
    }
  }
  return logic::make_constant(true);
}

logic::FormulaPtr CompiledModel::Impl::resolve_atom(const spec::FormulaAst& f, const Env& env,
                                                    std::set<std::string>& active) {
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
    if (auto a = assert_defs.find(head); a != assert_defs.end())
      named_def = a->second;
    else if (auto p = formula_defs.find(head); p != formula_defs.end())
      named_def = p->second;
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

logic::FormulaPtr CompiledModel::Impl::formula_of(const spec::FormulaDef& def, const std::vector<std::int64_t>& args,
                                                  const SourceLocation& at) {
  Env env = bind_parameters(def.parameters, args, def.name, at);
  std::set<std::string> active{args_key(def.name, args)};
  return resolve_formula(*def.formula, env, active);
}

void CompiledModel::Impl::build_fluents() {
  for (const auto& d : module.definitions) {
    const auto* fluent = spec::as<spec::FluentDef>(d);
    if (!fluent) continue;
    const auto& fd = *fluent;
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
}

void CompiledModel::Impl::build_formulas() {
  for (const auto& d : module.definitions) {
    const auto* formula = spec::as<spec::FormulaDef>(d);
    if (!formula) continue;
    const auto& fd = *formula;
    const auto& table = fd.kind == spec::FormulaDef::Kind::assertion ? assert_defs : formula_defs;
    if (auto t = table.find(fd.name); t == table.end() || t->second != &fd) continue;
    guarded([&] {
      auto f = formula_of(fd, {}, fd.location);
      if (fd.kind == spec::FormulaDef::Kind::assertion)
        asserts.push_back({fd.name, f, fd.location});
      else
        safety.push_back({fd.name, fd.kind == spec::FormulaDef::Kind::constraint, f, fd.location});
    });
  }
}

}  // namespace ama::lts
