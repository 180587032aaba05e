#include "ama/discretizer/mission.hpp"

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ama/common/json_input.hpp"

namespace ama::discretizer {
namespace {

using nlohmann::json;

using ama::json_input::InputError;
using ama::json_input::JsonAt;

std::string grid_text(const Mission& m) { return std::to_string(m.columns) + "x" + std::to_string(m.rows) + " grid"; }

std::vector<std::uint32_t> cells_of(const JsonAt& v, const Mission& m) {
  std::vector<std::uint32_t> out;
  const auto last = static_cast<std::int64_t>(m.cells()) - 1;
  if (v.json().is_array()) {
    for (const auto& c : v.elements()) {
      if (!c.json().is_number_integer()) c.fail("a cell must be an integer");
      if (c.json().get<std::int64_t>() < 0 || c.json().get<std::int64_t>() > last)
        c.fail("cell " + std::to_string(c.json().get<std::int64_t>()) + " is outside the " + grid_text(m));
      out.push_back(static_cast<std::uint32_t>(c.json().get<std::int64_t>()));
    }
  } else if (v.json().is_object() && v.has("polygon")) {
    // The cells whose centre lies inside the polygon (metres, the grid's frame; even-odd rule).
    v.keys({"polygon"});
    const auto poly = v.at("polygon");
    if (!poly.json().is_array() || poly.json().size() < 3) poly.fail("a polygon is a list of at least 3 [x, y] points");
    std::vector<std::array<double, 2>> pts;
    for (const auto& p : poly.elements()) {
      p.array_size(2);
      pts.push_back({p[0].number(), p[1].number()});
    }
    for (std::uint32_t c = 0; c < m.cells(); ++c) {
      const double x = m.origin_x + (c % m.columns + 0.5) * m.cell_size;
      const double y = m.origin_y + (static_cast<double>(c / m.columns) + 0.5) * m.cell_size;
      bool inside = false;
      for (std::size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++) {
        const auto& a = pts[i];
        const auto& b = pts[j];
        if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0]) inside = !inside;
      }
      if (inside) out.push_back(c);
    }
    if (out.empty()) poly.fail("the polygon holds the centre of no cell of the " + grid_text(m));
  } else if (v.json().is_object() && v.has("bitmap")) {
    // Rows as on a map: the first string is the northernmost row; '#' (or 'x', '1') marks a cell.
    v.keys({"bitmap"});
    const auto bm = v.at("bitmap");
    if (!bm.json().is_array() || bm.json().size() != m.rows)
      bm.fail("a bitmap is a list of " + std::to_string(m.rows) + " strings (one per row of the " + grid_text(m) +
              ", the northernmost first)");
    for (std::uint32_t i = 0; i < m.rows; ++i) {
      const auto line = bm[i];
      const std::string row = line.string();
      if (row.size() != m.columns)
        line.fail("a row of " + std::to_string(row.size()) + " characters; the grid has " + std::to_string(m.columns) +
                  " columns");
      for (std::uint32_t k = 0; k < m.columns; ++k) {
        const char ch = row[k];
        if (ch == '#' || ch == 'x' || ch == 'X' || ch == '1') {
          out.push_back((m.rows - 1 - i) * m.columns + k);
        } else if (ch != '.' && ch != '0' && ch != ' ' && ch != '-') {
          line.fail(std::string("character '") + ch + "' at column " + std::to_string(k) +
                    ": '#', 'x' or '1' mark a cell, '.', '-', '0' or ' ' do not");
        }
      }
    }
  } else if (v.json().is_object()) {
    v.keys({"rows", "columns"});
    const auto r = v.at("rows"), c = v.at("columns");
    r.array_size(2);
    c.array_size(2);
    const auto r0 = r[0].integer(0, m.rows - 1), r1 = r[1].integer(r0, m.rows - 1);
    const auto c0 = c[0].integer(0, m.columns - 1), c1 = c[1].integer(c0, m.columns - 1);
    for (auto row = r0; row <= r1; ++row)
      for (auto col = c0; col <= c1; ++col) out.push_back(static_cast<std::uint32_t>(row * m.columns + col));
  } else {
    v.fail(
        "a region is a list of cells, {\"rows\": [first, last], \"columns\": [first, last]}, {\"polygon\": [[x, y], "
        "...]} or {\"bitmap\": [\"#..#\", ...]}");
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])))) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

/// A list of region names, each known and listed once.
std::vector<std::string> region_list(const JsonAt& list, const Mission& m) {
  std::vector<std::string> out;
  for (const auto& r : list.elements()) {
    const auto name = r.string();
    if (!m.regions.count(name)) r.fail("unknown region '" + name + "'");
    if (std::find(out.begin(), out.end(), name) != out.end()) r.fail("region '" + name + "' is listed twice");
    out.push_back(name);
  }
  return out;
}

/// Where each region name of the goals was written, for errors that name two places.
using RegionPaths = std::map<std::string, std::string>;

MissionGoals goals_of(const JsonAt& j, const Mission& m, const std::string& default_name, RegionPaths& no_fly_at,
                      RegionPaths& patrol_at) {
  MissionGoals g;
  g.controller = j.string_or("controller", default_name);
  for (const char* key : {"patrol", "no_fly"}) {
    auto list = j.find(key);
    if (!list) continue;
    for (const auto& r : list->elements()) {
      const auto name = r.string();
      if (!m.regions.count(name)) r.fail("unknown region '" + name + "'");
      RegionPaths& at = std::string(key) == "patrol" ? patrol_at : no_fly_at;
      if (const auto [it, fresh] = at.emplace(name, r.path()); !fresh)
        r.fail("region '" + name + "' is listed twice (first at " + it->second + ")");
      (std::string(key) == "patrol" ? g.patrol : g.no_fly).push_back(name);
    }
  }
  if (auto l = j.find("lookout")) {
    if (!g.patrol.empty() || !g.no_fly.empty() || j.has("cover"))
      l->fail("a mission looks out, covers a region or patrols regions: one of them");
    if (!l->json().is_array() || l->json().empty())
      l->fail("a non-empty list of regions whose posts are looked out from");
    g.lookout = region_list(*l, m);
    g.spin = j.boolean_or("spin", true);
    return g;
  }
  if (auto s = j.find("spin")) s->fail("only a lookout mission spins (give \"lookout\")");
  if (auto d = j.find("deliver")) {
    if (!g.patrol.empty() || !g.no_fly.empty() || j.has("cover"))
      d->fail("a mission delivers, covers a region or patrols regions: one of them");
    if (!d->json().is_array() || d->json().empty())
      d->fail("a non-empty list of {\"payload\": P, \"from\": REGION, \"to\": REGION}");
    std::set<std::string> seen;
    for (const auto& e : d->elements()) {
      e.keys({"payload", "from", "to"});
      MissionGoals::Delivery x{e.at("payload").string(), e.at("from").string(), e.at("to").string()};
      if (!is_identifier(x.payload)) e.at("payload").fail("a payload type is an identifier (letters, digits, _)");
      if (!seen.insert(x.payload).second) e.at("payload").fail("payload '" + x.payload + "' is delivered twice");
      for (const char* key : {"from", "to"}) {
        const auto& r = std::string(key) == "from" ? x.from : x.to;
        if (!m.regions.count(r)) e.at(key).fail("unknown region '" + r + "'");
      }
      if (m.post_of(x.from) == m.post_of(x.to)) e.at("to").fail("the destination's post is the source's");
      g.deliver.push_back(std::move(x));
    }
    g.no_empty_trips = j.boolean_or("no_empty_trips", false);
    return g;
  }
  if (auto e = j.find("no_empty_trips")) e->fail("only a delivery has no_empty_trips (give \"deliver\")");
  for (const char* key : {"survey", "search"}) {
    auto r = j.find(key);
    if (!r) continue;
    if (!g.patrol.empty() || !g.no_fly.empty() || j.has("cover"))
      r->fail("a mission surveys, searches, covers a region or patrols regions: one of them");
    (std::string(key) == "survey" ? g.survey : g.search) = r->string();
    if (!m.regions.count(r->string())) r->fail("unknown region '" + r->string() + "'");
    return g;
  }
  if (auto c = j.find("cover")) {
    g.cover = c->string();
    if (!m.regions.count(g.cover)) c->fail("unknown region '" + g.cover + "'");
    if (!g.patrol.empty() || !g.no_fly.empty())
      c->fail("a mission covers a region or patrols regions, not both (a cover mission has no patrol nor no_fly)");
    return g;
  }
  if (g.patrol.empty())
    throw InputError("at least one region to patrol at " + j.path() + ".patrol (or a region to cover at " + j.path() +
                     ".cover, or regions to look out from at " + j.path() + ".lookout)");
  return g;
}

/// A goal region every cell of which is inside the no-fly regions of the same goals cannot be met.
void check_goals_outside_no_fly(const Mission& m, const MissionGoals& g, const RegionPaths& patrol_at,
                                const RegionPaths& no_fly_at) {
  for (const auto& p : g.patrol) {
    std::vector<std::string> covering;
    bool all = true;
    for (auto c : m.regions.at(p)) {
      bool in = false;
      for (const auto& z : g.no_fly) {
        const auto& zc = m.regions.at(z);
        if (std::binary_search(zc.begin(), zc.end(), c)) {
          in = true;
          if (std::find(covering.begin(), covering.end(), z) == covering.end()) covering.push_back(z);
          break;
        }
      }
      all = all && in;
    }
    if (!all) continue;
    std::string zones;
    for (const auto& z : covering) zones += (zones.empty() ? "" : ", ") + ("'" + z + "' (" + no_fly_at.at(z) + ")");
    throw InputError("goal region '" + p + "' at " + patrol_at.at(p) + " lies inside no-fly region" +
                     (covering.size() > 1 ? "s " : " ") + zones + ": it can never be visited");
  }
}

/// A name the model defines at the top level (a controller, the system composed with it, an
/// updating controller): a process name (upper-case first letter, letters, digits, _) that is not one
/// of the model's own names or FSP's reserved ones.
void check_model_name(const JsonAt& at, const std::string& name, const char* what) {
  if (!is_identifier(name) || !std::isupper(static_cast<unsigned char>(name[0])))
    at.fail(std::string(what) + " '" + name +
            "' must be a process name: an upper-case letter, then letters, digits, _");
  static const std::set<std::string> reserved{
      "STOP",          "END",      "ERROR",          "Drone",       "DRONE",
      "MAP",           "GROUND",   "TAKEOFF",        "Cells",       "Cell",
      "Controllable",  "OldSpec",  "MapEnvironment", "StopOldSpec", "StartNewSpec",
      "Reconfigure",   "ITERATOR", "HOME",           "AT",          "MV",
      "DOWN",          "HasNext",  "Exhausted",      "Reached",     "Landed",
      "IteratorReset", "Updating", "PARKED",         "SP",          "Spun",
      "OffPost",       "RECONFIG", "RECONFIGURED",   "Posts",       "CAMERA",
      "LANDING",       "High",     "Processed",      "Found",       "Moves"};
  auto numbered = [&](const std::string& prefix) {
    return name.size() >= prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
           name.find_first_not_of("0123456789", prefix.size()) == std::string::npos;
  };
  auto prefixed = [&](const std::string& prefix) { return name.rfind(prefix, 0) == 0; };
  // A drone state: the prefix, then a cell number (AT12, MV3_1, HC7_0).
  auto state = [&](const std::string& prefix) {
    return name.size() > prefix.size() && prefixed(prefix) &&
           std::isdigit(static_cast<unsigned char>(name[prefix.size()]));
  };
  if (reserved.count(name) || numbered("NewSpec") || numbered("UPDATE") || state("AT") || state("MV") ||
      prefixed("N_") || prefixed("In_") || prefixed("OldSpec_") || prefixed("NewSpec") || prefixed("Transition") ||
      prefixed("SENSOR_") || prefixed("SWITCH") || prefixed("NewDrone") || prefixed("NextIn_") ||
      prefixed("NextOut_") || prefixed("Sensing_") || (numbered("MVP") && name.size() > 3) || prefixed("AtPost_") ||
      prefixed("At_") || state("HC"))
    at.fail(std::string(what) + " '" + name + "' is a name the model of the mission uses itself; choose another");
}

}  // namespace

std::size_t Mission::free_cells() const { return static_cast<std::size_t>(std::count(free.begin(), free.end(), true)); }

std::vector<std::string> Mission::payloads() const {
  std::vector<std::string> out;
  auto add = [&](const MissionGoals& g) {
    for (const auto& d : g.deliver)
      if (std::find(out.begin(), out.end(), d.payload) == out.end()) out.push_back(d.payload);
  };
  add(mission);
  for (const auto& u : updates) add(u.goals);
  return out;
}

std::uint32_t Mission::post_of(const std::string& region) const {
  const auto& cells = regions.at(region);
  double cx = 0, cy = 0;
  for (auto c : cells) {
    cx += static_cast<double>(c % columns);
    cy += static_cast<double>(c / columns);
  }
  cx /= static_cast<double>(cells.size());
  cy /= static_cast<double>(cells.size());
  std::uint32_t best = cells.front();
  double best_d = -1;
  for (auto c : cells) {
    const double dx = static_cast<double>(c % columns) - cx, dy = static_cast<double>(c / columns) - cy,
                 d = dx * dx + dy * dy;
    if (best_d < 0 || d < best_d - 1e-9) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

std::vector<std::uint32_t> Mission::iterator_locations() const {
  std::vector<bool> covered(cells(), false);
  auto mark = [&](const std::string& region) {
    if (region.empty()) return;
    for (auto c : regions.at(region)) covered[c] = true;
  };
  mark(mission.cover);
  for (const auto& u : updates) mark(u.goals.cover);
  std::vector<std::uint32_t> out;
  for (std::uint32_t r = 0; r < rows; ++r)
    for (std::uint32_t k = 0; k < columns; ++k) {
      const std::uint32_t c = r * columns + (r % 2 == 0 ? k : columns - 1 - k);
      if (covered[c]) out.push_back(c);
    }
  return out;
}

Result<Mission> mission_from_json(std::string_view text) {
  try {
    const json parsed = ama::json_input::parse(text);
    const JsonAt j(parsed);
    if (!parsed.is_object()) j.fail("a mission file is a JSON object");
    j.keys({"name", "grid", "blocked", "start", "takeoff", "regions", "mission", "update", "updates", "battery"});
    Mission m;
    m.name = j.string_or("name", "mission");
    const auto g = j.at("grid");
    g.keys({"origin", "cell_size", "columns", "rows", "altitude", "speed"});
    if (auto o = g.find("origin")) {
      o->array_size(2);
      m.origin_x = (*o)[0].number();
      m.origin_y = (*o)[1].number();
    }
    m.cell_size = g.number_or("cell_size", 10, 1e-3, 1e6);
    m.columns = static_cast<std::uint32_t>(g.at("columns").integer(1, 4'000'000));
    m.rows = static_cast<std::uint32_t>(g.at("rows").integer(1, 4'000'000));
    if (static_cast<std::uint64_t>(m.columns) * m.rows > 4'000'000)
      g.fail("a grid has at most 4 million cells (columns x rows)");
    m.altitude = g.number_or("altitude", 10, 0.5, 10'000);
    m.speed = g.number_or("speed", 0, 0, 1'000);
    m.free.assign(m.cells(), true);
    if (auto b = j.find("blocked"))
      for (auto c : cells_of(*b, m)) m.free[c] = false;
    m.start = static_cast<std::uint32_t>(j.integer_or("start", 0, 0, static_cast<std::int64_t>(m.cells()) - 1));
    if (!m.free[m.start])
      throw InputError("start cell " + std::to_string(m.start) + " at $.start is a blocked cell ($.blocked)");
    m.takeoff = j.boolean_or("takeoff", true);
    if (auto rs = j.find("regions")) {
      for (const auto& [name, cells] : rs->members()) {
        if (!is_identifier(name)) cells.fail("region name '" + name + "' must be an identifier (letters, digits, _)");
        auto cs = cells_of(cells, m);
        cs.erase(std::remove_if(cs.begin(), cs.end(), [&](std::uint32_t c) { return !m.free[c]; }), cs.end());
        if (cs.empty()) cells.fail("region '" + name + "' has no free cell (all its cells are in $.blocked)");
        m.regions[name] = std::move(cs);
      }
    }
    RegionPaths no_fly_at, patrol_at;
    const auto mission = j.at("mission");
    mission.keys({"controller", "patrol", "no_fly", "cover", "lookout", "spin", "survey", "deliver", "no_empty_trips"});
    m.mission = goals_of(mission, m, "Mission", no_fly_at, patrol_at);
    check_model_name(mission.find("controller") ? mission.at("controller") : mission, m.mission.controller,
                     "controller name");
    for (const auto& z : m.mission.no_fly) {
      const auto& zc = m.regions.at(z);
      if (std::binary_search(zc.begin(), zc.end(), m.start))
        throw InputError("start cell " + std::to_string(m.start) + " at $.start is inside no-fly region '" + z + "' (" +
                         no_fly_at.at(z) + ")");
    }
    check_goals_outside_no_fly(m, m.mission, patrol_at, no_fly_at);
    const auto single = j.find("update"), list = j.find("updates");
    if (single && list) throw InputError("give either $.update or $.updates, not both");
    std::vector<JsonAt> updates;
    if (single) updates.push_back(*single);
    if (list) {
      if (!list->json().is_array() || list->json().empty()) list->fail("a non-empty list of updates");
      for (const auto& u : list->elements()) updates.push_back(u);
    }
    std::map<std::string, std::string> named_at{{m.mission.controller, mission.path() + ".controller"},
                                                {m.mission.controller + "System", mission.path() + ".controller"}};
    for (std::size_t i = 0; i < updates.size(); ++i) {
      const JsonAt& u = updates[i];
      if (!u.json().is_object()) u.fail("an update is an object");
      u.keys({"name", "controller", "patrol", "no_fly", "cover", "transition_no_fly", "always_under_a_mission",
              "reconfigure_when_sensors_idle", "reset_iterator", "hold_in_transition", "prompt",
              "reconfigure_after_start", "camera_down", "search", "altitude", "speed", "deliver", "no_empty_trips"});
      const std::string suffix = i == 0 ? "" : std::to_string(i + 1);
      MissionUpdate up;
      up.name = u.string_or("name", "Update" + suffix);
      check_model_name(u.find("name") ? u.at("name") : u, up.name, "update name");
      RegionPaths new_no_fly_at, new_patrol_at;
      up.goals = goals_of(u, m, "NewMission" + suffix, new_no_fly_at, new_patrol_at);
      check_model_name(u.find("controller") ? u.at("controller") : u, up.goals.controller, "controller name");
      for (const auto& [name, key] : {std::pair{up.name, "name"}, std::pair{up.goals.controller, "controller"},
                                      std::pair{up.goals.controller + "System", "controller"}}) {
        const auto [it, fresh] = named_at.emplace(name, u.path() + "." + key);
        if (!fresh)
          throw InputError("name '" + name + "' at " + u.path() + "." + key + " is already used at " + it->second);
      }
      check_goals_outside_no_fly(m, up.goals, new_patrol_at, new_no_fly_at);
      if (auto t = u.find("transition_no_fly")) up.transition_no_fly = region_list(*t, m);
      up.always_under_a_mission = u.boolean_or("always_under_a_mission", false);
      if (m.delivers() != !up.goals.deliver.empty())
        u.fail(m.delivers() ? "the update of a delivery is a delivery (give \"deliver\")"
                            : "only the update of a delivery delivers");
      if (m.delivers()) {
        for (const char* key : {"transition_no_fly", "reconfigure_when_sensors_idle", "reset_iterator",
                                "hold_in_transition", "prompt", "reconfigure_after_start", "camera_down"})
          if (u.has(key)) u.at(key).fail("a delivery's update takes always_under_a_mission only");
        up.always_under_a_mission = u.boolean_or("always_under_a_mission", false);
        m.updates.push_back(std::move(up));
        continue;
      }
      if (m.surveys() != !up.goals.search.empty())
        u.fail(m.surveys() ? "the update of a survey mission is a search (give \"search\")"
                           : "only the update of a survey mission searches");
      for (const char* key : {"altitude", "speed"})
        if (!m.surveys() && u.has(key)) u.at(key).fail("only a search has its own height and speed");
      if (m.surveys()) {
        for (const char* key :
             {"transition_no_fly", "always_under_a_mission", "reconfigure_when_sensors_idle", "reset_iterator",
              "hold_in_transition", "prompt", "reconfigure_after_start", "camera_down"})
          if (u.has(key))
            u.at(key).fail(
                "a search's transition is fixed: only height changes between stopOldSpec and startNewSpec, no move "
                "before the reconfigure");
        up.search_altitude = u.number_or("altitude", 4, 0.5, m.altitude);
        up.search_speed = u.number_or("speed", 0, 0, 1'000);
        m.updates.push_back(std::move(up));
        continue;
      }
      const bool iterator_based = m.covers() || m.looks_out();
      if (up.goals.cover.empty() != !iterator_based)
        u.fail(m.covers()      ? "the update of a cover mission is a cover mission (give \"cover\")"
               : m.looks_out() ? "the update of a lookout mission is a cover mission (give \"cover\")"
                               : "the update of a patrol mission is a patrol mission (give \"patrol\")");
      for (const char* key : {"reconfigure_when_sensors_idle", "reset_iterator", "hold_in_transition", "prompt",
                              "reconfigure_after_start", "camera_down"})
        if (!iterator_based && u.has(key)) u.at(key).fail("only a cover mission's update has this transition option");
      if (m.looks_out() && u.has("reconfigure_when_sensors_idle"))
        u.at("reconfigure_when_sensors_idle")
            .fail("the update of a lookout mission keeps its region sensor: no sensor changes at the reconfigure");
      if (iterator_based && !up.transition_no_fly.empty())
        u.at("transition_no_fly")
            .fail("a cover mission flies straight to the iterator's locations: no transition_no_fly");
      up.reconfigure_when_sensors_idle = m.covers() && u.boolean_or("reconfigure_when_sensors_idle", true);
      up.reset_iterator = u.boolean_or("reset_iterator", false);
      up.hold_in_transition = u.boolean_or("hold_in_transition", false);
      up.prompt = u.boolean_or("prompt", true);
      up.reconfigure_after_start = u.boolean_or("reconfigure_after_start", false);
      up.camera_down = u.boolean_or("camera_down", false);
      m.updates.push_back(std::move(up));
    }
    if (auto b = j.find("battery")) {
      b->keys({"return_below_pct"});
      m.return_below_pct = b->at("return_below_pct").number(1, 99);
      if (!m.covers()) b->fail("a battery threshold is for a cover mission (it returns to launch before covering all)");
    }
    if ((m.covers() || m.looks_out() || m.surveys()) && m.updates.size() > 1)
      throw InputError(std::string("a ") +
                       (m.covers()      ? "cover"
                        : m.looks_out() ? "lookout"
                                        : "survey") +
                       " mission has one update at $.update (its modules file binds one set of modules at the "
                       "reconfigure)");
    return m;
  } catch (const InputError& e) {
    return Failure{e.what()};
  } catch (const std::exception& e) {
    return Failure{std::string("malformed mission file: ") + e.what()};
  }
}

namespace {

std::vector<std::uint32_t> neighbours(const Mission& m, std::uint32_t c) {
  const std::uint32_t r = c / m.columns, col = c % m.columns;
  std::vector<std::uint32_t> out;
  if (r > 0) out.push_back(c - m.columns);
  if (col > 0) out.push_back(c - 1);
  if (col + 1 < m.columns) out.push_back(c + 1);
  if (r + 1 < m.rows) out.push_back(c + m.columns);
  out.erase(std::remove_if(out.begin(), out.end(), [&](std::uint32_t n) { return !m.free[n]; }), out.end());
  return out;
}

/// The drone process: P_AT<c> idle over cell c, P_MV<c> flying to c. With `reconfigure_to`, every
/// state can also be reconfigured into the same state of the process prefixed `reconfigure_to`.
void drone_process(std::ostringstream& o, const Mission& m, const std::string& p, const std::string& reconfigure_to) {
  auto reconf = [&](const std::string& state) {
    return reconfigure_to.empty() ? std::string() : " | reconfigure -> " + reconfigure_to + state;
  };
  bool first = true;
  auto def = [&](const std::string& head) {
    o << (first ? "" : ",\n") << head;
    first = false;
  };
  if (m.takeoff) {
    def(p + "GROUND = (takeoff -> " + p + "TAKEOFF" + reconf("GROUND") + ")");
    def(p + "TAKEOFF = (takeoff_done -> " + p + "AT" + std::to_string(m.start) + reconf("TAKEOFF") + ")");
  }
  for (std::uint32_t c = 0; c < m.cells(); ++c) {
    if (!m.free[c]) continue;
    std::string moves;
    for (auto n : neighbours(m, c))
      moves += (moves.empty() ? "" : " | ") + ("go[" + std::to_string(n) + "] -> " + p + "MV" + std::to_string(n));
    if (moves.empty()) moves = "hover -> " + p + "AT" + std::to_string(c);
    def(p + "AT" + std::to_string(c) + " = (" + moves + reconf("AT" + std::to_string(c)) + ")");
    def(p + "MV" + std::to_string(c) + " = (arrived[" + std::to_string(c) + "] -> " + p + "AT" + std::to_string(c) +
        reconf("MV" + std::to_string(c)) + ")");
  }
}

std::string arrivals(const std::vector<std::uint32_t>& cells) {
  std::string s;
  for (auto c : cells) s += (s.empty() ? "" : ", ") + ("arrived[" + std::to_string(c) + "]");
  return s;
}

void spec(std::ostringstream& o, const MissionGoals& g, const std::string& spec_name) {
  std::string safety, liveness;
  for (const auto& r : g.no_fly) {
    o << "ltl_property " << spec_name << "_NoFly_" << r << " = []!In_" << r << "\n";
    safety += (safety.empty() ? "" : ", ") + spec_name + "_NoFly_" + r;
  }
  for (const auto& r : g.patrol) {
    o << "assert " << spec_name << "_Visit_" << r << " = In_" << r << "\n";
    liveness += (liveness.empty() ? "" : ", ") + spec_name + "_Visit_" + r;
  }
  o << "controllerSpec " << spec_name << " = {\n";
  if (!safety.empty()) o << "    safety = {" << safety << "}\n";
  o << "    liveness = {" << liveness << "}\n";
  o << "    controllable = {Controllable}\n}\n";
}

/// The sensor of region r: is_next_in_r answered yes_next_in_r or no_next_in_r.
std::string sensor_answer(const std::string& r, const std::string& then) {
  return "(yes_next_in_" + r + " -> " + then + " | no_next_in_" + r + " -> " + then + ")";
}

/// The safety and liveness of covering region r under spec `spec_name`.
void cover_spec(std::ostringstream& o, const MissionGoals& g, const std::string& spec_name,
                std::vector<std::string> more_safety = {}, bool battery = false) {
  if (battery) more_safety.push_back(spec_name + "_NoCoverOnLowBattery");
  const std::string& r = g.cover;
  o << "ltl_property " << spec_name << "_AskWhenNext = [](is_next_in_" << r << " -> HasNext)\n";
  o << "ltl_property " << spec_name << "_GoOnlyInto_" << r << " = [](go.next -> (HasNext && NextIn_" << r << "))\n";
  o << "ltl_property " << spec_name << "_RemoveWhenDone = [](remove_next -> (NextOut_" << r << " || (NextIn_" << r
    << " && Reached)))\n";
  if (battery) {
    o << "ltl_property " << spec_name << "_HomeWhenCovered = [](return_to_launch -> (Exhausted || BatteryLow))\n";
    o << "ltl_property " << spec_name << "_NoCoverOnLowBattery = [](go.next -> !BatteryLow)\n";
  } else {
    o << "ltl_property " << spec_name << "_HomeWhenCovered = [](return_to_launch -> Exhausted)\n";
  }
  o << "ltl_property " << spec_name << "_ParkedWhenDown = []((has_next || remove_next || reset_iterator || is_next_in_"
    << r << ") -> !Landed)\n";
  o << "assert " << spec_name << "_Covered = Landed\n";
  o << "controllerSpec " << spec_name << " = {\n";
  o << "    safety = {" << spec_name << "_AskWhenNext, " << spec_name << "_GoOnlyInto_" << r << ", " << spec_name
    << "_RemoveWhenDone, " << spec_name << "_HomeWhenCovered, " << spec_name << "_ParkedWhenDown";
  for (const auto& p : more_safety) o << ", " << p;
  o << "}\n";
  o << "    liveness = {" << spec_name << "_Covered}\n";
  o << "    controllable = {Controllable}\n}\n";
}

/// The transition requirements of the update of an iterator-based mission (docs/discretizer.md) and
/// its updatingController. `more_moves` and `senses`: more actions that move the drone or sense,
/// besides go.next, return_to_launch and the iterator's; `sensor_from`: the region whose sensor gives
/// way at the reconfigure (empty: none does).
void cover_transition(std::ostringstream& o, const Mission& m, const MissionUpdate& u,
                      const std::vector<std::string>& more_moves, const std::vector<std::string>& sensing,
                      const std::string& sensor_from) {
  std::string moves, senses;
  for (const auto& a : more_moves) moves += " || " + a;
  for (const auto& a : sensing) senses += " || " + a;
  o << "fluent StopOldSpec = <stopOldSpec, beginUpdate>\n";
  o << "fluent StartNewSpec = <startNewSpec, beginUpdate>\n";
  std::vector<std::string> theta;
  if (u.always_under_a_mission) {
    o << "ltl_property Transition_Empty = [](!StopOldSpec || StartNewSpec)\n";
    theta.push_back("Transition_Empty");
  }
  if (u.prompt) {
    o << "fluent Updating = <beginUpdate, startNewSpec>\n";
    o << "ltl_property Transition_Prompt = []((go.next || return_to_launch" << moves << ") -> !Updating)\n";
    theta.push_back("Transition_Prompt");
  }
  if (u.reconfigure_when_sensors_idle && !sensor_from.empty()) {
    o << "ltl_property Transition_SensorIdle = [](reconfigure -> !Sensing_" << sensor_from << ")\n";
    theta.push_back("Transition_SensorIdle");
  }
  if (u.reconfigure_after_start) {
    o << "ltl_property Transition_ReconfigureAfterStart = [](reconfigure -> StartNewSpec)\n";
    theta.push_back("Transition_ReconfigureAfterStart");
  }
  if (u.reset_iterator) {
    o << "fluent IteratorReset = <reset_iterator, {has_next, beginUpdate}>\n";
    // Landed: the old mission is over and nothing is asked on the ground any more.
    o << "ltl_property Transition_ResetFirst = [](startNewSpec -> (IteratorReset || Landed))\n";
    theta.push_back("Transition_ResetFirst");
  }
  if (u.hold_in_transition) {
    o << "ltl_property Transition_Hold = []((StopOldSpec && !StartNewSpec) -> !(go.next || has_next || remove_next"
      << moves << senses << "))\n";
    theta.push_back("Transition_Hold");
  }
  o << "updatingController " << u.name << " = {\n";
  o << "    oldController = " << m.mission.controller << "System,\n";
  o << "    mapping = MapEnvironment,\n";
  o << "    oldGoal = OldSpec,\n    newGoal = NewSpec,\n";
  if (!theta.empty()) {
    std::string t;
    for (const auto& x : theta) t += (t.empty() ? "" : ", ") + x;
    o << "    transition = {" << t << "},\n";
  }
  o << "    nonblocking\n}\n";
}

/// Iterator-based cover (docs/discretizer.md, "Cover missions"): the drone flies to the iterator's
/// next location (go.next, arrived.next); the iterator counts the locations left; one sensor per
/// region answers whether the next location is in it.
std::string cover_model(const Mission& m) {
  std::ostringstream o;
  const auto locations = m.iterator_locations();
  std::vector<std::string> covered{m.mission.cover};
  for (const auto& u : m.updates)
    if (std::find(covered.begin(), covered.end(), u.goals.cover) == covered.end()) covered.push_back(u.goals.cover);
  o << "// Mission '" << m.name << "': cover with the iterator on a " << m.columns << " x " << m.rows << " grid of "
    << m.cell_size << " m cells at " << m.altitude << " m.\n";
  o << "// The iterator goes through the " << locations.size()
    << " cells of the regions covered, row by row in alternating directions; go.next flies\n"
       "// to its next location, a region sensor says whether that location is in its region.\n\n";
  o << "const Locations = " << locations.size() << "\n";
  std::string sensing;
  for (const auto& r : covered) sensing += ", is_next_in_" + r;
  o << "set Controllable = {" << (m.takeoff ? "takeoff, " : "") << "go.next, has_next, remove_next, reset_iterator"
    << sensing << ", return_to_launch, park}\n\n";
  o << "DRONE = " << (m.takeoff ? "GROUND" : "AT") << ",\n";
  if (m.takeoff) o << "GROUND = (takeoff -> TAKEOFF),\nTAKEOFF = (takeoff_done -> AT),\n";
  o << "AT = (go.next -> MV | return_to_launch -> HOME),\n";
  o << "MV = (arrived.next -> AT),\n";
  o << "// On the ground after the mission: parked (the vehicle waits there; on_ground never comes).\n";
  o << "HOME = (landed -> DOWN),\n";
  o << "DOWN = (park -> PARKED),\n";
  o << "PARKED = (on_ground -> DOWN).\n\n";
  o << "// The locations left: has_next answers truthfully; remove_next takes the next location off, once\n"
       "// has_next said there is one.\n";
  o << "ITERATOR = IT[Locations],\n";
  o << "IT[k:0..Locations] = (has_next -> ANS[k] | reset_iterator -> IT[Locations]),\n";
  o << "ANS[k:0..Locations] = (when (k > 0) yes_next -> NXT[k] | when (k == 0) no_next -> IT[k]),\n";
  o << "NXT[k:0..Locations] = (when (k > 0) remove_next -> IT[k - 1] | has_next -> ANS[k] | reset_iterator -> "
       "IT[Locations]).\n\n";
  for (const auto& r : covered)
    o << "SENSOR_" << r << " = (is_next_in_" << r << " -> " << sensor_answer(r, "SENSOR_" + r) << ").\n";
  const bool battery = m.return_below_pct > 0;
  const std::string battery_part = battery ? " || BATTERY" : "";
  if (battery) {
    // battery_low comes while the drone flies (a takeoff, a leg, the way home): the game gives a
    // state where an uncontrollable action is enabled to the environment, so an event enabled
    // everywhere would be one the controller could wait for. Once it came, nothing changes.
    o << "// The battery monitor: battery_low, once, when the charge falls below " << m.return_below_pct
      << " % in flight\n// (while hovering it would be unexpected: the fallback returns to launch).\n";
    o << "BATTERY = (" << (m.takeoff ? "takeoff -> B_TAKEOFF | " : "")
      << "go.next -> B_LEG | return_to_launch -> B_HOME),\n";
    if (m.takeoff) o << "B_TAKEOFF = (takeoff_done -> BATTERY | battery_low -> BATTERY_LOW),\n";
    o << "B_LEG = (arrived.next -> BATTERY | battery_low -> BATTERY_LOW),\n";
    o << "B_HOME = (landed -> BATTERY | battery_low -> BATTERY_LOW),\n";
    o << "BATTERY_LOW = (" << (m.takeoff ? "takeoff -> BATTERY_LOW | takeoff_done -> BATTERY_LOW | " : "")
      << "go.next -> BATTERY_LOW | arrived.next -> BATTERY_LOW | return_to_launch -> BATTERY_LOW | landed -> "
         "BATTERY_LOW).\n";
  }
  o << "\n||Drone = (DRONE || ITERATOR || SENSOR_" << m.mission.cover << battery_part << ").\n\n";
  o << "// What the controller knows of the next location. A property's condition on an action uses fluents the\n"
       "// action itself leaves alone (an action's own fluent changes hold where it happens).\n";
  o << "fluent HasNext = <yes_next, {remove_next, reset_iterator, beginUpdate}>\n";
  o << "fluent Exhausted = <no_next, reset_iterator>\n";
  o << "fluent Reached = <arrived.next, {go.next, has_next, reset_iterator, beginUpdate}>\n";
  o << "fluent Landed = <landed, go.next>\n";
  if (battery) o << "fluent BatteryLow = <battery_low, {}>\n";
  for (const auto& r : covered) {
    o << "fluent NextIn_" << r << " = <yes_next_in_" << r << ", {has_next, reset_iterator, beginUpdate}>\n";
    o << "fluent NextOut_" << r << " = <no_next_in_" << r << ", {has_next, reset_iterator, beginUpdate}>\n";
    o << "fluent Sensing_" << r << " = <is_next_in_" << r << ", {yes_next_in_" << r << ", no_next_in_" << r << "}>\n";
  }
  o << "\n// The mission: cover " << m.mission.cover << ", then return to launch"
    << (battery ? " (at once when the battery is low)" : "") << ".\n";
  cover_spec(o, m.mission, "OldSpec", {}, battery);
  o << "controller ||" << m.mission.controller << " = Drone~{OldSpec}.\n";
  o << "||" << m.mission.controller << "System = (" << m.mission.controller << " || Drone).\n";
  if (m.updates.empty()) return o.str();
  const MissionUpdate& u = m.updates.front();
  const std::string& from = m.mission.cover;
  const std::string& to = u.goals.cover;
  o << "\n// The update (" << u.name << "): cover " << to << ", then return to launch. At reconfigure the sensor of "
    << from << "\n// gives way to the sensor of " << to
    << " in its initial state; the drone and the iterator keep their state.\n";
  cover_spec(o, u.goals, "NewSpec", {}, battery);
  o << "||NewDrone = (DRONE || ITERATOR || SENSOR_" << to << battery_part << ").\n";
  o << "controller ||" << u.goals.controller << " = NewDrone~{NewSpec}.\n";
  o << "SWITCH = (is_next_in_" << from << " -> " << sensor_answer(from, "SWITCH") << " | reconfigure -> SWITCHED),\n";
  o << "SWITCHED = (is_next_in_" << to << " -> " << sensor_answer(to, "SWITCHED") << ").\n";
  o << "||MapEnvironment = (DRONE || ITERATOR || SWITCH" << battery_part << ").\n\n";
  std::vector<std::string> sensors;
  for (const auto& r : covered) sensors.push_back("is_next_in_" + r);
  cover_transition(o, m, u, {}, sensors, from);
  o << "||UPDATE = " << u.name << ".\n";
  return o.str();
}

/// Lookout (docs/discretizer.md, "Lookout missions"): the drone flies straight from post to post
/// (go[c], arrived[c] with c the post's cell) and spins at each before leaving it. With an update
/// (a cover mission) the iterator and the sensor of the region covered are part of the drone from
/// the start; the update's reconfigure may bind the camera's gimbal.
std::string lookout_model(const Mission& m) {
  std::ostringstream o;
  const MissionGoals& g = m.mission;
  std::vector<std::uint32_t> posts;
  for (const auto& r : g.lookout) posts.push_back(m.post_of(r));
  const bool update = !m.updates.empty();
  const std::string to = update ? m.updates.front().goals.cover : std::string();
  auto go = [](std::uint32_t c) { return "go[" + std::to_string(c) + "]"; };
  auto arrived = [](std::uint32_t c) { return "arrived[" + std::to_string(c) + "]"; };
  std::string post_moves, post_arrivals;
  for (auto c : posts) {
    post_moves += (post_moves.empty() ? "" : ", ") + go(c);
    post_arrivals += (post_arrivals.empty() ? "" : ", ") + arrived(c);
  }
  o << "// Mission '" << m.name << "': look out from " << posts.size() << " post" << (posts.size() == 1 ? "" : "s")
    << " on a " << m.columns << " x " << m.rows << " grid of " << m.cell_size << " m cells at " << m.altitude << " m"
    << (g.spin ? ", a 360-degree spin at each" : "") << ".\n";
  o << "// Posts (the cell nearest to each region's centre):";
  for (std::size_t i = 0; i < posts.size(); ++i) o << " " << g.lookout[i] << " cell " << posts[i];
  o << ".\n";
  if (update)
    o << "// The update covers " << to << " with the iterator (its " << m.iterator_locations().size()
      << " cells, row by row in alternating directions).\n";
  o << "\n";
  if (update) o << "const Locations = " << m.iterator_locations().size() << "\n";
  o << "set Posts = {" << post_moves << "}\n";
  o << "set Controllable = {" << (m.takeoff ? "takeoff, " : "") << "Posts" << (g.spin ? ", spin" : "");
  if (update) o << ", go.next, has_next, remove_next, reset_iterator, is_next_in_" << to << ", return_to_launch, park";
  o << "}\n\n";
  std::vector<std::string> drone{std::string("DRONE = ") + (m.takeoff ? "GROUND" : "AT")};
  if (m.takeoff) {
    drone.emplace_back("GROUND = (takeoff -> TAKEOFF)");
    drone.emplace_back("TAKEOFF = (takeoff_done -> AT)");
  }
  std::string at = "AT = (";
  for (std::size_t i = 0; i < posts.size(); ++i) at += (i ? " | " : "") + go(posts[i]) + " -> MVP" + std::to_string(i);
  if (g.spin) at += " | spin -> SP";
  if (update) at += " | go.next -> MV | return_to_launch -> HOME";
  drone.push_back(at + ")");
  if (g.spin) drone.emplace_back("SP = (spin_done -> AT)");
  for (std::size_t i = 0; i < posts.size(); ++i)
    drone.push_back("MVP" + std::to_string(i) + " = (" + arrived(posts[i]) + " -> AT)");
  if (update) {
    drone.emplace_back("MV = (arrived.next -> AT)");
    drone.emplace_back(
        "// On the ground after the mission: parked (the vehicle waits there; on_ground never comes).\n"
        "HOME = (landed -> DOWN)");
    drone.emplace_back("DOWN = (park -> PARKED)");
    drone.emplace_back("PARKED = (on_ground -> DOWN)");
  }
  for (std::size_t i = 0; i < drone.size(); ++i) o << drone[i] << (i + 1 < drone.size() ? ",\n" : ".\n\n");
  if (update) {
    o << "// The locations left: has_next answers truthfully; remove_next takes the next location off, once\n"
         "// has_next said there is one.\n";
    o << "ITERATOR = IT[Locations],\n";
    o << "IT[k:0..Locations] = (has_next -> ANS[k] | reset_iterator -> IT[Locations]),\n";
    o << "ANS[k:0..Locations] = (when (k > 0) yes_next -> NXT[k] | when (k == 0) no_next -> IT[k]),\n";
    o << "NXT[k:0..Locations] = (when (k > 0) remove_next -> IT[k - 1] | has_next -> ANS[k] | reset_iterator -> "
         "IT[Locations]).\n\n";
    o << "SENSOR_" << to << " = (is_next_in_" << to << " -> " << sensor_answer(to, "SENSOR_" + to) << ").\n\n";
    o << "||Drone = (DRONE || ITERATOR || SENSOR_" << to << ").\n\n";
  } else {
    o << "||Drone = (DRONE).\n\n";
  }
  o << "// What the controller knows. A property's condition on an action uses fluents the action itself\n"
       "// leaves alone (an action's own fluent changes hold where it happens).\n";
  std::string leave = post_moves + (update ? ", go.next, return_to_launch" : "");
  for (std::size_t i = 0; i < posts.size(); ++i)
    o << "fluent AtPost_" << g.lookout[i] << " = <" << arrived(posts[i]) << ", {" << leave << "}>\n";
  const std::string arrivals_all = post_arrivals + (update ? ", arrived.next" : "");
  if (g.spin) {
    o << "fluent Spun = <spin_done, {" << arrivals_all << ", beginUpdate}>\n";
    o << "// Not yet at a post since the takeoff (no spin owed).\n";
    o << "fluent OffPost = <" << (m.takeoff ? "takeoff_done" : "beginUpdate") << ", {" << arrivals_all << "}>"
      << (m.takeoff ? "" : " initially 1") << "\n";
  }
  if (update) {
    o << "fluent HasNext = <yes_next, {remove_next, reset_iterator, beginUpdate}>\n";
    o << "fluent Exhausted = <no_next, reset_iterator>\n";
    o << "fluent Reached = <arrived.next, {go.next, has_next, reset_iterator, beginUpdate}>\n";
    o << "fluent Landed = <landed, {" << post_moves << ", go.next}>\n";
    o << "fluent NextIn_" << to << " = <yes_next_in_" << to << ", {has_next, reset_iterator, beginUpdate}>\n";
    o << "fluent NextOut_" << to << " = <no_next_in_" << to << ", {has_next, reset_iterator, beginUpdate}>\n";
  }
  o << "\n// The mission: look out from ";
  for (std::size_t i = 0; i < posts.size(); ++i) o << (i ? ", " : "") << g.lookout[i];
  o << " again and again" << (g.spin ? ", a spin at each post before leaving it" : "") << ".\n";
  std::vector<std::string> safety;
  if (g.spin) {
    o << "ltl_property OldSpec_SpinBeforeLeaving = []((Posts) -> (Spun || OffPost))\n";
    safety.push_back("OldSpec_SpinBeforeLeaving");
  }
  if (update) {
    o << "ltl_property OldSpec_OnlyPosts = [](!(go.next || return_to_launch || has_next || remove_next || "
         "reset_iterator || is_next_in_"
      << to << "))\n";
    safety.push_back("OldSpec_OnlyPosts");
  }
  std::string liveness;
  for (const auto& r : g.lookout) {
    o << "assert OldSpec_Look_" << r << " = " << (g.spin ? "(AtPost_" + r + " && Spun)" : "AtPost_" + r) << "\n";
    liveness += (liveness.empty() ? "" : ", ") + ("OldSpec_Look_" + r);
  }
  o << "controllerSpec OldSpec = {\n";
  if (!safety.empty()) {
    std::string t;
    for (const auto& x : safety) t += (t.empty() ? "" : ", ") + x;
    o << "    safety = {" << t << "}\n";
  }
  o << "    liveness = {" << liveness << "}\n";
  o << "    controllable = {Controllable}\n}\n";
  o << "controller ||" << g.controller << " = Drone~{OldSpec}.\n";
  o << "||" << g.controller << "System = (" << g.controller << " || Drone).\n";
  if (!update) return o.str();
  const MissionUpdate& u = m.updates.front();
  o << "\n// The update (" << u.name << "): cover " << to << ", then return to launch; no more lookout.\n";
  o << "ltl_property NewSpec_NoLookout = [](!(Posts" << (g.spin ? " || spin" : "") << "))\n";
  cover_spec(o, u.goals, "NewSpec", {"NewSpec_NoLookout"});
  o << "controller ||" << u.goals.controller << " = Drone~{NewSpec}.\n";
  o << "// The reconfigure happens once" << (u.camera_down ? " (it binds the camera's gimbal, pointed down)" : "")
    << "; the drone, the iterator and the sensor keep their state.\n";
  o << "RECONFIG = (reconfigure -> RECONFIGURED),\nRECONFIGURED = STOP + {reconfigure}.\n";
  o << "||MapEnvironment = (DRONE || ITERATOR || SENSOR_" << to << " || RECONFIG).\n\n";
  std::vector<std::string> moves;
  for (auto c : posts) moves.push_back(go(c));
  if (g.spin) moves.emplace_back("spin");
  cover_transition(o, m, u, moves, {"is_next_in_" + to}, "");
  o << "||UPDATE = " << u.name << ".\n";
  return o.str();
}

/// Survey (docs/discretizer.md, "Survey and search"): every cell of a region visited again and
/// again at the grid's height; its update, a search, flies every cell of a region low with the
/// camera down and the red detector, the image of each cell processed before leaving it, and lands
/// on finding the red object. The drone is the patrol's drone with a height (1 high, 0 low).
std::string survey_model(const Mission& m) {
  std::ostringstream o;
  const bool update = !m.updates.empty();
  const auto& survey = m.regions.at(m.mission.survey);
  o << "// Mission '" << m.name << "': survey " << m.mission.survey << " (" << survey.size() << " cells) on a "
    << m.columns << " x " << m.rows << " grid of " << m.cell_size << " m cells at " << m.altitude << " m, "
    << m.free_cells() << " cells in the workspace.\n";
  if (update)
    o << "// The update searches " << m.updates.front().goals.search << " at " << m.updates.front().search_altitude
      << " m with the camera down and the red detector.\n";
  o << "// Cell c is row c / " << m.columns << ", column c % " << m.columns
    << "; AT<c>_<h>: over cell c at height h (1 high, 0 low).\n\n";
  o << "const Cells = " << m.cells() << "\nrange Cell = 0..Cells-1\n";
  o << "set Moves = {go[Cell]}\n";
  o << "set Controllable = {go[Cell]" << (m.takeoff ? ", takeoff" : "")
    << (update ? ", height[0..1], process_image, land" : "") << "}\n\n";
  const std::vector<int> heights = update ? std::vector<int>{1, 0} : std::vector<int>{1};
  auto at = [](std::uint32_t c, int h) { return "AT" + std::to_string(c) + "_" + std::to_string(h); };
  std::vector<std::string> drone{"DRONE = " + (m.takeoff ? std::string("GROUND") : at(m.start, 1))};
  if (m.takeoff) {
    drone.emplace_back("GROUND = (takeoff -> TAKEOFF)");
    drone.push_back("TAKEOFF = (takeoff_done -> " + at(m.start, 1) + ")");
  }
  for (std::uint32_t c = 0; c < m.cells(); ++c) {
    if (!m.free[c]) continue;
    for (int h : heights) {
      std::string choices;
      for (auto n : neighbours(m, c))
        choices += (choices.empty() ? "" : " | ") +
                   ("go[" + std::to_string(n) + "] -> MV" + std::to_string(n) + "_" + std::to_string(h));
      if (update)
        choices += (choices.empty() ? "" : " | ") + ("height[" + std::to_string(1 - h) + "] -> HC" + std::to_string(c) +
                                                     "_" + std::to_string(1 - h) + " | land -> LANDING");
      if (choices.empty()) choices = "hover -> " + at(c, h);
      drone.push_back(at(c, h) + " = (" + choices + ")");
      drone.push_back("MV" + std::to_string(c) + "_" + std::to_string(h) + " = (arrived[" + std::to_string(c) +
                      "] -> " + at(c, h) + ")");
      if (update)
        drone.push_back("HC" + std::to_string(c) + "_" + std::to_string(h) + " = (height_reached[" + std::to_string(h) +
                        "] -> " + at(c, h) + ")");
    }
  }
  if (update) {
    drone.emplace_back("LANDING = (landed -> DOWN)");
    drone.emplace_back("DOWN = (on_ground -> DOWN)");
  }
  for (std::size_t i = 0; i < drone.size(); ++i) o << drone[i] << (i + 1 < drone.size() ? ",\n" : ".\n\n");
  if (update) {
    o << "// The red detector: asked, it answers found or not found.\n";
    o << "CAMERA = (process_image -> (red_found -> CAMERA | red_not_found -> CAMERA)).\n";
    o << "||Drone = (DRONE || CAMERA).\n\n";
  } else {
    o << "||Drone = (DRONE).\n\n";
  }
  for (auto c : survey)
    o << "fluent At_" << c << " = <arrived[" << c << "], Moves>" << (!m.takeoff && c == m.start ? " initially 1" : "")
      << "\n";
  const auto* search = update ? &m.regions.at(m.updates.front().goals.search) : nullptr;
  if (update) {
    for (auto c : *search)
      if (!std::binary_search(survey.begin(), survey.end(), c))
        o << "fluent At_" << c << " = <arrived[" << c << "], Moves>"
          << (!m.takeoff && c == m.start ? " initially 1" : "") << "\n";
    o << "fluent High = <height_reached[1], height_reached[0]> initially 1\n";
    o << "fluent Landed = <landed, beginUpdate>\n";
    o << "// Terminated on arrival, not by the move itself (an action's own fluent changes hold where it happens).\n";
    o << "fluent Processed = <{red_found, red_not_found}, {arrived[Cell], beginUpdate}>\n";
    o << "fluent Found = <red_found, beginUpdate>\n";
  }
  o << "\n// The mission: every cell of " << m.mission.survey << " again and again, at the high height.\n";
  std::string liveness;
  for (auto c : survey) {
    o << "assert OldSpec_Visit_" << c << " = At_" << c << "\n";
    liveness += (liveness.empty() ? "" : ", ") + ("OldSpec_Visit_" + std::to_string(c));
  }
  if (update) {
    o << "ltl_property OldSpec_StayHigh = [](!height[0])\n";
    o << "ltl_property OldSpec_NoSearch = [](!(process_image || land))\n";
  }
  o << "controllerSpec OldSpec = {\n";
  if (update) o << "    safety = {OldSpec_StayHigh, OldSpec_NoSearch}\n";
  o << "    liveness = {" << liveness << "}\n";
  o << "    controllable = {Controllable}\n}\n";
  o << "controller ||" << m.mission.controller << " = Drone~{OldSpec}.\n";
  o << "||" << m.mission.controller << "System = (" << m.mission.controller << " || Drone).\n";
  if (!update) return o.str();
  const MissionUpdate& u = m.updates.front();
  o << "\n// The update (" << u.name << "): every cell of " << u.goals.search
    << " looked at from the low height, its image processed before leaving it; land on finding the red\n"
       "// object, and only then (no move once found: landing is the only way left to the liveness).\n";
  o << "ltl_property NewSpec_MoveLow = []((Moves) -> !High)\n";
  o << "ltl_property NewSpec_ProcessBeforeLeaving = []((Moves) -> Processed)\n";
  o << "ltl_property NewSpec_ProcessLow = [](process_image -> !High)\n";
  o << "ltl_property NewSpec_LandOnlyOnFound = [](land -> Found)\n";
  o << "ltl_property NewSpec_StopOnFound = []((Moves) -> !Found)\n";
  o << "ltl_property NewSpec_StayLow = [](!height[1])\n";
  std::string look;
  for (auto c : *search) {
    o << "assert NewSpec_Look_" << c << " = (Landed || (At_" << c << " && Processed))\n";
    look += (look.empty() ? "" : ", ") + ("NewSpec_Look_" + std::to_string(c));
  }
  o << "controllerSpec NewSpec = {\n";
  o << "    safety = {NewSpec_MoveLow, NewSpec_ProcessBeforeLeaving, NewSpec_ProcessLow, NewSpec_LandOnlyOnFound, "
       "NewSpec_StopOnFound, NewSpec_StayLow}\n";
  o << "    liveness = {" << look << "}\n";
  o << "    controllable = {Controllable}\n}\n";
  o << "controller ||" << u.goals.controller << " = Drone~{NewSpec}.\n";
  o << "// The reconfigure happens once: the low-height motion, the camera pointed down and the detector bound.\n";
  o << "RECONFIG = (reconfigure -> RECONFIGURED),\nRECONFIGURED = STOP + {reconfigure}.\n";
  o << "||MapEnvironment = (DRONE || CAMERA || RECONFIG).\n\n";
  o << "fluent StopOldSpec = <stopOldSpec, beginUpdate>\n";
  o << "fluent StartNewSpec = <startNewSpec, beginUpdate>\n";
  o << "fluent Reconfigure = <reconfigure, beginUpdate>\n";
  o << "// Only height changes between stopOldSpec and startNewSpec; no move before the reconfigure.\n";
  o << "ltl_property Transition_OnlyHeight = []((StopOldSpec && !StartNewSpec) -> !(Moves || process_image || land))\n";
  o << "ltl_property Transition_MoveAfterReconfigure = []((StopOldSpec && !Reconfigure) -> !(Moves))\n";
  o << "updatingController " << u.name << " = {\n";
  o << "    oldController = " << m.mission.controller << "System,\n";
  o << "    mapping = MapEnvironment,\n";
  o << "    oldGoal = OldSpec,\n    newGoal = NewSpec,\n";
  o << "    transition = {Transition_OnlyHeight, Transition_MoveAfterReconfigure},\n";
  o << "    nonblocking\n}\n";
  o << "||UPDATE = " << u.name << ".\n";
  return o.str();
}

/// Delivery (docs/discretizer.md, "Deliveries"): the drone flies straight between the posts of
/// the regions its deliveries name (go[c], arrived[c]); each payload type k is grabbed
/// (grab[k]) at the post of its source and released (release[k]) at the post of its destination,
/// again and again, with the gripper.
std::string delivery_model(const Mission& m) {
  std::ostringstream o;
  const auto payloads = m.payloads();
  // The locations: the posts of every region a delivery names, in order of first appearance.
  std::vector<std::string> places;
  auto place = [&](const std::string& r) {
    if (std::find(places.begin(), places.end(), r) == places.end()) places.push_back(r);
  };
  auto places_of = [&](const MissionGoals& g) {
    for (const auto& d : g.deliver) {
      place(d.from);
      place(d.to);
    }
  };
  places_of(m.mission);
  for (const auto& u : m.updates) places_of(u.goals);
  std::vector<std::uint32_t> cells;
  for (const auto& r : places) {
    const auto c = m.post_of(r);
    if (std::find(cells.begin(), cells.end(), c) == cells.end()) cells.push_back(c);
  }
  auto k_of = [&](const std::string& p) {
    return std::to_string(std::find(payloads.begin(), payloads.end(), p) - payloads.begin() + 1);
  };
  const bool update = !m.updates.empty();
  o << "// Mission '" << m.name << "': deliveries between " << cells.size() << " posts on a " << m.columns << " x "
    << m.rows << " grid of " << m.cell_size << " m cells at " << m.altitude << " m.\n// Posts:";
  for (const auto& r : places) o << " " << r << " cell " << m.post_of(r);
  o << ". Payload types:";
  for (std::size_t k = 0; k < payloads.size(); ++k) o << " " << payloads[k] << " = " << k + 1;
  o << ".\n\n";
  std::string moves, arrivals_all;
  for (auto c : cells) {
    moves += (moves.empty() ? "" : ", ") + ("go[" + std::to_string(c) + "]");
    arrivals_all += (arrivals_all.empty() ? "" : ", ") + ("arrived[" + std::to_string(c) + "]");
  }
  o << "set Moves = {" << moves << "}\n";
  o << "set Controllable = {" << (m.takeoff ? "takeoff, " : "") << "Moves, grab[1.." << payloads.size()
    << "], release[1.." << payloads.size() << "]}\n\n";
  const bool start_is_post = std::find(cells.begin(), cells.end(), m.start) != cells.end();
  const std::string first = start_is_post ? "AT_" + std::to_string(m.start) : std::string("AT_START");
  std::vector<std::string> drone{"DRONE = " + (m.takeoff ? std::string("GROUND") : first)};
  if (m.takeoff) {
    drone.emplace_back("GROUND = (takeoff -> TAKEOFF)");
    drone.push_back("TAKEOFF = (takeoff_done -> " + first + ")");
  }
  auto at_state = [&](const std::string& name, std::uint32_t here, bool at_post) {
    std::string choices;
    for (auto c : cells)
      if (!at_post || c != here)
        choices += (choices.empty() ? "" : " | ") + ("go[" + std::to_string(c) + "] -> MV_" + std::to_string(c));
    drone.push_back(name + " = (" + choices + ")");
  };
  if (!start_is_post) at_state("AT_START", m.start, false);
  for (auto c : cells) {
    at_state("AT_" + std::to_string(c), c, true);
    drone.push_back("MV_" + std::to_string(c) + " = (arrived[" + std::to_string(c) + "] -> AT_" + std::to_string(c) +
                    ")");
  }
  for (std::size_t i = 0; i < drone.size(); ++i) o << drone[i] << (i + 1 < drone.size() ? ",\n" : ".\n");
  o << "PACKAGE(I=1) = (grab[I] -> HOLDING), HOLDING = (release[I] -> PACKAGE).\n";
  o << "||Drone = (DRONE || forall [i:1.." << payloads.size() << "] PACKAGE(i)).\n\n";
  // Over the start cell after the takeoff (or from the start, without one).
  for (auto c : cells) {
    const bool start = c == m.start;
    o << "fluent At_" << c << " = <"
      << (start && m.takeoff ? "{arrived[" + std::to_string(c) + "], takeoff_done}"
                             : "arrived[" + std::to_string(c) + "]")
      << ", Moves>" << (start && !m.takeoff ? " initially 1" : "") << "\n";
  }
  for (std::size_t k = 1; k <= payloads.size(); ++k)
    o << "fluent With_" << k << " = <grab[" << k << "], release[" << k << "]>\n";
  o << "fluent Moving = <Moves, {" << arrivals_all << "}>\n";
  for (std::size_t k = 1; k <= payloads.size(); ++k) o << "assert Delivered_" << k << " = release[" << k << "]\n";
  auto spec = [&](const MissionGoals& g, const std::string& name) {
    std::string safety, liveness;
    auto add = [&](const std::string& property, const std::string& formula) {
      o << "ltl_property " << name << "_" << property << " = " << formula << "\n";
      safety += (safety.empty() ? "" : ", ") + (name + "_" + property);
    };
    std::set<std::string> used;
    for (const auto& d : g.deliver) {
      const auto k = k_of(d.payload);
      const auto from = std::to_string(m.post_of(d.from)), to = std::to_string(m.post_of(d.to));
      add("From" + k, "[](grab[" + k + "] -> At_" + from + ")");
      add("To" + k, "[](release[" + k + "] -> At_" + to + ")");
      add("Drop" + k, "[]((With_" + k + " && At_" + to + ") -> (!Moving W release[" + k + "]))");
      liveness += (liveness.empty() ? "" : ", ") + ("Delivered_" + k);
      used.insert(d.payload);
    }
    for (const auto& p : payloads)
      if (!used.count(p)) add("No" + k_of(p), "[](!grab[" + k_of(p) + "])");
    if (g.no_empty_trips) {
      std::string with;
      for (std::size_t k = 1; k <= payloads.size(); ++k)
        with += (with.empty() ? "" : " || ") + ("With_" + std::to_string(k));
      // The first leg, from a launch point that is no post, is not a trip between posts.
      add("NoEmptyTrip",
          start_is_post ? "[](Moving -> (" + with + "))" : "[]((Moving && !Launching) -> (" + with + "))");
    }
    o << "controllerSpec " << name << " = {\n    safety = {" << safety << "}\n    liveness = {" << liveness
      << "}\n    controllable = {Controllable}\n}\n";
  };
  if (!start_is_post &&
      (m.mission.no_empty_trips ||
       std::any_of(m.updates.begin(), m.updates.end(), [](const MissionUpdate& u) { return u.goals.no_empty_trips; })))
    o << "fluent Launching = <" << (m.takeoff ? "takeoff" : "beginUpdate") << ", {" << arrivals_all << "}>"
      << (m.takeoff ? "" : " initially 1") << "\n";
  o << "\n// The mission.\n";
  spec(m.mission, "OldSpec");
  o << "controller ||" << m.mission.controller << " = Drone~{OldSpec}.\n";
  o << "||" << m.mission.controller << "System = (" << m.mission.controller << " || Drone).\n";
  if (!update) return o.str();
  const MissionUpdate& u = m.updates.front();
  o << "\n// The update (" << u.name
    << "): the new deliveries; the reconfigure happens once, the drone and the\n"
       "// packages keep their state.\n";
  spec(u.goals, "NewSpec");
  o << "controller ||" << u.goals.controller << " = Drone~{NewSpec}.\n";
  o << "RECONFIG = (reconfigure -> RECONFIGURED),\nRECONFIGURED = STOP + {reconfigure}.\n";
  o << "||MapEnvironment = (DRONE || forall [i:1.." << payloads.size() << "] PACKAGE(i) || RECONFIG).\n\n";
  o << "fluent StopOldSpec = <stopOldSpec, beginUpdate>\n";
  o << "fluent StartNewSpec = <startNewSpec, beginUpdate>\n";
  std::string theta;
  if (u.always_under_a_mission) {
    o << "ltl_property Transition_Empty = [](!StopOldSpec || StartNewSpec)\n";
    theta = "Transition_Empty";
  }
  o << "updatingController " << u.name << " = {\n";
  o << "    oldController = " << m.mission.controller << "System,\n";
  o << "    mapping = MapEnvironment,\n";
  o << "    oldGoal = OldSpec,\n    newGoal = NewSpec,\n";
  if (!theta.empty()) o << "    transition = {" << theta << "},\n";
  o << "    nonblocking\n}\n";
  o << "||UPDATE = " << u.name << ".\n";
  return o.str();
}
}  // namespace

std::string mission_model(const Mission& m) {
  if (m.covers()) return cover_model(m);
  if (m.looks_out()) return lookout_model(m);
  if (m.surveys()) return survey_model(m);
  if (m.delivers()) return delivery_model(m);
  std::ostringstream o;
  o << "// Mission '" << m.name << "': a " << m.columns << " x " << m.rows << " grid of " << m.cell_size
    << " m cells at " << m.altitude << " m, " << m.free_cells() << " cells in the workspace.\n";
  o << "// Cell c is row c / " << m.columns << ", column c % " << m.columns
    << "; go[c] (controllable) flies to a neighbouring cell, arrived[c] reports it.\n\n";
  o << "const Cells = " << m.cells() << "\nrange Cell = 0..Cells-1\n";
  o << "set Controllable = {go[Cell]" << (m.takeoff ? ", takeoff" : "") << "}\n\n";
  o << "DRONE = " << (m.takeoff ? "GROUND" : "AT" + std::to_string(m.start)) << ",\n";
  drone_process(o, m, "", "");
  o << ".\n||Drone = (DRONE).\n\n";
  o << "// A region holds while the drone is over one of its cells (from arrival to the next go).\n";
  for (const auto& [name, cells] : m.regions) {
    o << "fluent In_" << name << " = <{" << arrivals(cells) << "}, {go[Cell]}>"
      << ((!m.takeoff && std::binary_search(cells.begin(), cells.end(), m.start)) ? " initially 1" : "") << "\n";
  }
  o << "\n// The mission.\n";
  spec(o, m.mission, "OldSpec");
  o << "controller ||" << m.mission.controller << " = Drone~{OldSpec}.\n";
  o << "||" << m.mission.controller << "System = (" << m.mission.controller << " || Drone).\n";
  if (!m.updates.empty()) {
    o << "\n// The mapping environment of every update: the drone interrupted by reconfigure into the same drone.\n";
    o << "MAP = " << (m.takeoff ? "GROUND" : "AT" + std::to_string(m.start)) << ",\n";
    drone_process(o, m, "", "N_");
    o << ",\n";
    drone_process(o, m, "N_", "");
    o << ".\n||MapEnvironment = (MAP).\n\n";
    o << "fluent StopOldSpec = <stopOldSpec, beginUpdate>\n";
    o << "fluent StartNewSpec = <startNewSpec, beginUpdate>\n";
    o << "fluent Reconfigure = <reconfigure, beginUpdate>\n";
  }
  for (std::size_t i = 0; i < m.updates.size(); ++i) {
    const auto& u = m.updates[i];
    const std::string suffix = i == 0 ? "" : std::to_string(i + 1);
    const std::string spec_name = "NewSpec" + suffix;
    o << "\n// Update " << i + 1 << " (" << u.name << "): the new mission"
      << (i == 0 ? std::string(", replacing the mission") : ", replacing the mission of " + m.updates[i - 1].name)
      << ".\n";
    spec(o, u.goals, spec_name);
    o << "controller ||" << u.goals.controller << " = Drone~{" << spec_name << "}.\n";
    std::string theta;
    const std::string t_name = "Transition" + suffix;
    for (const auto& r : u.transition_no_fly) {
      o << "ltl_property " << t_name << "_NoFly_" << r << " = []((StopOldSpec && !StartNewSpec) -> !In_" << r << ")\n";
      theta += (theta.empty() ? "" : ", ") + (t_name + "_NoFly_" + r);
    }
    if (u.always_under_a_mission) {
      o << "ltl_property " << t_name << "_Empty = [](!StopOldSpec || StartNewSpec)\n";
      theta += (theta.empty() ? "" : ", ") + t_name + "_Empty";
    }
    o << "updatingController " << u.name << " = {\n";
    o << "    oldController = " << (i == 0 ? m.mission.controller + "System" : m.updates[i - 1].name) << ",\n";
    o << "    mapping = MapEnvironment,\n";
    o << "    oldGoal = "
      << (i == 0 ? std::string("OldSpec") : "NewSpec" + (i == 1 ? std::string() : std::to_string(i)))
      << ",\n    newGoal = " << spec_name << ",\n";
    if (!theta.empty()) o << "    transition = {" << theta << "},\n";
    o << "    nonblocking\n}\n";
    o << "||UPDATE" << suffix << " = " << u.name << ".\n";
  }
  return o.str();
}

namespace {

/// The grid_motion parameters of the mission's grid.
json grid_parameters(const Mission& m) {
  return {{"origin", {m.origin_x, m.origin_y}},
          {"cell_size", m.cell_size},
          {"columns", m.columns},
          {"rows", m.rows},
          {"altitude", m.altitude},
          {"speed", m.speed},
          {"start_cell", m.start}};
}

json sensor_module(const Mission& m, const std::string& r) {
  return {{"id", "sensor_" + r},
          {"kind", "region_sensor"},
          {"parameters", {{"region", r}, {"cells", m.regions.at(r)}}},
          {"actions", {"is_next_in_" + r, "yes_next_in_" + r, "no_next_in_" + r}}};
}

/// The modules of an iterator-based mission: a cover, or a lookout (with its update, a cover).
std::string cover_modules(const Mission& m) {
  const bool lookout = m.looks_out(), update = !m.updates.empty();
  json modules = json::array();
  json motion_actions = lookout ? json{"go[*]", "arrived[*]", "go.*", "arrived.*"} : json{"go.*", "arrived.*"};
  modules.push_back(
      {{"id", "motion"}, {"kind", "grid_motion"}, {"parameters", grid_parameters(m)}, {"actions", motion_actions}});
  modules.push_back({{"id", "flight"},
                     {"kind", "flight"},
                     {"parameters", {{"takeoff_altitude", m.altitude}, {"heights", json::array()}}},
                     {"actions", {"takeoff", "takeoff_done"}}});
  if (lookout && m.mission.spin)
    modules.push_back(
        {{"id", "spin"}, {"kind", "spin"}, {"parameters", {{"rate_deg_s", 45.0}}}, {"actions", {"spin", "spin_done"}}});
  json bind = json::array(), unbind = json::array();
  if (lookout && !update) {
    json out = {{"modules", modules}, {"update_modules", {{"bind", bind}, {"unbind", unbind}}}};
    return out.dump(2) + "\n";
  }
  modules.push_back({{"id", "iterator"},
                     {"kind", "iterator"},
                     {"parameters", {{"locations", m.iterator_locations()}}},
                     {"actions", {"has_next", "yes_next", "no_next", "remove_next", "reset_iterator"}}});
  const std::string first_sensor = lookout ? m.updates.front().goals.cover : m.mission.cover;
  modules.push_back(sensor_module(m, first_sensor));
  modules.push_back({{"id", "safety"},
                     {"kind", "safety"},
                     {"parameters", json::object()},
                     {"actions", {"return_to_launch", "landed", "on_ground"}}});
  if (m.return_below_pct > 0)
    modules.push_back({{"id", "battery"},
                       {"kind", "battery_monitor"},
                       {"parameters", {{"threshold_pct", m.return_below_pct}}},
                       {"actions", {"battery_low"}}});
  if (update && m.updates.front().goals.cover != first_sensor) {
    const std::string& to = m.updates.front().goals.cover;
    modules.push_back(sensor_module(m, to));
    bind.push_back("sensor_" + to);
    unbind.push_back("sensor_" + first_sensor);
  }
  if (update && m.updates.front().camera_down) {
    // Bound at the reconfigure: the camera points straight down as the module initialises.
    modules.push_back(
        {{"id", "camera"}, {"kind", "gimbal"}, {"parameters", {{"on_bind_deg", -90.0}}}, {"actions", json::array()}});
    bind.push_back("camera");
  }
  // park (on the ground after the mission) is bookkeeping: no module performs it.
  json out = {{"modules", modules}, {"logical", {"park"}}, {"update_modules", {{"bind", bind}, {"unbind", unbind}}}};
  return out.dump(2) + "\n";
}

/// The modules of a survey and its search: the motion at each height (the low one bound at the
/// reconfigure, the high one unbound), the heights, the camera's gimbal and the red detector.
std::string survey_modules(const Mission& m) {
  json modules = json::array();
  modules.push_back({{"id", "motion"},
                     {"kind", "grid_motion"},
                     {"parameters", grid_parameters(m)},
                     {"actions", {"go[*]", "arrived[*]"}}});
  json bind = json::array(), unbind = json::array();
  if (m.updates.empty()) {
    modules.push_back({{"id", "flight"},
                       {"kind", "flight"},
                       {"parameters", {{"takeoff_altitude", m.altitude}, {"heights", json::array()}}},
                       {"actions", {"takeoff", "takeoff_done"}}});
  } else {
    const auto& u = m.updates.front();
    json low = grid_parameters(m);
    low["altitude"] = u.search_altitude;
    low["speed"] = u.search_speed;
    modules.push_back(
        {{"id", "motion_low"}, {"kind", "grid_motion"}, {"parameters", low}, {"actions", {"go[*]", "arrived[*]"}}});
    modules.push_back({{"id", "flight"},
                       {"kind", "flight"},
                       {"parameters", {{"takeoff_altitude", m.altitude}, {"heights", {u.search_altitude, m.altitude}}}},
                       {"actions", {"takeoff", "takeoff_done", "height[*]", "height_reached[*]", "land", "landed"}}});
    modules.push_back(
        {{"id", "camera"}, {"kind", "gimbal"}, {"parameters", {{"on_bind_deg", -90.0}}}, {"actions", json::array()}});
    modules.push_back({{"id", "red"},
                       {"kind", "red_detector"},
                       {"parameters", {{"pitch_deg", -90.0}}},
                       {"actions", {"process_image", "red_found", "red_not_found"}}});
    bind = {"motion_low", "camera", "red"};
    unbind = {"motion"};
  }
  json out = {{"modules", modules}, {"update_modules", {{"bind", bind}, {"unbind", unbind}}}};
  return out.dump(2) + "\n";
}

/// The modules of a delivery: the motion, the takeoff, the gripper (payload type k is grab[k],
/// release[k]; it descends to pick and drop).
std::string delivery_modules(const Mission& m) {
  json types = json::object();
  const auto payloads = m.payloads();
  for (std::size_t k = 0; k < payloads.size(); ++k) types[std::to_string(k + 1)] = payloads[k];
  json grid = grid_parameters(m);
  grid.erase("speed");
  grid.erase("start_cell");
  json modules = json::array();
  modules.push_back({{"id", "motion"},
                     {"kind", "grid_motion"},
                     {"parameters", grid_parameters(m)},
                     {"actions", {"go[*]", "arrived[*]"}}});
  modules.push_back({{"id", "flight"},
                     {"kind", "flight"},
                     {"parameters", {{"takeoff_altitude", m.altitude}, {"heights", json::array()}}},
                     {"actions", {"takeoff", "takeoff_done"}}});
  modules.push_back({{"id", "gripper"},
                     {"kind", "gripper"},
                     {"parameters", {{"types", types}, {"pick_height", 1.0}, {"grid", grid}}},
                     {"actions", {"grab[*]", "release[*]"}}});
  json out = {{"modules", modules}, {"update_modules", {{"bind", json::array()}, {"unbind", json::array()}}}};
  return out.dump(2) + "\n";
}

}  // namespace

std::string mission_modules(const Mission& m) {
  if (m.covers() || m.looks_out()) return cover_modules(m);
  if (m.surveys()) return survey_modules(m);
  if (m.delivers()) return delivery_modules(m);
  json motion = {{"id", "motion"},
                 {"kind", "grid_motion"},
                 {"parameters", grid_parameters(m)},
                 {"actions", {"go[*]", "arrived[*]"}}};
  json flight = {{"id", "flight"},
                 {"kind", "flight"},
                 {"parameters", {{"takeoff_altitude", m.altitude}, {"heights", json::array()}}},
                 {"actions", {"takeoff", "takeoff_done", "land", "landed"}}};
  json out = {{"modules", {motion, flight}}, {"update_modules", {{"bind", json::array()}, {"unbind", json::array()}}}};
  return out.dump(2) + "\n";
}

}  // namespace ama::discretizer
