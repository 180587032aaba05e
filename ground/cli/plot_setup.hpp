#pragma once
// The picture's frame for `watch --png` and `render`: the grid, blocked cells and each mission's
// zones of a mission file, or the grid of a modules file's grid_motion module (with both, the
// modules' other workspaces too), the no-fly cell lists and the names of the actions marked where
// they happened.
#include <set>
#include <string>

#include "ama/common/cli.hpp"
#include "ama/common/result.hpp"
#include "ama/viewer/trajectory_plot.hpp"

namespace ama::cli {

/// The options a picture takes besides its output.
inline const std::vector<std::string> kPlotOptions{"--mission", "--modules", "--no-fly-old", "--no-fly-new", "--marks"};

/// Loads the picture plugin (a failure naming its file when it is missing: before any work, not
/// at the end), then fills plot.grid, plot.blocked and plot.zones from the mission file of
/// --mission (docs/discretizer.md) and/or plot.grid and plot.other_cells from the grid_motion
/// modules of --modules (UsageError when neither is given), the no-fly cells from --no-fly-old /
/// --no-fly-new (comma-separated cell numbers; UsageError when malformed) and returns the base
/// names of --marks (default grab,release,red_found).
[[nodiscard]] Result<std::set<std::string>> setup_plot(const Args& args, viewer::TrajectoryPlot& plot);

/// "grab" for "grab[2]" or "grab.1": the name --marks lists.
[[nodiscard]] std::string mark_base(const std::string& action);

}  // namespace ama::cli
