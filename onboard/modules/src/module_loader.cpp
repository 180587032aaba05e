#include "ama/onboard/module_loader.hpp"

#include <algorithm>
#include <set>

namespace ama::onboard {

ModuleLoader::ModuleLoader(ModuleRegistry registry) : registry_(std::move(registry)) {}

Result<ModuleLoader::Bound> ModuleLoader::instantiate(const Stored& s) const {
  auto m = registry_.create(s.package);
  if (!m) return Failure{m.reason()};
  return Bound{std::move(m).value(), s.names};
}

bool valid_module_id(std::string_view id) {
  if (id.empty() || id.size() > 64 || id.front() == '.') return false;
  for (char c : id)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
          c == '.'))
      return false;
  return true;
}

Result<ModuleLoader::Stored> ModuleLoader::prepared(ModulePackage package) const {
  if (package.id.empty()) return Failure{"module package without id"};
  if (!valid_module_id(package.id))
    return Failure{"module id of " + std::to_string(package.id.size()) +
                   " bytes: use 1 to 64 of A-Z a-z 0-9 _ - . (not starting with '.')"};
  auto names = std::make_shared<Names>();
  if (package.parameters.contains("names")) {
    const auto& n = package.parameters["names"];
    if (!n.is_object()) return Failure{"module '" + package.id + "': 'names' must map module names to action names"};
    for (const auto& [from, to] : n.items()) {
      if (!to.is_string()) return Failure{"module '" + package.id + "': names." + from + " must be a string"};
      names->to_controller[from] = to.get<std::string>();
      names->to_module[to.get<std::string>()] = from;
    }
  }
  Stored s{std::move(package), std::move(names)};
  auto probe = instantiate(s);
  if (!probe) return Failure{probe.reason()};
  return s;
}

Result<bool> ModuleLoader::check(const ModulePackage& package) const {
  auto s = prepared(package);
  if (!s) return Failure{s.reason()};
  return true;
}

Result<bool> ModuleLoader::store(ModulePackage package) {
  auto s = prepared(std::move(package));
  if (!s) return Failure{s.reason()};
  const std::string id = s.value().package.id;
  stored_[id] = std::move(s).value();
  return true;
}

std::vector<std::string> ModuleLoader::bound() const {
  std::vector<std::string> v;
  for (const auto& [id, b] : bound_) v.push_back(id);
  return v;
}

std::vector<std::string> ModuleLoader::stored() const {
  std::vector<std::string> v;
  for (const auto& [id, s] : stored_) v.push_back(id);
  return v;
}

Result<bool> ModuleLoader::reconfigure(const std::vector<std::string>& bind, const std::vector<std::string>& unbind,
                                       ModuleContext& context) {
  const std::set<std::string> unbinding(unbind.begin(), unbind.end());
  std::map<std::string, Bound> fresh;
  for (const auto& id : bind) {
    if (bound_.count(id) && !unbinding.count(id)) continue;
    const auto it = stored_.find(id);
    if (it == stored_.end()) return Failure{"module '" + id + "' is not stored"};
    auto b = instantiate(it->second);
    if (!b) return Failure{b.reason()};
    fresh.emplace(id, std::move(b).value());
  }
  for (const auto& id : unbind) {
    const auto it = bound_.find(id);
    if (it == bound_.end()) continue;
    it->second.module->on_unbind(context);
    bound_.erase(it);
  }
  for (auto& [id, b] : fresh) {
    b.module->on_bind(context);
    bound_[id] = std::move(b);
  }
  return true;
}

Result<bool> ModuleLoader::bind_exactly(const std::vector<std::string>& ids, ModuleContext& context) {
  const std::set<std::string> wanted(ids.begin(), ids.end());
  std::vector<std::string> unbind;
  for (const auto& [id, b] : bound_)
    if (!wanted.count(id)) unbind.push_back(id);
  for (const auto& id : ids)
    if (!stored_.count(id)) return Failure{"module '" + id + "' is not stored"};
  return reconfigure(ids, unbind, context);
}

std::string ModuleLoader::translate(const std::map<std::string, std::string, std::less<>>& m, std::string_view name) {
  if (m.empty()) return std::string(name);
  if (const auto it = m.find(name); it != m.end()) return it->second;
  const auto n = parse_indexed(name);
  if (const auto it = m.find(n.base); it != m.end() && !n.indices.empty())
    return format_indexed(it->second, n.indices, n.dotted);
  return std::string(name);
}

StartResult ModuleLoader::start(const std::string& id, std::string_view action, ModuleContext& context) {
  const auto it = bound_.find(id);
  if (it == bound_.end()) return StartResult::failed("module '" + id + "' is not bound");
  const std::string local = translate(it->second.names->to_module, action);
  if (!it->second.module->performs(local))
    return StartResult::failed("module '" + id + "' does not perform '" + std::string(action) + "'");
  StartResult r = it->second.module->start(local, context);
  for (auto& e : r.events) e = translate(it->second.names->to_controller, e);
  for (auto& e : r.completions) e = translate(it->second.names->to_controller, e);
  return r;
}

bool ModuleLoader::performs(const std::string& id, std::string_view action) const {
  const auto it = bound_.find(id);
  return it != bound_.end() && it->second.module->performs(translate(it->second.names->to_module, action));
}

void ModuleLoader::poll(ModuleContext& context, std::vector<ModuleReport>& out) {
  ModuleOutput o;
  for (auto& [id, b] : bound_) {
    o.events.clear();
    o.faults.clear();
    b.module->poll(context, o);
    for (auto& e : o.events) out.push_back({id, translate(b.names->to_controller, e), false});
    for (auto& f : o.faults) out.push_back({id, std::move(f), true});
  }
}

Module* ModuleLoader::bound_module(const std::string& id) const {
  const auto it = bound_.find(id);
  return it == bound_.end() ? nullptr : it->second.module.get();
}

BindingTable::BindingTable(const Controller& c) : BindingTable(c, {}) {}

BindingTable::BindingTable(const Controller& c, const std::vector<ActionBinding>& inherited)
    : module_(c.alphabet().size()) {
  std::vector<bool> own(c.alphabet().size(), false);
  std::vector<LabelId> labels;  // of bindings_, in order
  const auto list = c.bindings();
  bindings_.reserve(list.size());
  labels.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const LabelId l = c.binding_index()[i].action;
    own[l] = true;
    bindings_.push_back(list[i]);
    labels.push_back(l);
  }
  for (const auto& b : inherited) {
    const auto l = c.alphabet().find(b.action);
    if (!l || own[*l]) continue;
    bindings_.push_back(b);
    labels.push_back(*l);
  }
  for (const auto& b : bindings_)
    if (modules_.empty() || modules_.back() != b.module) modules_.push_back(b.module);
  std::sort(modules_.begin(), modules_.end());
  modules_.erase(std::unique(modules_.begin(), modules_.end()), modules_.end());
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    const auto& m = bindings_[i].module;
    const int pos = static_cast<int>(std::lower_bound(modules_.begin(), modules_.end(), m) - modules_.begin());
    auto& slot = module_[labels[i]];
    if (std::find(slot.begin(), slot.end(), pos) == slot.end()) slot.push_back(pos);
  }
}

const std::string* BindingTable::performer_of(LabelId label, const ModuleLoader& loader) const {
  if (label >= module_.size() || module_[label].empty()) return nullptr;
  for (const int m : module_[label])
    if (loader.is_bound(modules_[static_cast<std::size_t>(m)])) return &modules_[static_cast<std::size_t>(m)];
  return &modules_[static_cast<std::size_t>(module_[label][0])];
}

bool BindingTable::binds(LabelId label, const std::string& module) const {
  if (label >= module_.size()) return false;
  return std::any_of(module_[label].begin(), module_[label].end(),
                     [&](int m) { return modules_[static_cast<std::size_t>(m)] == module; });
}

}  // namespace ama::onboard
