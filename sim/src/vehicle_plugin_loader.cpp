#include <array>

#include "ama/common/plugin.hpp"
#include "ama/sim/simulated_vehicle.hpp"

namespace ama::sim {

Result<std::unique_ptr<vehicle::VehicleLink>> load_simulated_vehicle(const SimulatedVehicleOptions& options,
                                                                     const std::filesystem::path& plugin) {
  const PluginSpec spec{"the simulator plugin", "built with ama-onboard, target ama_sim_vehicle",
                        "ama_sim_vehicle_interface", kVehiclePluginInterface, {"ama_sim_make_vehicle"}};
  auto loaded = Plugin::load(plugin.empty() ? beside_executable(kVehiclePluginFile) : plugin, spec);
  if (!loaded) return Failure{loaded.reason()};
  using MakeFn = vehicle::VehicleLink*(const SimulatedVehicleOptions*, char*, std::size_t);
  std::array<char, 1024> error{};
  vehicle::VehicleLink* link = loaded.value().entry<MakeFn>("ama_sim_make_vehicle")(&options, error.data(), error.size());
  if (link == nullptr) return Failure{error.data()};
  return std::unique_ptr<vehicle::VehicleLink>(link);
}

}  // namespace ama::sim
