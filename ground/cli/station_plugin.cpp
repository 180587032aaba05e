// libama_station_plugin.so: the entry points of station_plugin.hpp over the commands registered
// in it. Nothing thrown leaves the plugin: failures come back as text.
#include "station_plugin.hpp"

#include <exception>
#include <new>

#include "ama/common/cli.hpp"
#include "ama/common/progress.hpp"
#include "ama/plugin/plugin.hpp"

namespace ama::cli::station_plugin {

std::map<std::string, Run>& commands() {
  static std::map<std::string, Run> registered;
  return registered;
}

}  // namespace ama::cli::station_plugin

extern "C" __attribute__((visibility("default"))) int ama_station_plugin_interface() {
  return ama::cli::station_plugin::kInterface;
}

extern "C" __attribute__((visibility("default"))) int ama_station_plugin_run(const char* name, const char* const* args,
                                                                             std::size_t count, char* error,
                                                                             std::size_t error_size) {
  namespace sp = ama::cli::station_plugin;
  using ama::plugin::copy_reason;
  try {
    const auto it = sp::commands().find(name != nullptr ? name : "");
    if (it == sp::commands().end())
      return copy_reason(std::string("the station plugin has no command '") + (name != nullptr ? name : "") + "'",
                         error, error_size, sp::kError);
    return it->second(std::vector<std::string>(args, args + count));
  } catch (const ama::cli::UsageError& e) {
    return copy_reason(e.what(), error, error_size, sp::kUsageError);
  } catch (const std::bad_alloc&) {
    const std::string what = ama::progress::failed_activity();
    return copy_reason("out of memory" + (what.empty() ? std::string() : " while " + what), error, error_size,
                       sp::kError);
  } catch (const std::exception& e) {
    return copy_reason(e.what(), error, error_size, sp::kError);
  }
}
