// Primitive processes: a process definition and its local processes expanded into one Lts.
//
// The definition is first compiled once (model_code.hpp): every expression with its names
// resolved to slots of a frame of integers, labels to cached label ids, references to local
// processes to tables of states indexed by their index values. Expanding the states then
// evaluates compiled code only; nothing is looked up by name or re-interpreted per state. The
// result, errors and warnings are those of a direct reading of the definition (docs/spec-language.md,
// "Processes"): errors met only in branches that are taken are raised only when taken.
#include <map>

#include "ama/lts/operators.hpp"
#include "model_code.hpp"
#include "model_impl.hpp"

namespace ama::lts {

namespace {

using NodeId = ExprCode::NodeId;
using Scope = ExprCode::Scope;
using Frame = std::vector<std::int64_t>;
constexpr StateId kNoState = ~StateId{0};

/// An index of a local definition, a foreach or a label part: the values lo..hi (a single
/// expression has lo == hi), binding a variable or not.
struct CIndex {
  NodeId lo = 0, hi = 0;
  bool single = false;
  bool binds = false;
  std::optional<CompileError> error;  // raised when used
  SourceLocation location;
};

/// An action label. Labels of names and indices are expanded by compiled code and their ids
/// cached by index values; labels with sets are expanded by the model's label expansion.
struct CLabel {
  struct Part {
    bool is_index = false;
    std::string text;
    CIndex index;
  };
  const spec::Label* source = nullptr;
  bool compiled = true;
  bool ranges = false;  // some index part has several values or binds a variable
  std::vector<Part> parts;
  std::size_t indices = 0;
  ValuesMap<LabelId> ids;
  Scope scope;  // the variables of its frame, for a label the model expands
};

struct CProc;

struct CBranch {
  bool is_foreach = false;
  CIndex foreach;
  std::optional<CompileError> error;  // a foreach without a variable, a branch without an action
  std::vector<CBranch> foreach_branches;
  bool has_guard = false;
  NodeId guard = 0;
  std::vector<std::unique_ptr<CLabel>> actions;
  std::unique_ptr<CProc> next;
};

struct Target;

struct CProc {
  spec::ProcExpr::Kind kind = spec::ProcExpr::Kind::stop;
  const spec::ProcExpr* source = nullptr;
  std::optional<CompileError> error;
  Target* target = nullptr;
  std::vector<NodeId> indices;
  NodeId condition = 0;
  std::unique_ptr<CProc> then_branch, else_branch;
  std::vector<CBranch> branches;
};

struct CLocal {
  const spec::LocalDef* def = nullptr;
  std::vector<CIndex> indices;
  std::unique_ptr<CProc> body;
};

/// The states of the instances `name[v1]...[vn]` of a local process: a dense table over the
/// box of its definitions' declared index ranges, a hash table for values outside it.
struct Target {
  std::string name;
  std::size_t arity = 0;
  bool main = false;       // the process itself
  bool any_local = false;  // some local process has this name (of any arity)
  std::vector<CLocal*> candidates;
  std::vector<std::int64_t> low, extent;  // the box (empty: none)
  std::vector<StateId> dense;
  std::unordered_map<std::vector<std::int64_t>, StateId, ValuesHash> other;
  std::vector<std::int64_t> key;

  std::optional<std::size_t> slot(const std::int64_t* v) const {
    if (low.empty()) return std::nullopt;
    std::size_t s = 0;
    for (std::size_t i = 0; i < arity; ++i) {
      const std::int64_t d = v[i] - low[i];
      if (d < 0 || d >= extent[i]) return std::nullopt;
      s = s * static_cast<std::size_t>(extent[i]) + static_cast<std::size_t>(d);
    }
    return s;
  }
  StateId find(const std::int64_t* v) {
    if (auto s = slot(v)) return dense.empty() ? kNoState : dense[*s];
    key.assign(v, v + arity);
    auto it = other.find(key);
    return it == other.end() ? kNoState : it->second;
  }
  void assign(const std::int64_t* v, StateId state) {
    if (auto s = slot(v)) {
      if (dense.empty()) {
        std::size_t n = 1;
        for (auto e : extent) n *= static_cast<std::size_t>(e);
        dense.assign(n, kNoState);
      }
      dense[*s] = state;
      return;
    }
    other.insert_or_assign(std::vector<std::int64_t>(v, v + arity), state);
  }
  std::string text(const std::int64_t* v) const {
    std::string k = name;
    for (std::size_t i = 0; i < arity; ++i) k += "[" + std::to_string(v[i]) + "]";
    return k;
  }
};

constexpr std::size_t kMaxDenseStates = std::size_t{1} << 25;

struct ProcessBuild {
  CompiledModel::Impl& m;
  ExprCode& code;
  const spec::ProcessDef& def;
  Scope param_names;
  Frame params;
  /// The states and their rows. States get an id when they are created; a row is written when
  /// its state's transitions are complete (a choice state's when its work item is done, with
  /// the intermediate states of its prefixes; STOP, END and ERROR at once), and the rows'
  /// order numbers the states of the result.
  struct Rows {
    std::vector<StateId> final_of;  // state id -> row number
    std::vector<std::uint32_t> offsets{0};
    std::vector<Edge> edges;  // targets are state ids until finish()
    StateId add_state() {
      final_of.push_back(kNoState);
      return static_cast<StateId>(final_of.size() - 1);
    }
    [[nodiscard]] std::size_t num_states() const { return final_of.size(); }
    void row(StateId s) {
      final_of[s] = static_cast<StateId>(offsets.size() - 1);
      offsets.push_back(static_cast<std::uint32_t>(edges.size()));
    }
  } b;
  struct Pending {
    StateId from;
    LabelId label;
    StateId to;
  };
  std::vector<Pending> pending;        // transitions of the work item being expanded
  std::vector<StateId> intermediates;  // states after a prefix's actions, created by that item
  StateId empty_state() {
    const StateId s = b.add_state();
    b.row(s);
    return s;
  }
  void add_transition(StateId from, LabelId label, StateId to) { pending.push_back({from, label, to}); }
  // Writes the rows of `head` and of the intermediate states created while expanding it.
  void write_rows(StateId head) {
    std::stable_sort(pending.begin(), pending.end(),
                     [](const Pending& a, const Pending& c) { return a.from < c.from; });
    std::size_t k = 0;
    auto write = [&](StateId s) {
      for (; k < pending.size() && pending[k].from == s; ++k) b.edges.push_back(Edge{pending[k].label, pending[k].to});
      b.row(s);
    };
    write(head);
    for (const StateId s : intermediates) write(s);
    pending.clear();
    intermediates.clear();
  }
  std::vector<std::unique_ptr<CLocal>> locals;
  std::map<std::pair<std::string, std::size_t>, std::unique_ptr<Target>> targets;
  std::unique_ptr<CProc> main_body;
  std::vector<std::pair<const Target*, std::size_t>> resolving;  // instances being resolved
  std::vector<std::int64_t> resolving_values;
  std::deque<Frame> frame_pool;  // stable: an outer level keeps its frame while inner ones are added
  std::size_t depth = 0;
  std::optional<StateId> stop, error, end;
  struct Work {
    StateId state;
    const CProc* choice;
    std::uint32_t frame_size;
  };
  std::deque<Work> work;
  std::deque<std::int64_t> frames;  // the frames of `work`, concatenated

  ProcessBuild(CompiledModel::Impl& model, ExprCode& c, const spec::ProcessDef& d, const Env& env)
      : m(model), code(c), def(d) {
    for (const auto& [name, value] : env) {
      param_names.push_back(name);
      params.push_back(value);
    }
  }

  // ------------------------------------------------------------------ compilation
  CIndex compile_index(const spec::IndexSpec& s, const Scope& scope) {
    CIndex c;
    c.location = s.location;
    c.binds = !s.variable.empty();
    if (s.low) {
      c.lo = code.compile(*s.low, scope);
      c.hi = code.compile(*s.high, scope);
      return c;
    }
    if (code.names_range(s.expr, scope)) {
      const auto* r = m.ranges.at(s.expr->text);
      c.lo = code.compile(*r->low, {});
      c.hi = code.compile(*r->high, {});
      return c;
    }
    if (c.binds && s.expr->kind == spec::Expr::Kind::name && !ExprCode::in_scope(scope, s.expr->text) &&
        !m.consts.count(s.expr->text))
      c.error = CompileError{s.expr->location, "undefined range '" + s.expr->text + "'"};
    c.single = true;
    c.lo = c.hi = code.compile(*s.expr, scope);
    return c;
  }

  std::unique_ptr<CLabel> compile_label(const spec::Label& l, Scope& scope) {
    auto c = std::make_unique<CLabel>();
    c->source = &l;
    const std::size_t before = scope.size();
    using K = spec::LabelPart::Kind;
    for (const auto& p : l.parts) {
      if (p.kind == K::set || (p.kind == K::name && is_upper(p.name)) ||
          (p.kind == K::index && p.index.variable.empty() && code.names_set(p.index.expr, scope))) {
        c->compiled = false;
        continue;
      }
      CLabel::Part part;
      if (p.kind == K::name) {
        part.text = p.name;
      } else {
        part.is_index = true;
        part.index = compile_index(p.index, scope);
        if (!part.index.single || part.index.binds) c->ranges = true;
        ++c->indices;
        if (part.index.binds) scope.push_back(p.index.variable);
      }
      c->parts.push_back(std::move(part));
    }
    if (!c->compiled) {
      // expanded by the model: the variables it binds are those of its index parts, in order
      scope.resize(before);
      c->scope = scope;
      c->parts.clear();
      for (const auto& p : l.parts)
        if (p.kind == K::index && !p.index.variable.empty()) scope.push_back(p.index.variable);
    }
    return c;
  }

  Target* target(const std::string& name, std::size_t arity) {
    auto& t = targets[{name, arity}];
    if (t) return t.get();
    t = std::make_unique<Target>();
    t->name = name;
    t->arity = arity;
    t->main = name == def.name && arity == 0;
    for (const auto& ld : def.locals)
      if (ld.name == name) t->any_local = true;
    if (!t->main)
      for (const auto& l : locals)
        if (l->def->name == name && l->indices.size() == arity) t->candidates.push_back(l.get());
    box(*t);
    return t.get();
  }

  // The box of the candidates' index values, when they evaluate without the bound variables
  // (their first values stand in for those); only a table layout, never a meaning.
  void box(Target& t) {
    if (t.arity == 0 || t.candidates.empty()) return;
    std::vector<std::int64_t> lo(t.arity, std::numeric_limits<std::int64_t>::max());
    std::vector<std::int64_t> hi(t.arity, std::numeric_limits<std::int64_t>::min());
    try {
      for (const auto* c : t.candidates) {
        Frame f = params;
        for (std::size_t i = 0; i < t.arity; ++i) {
          const auto& ix = c->indices[i];
          if (ix.error) return;
          const auto a = code.eval(ix.lo, f.data()), z = code.eval(ix.hi, f.data());
          if (z < a) return;
          lo[i] = std::min(lo[i], a);
          hi[i] = std::max(hi[i], z);
          if (ix.binds) f.push_back(a);
        }
      }
    } catch (const CompileError&) {
      return;
    }
    std::size_t n = 1;
    std::vector<std::int64_t> extent(t.arity);
    for (std::size_t i = 0; i < t.arity; ++i) {
      if (hi[i] - lo[i] >= static_cast<std::int64_t>(kMaxDenseStates)) return;
      extent[i] = hi[i] - lo[i] + 1;
      n *= static_cast<std::size_t>(extent[i]);
      if (n > kMaxDenseStates) return;
    }
    t.low = std::move(lo);
    t.extent = std::move(extent);
  }

  std::unique_ptr<CProc> compile_proc(const spec::ProcExpr& e, Scope& scope) {
    auto c = std::make_unique<CProc>();
    c->kind = e.kind;
    c->source = &e;
    using K = spec::ProcExpr::Kind;
    switch (e.kind) {
      case K::ref:
        if (!e.args.empty()) {
          c->error = CompileError{e.location, "process arguments are only supported in compositions ('||')"};
          break;
        }
        for (const auto& ix : e.indices) c->indices.push_back(code.compile(*ix, scope));
        pending_refs.emplace_back(c.get(), e.name, e.indices.size());
        break;
      case K::conditional:
        c->condition = code.compile(*e.condition, scope);
        c->then_branch = compile_proc(*e.then_branch, scope);
        if (e.else_branch) c->else_branch = compile_proc(*e.else_branch, scope);
        break;
      case K::choice:
        c->branches = compile_branches(e.branches, scope);
        break;
      case K::sequence:
        c->error = CompileError{e.location, "sequential composition ';' is not supported"};
        break;
      default:
        break;
    }
    return c;
  }

  std::vector<CBranch> compile_branches(const std::vector<spec::Branch>& branches, Scope& scope) {
    std::vector<CBranch> out;
    for (const auto& br : branches) {
      CBranch c;
      if (!br.foreach_branches.empty()) {
        c.is_foreach = true;
        if (br.foreach.variable.empty()) {
          c.error = CompileError{br.foreach.location, "foreach needs a variable, as in 'foreach [i:R]'"};
        } else {
          c.foreach = compile_index(br.foreach, scope);
          scope.push_back(br.foreach.variable);
          c.foreach_branches = compile_branches(br.foreach_branches, scope);
          scope.pop_back();
        }
        out.push_back(std::move(c));
        continue;
      }
      if (br.guard) {
        c.has_guard = true;
        c.guard = code.compile(*br.guard, scope);
      }
      if (br.actions.empty()) {
        c.error =
            CompileError{br.next ? br.next->location : SourceLocation{}, "a choice branch must start with an action"};
        out.push_back(std::move(c));
        continue;
      }
      const std::size_t before = scope.size();
      for (const auto& a : br.actions) c.actions.push_back(compile_label(a, scope));
      c.next = compile_proc(*br.next, scope);
      scope.resize(before);
      out.push_back(std::move(c));
    }
    return out;
  }

  std::vector<std::tuple<CProc*, std::string, std::size_t>> pending_refs;

  void compile() {
    for (const auto& ld : def.locals) {
      auto l = std::make_unique<CLocal>();
      l->def = &ld;
      Scope scope = param_names;
      for (const auto& ix : ld.indices) {
        l->indices.push_back(compile_index(ix, scope));
        if (!ix.variable.empty()) scope.push_back(ix.variable);
      }
      l->body = compile_proc(*ld.body, scope);
      locals.push_back(std::move(l));
    }
    Scope scope = param_names;
    main_body = compile_proc(*def.body, scope);
    for (auto& [proc, name, arity] : pending_refs) proc->target = target(name, arity);
  }

  // ------------------------------------------------------------------ expansion
  StateId stop_state() {
    if (!stop) stop = empty_state();
    return *stop;
  }
  StateId error_state() {
    if (!error) error = empty_state();
    return *error;
  }
  StateId end_state() {
    if (!end) end = empty_state();
    return *end;
  }
  void check_size(const SourceLocation& at) {
    if (b.num_states() > m.max_states)
      throw CompileError{at, "process '" + def.name + "' exceeds " + m.state_limit_text()};
  }

  bool matches(const CIndex& ix, std::int64_t v, Frame& frame) {
    if (ix.error) throw *ix.error;
    const auto lo = code.eval(ix.lo, frame.data());
    const auto hi = ix.single ? lo : code.eval(ix.hi, frame.data());
    if (v < lo || v > hi) return false;
    if (ix.binds) frame.push_back(v);
    return true;
  }

  // The values of an index that expands (a foreach, a label part), as Impl::index_values.
  template <class F>
  void for_values(const CIndex& ix, const Frame& frame, F&& f) {
    if (ix.error) throw *ix.error;
    if (ix.single) {
      f(code.eval(ix.lo, frame.data()));
      return;
    }
    const auto lo = code.eval(ix.lo, frame.data());
    const auto hi = code.eval(ix.hi, frame.data());
    if (hi < lo) return;
    if (hi - lo >= static_cast<std::int64_t>(kMaxExpansion)) throw CompileError{ix.location, "range too large"};
    for (auto v = lo; v <= hi; ++v) f(v);
  }

  struct Key {
    Target* target;
    std::size_t offset;  // of its values in resolving_values
  };

  StateId state_for_key(Target& t, const std::int64_t* vals, const SourceLocation& at) {
    if (const StateId s = t.find(vals); s != kNoState) return s;
    for (const auto& [target, offset] : resolving)
      if (target == &t &&
          std::equal(vals, vals + t.arity, resolving_values.begin() + static_cast<std::ptrdiff_t>(offset)))
        throw CompileError{at, "'" + t.text(vals) + "' is defined in terms of itself without an action"};
    // a frame per level of references resolved through each other, reused
    if (depth == frame_pool.size()) frame_pool.emplace_back();
    Frame& frame = frame_pool[depth];
    struct Level {
      std::size_t& d;
      ~Level() { --d; }
    } level{++depth};
    const CProc* body = nullptr;
    frame.assign(params.begin(), params.end());
    if (t.main) {
      body = main_body.get();
    } else {
      for (const auto* c : t.candidates) {
        frame.assign(params.begin(), params.end());
        bool ok = true;
        for (std::size_t i = 0; i < t.arity && ok; ++i) ok = matches(c->indices[i], vals[i], frame);
        if (ok) {
          body = c->body.get();
          break;
        }
      }
      if (!body) {
        const std::string key = t.text(vals);
        if (!t.any_local && !m.options.undefined_as_stop)
          throw CompileError{at, CompiledModel::Impl::undefined_process_message(key, def.name)};
        m.report(Severity::warning, at,
                 t.any_local ? "'" + key + "' is outside the defined indices of '" + t.name + "'; treated as STOP"
                             : "process '" + key + "' is not defined in '" + def.name + "'; treated as STOP");
        const StateId s = stop_state();
        t.assign(vals, s);
        return s;
      }
    }
    const std::size_t offset = resolving_values.size();
    resolving_values.insert(resolving_values.end(), vals, vals + t.arity);
    resolving.emplace_back(&t, offset);
    const StateId s = state_for_proc(*body, frame, Key{&t, offset});
    resolving.pop_back();
    resolving_values.resize(offset);
    t.assign(vals, s);
    return s;
  }

  StateId state_for_proc(const CProc& p, Frame& frame, std::optional<Key> key = std::nullopt) {
    using K = spec::ProcExpr::Kind;
    switch (p.kind) {
      case K::stop:
        return stop_state();
      case K::error:
        return error_state();
      case K::end:
        return end_state();
      case K::ref: {
        if (p.error) throw *p.error;
        ValuesBuffer buffer(p.indices.size());
        std::int64_t* vals = buffer.data();
        for (std::size_t i = 0; i < p.indices.size(); ++i) vals[i] = code.eval(p.indices[i], frame.data());
        return state_for_key(*p.target, vals, p.source->location);
      }
      case K::conditional: {
        if (code.eval(p.condition, frame.data()) != 0) return state_for_proc(*p.then_branch, frame, key);
        if (p.else_branch) return state_for_proc(*p.else_branch, frame, key);
        return stop_state();
      }
      case K::choice: {
        const StateId s = b.add_state();
        check_size(p.source->location);
        if (key) key->target->assign(resolving_values.data() + key->offset, s);
        work.push_back({s, &p, static_cast<std::uint32_t>(frame.size())});
        frames.insert(frames.end(), frame.begin(), frame.end());
        return s;
      }
      case K::sequence:
        throw *p.error;
    }
    return stop_state();
  }

  LabelId label_id(CLabel& l, const std::int64_t* values) {
    if (const LabelId* id = l.ids.find(values, l.indices)) return *id;
    std::string text;
    std::size_t k = 0;
    for (std::size_t i = 0; i < l.parts.size(); ++i) {
      const auto& p = l.parts[i];
      if (p.is_index)
        text += "[" + std::to_string(values[k++]) + "]";
      else
        text += (i == 0 ? "" : ".") + p.text;
    }
    const LabelId id = m.alphabet.intern(text);
    l.ids.insert(values, l.indices, id);
    return id;
  }

  /// The expansions of label `l` in `frame`, grouped by the values of the variables they bind
  /// (in the order they first appear), each group with its labels.
  struct Group {
    std::vector<std::int64_t> bound;
    std::vector<LabelId> labels;
  };
  std::vector<Group> expand(CLabel& l, Frame& frame) {
    std::vector<Group> groups;
    if (!l.compiled) {
      Env env;
      for (std::size_t i = 0; i < frame.size(); ++i) env.emplace_back(l.scope[i], frame[i]);
      std::map<Env, std::size_t> index;
      for (auto& x : m.expand_label(*l.source, env)) {
        auto [it, inserted] = index.try_emplace(x.env, groups.size());
        if (inserted) {
          Group g;
          for (std::size_t i = frame.size(); i < x.env.size(); ++i) g.bound.push_back(x.env[i].second);
          groups.push_back(std::move(g));
        }
        groups[it->second].labels.push_back(m.alphabet.intern(x.text));
      }
      return groups;
    }
    std::vector<std::int64_t> values;
    std::vector<std::int64_t> bound;
    std::map<std::vector<std::int64_t>, std::size_t> index;
    std::size_t count = 0;
    const std::size_t base = frame.size();
    auto rec = [&](auto& self, std::size_t part) -> void {
      if (part == l.parts.size()) {
        if (++count > kMaxExpansion) throw CompileError{l.source->location, "label expands to too many actions"};
        auto [it, inserted] = index.try_emplace(bound, groups.size());
        if (inserted) groups.push_back({bound, {}});
        groups[it->second].labels.push_back(label_id(l, values.data()));
        return;
      }
      const auto& p = l.parts[part];
      if (!p.is_index) {
        self(self, part + 1);
        return;
      }
      for_values(p.index, frame, [&](std::int64_t v) {
        values.push_back(v);
        if (p.index.binds) {
          bound.push_back(v);
          frame.push_back(v);
        }
        self(self, part + 1);
        if (p.index.binds) {
          bound.pop_back();
          frame.pop_back();
        }
        values.pop_back();
      });
    };
    rec(rec, 0);
    frame.resize(base);
    return groups;
  }

  void expand_branches(StateId from, const std::vector<CBranch>& branches, Frame& frame) {
    for (const auto& br : branches) {
      if (br.is_foreach) {
        if (br.error) throw *br.error;
        for_values(br.foreach, frame, [&](std::int64_t v) {
          frame.push_back(v);
          expand_branches(from, br.foreach_branches, frame);
          frame.pop_back();
        });
        continue;
      }
      if (br.has_guard && code.eval(br.guard, frame.data()) == 0) continue;
      if (br.error) throw *br.error;
      chain(from, br, frame);
    }
  }

  // The prefix `a -> b -> ... -> P`, one state after each action, depth first as written; an
  // explicit stack instead of recursion, so that a chain of any length compiles.
  struct ChainStep {
    StateId from;
    std::size_t action;
    Frame frame;
    std::vector<Group> groups;
    std::size_t next = 0;
  };
  void chain(StateId from, const CBranch& br, Frame& frame) {
    const std::size_t n = br.actions.size();
    CLabel& first = *br.actions[0];
    if (n == 1 && first.compiled && !first.ranges) {
      // `a[e] -> P`: one label, the frame unchanged
      ValuesBuffer buffer(first.indices);
      std::int64_t* values = buffer.data();
      std::size_t k = 0;
      for (const auto& p : first.parts)
        if (p.is_index) {
          if (p.index.error) throw *p.index.error;
          values[k++] = code.eval(p.index.lo, frame.data());
        }
      const LabelId label = label_id(first, values);
      const StateId to = state_for_proc(*br.next, frame);
      check_size(first.source->location);
      add_transition(from, label, to);
      return;
    }
    std::vector<ChainStep> stack;
    auto open = [&](StateId f, std::size_t i, Frame fr) {
      ChainStep step{f, i, std::move(fr), {}, 0};
      step.groups = expand(*br.actions[i], step.frame);
      stack.push_back(std::move(step));
    };
    open(from, 0, frame);
    while (!stack.empty()) {
      ChainStep& step = stack.back();
      if (step.next == step.groups.size()) {
        stack.pop_back();
        continue;
      }
      const Group& g = step.groups[step.next++];
      Frame e2 = step.frame;
      e2.insert(e2.end(), g.bound.begin(), g.bound.end());
      const std::vector<LabelId> labels = g.labels;
      const std::size_t i = step.action;
      const StateId source = step.from;
      const bool last = i + 1 == n;
      StateId to = 0;
      if (last) {
        to = state_for_proc(*br.next, e2);
      } else {
        to = b.add_state();
        intermediates.push_back(to);
      }
      check_size(br.actions[i]->source->location);
      for (const auto label : labels) add_transition(source, label, to);
      if (!last) open(to, i + 1, std::move(e2));
    }
  }

  Lts run() {
    progress::Activity activity("building process '" + def.name + "' (" + CompiledModel::Impl::where(def.location) +
                                ")");
    compile();
    const StateId init = state_for_key(*target(def.name, 0), nullptr, def.location);
    Frame frame;
    while (!work.empty()) {
      const Work w = work.front();
      work.pop_front();
      frame.assign(frames.begin(), frames.begin() + w.frame_size);
      frames.erase(frames.begin(), frames.begin() + w.frame_size);
      expand_branches(w.state, w.choice->branches, frame);
      write_rows(w.state);
      activity.update(b.num_states());
    }
    for (auto& e : b.edges) e.target = b.final_of[e.target];
    std::optional<StateId> error_row;
    if (error) error_row = b.final_of[*error];
    const StateId initial = b.final_of[init];
    std::vector<StateId>().swap(b.final_of);
    return reachable_part(lts_from_rows(std::move(b.offsets), std::move(b.edges), initial, error_row));
  }
};

}  // namespace

Lts CompiledModel::Impl::build_process(const spec::ProcessDef& def, const Env& params) {
  if (!code) code = std::make_shared<ExprCode>(*this);
  return ProcessBuild{*this, *code, def, params}.run();
}

}  // namespace ama::lts
