#pragma once
/// Plugins: shared objects beside the executable, loaded with dlopen by the commands that need
/// them (ama-ground's picture plugin with OpenCV and station plugin with Cyclone DDS and OpenSSL,
/// ama-onboard's in-process simulator with Bullet), so that everything else starts without them.

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ama/common/result.hpp"

namespace ama::plugin {

/// What is checked when a plugin is loaded, and how the failures name it.
struct Spec {
  std::string what;                       ///< "picture": failures say "the picture plugin FILE ..."
  std::string target;                     ///< the build target of the plugin, named when the file is missing
  std::string interface_symbol;           ///< `int f()` returning the plugin's interface version
  int interface = 0;                      ///< the version this program needs
  std::vector<std::string> entry_points;  ///< the other symbols the program calls
  std::string built_with = "ama-ground";  ///< the program the plugin is built and installed with
};

/// `file` in the directory of the running executable (/proc/self/exe), where plugins are built
/// and installed.
[[nodiscard]] std::filesystem::path beside_executable(const std::string& file);

/// A loaded plugin; it stays loaded for the life of the process.
class Plugin {
 public:
  explicit Plugin(void* handle) : handle_(handle) {}
  /// The symbol `name`, or nullptr.
  [[nodiscard]] void* symbol(const std::string& name) const;
  /// The entry point `name` (one of the Spec's, so known to be there) as a function pointer.
  template <class Fn>
  [[nodiscard]] Fn function(const std::string& name) const {
    // dlsym returns an object pointer; POSIX guarantees it converts to a function pointer.
    return reinterpret_cast<Fn>(symbol(name));
  }

 private:
  void* handle_;
};

/// Loads the plugin at `file` (once per process) and checks its entry points and interface
/// version: a failure naming the file when it is missing, does not load, lacks an entry point or
/// has another interface.
[[nodiscard]] Result<Plugin> load(const std::filesystem::path& file, const Spec& spec);

/// In a plugin: copies `reason` into the caller's buffer `error` (at most error_size bytes,
/// NUL-terminated) and returns `status`, for an entry point that reports a failure as text.
inline int copy_reason(const std::string& reason, char* error, std::size_t error_size, int status) {
  if (error != nullptr && error_size > 0) {
    const std::size_t n = std::min(reason.size(), error_size - 1);
    std::memcpy(error, reason.data(), n);
    error[n] = '\0';
  }
  return status;
}

}  // namespace ama::plugin
