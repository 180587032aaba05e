#pragma once
// The picture's frame for `watch --png` and `render`: the grid of a modules file's grid_motion
// module, the no-fly cell lists and the names of the actions marked where they happened.
#include <set>
#include <string>

#include "ama/common/cli.hpp"
#include "ama/common/result.hpp"
#include "ama/viewer/trajectory_plot.hpp"

namespace ama::cli {

/// The options a picture takes besides its output.
inline const std::vector<std::string> kPlotOptions{"--modules", "--no-fly-old", "--no-fly-new", "--marks"};

/// Loads the picture plugin (a failure naming its file when it is missing: before any work, not
/// at the end), then fills plot.grid (and plot.other_cells) from the grid_motion modules of `modules_file`, the
/// no-fly cells from --no-fly-old / --no-fly-new (comma-separated cell numbers; UsageError when
/// malformed) and returns the base names of --marks (default grab,release,red_found).
[[nodiscard]] Result<std::set<std::string>> setup_plot(const Args& args, const std::string& modules_file,
                                                       viewer::TrajectoryPlot& plot);

/// "grab" for "grab[2]" or "grab.1": the name --marks lists.
[[nodiscard]] std::string mark_base(const std::string& action);

}  // namespace ama::cli
