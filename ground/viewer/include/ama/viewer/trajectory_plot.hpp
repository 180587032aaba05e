#pragma once
/// The Mission Viewer's trajectory picture: the grid cells (numbered when there is room), blocked
/// cells, each mission's zones (goals, no-fly, the transition zone, other regions, lookout posts),
/// the flown path in segments (old mission / update / new mission / fallback, one colour each) in
/// time order (each segment kind a little apart so that a later one does not hide an earlier one,
/// arrows along it, time ticks), markers where the hot-swap and the update's phases happened, seen
/// from above (x east to the right, y north up); below, a panel of height, battery and the segment
/// over time. This header is the plot's description and geometry only; the drawing (cairo: PNG or
/// SVG) is in the picture plugin (ama/viewer/draw.hpp), which programs load when they draw
/// (ama/viewer/plugin.hpp).

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace ama::viewer {

enum class PathSegment : std::uint8_t { old_mission, update, new_mission, fallback };

inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

struct PathSample {
  double x = 0.0;  ///< ENU [m]
  double y = 0.0;  ///< ENU [m]
  PathSegment segment = PathSegment::old_mission;
  double time = kUnknown;     ///< [s] (unknown: no time ticks, no panel)
  double z = kUnknown;        ///< height [m]
  double battery = kUnknown;  ///< remaining charge [%]
  bool break_before = false;  ///< not joined to the sample before (another vehicle's path begins)
};

/// An action worth seeing where it happened (a pickup, a drop, a detection).
/// The labels "hot-swap", "stopOldSpec", "reconfigure", "startNewSpec" and "fallback" are drawn as
/// the update's markers (a shape each, with the time); any other label as an action mark.
struct PlotMark {
  double x = 0.0;  ///< ENU [m]
  double y = 0.0;  ///< ENU [m]
  std::string label;
  PathSegment segment = PathSegment::old_mission;
  double time = kUnknown;  ///< [s]
};

/// What a zone of cells is to the missions.
enum class ZoneKind : std::uint8_t {
  goal_old,    ///< a goal of the old mission (patrolled, covered)
  goal_new,    ///< a goal of the new mission
  no_fly_old,  ///< never entered under the old mission
  no_fly_new,  ///< never entered under the new mission
  transition,  ///< not entered between stopOldSpec and startNewSpec
  post,        ///< a lookout post (its first cell)
  region       ///< a named region no mission uses
};

struct PlotZone {
  std::string name;
  ZoneKind kind = ZoneKind::region;
  std::vector<std::uint32_t> cells;
};

/// A cell of another workspace (an update's re-discretisation), drawn dashed with its number.
struct PlotCell {
  std::uint32_t number = 0;
  double x = 0.0;  ///< centre, ENU [m]
  double y = 0.0;
  double size = 10.0;  ///< side [m]
};

struct PlotGrid {
  double origin_x = 0.0;    ///< [m] corner of cell 0
  double origin_y = 0.0;    ///< [m]
  double cell_size = 10.0;  ///< [m]
  std::uint32_t columns = 1;
  std::uint32_t rows = 1;
};

struct TrajectoryPlot {
  PlotGrid grid;
  std::vector<std::uint32_t> no_fly_old;  ///< cells forbidden by the old mission
  std::vector<std::uint32_t> no_fly_new;  ///< cells forbidden by the new mission
  std::vector<std::uint32_t> blocked;     ///< cells outside the workspace
  std::vector<PlotZone> zones;
  std::vector<PathSample> path;
  /// Drawn as small squares in their segment's colour; the labels are listed in the mark's cell,
  /// one line per (label, segment) with the number of times ("release[1] x3").
  std::vector<PlotMark> marks;
  /// Cells of other workspaces (e.g. the new mission's), drawn dashed over the grid.
  std::vector<PlotCell> other_cells;
  /// Names written where they are (the vehicles of a fleet, at the end of each one's path).
  std::vector<PlotMark> names;
  std::string title;
  double pixels_per_metre = 8.0;
};

/// Where render_trajectory puts the plot: the title and legend on top (map_top pixels), the map
/// (the extent in metres: a margin of one cell around the grid and the path, at `scale`), then,
/// when the path has times, the panel over time (panel_height pixels from panel_top).
struct PictureFrame {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;  ///< [m]
  double scale = 1.0;                                         ///< [pixel / m]
  int width = 0, height = 0;                                  ///< [pixel]
  int map_top = 0;                                            ///< [pixel] rows of the title and legend
  int panel_top = 0, panel_height = 0;                        ///< [pixel] the panel (0 high: none)
  /// The pixel (column, row) of ENU point (x, y).
  [[nodiscard]] std::pair<int, int> pixel(double x, double y) const;
  /// The same, exact (sub-pixel).
  [[nodiscard]] std::pair<double, double> point(double x, double y) const;
};

[[nodiscard]] PictureFrame picture_frame(const TrajectoryPlot& plot);

/// How far a segment kind is drawn from the flown line [pixel, down and right]: each kind a little
/// apart, so that a later segment over the same cells leaves the earlier one visible.
[[nodiscard]] double segment_offset(PathSegment s);

/// The pixel where the path is drawn through sample `s` (its point, offset for its segment).
[[nodiscard]] std::pair<int, int> path_pixel(const PictureFrame& frame, const PathSample& s);

/// Whether the picture's output file is SVG (by its extension, .svg) rather than PNG.
[[nodiscard]] bool is_svg(const std::string& file);

/// The colour of a segment, {b, g, r}: old blue, update orange, new green, fallback red.
[[nodiscard]] std::vector<std::uint8_t> segment_colour(PathSegment s);

/// The pixel (column, row) of ENU point (x, y) in the plot's picture.
[[nodiscard]] std::pair<int, int> pixel_of(const TrajectoryPlot& plot, double x, double y);

}  // namespace ama::viewer
