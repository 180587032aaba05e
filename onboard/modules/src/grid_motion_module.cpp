#include <cmath>

#include "ama/onboard/builtin_modules.hpp"
#include "module_util.hpp"

namespace ama::onboard {

std::uint32_t GridGeometry::cells() const {
  return explicit_centres.empty() ? columns * rows : explicit_centres.rbegin()->first + 1;
}

bool GridGeometry::has_cell(std::uint32_t cell) const {
  return explicit_centres.empty() ? cell < columns * rows : explicit_centres.count(cell) != 0;
}

std::array<double, 3> GridGeometry::centre(std::uint32_t cell) const {
  if (const auto it = explicit_centres.find(cell); it != explicit_centres.end())
    return {it->second[0], it->second[1], altitude};
  const std::uint32_t row = cell / columns;
  const std::uint32_t col = cell % columns;
  return {origin_x + (col + 0.5) * cell_size, origin_y + (row + 0.5) * cell_size, altitude};
}

std::optional<std::uint32_t> GridGeometry::cell_at(double x, double y) const {
  if (!explicit_centres.empty()) {
    std::optional<std::uint32_t> best;
    double best_d = cell_size;
    for (const auto& [cell, c] : explicit_centres) {
      const double d = std::hypot(x - c[0], y - c[1]);
      if (d < best_d) {
        best = cell;
        best_d = d;
      }
    }
    return best;
  }
  const double cx = std::floor((x - origin_x) / cell_size);
  const double cy = std::floor((y - origin_y) / cell_size);
  if (cx < 0 || cy < 0 || cx >= columns || cy >= rows) return std::nullopt;
  return static_cast<std::uint32_t>(cy) * columns + static_cast<std::uint32_t>(cx);
}

Result<GridGeometry> grid_geometry_from_json(const nlohmann::json& j) {
  try {
    GridGeometry g;
    if (j.contains("origin")) {
      const auto& o = j.at("origin");
      if (!o.is_array() || o.size() != 2) return Failure{"grid: 'origin' must be [x, y]"};
      g.origin_x = o[0].get<double>();
      g.origin_y = o[1].get<double>();
    }
    g.cell_size = j.at("cell_size").get<double>();
    g.altitude = j.at("altitude").get<double>();
    if (j.contains("cells")) {
      if (!j.at("cells").is_object() || j.at("cells").empty())
        return Failure{"grid: 'cells' must map cell numbers to centres [x, y]"};
      for (const auto& [key, xy] : j.at("cells").items()) {
        std::size_t used = 0;
        unsigned long n = 0;
        try {
          n = std::stoul(key, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != key.size() || n > 0xffffffffUL) return Failure{"grid: cell '" + key + "' is not a cell number"};
        if (!xy.is_array() || xy.size() != 2) return Failure{"grid: cell " + key + " needs a centre [x, y]"};
        g.explicit_centres[static_cast<std::uint32_t>(n)] = {xy[0].get<double>(), xy[1].get<double>()};
      }
    } else {
      g.columns = j.at("columns").get<std::uint32_t>();
      g.rows = j.at("rows").get<std::uint32_t>();
    }
    if (!(g.cell_size > 0.0)) return Failure{"grid: cell_size must be positive"};
    if (g.columns == 0 || g.rows == 0) return Failure{"grid: columns and rows must be positive"};
    if (!(g.altitude > 0.0)) return Failure{"grid: altitude must be positive"};
    return g;
  } catch (const nlohmann::json::exception& e) {
    return Failure{std::string("grid: ") + e.what()};
  }
}

bool GridMotionModule::performs(std::string_view action) const {
  const auto n = parse_indexed(action);
  return n.base == "go" && (n.indices.size() == 1 || n.indices.size() == 2);
}

StartResult GridMotionModule::start(std::string_view action, ModuleContext& context) {
  const auto n = parse_indexed(action);
  std::uint32_t cell = 0;
  if (n.indices.size() == 1 && n.indices[0] == "next") {
    if (!context.cursor().next) return StartResult::failed(std::string(action) + ": the iterator has no next location");
    cell = *context.cursor().next;
  } else if (n.indices.size() == 1) {
    const auto i = detail::parse_index(n.indices[0]);
    if (!i) return StartResult::failed(std::string(action) + ": bad cell index");
    cell = *i;
  } else {
    const auto r = detail::parse_index(n.indices[0]);
    const auto c = detail::parse_index(n.indices[1]);
    if (!r || !c || *c >= grid_.columns || !grid_.explicit_centres.empty())
      return StartResult::failed(std::string(action) + ": bad cell index");
    cell = *r * grid_.columns + *c;
  }
  if (!grid_.has_cell(cell))
    return StartResult::failed(std::string(action) + ": cell " + std::to_string(cell) + " outside the " +
                               std::to_string(grid_.cells()) + "-cell grid");
  const auto p = grid_.centre(cell);
  command_ = context.send(vehicle::VehicleCommand::go_to(0, p[0], p[1], p[2], speed_));
  pending_event_ = format_indexed("arrived", n.indices, n.dotted);
  pending_action_ = std::string(action);
  return StartResult::until({pending_event_});
}

void GridMotionModule::poll(ModuleContext& context, ModuleOutput& out) {
  if (!command_) return;
  if (context.find(*command_, vehicle::NotificationKind::completed)) {
    out.events.push_back(pending_event_);
    command_.reset();
  } else if (const auto* r = context.find(*command_, vehicle::NotificationKind::rejected)) {
    out.faults.push_back(pending_action_ + " rejected: " + r->reason);
    command_.reset();
  } else if (const auto* a = context.find(*command_, vehicle::NotificationKind::aborted)) {
    out.faults.push_back(pending_action_ + " aborted: " + a->reason);
    command_.reset();
  }
}

}  // namespace ama::onboard
