#include "ama/viewer/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>

namespace ama::viewer {

std::pair<double, double> PictureFrame::point(double x, double y) const {
  return {(x - min_x) * scale, map_top + (max_y - y) * scale};
}

std::pair<int, int> PictureFrame::pixel(double x, double y) const {
  const auto [px, py] = point(x, y);
  return {static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py))};
}

double segment_offset(PathSegment s) {
  switch (s) {
    case PathSegment::old_mission:
      return -2.5;
    case PathSegment::update:
      return 0.0;
    case PathSegment::new_mission:
      return 2.5;
    case PathSegment::fallback:
      return 5.0;
  }
  return 0.0;
}

std::pair<int, int> path_pixel(const PictureFrame& frame, const PathSample& s) {
  const auto [px, py] = frame.point(s.x, s.y);
  const double d = segment_offset(s.segment);
  return {static_cast<int>(std::lround(px + d)), static_cast<int>(std::lround(py + d))};
}

bool is_svg(const std::string& file) {
  return file.size() >= 4 &&
         (file.compare(file.size() - 4, 4, ".svg") == 0 || file.compare(file.size() - 4, 4, ".SVG") == 0);
}

PictureFrame picture_frame(const TrajectoryPlot& p) {
  const auto& g = p.grid;
  double min_x = g.origin_x, min_y = g.origin_y;
  double max_x = g.origin_x + g.columns * g.cell_size, max_y = g.origin_y + g.rows * g.cell_size;
  for (const auto& c : p.other_cells) {
    min_x = std::min(min_x, c.x - 0.5 * c.size);
    min_y = std::min(min_y, c.y - 0.5 * c.size);
    max_x = std::max(max_x, c.x + 0.5 * c.size);
    max_y = std::max(max_y, c.y + 0.5 * c.size);
  }
  for (const auto& s : p.path) {
    min_x = std::min(min_x, s.x);
    min_y = std::min(min_y, s.y);
    max_x = std::max(max_x, s.x);
    max_y = std::max(max_y, s.y);
  }
  const double margin = g.cell_size;
  min_x -= margin;
  min_y -= margin;
  max_x += margin;
  max_y += margin;
  double scale = p.pixels_per_metre;
  const double longest = std::max(max_x - min_x, max_y - min_y);
  if ((max_x - min_x) * scale < 900.0) scale = 900.0 / (max_x - min_x);  // room for the legend
  if (longest * scale > 1600.0) scale = 1600.0 / longest;
  PictureFrame f{min_x, min_y, max_x, max_y, scale};
  f.map_top = 96;
  f.width = static_cast<int>(std::ceil((max_x - min_x) * scale));
  const int map_bottom = f.map_top + static_cast<int>(std::ceil((max_y - min_y) * scale));
  const bool timed = std::any_of(p.path.begin(), p.path.end(), [](const PathSample& s) { return !std::isnan(s.time); });
  f.panel_height = timed ? 230 : 0;
  f.panel_top = map_bottom + (timed ? 24 : 0);
  f.height = f.panel_top + f.panel_height + (timed ? 36 : 8);
  return f;
}

std::vector<std::uint8_t> segment_colour(PathSegment s) {
  switch (s) {
    case PathSegment::old_mission:
      return {200, 90, 20};
    case PathSegment::update:
      return {0, 140, 255};
    case PathSegment::new_mission:
      return {40, 160, 40};
    case PathSegment::fallback:
      return {30, 30, 220};
  }
  return {0, 0, 0};
}

std::pair<int, int> pixel_of(const TrajectoryPlot& plot, double x, double y) { return picture_frame(plot).pixel(x, y); }

}  // namespace ama::viewer
