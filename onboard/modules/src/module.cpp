#include "ama/onboard/module.hpp"

#include "ama/common/json_input.hpp"

namespace ama::onboard {

const vehicle::VehicleNotification* ModuleContext::find(vehicle::CommandId id, vehicle::NotificationKind kind) const {
  for (const auto& n : notifications_)
    if (n.command_id == id && n.kind == kind) return &n;
  return nullptr;
}

Result<ModulePackage> module_package_from_json(std::string_view text) {
  std::string why = "not an object";
  const auto j = json_input::parse_or_discarded(text, &why);
  if (j.is_discarded() || !j.is_object()) return Failure{"module package: " + why};
  ModulePackage p;
  if (!j.contains("id") || !j["id"].is_string() || j["id"].get<std::string>().empty())
    return Failure{"module package: missing string field 'id'"};
  if (!j.contains("kind") || !j["kind"].is_string()) return Failure{"module package: missing string field 'kind'"};
  p.id = j["id"].get<std::string>();
  p.kind = j["kind"].get<std::string>();
  if (j.contains("parameters")) {
    if (!j["parameters"].is_object()) return Failure{"module package: 'parameters' must be an object"};
    p.parameters = j["parameters"];
  }
  if (j.contains("payload")) {
    if (!j["payload"].is_array()) return Failure{"module package: 'payload' must be an array of bytes"};
    for (const auto& b : j["payload"]) {
      if (!b.is_number_unsigned() || b.get<unsigned>() > 255)
        return Failure{"module package: payload byte out of range"};
      p.payload.push_back(static_cast<std::uint8_t>(b.get<unsigned>()));
    }
  }
  return p;
}

std::string module_package_to_json(const ModulePackage& p) {
  nlohmann::json j;
  j["id"] = p.id;
  j["kind"] = p.kind;
  j["parameters"] = p.parameters;
  if (!p.payload.empty()) j["payload"] = p.payload;
  return j.dump();
}

Result<std::unique_ptr<Module>> ModuleRegistry::create(const ModulePackage& p) const {
  const auto it = factories_.find(p.kind);
  if (it == factories_.end()) return Failure{"unknown module kind '" + p.kind + "'"};
  return it->second(p);
}

std::vector<std::string> ModuleRegistry::kinds() const {
  std::vector<std::string> v;
  for (const auto& [k, f] : factories_) v.push_back(k);
  return v;
}

IndexedName parse_indexed(std::string_view name) {
  IndexedName r;
  const auto bracket = name.find('[');
  if (bracket != std::string_view::npos && name.back() == ']') {
    r.base = std::string(name.substr(0, bracket));
    std::size_t i = bracket;
    while (i < name.size() && name[i] == '[') {
      const auto close = name.find(']', i);
      if (close == std::string_view::npos) break;
      r.indices.emplace_back(name.substr(i + 1, close - i - 1));
      i = close + 1;
    }
    return r;
  }
  const auto dot = name.find('.');
  if (dot != std::string_view::npos) {
    r.base = std::string(name.substr(0, dot));
    r.dotted = true;
    std::size_t i = dot + 1;
    while (true) {
      const auto next = name.find('.', i);
      r.indices.emplace_back(name.substr(i, next == std::string_view::npos ? std::string_view::npos : next - i));
      if (next == std::string_view::npos) break;
      i = next + 1;
    }
    return r;
  }
  r.base = std::string(name);
  return r;
}

std::string format_indexed(const std::string& base, const std::vector<std::string>& indices, bool dotted) {
  std::string s = base;
  for (const auto& i : indices) s += dotted ? "." + i : "[" + i + "]";
  return s;
}

}  // namespace ama::onboard
