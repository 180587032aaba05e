#include "ama/lts/model.hpp"

#include <fstream>
#include <sstream>

#include "ama/common/controller_file.hpp"
#include "model_impl.hpp"

namespace ama::lts {

// ------------------------------------------------------------------ lookup and build
const Lts* CompiledModel::Impl::get(const std::string& name, const std::vector<std::int64_t>& args,
                                    const SourceLocation& at) {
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
  const Unmark unmark{building, key};
  Lts result;
  if (auto p = processes.find(name); p != processes.end()) {
    const auto& def = *p->second;
    const Env params = bind_parameters(def.parameters, args, name, at);
    result = apply_modifiers(apply_suffixes(build_process(def, params), def.suffixes, params), def.modifiers);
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
    return Failure{(e.location.file.empty() ? "<input>" : e.location.file) + ":" + std::to_string(e.location.line) +
                   ":" + std::to_string(e.location.column) + ": " + e.message};
  }
}

namespace {
/// One Lts as a list of one.
Result<std::vector<const Lts*>> as_list(Result<const Lts*> l) {
  if (!l) return Failure{l.reason()};
  return std::vector<const Lts*>{l.value()};
}
}  // namespace

Result<std::vector<const Lts*>> CompiledModel::safety_monitors(const std::string& name) {
  auto whole = [&] { return as_list(lts(name)); };
  auto& im = *impl_;
  auto cached = [&](const std::vector<std::unique_ptr<Lts>>& monitors) {
    std::vector<const Lts*> out;
    for (const auto& m : monitors) out.push_back(m.get());
    return out;
  };
  if (auto c = im.conjunct_cache.find(name); c != im.conjunct_cache.end()) return cached(c->second);
  const auto f = im.formula_defs.find(name);
  if (f == im.formula_defs.end() || !f->second->parameters.empty()) return whole();
  logic::FormulaPtr formula;
  try {
    formula = im.formula_of(*f->second, {}, f->second->location);
  } catch (const CompileError&) {
    return whole();  // reported with its location there
  }
  std::vector<const logic::Formula*> conjuncts, open{formula.get()};
  while (!open.empty()) {
    const logic::Formula* g = open.back();
    open.pop_back();
    if (g->op == logic::Op::and_) {
      open.push_back(g->rhs.get());
      open.push_back(g->lhs.get());
    } else {
      conjuncts.push_back(g);
    }
  }
  if (conjuncts.size() < 2) return whole();
  std::vector<std::unique_ptr<Lts>> monitors;
  const bool constraint = f->second->kind == spec::FormulaDef::Kind::constraint;
  for (const logic::Formula* g : conjuncts) {
    auto mon = logic::build_safety_monitor(*g, im.fluents, constraint, im.max_states);
    if (!mon) return whole();  // the whole formula gives the located reason
    monitors.push_back(std::make_unique<Lts>(std::move(mon).value()));
  }
  return cached(im.conjunct_cache.emplace(name, std::move(monitors)).first->second);
}

Result<std::vector<const Lts*>> CompiledModel::parallel_parts(const std::string& name) {
  auto whole = [&] { return as_list(lts(name)); };
  auto& im = *impl_;
  if (im.defined.count(name)) return whole();
  const auto c = im.composites.find(name);
  if (c == im.composites.end()) return whole();
  const auto& def = *c->second;
  if (def.modifiers.property || def.modifiers.deterministic || def.modifiers.minimal || def.suffixes.hide ||
      def.suffixes.priority || def.suffixes.alphabet_extension)
    return whole();
  if (auto cached = im.parts_cache.find(name); cached != im.parts_cache.end()) return cached->second.list;
  try {
    Impl::Parts parts, top;
    im.unfold_composites = true;
    struct Reset {
      bool& flag;
      ~Reset() { flag = false; }
    } reset{im.unfold_composites};
    const Env env = im.bind_parameters(def.parameters, {}, name, def.location);
    im.collect(*def.body, env, parts);
    im.apply_composite_suffixes(parts, def.suffixes, env, def.location, top);
    if (top.list.empty()) return whole();
    for (const auto* p : top.list)
      if (p->num_states() > im.max_states)
        throw CompileError{def.location, "a part of '" + name + "' exceeds " + im.state_limit_text()};
    auto& slot = im.parts_cache[name];
    slot = std::move(top);
    return slot.list;
  } catch (const UnresolvedController& e) {
    im.report(Severity::note, e.location, e.message);
    return Failure{e.message};
  } catch (const CompileError& e) {
    im.report(Severity::error, e.location, e.message);
    return Failure{(e.location.file.empty() ? "<input>" : e.location.file) + ":" + std::to_string(e.location.line) +
                   ":" + std::to_string(e.location.column) + ": " + e.message};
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
  for (auto& [key, parts] : impl_->parts_cache)
    for (auto& owned : parts.owned) impl_->retired.push_back(std::move(owned));
  impl_->parts_cache.clear();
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
