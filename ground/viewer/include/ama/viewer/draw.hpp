#pragma once
/// Drawing the trajectory picture with cairo (antialiased lines and text; PNG, or SVG for a vector
/// picture): what the picture plugin (libama_viewer_plugin.so) does. Programs do not link this;
/// they load the plugin through ama/viewer/plugin.hpp, so that cairo and its fonts are loaded only
/// by the commands that draw.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/viewer/trajectory_plot.hpp"

namespace ama::viewer {

/// An 8-bit BGR image, row-major.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;
  /// The colour at (column, row) as {b, g, r}.
  [[nodiscard]] std::vector<std::uint8_t> at(int column, int row) const;
};

/// Draws the plot in picture_frame(plot).
[[nodiscard]] Image render_trajectory(const TrajectoryPlot& plot);
/// Writes `image` as PNG.
[[nodiscard]] Result<bool> write_png(const Image& image, const std::filesystem::path& path);
/// Draws the plot and writes it: SVG when `path` ends in .svg (is_svg), else PNG.
[[nodiscard]] Result<bool> write_picture(const TrajectoryPlot& plot, const std::filesystem::path& path);

}  // namespace ama::viewer
