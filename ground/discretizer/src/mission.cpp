#include "ama/discretizer/mission.hpp"

#include <algorithm>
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
    v.fail("a region is a list of cells or {\"rows\": [first, last], \"columns\": [first, last]}");
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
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
  if (auto c = j.find("cover")) {
    g.cover = c->string();
    if (!m.regions.count(g.cover)) c->fail("unknown region '" + g.cover + "'");
    if (!g.patrol.empty() || !g.no_fly.empty())
      c->fail("a mission covers a region or patrols regions, not both (a cover mission has no patrol nor no_fly)");
    return g;
  }
  if (g.patrol.empty())
    throw InputError("at least one region to patrol at " + j.path() + ".patrol (or a region to cover at " + j.path() +
                     ".cover)");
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

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])))) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

/// A name the model defines at the top level (a controller, the system composed with it, an
/// updating controller): a process name (upper-case first letter, letters, digits, _) that is not one
/// of the model's own names or FSP's reserved ones.
void check_model_name(const JsonAt& at, const std::string& name, const char* what) {
  if (!is_identifier(name) || !std::isupper(static_cast<unsigned char>(name[0])))
    at.fail(std::string(what) + " '" + name +
            "' must be a process name: an upper-case letter, then letters, digits, _");
  static const std::set<std::string> reserved{"STOP",           "END",           "ERROR",        "Drone",
                                              "DRONE",          "MAP",           "GROUND",       "TAKEOFF",
                                              "Cells",          "Cell",          "Controllable", "OldSpec",
                                              "MapEnvironment", "StopOldSpec",   "StartNewSpec", "Reconfigure",
                                              "ITERATOR",       "HOME",          "AT",           "MV",
                                              "DOWN",           "HasNext",       "Exhausted",    "Reached",
                                              "Landed",         "IteratorReset", "Updating",     "PARKED"};
  auto numbered = [&](const std::string& prefix) {
    return name.size() >= prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
           name.find_first_not_of("0123456789", prefix.size()) == std::string::npos;
  };
  auto prefixed = [&](const std::string& prefix) { return name.rfind(prefix, 0) == 0; };
  if (reserved.count(name) || numbered("NewSpec") || numbered("UPDATE") || (numbered("AT") && name.size() > 2) ||
      (numbered("MV") && name.size() > 2) || prefixed("N_") || prefixed("In_") || prefixed("OldSpec_") ||
      prefixed("NewSpec") || prefixed("Transition") || prefixed("SENSOR_") || prefixed("SWITCH") ||
      prefixed("NewDrone") || prefixed("NextIn_") || prefixed("NextOut_") || prefixed("Sensing_"))
    at.fail(std::string(what) + " '" + name + "' is a name the model of the mission uses itself; choose another");
}

}  // namespace

std::size_t Mission::free_cells() const { return static_cast<std::size_t>(std::count(free.begin(), free.end(), true)); }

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
    j.keys({"name", "grid", "blocked", "start", "takeoff", "regions", "mission", "update", "updates"});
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
    mission.keys({"controller", "patrol", "no_fly", "cover"});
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
              "reconfigure_when_sensors_idle", "reset_iterator", "hold_in_transition", "prompt"});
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
      if (auto t = u.find("transition_no_fly"))
        for (const auto& r : t->elements()) {
          const auto name = r.string();
          if (!m.regions.count(name)) r.fail("unknown region '" + name + "'");
          if (std::find(up.transition_no_fly.begin(), up.transition_no_fly.end(), name) != up.transition_no_fly.end())
            r.fail("region '" + name + "' is listed twice");
          up.transition_no_fly.push_back(name);
        }
      up.always_under_a_mission = u.boolean_or("always_under_a_mission", false);
      if (up.goals.cover.empty() != m.mission.cover.empty())
        u.fail(m.covers() ? "the update of a cover mission is a cover mission (give \"cover\")"
                          : "the update of a patrol mission is a patrol mission (give \"patrol\")");
      for (const char* key : {"reconfigure_when_sensors_idle", "reset_iterator", "hold_in_transition", "prompt"})
        if (!m.covers() && u.has(key)) u.at(key).fail("only a cover mission's update has this transition option");
      if (m.covers() && !up.transition_no_fly.empty())
        u.at("transition_no_fly")
            .fail("a cover mission flies straight to the iterator's locations: no transition_no_fly");
      up.reconfigure_when_sensors_idle = u.boolean_or("reconfigure_when_sensors_idle", true);
      up.reset_iterator = u.boolean_or("reset_iterator", false);
      up.hold_in_transition = u.boolean_or("hold_in_transition", false);
      up.prompt = u.boolean_or("prompt", true);
      m.updates.push_back(std::move(up));
    }
    if (m.covers() && m.updates.size() > 1)
      throw InputError("a cover mission has one update at $.update (its modules file binds one region sensor)");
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
void cover_spec(std::ostringstream& o, const MissionGoals& g, const std::string& spec_name) {
  const std::string& r = g.cover;
  o << "ltl_property " << spec_name << "_AskWhenNext = [](is_next_in_" << r << " -> HasNext)\n";
  o << "ltl_property " << spec_name << "_GoOnlyInto_" << r << " = [](go.next -> (HasNext && NextIn_" << r << "))\n";
  o << "ltl_property " << spec_name << "_RemoveWhenDone = [](remove_next -> (NextOut_" << r << " || (NextIn_" << r
    << " && Reached)))\n";
  o << "ltl_property " << spec_name << "_HomeWhenCovered = [](return_to_launch -> Exhausted)\n";
  o << "ltl_property " << spec_name << "_ParkedWhenDown = []((has_next || remove_next || reset_iterator || is_next_in_"
    << r << ") -> !Landed)\n";
  o << "assert " << spec_name << "_Covered = Landed\n";
  o << "controllerSpec " << spec_name << " = {\n";
  o << "    safety = {" << spec_name << "_AskWhenNext, " << spec_name << "_GoOnlyInto_" << r << ", " << spec_name
    << "_RemoveWhenDone, " << spec_name << "_HomeWhenCovered, " << spec_name << "_ParkedWhenDown}\n";
  o << "    liveness = {" << spec_name << "_Covered}\n";
  o << "    controllable = {Controllable}\n}\n";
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
  o << "\n||Drone = (DRONE || ITERATOR || SENSOR_" << m.mission.cover << ").\n\n";
  o << "// What the controller knows of the next location. A property's condition on an action uses fluents the\n"
       "// action itself leaves alone (an action's own fluent changes hold where it happens).\n";
  o << "fluent HasNext = <yes_next, {remove_next, reset_iterator, beginUpdate}>\n";
  o << "fluent Exhausted = <no_next, reset_iterator>\n";
  o << "fluent Reached = <arrived.next, {go.next, has_next, reset_iterator, beginUpdate}>\n";
  o << "fluent Landed = <landed, go.next>\n";
  for (const auto& r : covered) {
    o << "fluent NextIn_" << r << " = <yes_next_in_" << r << ", {has_next, reset_iterator, beginUpdate}>\n";
    o << "fluent NextOut_" << r << " = <no_next_in_" << r << ", {has_next, reset_iterator, beginUpdate}>\n";
    o << "fluent Sensing_" << r << " = <is_next_in_" << r << ", {yes_next_in_" << r << ", no_next_in_" << r << "}>\n";
  }
  o << "\n// The mission: cover " << m.mission.cover << ", then return to launch.\n";
  cover_spec(o, m.mission, "OldSpec");
  o << "controller ||" << m.mission.controller << " = Drone~{OldSpec}.\n";
  o << "||" << m.mission.controller << "System = (" << m.mission.controller << " || Drone).\n";
  if (m.updates.empty()) return o.str();
  const MissionUpdate& u = m.updates.front();
  const std::string& from = m.mission.cover;
  const std::string& to = u.goals.cover;
  o << "\n// The update (" << u.name << "): cover " << to << ", then return to launch. At reconfigure the sensor of "
    << from << "\n// gives way to the sensor of " << to
    << " in its initial state; the drone and the iterator keep their state.\n";
  cover_spec(o, u.goals, "NewSpec");
  o << "||NewDrone = (DRONE || ITERATOR || SENSOR_" << to << ").\n";
  o << "controller ||" << u.goals.controller << " = NewDrone~{NewSpec}.\n";
  o << "SWITCH = (is_next_in_" << from << " -> " << sensor_answer(from, "SWITCH") << " | reconfigure -> SWITCHED),\n";
  o << "SWITCHED = (is_next_in_" << to << " -> " << sensor_answer(to, "SWITCHED") << ").\n";
  o << "||MapEnvironment = (DRONE || ITERATOR || SWITCH).\n\n";
  o << "fluent StopOldSpec = <stopOldSpec, beginUpdate>\n";
  o << "fluent StartNewSpec = <startNewSpec, beginUpdate>\n";
  std::vector<std::string> theta;
  if (u.always_under_a_mission) {
    o << "ltl_property Transition_Empty = [](!StopOldSpec || StartNewSpec)\n";
    theta.push_back("Transition_Empty");
  }
  if (u.prompt) {
    o << "fluent Updating = <beginUpdate, startNewSpec>\n";
    o << "ltl_property Transition_Prompt = []((go.next || return_to_launch) -> !Updating)\n";
    theta.push_back("Transition_Prompt");
  }
  if (u.reconfigure_when_sensors_idle) {
    o << "ltl_property Transition_SensorIdle = [](reconfigure -> !Sensing_" << from << ")\n";
    theta.push_back("Transition_SensorIdle");
  }
  if (u.reset_iterator) {
    o << "fluent IteratorReset = <reset_iterator, {has_next, beginUpdate}>\n";
    // Landed: the old mission is over and nothing is asked on the ground any more.
    o << "ltl_property Transition_ResetFirst = [](startNewSpec -> (IteratorReset || Landed))\n";
    theta.push_back("Transition_ResetFirst");
  }
  if (u.hold_in_transition) {
    o << "ltl_property Transition_Hold = []((StopOldSpec && !StartNewSpec) -> !(go.next || has_next || remove_next"
      << sensing << "))\n";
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
  o << "||UPDATE = " << u.name << ".\n";
  return o.str();
}

}  // namespace

std::string mission_model(const Mission& m) {
  if (m.covers()) return cover_model(m);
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

std::string cover_modules(const Mission& m) {
  json modules = json::array();
  modules.push_back({{"id", "motion"},
                     {"kind", "grid_motion"},
                     {"parameters", grid_parameters(m)},
                     {"actions", {"go.*", "arrived.*"}}});
  modules.push_back({{"id", "flight"},
                     {"kind", "flight"},
                     {"parameters", {{"takeoff_altitude", m.altitude}, {"heights", json::array()}}},
                     {"actions", {"takeoff", "takeoff_done"}}});
  modules.push_back({{"id", "iterator"},
                     {"kind", "iterator"},
                     {"parameters", {{"locations", m.iterator_locations()}}},
                     {"actions", {"has_next", "yes_next", "no_next", "remove_next", "reset_iterator"}}});
  modules.push_back(sensor_module(m, m.mission.cover));
  modules.push_back({{"id", "safety"},
                     {"kind", "safety"},
                     {"parameters", json::object()},
                     {"actions", {"return_to_launch", "landed", "on_ground"}}});
  json bind = json::array(), unbind = json::array();
  if (!m.updates.empty() && m.updates.front().goals.cover != m.mission.cover) {
    const std::string& to = m.updates.front().goals.cover;
    modules.push_back(sensor_module(m, to));
    bind.push_back("sensor_" + to);
    unbind.push_back("sensor_" + m.mission.cover);
  }
  // park (on the ground after the mission) is bookkeeping: no module performs it.
  json out = {{"modules", modules}, {"logical", {"park"}}, {"update_modules", {{"bind", bind}, {"unbind", unbind}}}};
  return out.dump(2) + "\n";
}

}  // namespace

std::string mission_modules(const Mission& m) {
  if (m.covers()) return cover_modules(m);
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
