#include "ama/station/modules_file.hpp"

#include <algorithm>
#include <set>

#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "ama/common/module_parameters.hpp"

namespace ama::station {

const ModuleSpec* ModulesFile::find(const std::string& id) const {
  for (const auto& m : modules)
    if (m.id == id) return &m;
  return nullptr;
}

Result<ModulesFile> modules_file_from_json(std::string_view text) {
  using ama::json_input::JsonAt;
  ModulesFile f;
  try {
    const auto parsed = ama::json_input::parse(text);
    const JsonAt j(parsed);
    if (!parsed.is_object()) j.fail("expected an object with a 'modules' list");
    j.keys({"modules", "update_modules", "logical"});
    std::set<std::string> ids;
    for (const auto& m : j.at("modules").elements()) {
      m.keys({"id", "kind", "parameters", "actions"});
      ModuleSpec s;
      s.id = m.at("id").string();
      s.kind = m.at("kind").string();
      if (s.id.empty()) m.at("id").fail("a module has an empty id");
      if (s.kind.empty()) m.at("kind").fail("module '" + s.id + "' has an empty kind");
      if (!ids.insert(s.id).second) m.at("id").fail("module '" + s.id + "' listed twice");
      if (auto p = m.find("parameters")) {
        if (!p->json().is_object()) p->fail("parameters of '" + s.id + "' must be an object");
        s.parameters = p->json();
      }
      check_module_parameters(s.kind, m.at("kind"),
                              m.find("parameters").value_or(JsonAt(s.parameters, m.path() + ".parameters")));
      if (auto a = m.find("actions"))
        for (const auto& pattern : a->elements()) {
          s.actions.push_back(pattern.string());
          if (s.actions.back().empty()) pattern.fail("an action pattern is empty");
        }
      f.modules.push_back(std::move(s));
    }
    if (auto l = j.find("logical"))
      for (const auto& pattern : l->elements()) {
        f.logical.push_back(pattern.string());
        if (f.logical.back().empty()) pattern.fail("a logical action pattern is empty");
      }
    if (auto u = j.find("update_modules")) {
      u->keys({"bind", "unbind"});
      for (auto [key, list] : {std::pair{"bind", &f.update_bind}, std::pair{"unbind", &f.update_unbind}})
        if (auto l = u->find(key))
          for (const auto& id : l->elements()) {
            list->push_back(id.string());
            if (!ids.count(list->back())) id.fail("update_modules names '" + list->back() + "', which is not a module");
          }
    }
  } catch (const ama::json_input::InputError& e) {
    return Failure{std::string("modules file: ") + e.what()};
  } catch (const nlohmann::json::exception& e) {
    return Failure{std::string("modules file: ") + e.what()};
  }
  return f;
}

Result<ModulesFile> read_modules_file(const std::filesystem::path& path) {
  auto text = read_file(path);
  if (!text) return Failure{text.reason()};
  auto f = modules_file_from_json(text.value());
  if (!f) return Failure{path.string() + ": " + f.reason()};
  return f;
}

namespace {
bool index_char(char c) { return c != '[' && c != ']' && c != '.'; }
}  // namespace

bool action_matches(std::string_view pattern, std::string_view action) {
  std::size_t a = 0;
  for (std::size_t p = 0; p < pattern.size(); ++p) {
    if (pattern[p] == '*') {
      const std::size_t start = a;
      while (a < action.size() && index_char(action[a])) ++a;
      if (a == start) return false;
    } else {
      if (a >= action.size() || action[a] != pattern[p]) return false;
      ++a;
    }
  }
  return a == action.size();
}

namespace {
bool matches(const ModuleSpec& m, const std::string& action) {
  return std::any_of(m.actions.begin(), m.actions.end(),
                     [&](const std::string& p) { return action_matches(p, action); });
}

Controller rebound(const Controller& c, std::vector<ActionBinding> bindings) {
  auto made =
      Controller::make(c.name(), c.alphabet(), c.controllable_flags(), c.lts(), std::move(bindings), c.id().value);
  if (!made) throw std::logic_error("rebinding a valid controller failed: " + made.reason());
  return std::move(made).value();
}
}  // namespace

std::vector<ActionBinding> bindings_for(const Controller& c, const ModulesFile& file) {
  std::vector<ActionBinding> out;
  const auto later = [&](const ModuleSpec& m) {
    return std::find(file.update_bind.begin(), file.update_bind.end(), m.id) != file.update_bind.end();
  };
  for (const auto& name : c.alphabet().names())
    for (const auto& m : file.modules)
      if (!later(m) && matches(m, name)) {
        out.push_back({name, m.id});
        break;
      }
  return out;
}

std::vector<ActionBinding> update_bindings_for(const Controller& c, const ModulesFile& file) {
  std::vector<ActionBinding> out;
  for (const auto& name : c.alphabet().names())
    for (const auto& m : file.modules)
      if (matches(m, name)) out.push_back({name, m.id});
  return out;
}

Controller with_bindings(const Controller& c, const ModulesFile& file) { return rebound(c, bindings_for(c, file)); }

Controller with_update_bindings(const Controller& c, const ModulesFile& file) {
  return rebound(c, update_bindings_for(c, file));
}

std::vector<std::string> unperformed_actions(const Controller& c, const ModulesFile& file) {
  std::vector<bool> taken(c.alphabet().size(), false);
  for (const auto& e : c.lts().edges()) taken[e.label] = true;
  std::set<std::string> bound;
  for (const auto& b : c.bindings()) bound.insert(b.action);
  std::vector<std::string> out;
  for (LabelId l = 0; l < c.alphabet().size(); ++l) {
    if (!taken[l] || !c.controllable(l)) continue;
    const auto& name = c.alphabet().name(l);
    if (bound.count(name)) continue;
    if (std::find(kDcuLogicalActions.begin(), kDcuLogicalActions.end(), name) != kDcuLogicalActions.end()) continue;
    if (std::any_of(file.logical.begin(), file.logical.end(),
                    [&](const std::string& p) { return action_matches(p, name); }))
      continue;
    out.push_back(name);
  }
  return out;
}

std::string unperformed_message(const std::string& what, const std::vector<std::string>& actions,
                                bool have_modules_file) {
  std::string list;
  for (std::size_t i = 0; i < actions.size() && i < 20; ++i) list += (i ? ", " : "") + actions[i];
  if (actions.size() > 20) list += ", ... (" + std::to_string(actions.size()) + " in all)";
  std::string msg = what + ": no module performs the controllable action" + (actions.size() == 1 ? " " : "s ") + list +
                    " (on board " + (actions.size() == 1 ? "it" : "they") + " would complete at once, doing nothing). ";
  msg += have_modules_file
             ? "Add to the modules file a module whose \"actions\" patterns match them (e.g. \"go[*]\" for go[3]), or "
               "list them as bookkeeping actions: \"logical\": [\"" +
                   actions.front() + "\", ...]"
             : "Give --modules with the modules that perform them (the Discretizer writes one), or list them in its "
               "\"logical\": [...]";
  return msg;
}

std::vector<std::string> bound_module_ids(const std::vector<ActionBinding>& bindings) {
  std::set<std::string> ids;
  for (const auto& b : bindings) ids.insert(b.module);
  return {ids.begin(), ids.end()};
}

ama::ModuleContent module_content(const ModuleSpec& m) {
  ama::ModuleContent w;
  w.module_id = m.id;
  w.kind = m.kind;
  w.parameters_json = m.parameters.dump();
  return w;
}

}  // namespace ama::station
