// libama_viewer_plugin.so: the entry points of ama/viewer/plugin.hpp over the cairo drawing.
// Nothing thrown leaves the plugin: failures come back as text.
#include "ama/viewer/plugin.hpp"

#include <exception>
#include <string>

#include "ama/plugin/plugin.hpp"
#include "ama/viewer/draw.hpp"

namespace {

int fail(const std::string& reason, char* error, std::size_t error_size) {
  return ama::plugin::copy_reason(reason, error, error_size, 1);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int ama_viewer_plugin_interface() {
  return ama::viewer::kPluginInterface;
}

extern "C" __attribute__((visibility("default"))) int ama_viewer_write_picture(const ama::viewer::TrajectoryPlot* plot,
                                                                               const char* out, char* error,
                                                                               std::size_t error_size) {
  if (plot == nullptr || out == nullptr) return fail("no plot or no output file", error, error_size);
  try {
    auto written = ama::viewer::write_picture(*plot, out);
    return written ? 0 : fail(written.reason(), error, error_size);
  } catch (const std::exception& e) {
    return fail(std::string("drawing failed: ") + e.what(), error, error_size);
  }
}
