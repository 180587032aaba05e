#include "ama/plugin/plugin.hpp"

#include <dlfcn.h>

#include <map>
#include <mutex>
#include <system_error>

namespace ama::plugin {

std::filesystem::path beside_executable(const std::string& file) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (ec ? std::filesystem::path(".") : exe.parent_path()) / file;
}

void* Plugin::symbol(const std::string& name) const { return ::dlsym(handle_, name.c_str()); }

Result<Plugin> load(const std::filesystem::path& file, const Spec& spec) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, void*> loaded;
  const std::lock_guard lock(mutex);
  if (const auto it = loaded.find(file); it != loaded.end()) return Plugin{it->second};
  const std::string name = file.string();
  const std::string the = "the " + spec.what + " plugin " + name;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return Failure{the + " is missing (it is built with " + spec.built_with + ", target " + spec.target +
                   ", and belongs beside the executable)"};
  void* handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    return Failure{"cannot load " + the + ": " + (why != nullptr ? why : "unknown error")};
  }
  const Plugin plugin{handle};
  using InterfaceFn = int (*)();
  const auto interface = plugin.function<InterfaceFn>(spec.interface_symbol);
  bool complete = interface != nullptr;
  for (const auto& entry : spec.entry_points) complete = complete && plugin.symbol(entry) != nullptr;
  // A refused library stays loaded, unused: its constructors have run, and what they registered
  // with the process (exit handlers, thread keys, caches of the libraries it pulled in) would be
  // left pointing into unmapped code by dlclose.
  if (!complete) return Failure{the + " lacks its entry points (not an AMA " + spec.what + " plugin?)"};
  if (const int version = interface(); version != spec.interface) {
    return Failure{the + " has interface " + std::to_string(version) + ", this program needs " +
                   std::to_string(spec.interface) + " (rebuild or reinstall them together)"};
  }
  loaded.emplace(file, handle);
  return plugin;
}

}  // namespace ama::plugin
