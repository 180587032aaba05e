#pragma once
/// The Mission Viewer's trajectory picture: the grid cells (numbered), the no-fly cells of the old
/// and of the new mission, and the flown path in segments (old mission / update / new mission /
/// fallback, one colour each), seen from above (x east to the right, y north up).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ama/common/result.hpp"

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

/// An 8-bit BGR image, row-major.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;
  /// The colour at (column, row) as {b, g, r}.
  [[nodiscard]] std::vector<std::uint8_t> at(int column, int row) const;
};

/// The colour of a segment, {b, g, r}: old blue, update orange, new green, fallback red.
[[nodiscard]] std::vector<std::uint8_t> segment_colour(PathSegment s);

/// Draws the plot (a margin of one cell around the grid and the path).
[[nodiscard]] Image render_trajectory(const TrajectoryPlot& plot);
/// The pixel (column, row) of ENU point (x, y) in render_trajectory's image.
[[nodiscard]] std::pair<int, int> pixel_of(const TrajectoryPlot& plot, double x, double y);
/// Writes `image` as PNG.
[[nodiscard]] Result<bool> write_png(const Image& image, const std::filesystem::path& path);

}  // namespace ama::viewer
