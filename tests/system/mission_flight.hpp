#pragma once
// A mission file flown in lockstep: its model and modules written by the Discretizer (into a
// temporary directory), both controllers synthesised and verified as make_lockstep_mission does.
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"
#include "lockstep_flight.hpp"

namespace ama::test {

/// Discretizes `m` and synthesises `old_name` and each of `update_names`.
inline LockstepMission discretized_mission(const discretizer::Mission& m, const std::vector<std::string>& update_names,
                                           const std::string& old_name) {
  namespace fs = std::filesystem;
  static int made = 0;
  const auto dir =
      fs::temp_directory_path() / ("ama_mission_" + std::to_string(::getpid()) + "_" + std::to_string(made++));
  fs::create_directories(dir);
  const auto model_path = (dir / "model.lts").string(), modules_path = (dir / "modules.json").string();
  if (!write_file_atomic(model_path, discretizer::mission_model(m)) ||
      !write_file_atomic(modules_path, discretizer::mission_modules(m)))
    throw std::runtime_error("cannot write the model of mission " + m.name);
  auto out = make_lockstep_mission(model_path, modules_path, update_names, old_name);
  fs::remove_all(dir);
  return out;
}

/// The mission file at `path`, read (it must be valid).
inline discretizer::Mission mission_file(const std::string& path) {
  auto text = read_file(path);
  if (!text) throw std::runtime_error(path + ": " + text.reason());
  auto m = discretizer::mission_from_json(text.value());
  if (!m) throw std::runtime_error(path + ": " + m.reason());
  return m.value();
}

}  // namespace ama::test
