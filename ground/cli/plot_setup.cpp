#include "plot_setup.hpp"

#include <sstream>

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

}  // namespace

std::string mark_base(const std::string& action) { return action.substr(0, action.find_first_of("[.")); }

Result<std::set<std::string>> setup_plot(const Args& args, const std::string& modules_file,
                                         viewer::TrajectoryPlot& plot) {
  if (auto plugin = viewer::load_plugin(); !plugin) return Failure{plugin.reason()};
  auto f = station::read_modules_file(modules_file);
  if (!f) return Failure{f.reason()};
  bool found = false;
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
  plot.no_fly_old = cell_list("--no-fly-old", args.value_or("--no-fly-old", ""));
  plot.no_fly_new = cell_list("--no-fly-new", args.value_or("--no-fly-new", ""));
  std::set<std::string> marks;
  std::stringstream names(args.value_or("--marks", "grab,release,red_found"));
  for (std::string n; std::getline(names, n, ',');)
    if (!n.empty()) marks.insert(n);
  return marks;
}

}  // namespace ama::cli
