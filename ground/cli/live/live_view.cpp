#include "live_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"

namespace ama::live {
namespace {

nlohmann::json grid_json(double ox, double oy, double cell, std::uint32_t columns, std::uint32_t rows) {
  return {{"origin", {ox, oy}},
          {"cell_size", cell},
          {"columns", columns},
          {"rows", rows},
          {"blocked", nlohmann::json::array()},
          {"layers", nlohmann::json::array()}};
}

// The cells of the named regions of `m`, in order, each once.
std::vector<std::uint32_t> cells_of(const discretizer::Mission& m, const std::vector<std::string>& regions) {
  std::set<std::uint32_t> cells;
  for (const auto& r : regions)
    if (auto it = m.regions.find(r); it != m.regions.end()) cells.insert(it->second.begin(), it->second.end());
  return {cells.begin(), cells.end()};
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The controller's name: its id without the "@hash" tail.
std::string name_of(const std::string& controller_id) { return controller_id.substr(0, controller_id.find('@')); }

}  // namespace

nlohmann::json map_of_modules(const station::ModulesFile& modules) {
  for (const auto& m : modules.modules) {
    if (m.kind != "grid_motion") continue;
    const auto& p = m.parameters;
    if (!p.contains("columns") || !p.contains("rows") || !p.contains("cell_size")) continue;
    const auto origin = p.value("origin", std::vector<double>{0.0, 0.0});
    return grid_json(origin.size() > 0 ? origin[0] : 0.0, origin.size() > 1 ? origin[1] : 0.0,
                     p.at("cell_size").get<double>(), p.at("columns").get<std::uint32_t>(),
                     p.at("rows").get<std::uint32_t>());
  }
  return nullptr;
}

Result<KnownMission> mission_from_file(const std::filesystem::path& file, const std::filesystem::path& work_dir) {
  auto text = read_file(file);
  if (!text) return Failure{file.string() + ": error: " + text.reason()};
  auto parsed = discretizer::mission_from_json(text.value());
  if (!parsed) return Failure{file.string() + ": error: " + parsed.reason()};
  const auto& m = parsed.value();
  KnownMission k;
  k.name = file.stem().string();
  k.source = file.string();
  k.controller = m.mission.controller;
  for (const auto& u : m.updates) k.updates.push_back(u.name);
  const auto dir = work_dir / k.name;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  k.model = (dir / "model.lts").string();
  k.modules = (dir / "modules.json").string();
  for (const auto& [path, content] :
       {std::pair{k.model, discretizer::mission_model(m)}, std::pair{k.modules, discretizer::mission_modules(m)}})
    if (auto w = write_file_atomic(path, content); !w) return Failure{path + ": error: " + w.reason()};

  nlohmann::json map = grid_json(m.origin_x, m.origin_y, m.cell_size, m.columns, m.rows);
  for (std::uint32_t c = 0; c < m.cells(); ++c)
    if (c < m.free.size() && !m.free[c]) map["blocked"].push_back(c);
  auto layer = [&](const std::string& name, const char* kind, std::vector<std::uint32_t> cells) {
    if (!cells.empty()) map["layers"].push_back({{"name", name}, {"kind", kind}, {"cells", cells}});
  };
  layer("start", "start", {m.start});
  const auto& old = m.mission;
  layer("no-fly (" + m.mission.controller + "): " + join(old.no_fly), "no_fly_old", cells_of(m, old.no_fly));
  std::vector<std::string> old_goals = old.patrol;
  if (!old.cover.empty()) old_goals.push_back(old.cover);
  layer("goals (" + m.mission.controller + "): " + join(old_goals), "goal_old", cells_of(m, old_goals));
  for (const auto& u : m.updates) {
    layer("no-fly (" + u.name + "): " + join(u.goals.no_fly), "no_fly_new", cells_of(m, u.goals.no_fly));
    std::vector<std::string> goals = u.goals.patrol;
    if (!u.goals.cover.empty()) goals.push_back(u.goals.cover);
    layer("goals (" + u.name + "): " + join(goals), "goal_new", cells_of(m, goals));
  }
  k.map = std::move(map);
  return k;
}

FleetView::Vehicle& FleetView::vehicle(const std::string& id) { return vehicles_[id]; }

void FleetView::add(Vehicle& v, double time, const std::string& kind, const std::string& text) {
  v.log.push_back({{"n", v.next_entry++}, {"time", time}, {"kind", kind}, {"text", text}});
  while (v.log.size() > kLogKept) v.log.pop_front();
}

void FleetView::on_status(const VehicleStatus& s) {
  const std::lock_guard lock(mutex_);
  Vehicle& v = vehicle(s.vehicle_id);
  v.time = std::max(v.time, s.time);
  const auto& last = v.status;
  if (!last || last->mode != s.mode) {
    const bool fallback = s.mode == VehicleMode::fallback;
    if (fallback) v.segment = 3;
    add(v, s.time, fallback ? "fallback" : "status",
        std::string("mode ") + to_string(s.mode) + (last ? std::string(" (was ") + to_string(last->mode) + ")" : ""));
  }
  if (!last || last->controller_id != s.controller_id)
    add(v, s.time, last && !last->controller_id.empty() ? "hot_swap" : "status",
        "controller " + (s.controller_id.empty() ? std::string("none") : s.controller_id));
  if ((!last && s.update_phase != UpdatePhase::none) || (last && last->update_phase != s.update_phase))
    add(v, s.time, "phase",
        std::string("update phase ") + to_string(s.update_phase) +
            (s.update_id.empty() ? "" : " (" + s.update_id + ")"));
  // Not deployed from this page: the mission whose controller or update the vehicle runs, kept
  // (through a fallback controller too) until another is deployed or recognised.
  if (!s.controller_id.empty() && (!last || last->controller_id != s.controller_id))
    if (auto m = mission_of(s.controller_id); !m.empty()) v.mission = m;
  if (!s.last_error.empty() && (!last || last->last_error != s.last_error))
    add(v, s.time, "refused", "vehicle error: " + s.last_error);
  v.status = s;
}

void FleetView::on_event(const std::string& vehicle_id, const VehicleEvent& e) {
  const std::lock_guard lock(mutex_);
  Vehicle& v = vehicle(vehicle_id);
  v.time = std::max(v.time, e.time);
  static const std::vector<std::string> kSteps{"beginUpdate", "stopOldSpec", "reconfigure", "startNewSpec"};
  const auto step = std::find(kSteps.begin(), kSteps.end(), e.action);
  if (step != kSteps.end()) {
    if (step == kSteps.begin()) {
      v.phases = nlohmann::json::array();
      v.segment = 1;
    }
    if (*step == "startNewSpec") v.segment = 2;
    v.phases.push_back({{"step", e.action}, {"time", e.time}, {"controller", e.controller_id}});
  }
  char where[96];
  std::snprintf(where, sizeof where, " %u->%u at (%.1f, %.1f, %.1f)", e.state_before, e.state_after, e.position[0],
                e.position[1], e.position[2]);
  add(v, e.time, e.controllable ? "action" : "event",
      "#" + std::to_string(e.number) + " " + e.action + where + " [" + e.controller_id + "]");
}

void FleetView::on_telemetry(const VehicleTelemetry& t) {
  const std::lock_guard lock(mutex_);
  Vehicle& v = vehicle(t.vehicle_id);
  v.time = std::max(v.time, t.time);
  v.telemetry = t;
  const double x = t.position[0], y = t.position[1];
  const auto seg = static_cast<double>(v.segment);
  // A point each 0.5 m moved (or at a segment change), the oldest dropped past kTrailKept.
  if (v.trail.empty() || std::hypot(v.trail.back()[0] - x, v.trail.back()[1] - y) >= 0.5 || v.trail.back()[2] != seg)
    v.trail.push_back({x, y, seg});
  while (v.trail.size() > kTrailKept) v.trail.pop_front();
}

void FleetView::note(const std::string& vehicle_id, const std::string& kind, const std::string& text) {
  const std::lock_guard lock(mutex_);
  Vehicle& v = vehicle(vehicle_id);
  add(v, v.time, kind, text);
}

void FleetView::set_mission(const std::string& vehicle_id, const std::string& mission) {
  const std::lock_guard lock(mutex_);
  vehicle(vehicle_id).mission = mission;
}

void FleetView::add_mission(KnownMission m) {
  const std::lock_guard lock(mutex_);
  auto name = m.name;
  missions_[name] = std::move(m);
}

void FleetView::add_update(const std::string& model, const std::string& controller) {
  const std::lock_guard lock(mutex_);
  for (auto& [name, m] : missions_)
    if (m.model == model && std::find(m.updates.begin(), m.updates.end(), controller) == m.updates.end())
      m.updates.push_back(controller);
}

std::optional<KnownMission> FleetView::mission(const std::string& name) const {
  const std::lock_guard lock(mutex_);
  const auto it = missions_.find(name);
  if (it == missions_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> FleetView::mission_names() const {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> names;
  for (const auto& [name, m] : missions_) names.push_back(name);
  return names;
}

std::string FleetView::mission_of(const std::string& controller_id) const {
  const std::string running = name_of(controller_id);
  for (const auto& [name, m] : missions_)
    if (m.controller == running || std::find(m.updates.begin(), m.updates.end(), running) != m.updates.end())
      return name;
  return {};
}

nlohmann::json FleetView::state(std::size_t log_entries) const {
  const std::lock_guard lock(mutex_);
  nlohmann::json out = {
      {"domain", domain_}, {"missions", nlohmann::json::array()}, {"vehicles", nlohmann::json::array()}};
  for (const auto& [name, m] : missions_)
    out["missions"].push_back(
        {{"name", name}, {"controller", m.controller}, {"updates", m.updates}, {"source", m.source}});
  for (const auto& [id, v] : vehicles_) {
    nlohmann::json j = {{"id", id}, {"time", v.time}, {"phases", v.phases}};
    if (v.status) {
      const auto& s = *v.status;
      j["status"] = {
          {"mode", to_string(s.mode)}, {"controller", s.controller_id},      {"controller_state", s.controller_state},
          {"update", s.update_id},     {"phase", to_string(s.update_phase)}, {"modules", s.bound_modules},
          {"error", s.last_error}};
    } else {
      j["status"] = nullptr;
    }
    if (v.telemetry) {
      const auto& t = *v.telemetry;
      j["telemetry"] = {{"position", t.position},
                        {"speed", std::hypot(t.velocity[0], t.velocity[1])},
                        {"battery_pct", t.battery_pct},
                        {"battery_voltage", t.battery_voltage},
                        {"flight_mode", t.flight_mode},
                        {"armed", t.armed},
                        {"landed", t.landed}};
    } else {
      j["telemetry"] = nullptr;
    }
    j["trail"] = nlohmann::json::array();
    for (const auto& p : v.trail)
      j["trail"].push_back({std::round(p[0] * 100) / 100, std::round(p[1] * 100) / 100, p[2]});
    j["log"] = nlohmann::json::array();
    const std::size_t from = log_entries == 0 || v.log.size() <= log_entries ? 0 : v.log.size() - log_entries;
    for (std::size_t i = from; i < v.log.size(); ++i) j["log"].push_back(v.log[i]);
    j["mission"] = v.mission;
    const auto it = missions_.find(v.mission);
    j["map"] = it != missions_.end() ? it->second.map : nlohmann::json(nullptr);
    out["vehicles"].push_back(std::move(j));
  }
  return out;
}

}  // namespace ama::live
