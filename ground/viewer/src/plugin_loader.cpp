#include <array>
#include <string>

#include "ama/plugin/plugin.hpp"
#include "ama/viewer/plugin.hpp"

namespace ama::viewer {
namespace {

using WriteFn = int (*)(const TrajectoryPlot*, const char*, char*, std::size_t);

Result<plugin::Plugin> load(const std::filesystem::path& file) {
  static const plugin::Spec spec{
      "picture", "ama_viewer_plugin", "ama_viewer_plugin_interface", kPluginInterface, {"ama_viewer_write_picture"}};
  return plugin::load(file, spec);
}

}  // namespace

std::filesystem::path plugin_path() { return plugin::beside_executable(kPluginFile); }

Result<bool> load_plugin(const std::filesystem::path& plugin) {
  auto loaded = load(plugin);
  if (!loaded) return Failure{loaded.reason()};
  return true;
}

Result<bool> write_trajectory_picture(const TrajectoryPlot& plot, const std::filesystem::path& out) {
  return write_trajectory_picture(plot, out, plugin_path());
}

Result<bool> write_trajectory_picture(const TrajectoryPlot& plot, const std::filesystem::path& out,
                                      const std::filesystem::path& plugin) {
  auto loaded = load(plugin);
  if (!loaded) return Failure{loaded.reason()};
  const auto write = loaded.value().function<WriteFn>("ama_viewer_write_picture");
  std::array<char, 1024> error{};
  if (write(&plot, out.string().c_str(), error.data(), error.size()) != 0) return Failure{error.data()};
  return true;
}

}  // namespace ama::viewer
