#include <array>

#include "ama/plugin/plugin.hpp"
#include "ama/sim/simulated_vehicle.hpp"

namespace ama::sim {

Result<std::unique_ptr<vehicle::VehicleLink>> load_simulated_vehicle(const SimulatedVehicleOptions& options,
                                                                     const std::filesystem::path& file) {
  static const plugin::Spec spec{
      "simulator",  "ama_sim_vehicle", "ama_sim_vehicle_interface", kVehiclePluginInterface, {"ama_sim_make_vehicle"},
      "ama-onboard"};
  auto loaded = plugin::load(file.empty() ? plugin::beside_executable(kVehiclePluginFile) : file, spec);
  if (!loaded) return Failure{loaded.reason()};
  using MakeFn = vehicle::VehicleLink* (*)(const SimulatedVehicleOptions*, char*, std::size_t);
  std::array<char, 1024> error{};
  vehicle::VehicleLink* link =
      loaded.value().function<MakeFn>("ama_sim_make_vehicle")(&options, error.data(), error.size());
  if (link == nullptr) return Failure{error.data()};
  return std::unique_ptr<vehicle::VehicleLink>(link);
}

}  // namespace ama::sim
