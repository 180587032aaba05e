#include "plot_setup.hpp"

#include <sstream>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "ama/station/modules_file.hpp"
#include "ama/viewer/plugin.hpp"

namespace ama::cli {
namespace {

std::vector<std::uint32_t> cell_list(const std::string& option, const std::string& text) {
  std::vector<std::uint32_t> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t used = 0;
    unsigned long v = 0;
    try {
      v = std::stoul(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || item[0] == '-' || v > 0xffffffffUL)
      throw UsageError(option + ": bad cell list '" + text + "' (comma-separated cell numbers)");
    out.push_back(static_cast<std::uint32_t>(v));
  }
  return out;
}

/// The grid, blocked cells and every mission's zones of a mission file (docs/discretizer.md).
Result<bool> mission_zones(const std::string& file, viewer::TrajectoryPlot& plot) {
  auto text = read_file(file);
  if (!text) return Failure{file + ": " + text.reason()};
  auto m = discretizer::mission_from_json(text.value());
  if (!m) return Failure{file + ": " + m.reason()};
  const auto& mission = m.value();
  plot.grid = {mission.origin_x, mission.origin_y, mission.cell_size, mission.columns, mission.rows};
  for (std::uint32_t c = 0; c < mission.cells(); ++c)
    if (!mission.free[c]) plot.blocked.push_back(c);
  std::set<std::string> used;
  auto add = [&](const std::string& region, viewer::ZoneKind kind) {
    plot.zones.push_back({region, kind, mission.regions.at(region)});
    used.insert(region);
  };
  const auto& g = mission.mission;
  for (const auto& r : g.patrol) add(r, viewer::ZoneKind::goal_old);
  if (!g.cover.empty()) add(g.cover, viewer::ZoneKind::goal_old);
  if (!g.survey.empty()) add(g.survey, viewer::ZoneKind::goal_old);
  for (const auto& r : g.no_fly) add(r, viewer::ZoneKind::no_fly_old);
  for (const auto& r : g.lookout) {
    plot.zones.push_back({r, viewer::ZoneKind::region, mission.regions.at(r)});
    plot.zones.push_back({r, viewer::ZoneKind::post, {mission.post_of(r)}});
    used.insert(r);
  }
  for (const auto& u : mission.updates) {
    for (const auto& r : u.goals.patrol) add(r, viewer::ZoneKind::goal_new);
    if (!u.goals.cover.empty()) add(u.goals.cover, viewer::ZoneKind::goal_new);
    if (!u.goals.search.empty()) add(u.goals.search, viewer::ZoneKind::goal_new);
    for (const auto& r : u.goals.no_fly) add(r, viewer::ZoneKind::no_fly_new);
    for (const auto& r : u.transition_no_fly) add(r, viewer::ZoneKind::transition);
  }
  for (const auto& [name, cells] : mission.regions)
    if (!used.count(name)) plot.zones.push_back({name, viewer::ZoneKind::region, cells});
  return true;
}

}  // namespace

std::string mark_base(const std::string& action) { return action.substr(0, action.find_first_of("[.")); }

Result<std::set<std::string>> setup_plot(const Args& args, viewer::TrajectoryPlot& plot) {
  if (auto plugin = viewer::load_plugin(); !plugin) return Failure{plugin.reason()};
  const auto mission_file = args.value("--mission");
  const auto modules = args.value("--modules");
  if (!mission_file && !modules)
    throw UsageError("a picture needs --mission MISSION.json or --modules modules.json (for the grid)");
  bool found = false;
  if (mission_file) {
    if (auto z = mission_zones(*mission_file, plot); !z) return Failure{z.reason()};
    found = true;
  }
  if (modules) {
    const std::string& modules_file = *modules;
    auto f = station::read_modules_file(modules_file);
    if (!f) return Failure{f.reason()};
    for (const auto& mod : f.value().modules) {
      if (mod.kind != "grid_motion") continue;
      const auto& p = mod.parameters;
      try {
        const double size = p.at("cell_size").get<double>();
        if (p.contains("cells")) {  // a workspace of explicit cells: drawn dashed
          for (const auto& [key, xy] : p.at("cells").items())
            plot.other_cells.push_back(
                {static_cast<std::uint32_t>(std::stoul(key)), xy.at(0).get<double>(), xy.at(1).get<double>(), size});
          continue;
        }
        viewer::PlotGrid g;
        if (p.contains("origin")) {
          g.origin_x = p.at("origin").at(0).get<double>();
          g.origin_y = p.at("origin").at(1).get<double>();
        }
        g.cell_size = size;
        g.columns = p.at("columns").get<std::uint32_t>();
        g.rows = p.at("rows").get<std::uint32_t>();
        if (!found) {
          plot.grid = g;
          found = true;
        } else if (g.origin_x != plot.grid.origin_x || g.origin_y != plot.grid.origin_y ||
                   g.cell_size != plot.grid.cell_size || g.columns != plot.grid.columns || g.rows != plot.grid.rows) {
          // another regular workspace (not the same grid at another height): its cells dashed
          for (std::uint32_t c = 0; c < g.columns * g.rows; ++c)
            plot.other_cells.push_back(
                {c, g.origin_x + (c % g.columns + 0.5) * size, g.origin_y + (c / g.columns + 0.5) * size, size});
        }
      } catch (const std::exception& e) {
        return Failure{modules_file + ": grid of module " + mod.id + ": " + e.what()};
      }
    }
    if (!found) return Failure{modules_file + " has no grid_motion module with a regular grid"};
  }
  plot.no_fly_old = cell_list("--no-fly-old", args.value_or("--no-fly-old", ""));
  plot.no_fly_new = cell_list("--no-fly-new", args.value_or("--no-fly-new", ""));
  std::set<std::string> marks;
  std::stringstream names(args.value_or("--marks", "grab,release,red_found"));
  for (std::string n; std::getline(names, n, ',');)
    if (!n.empty()) marks.insert(n);
  return marks;
}

}  // namespace ama::cli
