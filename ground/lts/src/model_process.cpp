// Primitive processes: a process definition and its local processes expanded into one Lts.
#include "ama/lts/operators.hpp"
#include "model_impl.hpp"

namespace ama::lts {

namespace {

struct ProcessBuild {
  CompiledModel::Impl& m;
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
    if (resolving.count(key)) throw CompileError{at, "'" + key + "' is defined in terms of itself without an action"};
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
          throw CompileError{at, CompiledModel::Impl::undefined_process_message(key, def.name)};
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
      case K::stop:
        return stop_state();
      case K::error:
        return error_state();
      case K::end:
        return end_state();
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
    progress::Activity activity("building process '" + def.name + "' (" + CompiledModel::Impl::where(def.location) +
                                ")");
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

}  // namespace

Lts CompiledModel::Impl::build_process(const spec::ProcessDef& def, const Env& params) {
  return ProcessBuild{*this, def, params, LtsBuilder{}, {}, {}, {}, {}, {}, {}}.run();
}

}  // namespace ama::lts
