// ama-ground discretize MISSION.json -o DIR: the mission's MTSA model and its modules file.
#include <filesystem>
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/discretizer/mission.hpp"

namespace {

int run_discretize(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv, {"-o", "--out"}, {});
  if (args.positionals().size() != 1) throw ama::cli::UsageError("expected exactly one mission file");
  const auto out = args.value("-o") ? *args.value("-o") : args.value_or("--out", "");
  if (out.empty()) throw ama::cli::UsageError("missing -o DIR");
  const std::string file = args.positionals()[0];
  auto text = ama::read_file(file);
  if (!text) {
    std::cerr << file << ": error: " << text.reason() << "\n";
    return 1;
  }
  auto mission = ama::discretizer::mission_from_json(text.value());
  if (!mission) {
    std::cerr << file << ": error: " << mission.reason() << "\n";
    return 1;
  }
  const auto& m = mission.value();
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  const auto model_path = std::filesystem::path(out) / "model.lts";
  const auto modules_path = std::filesystem::path(out) / "modules.json";
  for (const auto& [path, content] : {std::pair{model_path, ama::discretizer::mission_model(m)},
                                      std::pair{modules_path, ama::discretizer::mission_modules(m)}}) {
    auto w = ama::write_file_atomic(path, content);
    if (!w) {
      std::cerr << path.string() << ": error: " << w.reason() << "\n";
      return 1;
    }
  }
  std::cout << m.name << ": " << m.free_cells() << " cells (" << m.columns << " x " << m.rows << ", " << m.cell_size
            << " m), " << m.regions.size() << " regions\n";
  std::cout << "  model:   " << model_path.string() << " (controller " << m.mission.controller;
  for (std::size_t i = 0; i < m.updates.size(); ++i)
    std::cout << (i == 0 ? ", update " : ", then ") << m.updates[i].name;
  std::cout << ")\n  modules: " << modules_path.string() << "\n";
  return 0;
}

const ama::cli::Registration kDiscretize{ama::cli::Command{
    "discretize", "turn a mission file (grid, regions, no-fly zones, goals) into a model and its modules",
    "discretize MISSION.json -o DIR\n"
    "  Writes DIR/model.lts (the drone on the grid, the mission's controllerSpec and controller, and,\n"
    "  when the file has updates, the mapping environment and one updatingController per update) and\n"
    "  DIR/modules.json (the hybrid modules and which actions they perform). See docs/discretizer.md.\n"
    "  \"update\": {...} is one mission change; \"updates\": [{...}, {...}] a chain flown in order, each\n"
    "  an update of the one before (oldController = the previous update; `ama-ground update` it\n"
    "  while that update's new mission runs).",
    run_discretize}};

}  // namespace
