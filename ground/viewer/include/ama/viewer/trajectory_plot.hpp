#pragma once
/// The Mission Viewer's trajectory picture: the grid cells (numbered), the no-fly cells of the old
/// and of the new mission, and the flown path in segments (old mission / update / new mission /
/// fallback, one colour each), seen from above (x east to the right, y north up).
/// This header is the plot's description and geometry only; the drawing (OpenCV) is in the picture
/// plugin (ama/viewer/draw.hpp), which programs load when they draw (ama/viewer/plugin.hpp).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ama::viewer {

enum class PathSegment : std::uint8_t { old_mission, update, new_mission, fallback };

struct PathSample {
  double x = 0.0;  ///< ENU [m]
  double y = 0.0;  ///< ENU [m]
  PathSegment segment = PathSegment::old_mission;
};

/// An action worth seeing where it happened (a pickup, a drop, a detection).
struct PlotMark {
  double x = 0.0;  ///< ENU [m]
  double y = 0.0;  ///< ENU [m]
  std::string label;
  PathSegment segment = PathSegment::old_mission;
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
  std::vector<PathSample> path;
  /// Drawn as small squares in their segment's colour; the labels are listed in the mark's cell,
  /// one line per (label, segment) with the number of times ("release[1] x3").
  std::vector<PlotMark> marks;
  /// Cells of other workspaces (e.g. the new mission's), drawn dashed over the grid.
  std::vector<PlotCell> other_cells;
  std::string title;
  double pixels_per_metre = 8.0;
};

/// Where render_trajectory puts the plot: the extent in metres (a margin of one cell around the
/// grid and the path, room for the title and legend on top) and the scale.
struct PictureFrame {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;  ///< [m]
  double scale = 1.0;                                         ///< [pixel / m]
  int width = 0, height = 0;                                  ///< [pixel]
  /// The pixel (column, row) of ENU point (x, y).
  [[nodiscard]] std::pair<int, int> pixel(double x, double y) const;
};

[[nodiscard]] PictureFrame picture_frame(const TrajectoryPlot& plot);

/// The colour of a segment, {b, g, r}: old blue, update orange, new green, fallback red.
[[nodiscard]] std::vector<std::uint8_t> segment_colour(PathSegment s);

/// The pixel (column, row) of ENU point (x, y) in the plot's picture.
[[nodiscard]] std::pair<int, int> pixel_of(const TrajectoryPlot& plot, double x, double y);

}  // namespace ama::viewer
