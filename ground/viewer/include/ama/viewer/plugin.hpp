#pragma once
/// The picture plugin: the trajectory picture is drawn by libama_viewer_plugin.so (cairo), loaded
/// with dlopen by the commands that draw (`ama-ground render`, `watch --png`) from beside the
/// running executable, so that every other command starts without cairo and its fonts.

#include <cstddef>
#include <filesystem>

#include "ama/common/result.hpp"
#include "ama/viewer/trajectory_plot.hpp"

namespace ama::viewer {

/// The plugin's file name; it is built into the directory of the executables and installed there.
inline constexpr const char* kPluginFile = "libama_viewer_plugin.so";

/// The version of the interface below (the entry point and the layout of TrajectoryPlot); a plugin
/// of another version is refused. Change it with either.
inline constexpr int kPluginInterface = 2;

/// Where the running program finds the plugin: beside its executable (/proc/self/exe).
[[nodiscard]] std::filesystem::path plugin_path();

/// Loads the plugin at `plugin` (once per process): for a command to refuse before its work when
/// it could not draw at the end.
[[nodiscard]] Result<bool> load_plugin(const std::filesystem::path& plugin = plugin_path());

/// Draws `plot` and writes it to `out` (SVG when it ends in .svg, else PNG), with the plugin at
/// plugin_path(). A missing plugin, one that does not load or one of another interface is a
/// failure naming its file.
[[nodiscard]] Result<bool> write_trajectory_picture(const TrajectoryPlot& plot, const std::filesystem::path& out);
/// The same with the plugin at `plugin`.
[[nodiscard]] Result<bool> write_trajectory_picture(const TrajectoryPlot& plot, const std::filesystem::path& out,
                                                    const std::filesystem::path& plugin);

}  // namespace ama::viewer

/// The plugin's entry points (C linkage, looked up by name).
extern "C" {
/// kPluginInterface of the plugin.
int ama_viewer_plugin_interface();
/// Draws *plot and writes it to `out` (SVG or PNG by its extension): 0 when written; otherwise
/// non-zero with the reason in `error` (at most error_size bytes, NUL-terminated).
int ama_viewer_write_picture(const ama::viewer::TrajectoryPlot* plot, const char* out, char* error,
                             std::size_t error_size);
}
