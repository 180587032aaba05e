#pragma once
// The Dynamic Controller Update parts of `ama-ground synth` and `ama-ground verify`.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ama/common/cli.hpp"
#include "ama/lts/model.hpp"
#include "ama/synthesis/synthesise.hpp"

namespace ama::cli {

/// Synthesises the updating controller `name`; fills `report` (the keys of `synth --json`) and
/// writes the update file to `out` when given. `strategy` and `guided` as for controllers (`synth
/// --strategy`, `--breadth-first`). Returns the exit status contribution (0 or 1).
int synth_update(lts::CompiledModel& model, const std::string& name,
                 const std::optional<std::string>& old_controller_file, const std::optional<std::string>& out,
                 bool json, nlohmann::json& report, synthesis::Strategy strategy = synthesis::Strategy::automatic,
                 bool guided = true);

/// Verifies an update file against the updating controller `name`. Returns 0, 1 (a check failed)
/// or 2 (unreadable input).
int verify_update_file(lts::CompiledModel& model, const std::string& name, const std::string& update_file,
                       const std::optional<std::string>& old_controller_file);

}  // namespace ama::cli
