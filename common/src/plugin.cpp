#include "ama/common/plugin.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>
#include <system_error>

namespace ama {

std::filesystem::path beside_executable(const std::string& file) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (ec ? std::filesystem::path(".") : exe.parent_path()) / file;
}

Result<Plugin> Plugin::load(const std::filesystem::path& file, const PluginSpec& spec) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, void*> loaded;
  const std::lock_guard lock(mutex);
  if (const auto it = loaded.find(file); it != loaded.end()) return Plugin(it->second);
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return Failure{spec.what + " " + name + " is missing (it is " + spec.built_by + ", and belongs beside the executable)"};
  void* handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    return Failure{"cannot load " + spec.what + " " + name + ": " + (why != nullptr ? why : "unknown error")};
  }
  const auto interface = reinterpret_cast<int (*)()>(::dlsym(handle, spec.interface_symbol.c_str()));
  const bool complete = interface != nullptr && std::all_of(spec.entries.begin(), spec.entries.end(), [&](const auto& e) {
                          return ::dlsym(handle, e.c_str()) != nullptr;
                        });
  if (!complete) {
    ::dlclose(handle);
    return Failure{spec.what + " " + name + " lacks its entry points (not an AMA plugin of this kind?)"};
  }
  if (const int version = interface(); version != spec.interface_version) {
    ::dlclose(handle);
    return Failure{spec.what + " " + name + " has interface " + std::to_string(version) + ", this program needs " +
                   std::to_string(spec.interface_version) + " (rebuild or reinstall them together)"};
  }
  loaded.emplace(file, handle);
  return Plugin(handle);
}

void* Plugin::symbol(const char* name) const { return ::dlsym(handle_, name); }

int plugin_failure(const std::string& reason, char* error, std::size_t error_size) {
  if (error != nullptr && error_size > 0) {
    const std::size_t n = std::min(reason.size(), error_size - 1);
    std::memcpy(error, reason.data(), n);
    error[n] = '\0';
  }
  return 1;
}

}  // namespace ama
