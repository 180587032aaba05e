#pragma once
// The station plugin, libama_station_plugin.so: the commands that talk to vehicles or sign
// (command, deploy, keygen, serve, update, upload, watch), with Cyclone DDS and OpenSSL. ama-ground keeps
// their help (station_commands.cpp) and loads the plugin from beside its executable only when one
// of them runs, so that the other commands start without those libraries.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace ama::cli::station_plugin {

/// The plugin's file name; it is built into the directory of the executables and installed there.
inline constexpr const char* kFile = "libama_station_plugin.so";

/// The version of the entry points below; a plugin of another version is refused. Change it with them.
inline constexpr int kInterface = 1;

/// What ama_station_plugin_run returns when the command ended with an exception instead of an exit
/// status (the reason is in its error buffer): a usage error (ama-ground prints it with the
/// command's usage, exit 2) and any other failure (printed as "error: ...", exit 1).
inline constexpr int kUsageError = -1;
inline constexpr int kError = -2;

/// In the plugin: the entry point of each command by name (each cmd_*.cpp registers its own).
using Run = int (*)(const std::vector<std::string>& args);
std::map<std::string, Run>& commands();
struct Registration {
  Registration(const char* name, Run run) { commands().emplace(name, run); }
};

}  // namespace ama::cli::station_plugin

/// The plugin's entry points (C linkage, looked up by name).
extern "C" {
/// kInterface of the plugin.
int ama_station_plugin_interface();
/// Runs the command `name` with its `count` arguments `args`: its exit status; kUsageError or
/// kError with the reason in `error` (at most error_size bytes, NUL-terminated) when it threw.
int ama_station_plugin_run(const char* name, const char* const* args, std::size_t count, char* error,
                           std::size_t error_size);
}
