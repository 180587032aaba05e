#include <dlfcn.h>

#include <array>
#include <map>
#include <mutex>
#include <string>
#include <system_error>

#include "ama/viewer/plugin.hpp"

namespace ama::viewer {
namespace {

using InterfaceFn = int (*)();
using WriteFn = int (*)(const TrajectoryPlot*, const char*, char*, std::size_t);

/// A loaded plugin (it stays loaded for the life of the process).
struct Plugin {
  WriteFn write = nullptr;
};

Result<Plugin> load(const std::filesystem::path& plugin) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, Plugin> loaded;
  const std::lock_guard lock(mutex);
  if (const auto it = loaded.find(plugin); it != loaded.end()) return it->second;
  const std::string name = plugin.string();
  std::error_code ec;
  if (!std::filesystem::exists(plugin, ec))
    return Failure{"the picture plugin " + name +
                   " is missing (it is built with ama-ground, target ama_viewer_plugin, and belongs beside the "
                   "executable)"};
  void* handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    return Failure{"cannot load the picture plugin " + name + ": " + (why != nullptr ? why : "unknown error")};
  }
  // dlsym returns an object pointer; POSIX guarantees it converts to a function pointer.
  const auto interface = reinterpret_cast<InterfaceFn>(::dlsym(handle, "ama_viewer_plugin_interface"));
  const auto write = reinterpret_cast<WriteFn>(::dlsym(handle, "ama_viewer_write_png"));
  if (interface == nullptr || write == nullptr) {
    ::dlclose(handle);
    return Failure{"the picture plugin " + name + " lacks its entry points (not an AMA picture plugin?)"};
  }
  if (const int version = interface(); version != kPluginInterface) {
    ::dlclose(handle);
    return Failure{"the picture plugin " + name + " has interface " + std::to_string(version) +
                   ", this program needs " + std::to_string(kPluginInterface) +
                   " (rebuild or reinstall them together)"};
  }
  loaded.emplace(plugin, Plugin{write});
  return Plugin{write};
}

}  // namespace

std::filesystem::path plugin_path() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (ec ? std::filesystem::path(".") : exe.parent_path()) / kPluginFile;
}

Result<bool> load_plugin(const std::filesystem::path& plugin) {
  auto loaded = load(plugin);
  if (!loaded) return Failure{loaded.reason()};
  return true;
}

Result<bool> write_trajectory_png(const TrajectoryPlot& plot, const std::filesystem::path& out) {
  return write_trajectory_png(plot, out, plugin_path());
}

Result<bool> write_trajectory_png(const TrajectoryPlot& plot, const std::filesystem::path& out,
                                  const std::filesystem::path& plugin) {
  auto loaded = load(plugin);
  if (!loaded) return Failure{loaded.reason()};
  std::array<char, 1024> error{};
  if (loaded.value().write(&plot, out.string().c_str(), error.data(), error.size()) != 0) return Failure{error.data()};
  return true;
}

}  // namespace ama::viewer
