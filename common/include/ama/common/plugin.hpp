#pragma once
/// Shared libraries loaded at run time (dlopen) from beside the executable: the parts with heavy
/// dependencies that only some commands need (the picture plugin with OpenCV's image codecs, the
/// in-process simulator with Bullet), so that every other command starts without them.
///
/// A plugin exports C entry points; one of them, `<name>_interface`, returns the version of the
/// interface it was built for, and a loader refuses any other version (program and plugin are
/// built and installed together).

#include <filesystem>
#include <string>
#include <vector>

#include "ama/common/result.hpp"

namespace ama {

/// `file` in the directory of the running executable.
[[nodiscard]] std::filesystem::path beside_executable(const std::string& file);

/// What a loader expects of a plugin.
struct PluginSpec {
  std::string what;              ///< in messages: "the picture plugin"
  std::string built_by;          ///< how to get it: "built with ama-ground, target ama_viewer_plugin"
  std::string interface_symbol;  ///< `int NAME()`, returning the interface version
  int interface_version = 0;
  std::vector<std::string> entries;  ///< the other entry points it must export
};

/// A loaded plugin. It stays loaded for the life of the process: loading the same file again
/// gives the same plugin, and what it made (objects, function pointers) stays valid.
class Plugin {
 public:
  /// Loads `file` and checks its interface version and entry points; a failure names the file
  /// and says what is wrong (missing, not loadable, another interface, entry points lacking).
  [[nodiscard]] static Result<Plugin> load(const std::filesystem::path& file, const PluginSpec& spec);

  /// The entry point `name` (one of the spec's entries) as a function of type Fn.
  template <class Fn>
  [[nodiscard]] Fn* entry(const char* name) const {
    // POSIX guarantees that the object pointer dlsym returns converts to a function pointer.
    return reinterpret_cast<Fn*>(symbol(name));
  }

 private:
  explicit Plugin(void* handle) : handle_(handle) {}
  [[nodiscard]] void* symbol(const char* name) const;
  void* handle_ = nullptr;
};

/// Copies `reason` into a plugin entry point's error buffer (truncated, terminated); returns 1,
/// the entry points' failure value.
int plugin_failure(const std::string& reason, char* error, std::size_t error_size);

}  // namespace ama
