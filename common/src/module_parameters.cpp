// The parameters of the built-in module kinds (onboard/modules reads them when a module is bound),
// checked on the ground when the modules file is read, so that a bad value is refused with its JSON
// path before anything is sent. Kinds the ground does not know are not checked (a vehicle may carry
// more kinds), except that a kind one typo away from a built-in one is refused with the suggestion.
#include "ama/common/module_parameters.hpp"

#include <algorithm>
#include <cstdint>

#include "ama/common/json_input.hpp"
#include "ama/vehicle/vehicle_link.hpp"

namespace ama {

namespace {

using json_input::JsonAt;

constexpr double kMaxCoordinate = 1e6;   // [m]
constexpr double kMaxAltitude = 10'000;  // [m]

/// A cell number: a non-negative integer that fits the onboard's 32-bit cells.
std::uint32_t cell(const JsonAt& v) { return static_cast<std::uint32_t>(v.integer(0, kMaxGridCells - 1)); }

void cells(const JsonAt& p, const char* key) {
  if (auto l = p.find(key))
    for (const auto& c : l->elements()) cell(c);
}

void xy(const JsonAt& v) {
  v.array_size(2);
  v[0].number(-kMaxCoordinate, kMaxCoordinate);
  v[1].number(-kMaxCoordinate, kMaxCoordinate);
}

/// A grid (grid_motion's parameters, gripper's "grid"): `cell_size` and `altitude` (0, ...], and
/// either `columns` x `rows` (at most kMaxGridCells cells) with an optional `origin`, or `cells`
/// mapping cell numbers to centres.
void grid(const JsonAt& g, std::vector<std::string> extra) {
  for (const char* k : {"origin", "cell_size", "columns", "rows", "altitude", "cells"}) extra.emplace_back(k);
  g.keys(extra);
  if (auto o = g.find("origin")) xy(*o);
  const double size = g.at("cell_size").number(0, 1e5);
  if (!(size > 0)) g.at("cell_size").fail("cell_size must be positive");
  const double altitude = g.at("altitude").number(0, kMaxAltitude);
  if (!(altitude > 0)) g.at("altitude").fail("altitude must be positive");
  if (auto c = g.find("cells")) {
    if (g.has("columns") || g.has("rows")) g.fail("a grid has either cells or columns and rows, not both");
    const auto members = c->members();
    if (members.empty()) c->fail("cells maps cell numbers to centres [x, y]; it is empty");
    for (const auto& [key, centre] : members) {
      const bool digits = !key.empty() && key.size() <= 10 &&
                          std::all_of(key.begin(), key.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
      if (!digits || std::stoull(key) >= kMaxGridCells) centre.fail("'" + key + "' is not a cell number");
      xy(centre);
    }
    return;
  }
  const auto columns = g.at("columns").integer(1, kMaxGridCells);
  const auto rows = g.at("rows").integer(1, kMaxGridCells);
  if (columns * rows > static_cast<std::int64_t>(kMaxGridCells))
    g.fail("a grid has at most " + std::to_string(kMaxGridCells) +
           " cells (columns x rows = " + std::to_string(columns * rows) + ")");
}

void angles(const JsonAt& p, const char* key) {
  if (auto a = p.find(key))
    for (const auto& v : a->elements()) v.number(-90, 30);
}

void positive(const JsonAt& p, const char* key, double hi) {
  if (auto v = p.find(key))
    if (!(v->number(0, hi) > 0)) v->fail(std::string(key) + " must be positive");
}

void names(const JsonAt& p) {
  if (auto n = p.find("names"))
    for (const auto& [from, to] : n->members())
      if (to.string().empty()) to.fail("a name maps to a non-empty action name");
}

using Check = void (*)(const JsonAt&);

const std::vector<std::pair<std::string, Check>>& kinds() {
  static const std::vector<std::pair<std::string, Check>> k{
      {"grid_motion",
       [](const JsonAt& p) {
         grid(p, {"speed", "names", "start_cell"});
         p.number_or("speed", 0, 0, 100);  // 0: the flight controller's waypoint speed
         // The cell the controller's initial state is in: the vehicle refuses a launch point elsewhere.
         if (auto s = p.find("start_cell")) s->integer(0, static_cast<std::int64_t>(kMaxGridCells) - 1);
       }},
      {"flight",
       [](const JsonAt& p) {
         p.keys({"takeoff_altitude", "heights", "names"});
         positive(p, "takeoff_altitude", kMaxAltitude);
         if (auto h = p.find("heights"))
           for (const auto& v : h->elements())
             if (!(v.number(0, kMaxAltitude) > 0)) v.fail("a height must be positive");
       }},
      {"spin",
       [](const JsonAt& p) {
         p.keys({"rate_deg_s", "turns", "names"});
         if (auto r = p.find("rate_deg_s"))
           if (r->number(-3600, 3600) == 0) r->fail("rate_deg_s must not be zero");
         positive(p, "turns", 1000);
       }},
      {"gimbal",
       [](const JsonAt& p) {
         p.keys({"angles_deg", "on_bind_deg", "names"});
         angles(p, "angles_deg");
         p.number_or("on_bind_deg", 0, -90, 30);
       }},
      {"gripper",
       [](const JsonAt& p) {
         p.keys({"types", "pick_height", "grid", "tolerance", "timeout_s", "names"});
         if (auto t = p.find("types"))
           for (const auto& [index, type] : t->members()) {
             if (index.empty() ||
                 !std::all_of(index.begin(), index.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
               type.fail("'" + index + "' is not an index");
             if (type.string().size() > vehicle::kMaxPayloadTypeLength)
               type.fail("a payload type has at most " + std::to_string(vehicle::kMaxPayloadTypeLength) +
                         " characters");
           }
         positive(p, "pick_height", kMaxAltitude);
         if (auto g = p.find("grid")) grid(*g, {});
         positive(p, "tolerance", 1000);
         positive(p, "timeout_s", 1e6);
       }},
      {"iterator",
       [](const JsonAt& p) {
         p.keys({"locations", "names"});
         cells(p, "locations");
       }},
      {"region_sensor",
       [](const JsonAt& p) {
         p.keys({"region", "cells", "names"});
         if (p.at("region").string().empty()) p.at("region").fail("a region name is not empty");
         cells(p, "cells");
       }},
      {"battery_monitor",
       [](const JsonAt& p) {
         p.keys({"threshold_pct", "names"});
         p.number_or("threshold_pct", 30, 0, 100);
       }},
      {"safety",
       [](const JsonAt& p) {
         p.keys({"hold_time_s", "names"});
         p.number_or("hold_time_s", 3, 0, 1e6);
       }},
      {"red_detector",
       [](const JsonAt& p) {
         p.keys({"min_fraction", "saturation_min", "value_min", "hue_margin", "timeout_s", "pitch_deg", "names"});
         p.number_or("min_fraction", 0, 0, 1);
         p.integer_or("saturation_min", 0, 0, 255);
         p.integer_or("value_min", 0, 0, 255);
         p.integer_or("hue_margin", 0, 0, 90);
         positive(p, "timeout_s", 1e6);
         p.number_or("pitch_deg", 0, -90, 30);
       }},
  };
  return k;
}

}  // namespace

const std::vector<std::string>& builtin_module_kinds() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [kind, check] : kinds()) n.push_back(kind);
    return n;
  }();
  return names;
}

void check_module_parameters(const std::string& kind, const json_input::JsonAt& kind_at,
                             const json_input::JsonAt& parameters) {
  for (const auto& [k, check] : kinds())
    if (k == kind) {
      names(parameters);
      check(parameters);
      return;
    }
  if (auto near = json_input::closest_key(kind, builtin_module_kinds()))
    kind_at.fail("unknown module kind '" + kind + "'; did you mean '" + *near + "'?");
}

}  // namespace ama
