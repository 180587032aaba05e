// libama_sim_vehicle.so: make_simulated_vehicle behind C entry points (ama/sim/simulated_vehicle.hpp).
// Nothing thrown leaves the plugin: failures come back as text.
#include <exception>
#include <string>

#include "ama/plugin/plugin.hpp"
#include "ama/sim/simulated_vehicle.hpp"

extern "C" __attribute__((visibility("default"))) int ama_sim_vehicle_interface() {
  return ama::sim::kVehiclePluginInterface;
}

/// A new simulated vehicle (the caller owns it and deletes it through its virtual destructor),
/// or nullptr with the reason in `error`.
extern "C" __attribute__((visibility("default"))) ama::vehicle::VehicleLink* ama_sim_make_vehicle(
    const ama::sim::SimulatedVehicleOptions* options, char* error, std::size_t error_size) {
  if (options == nullptr) {
    (void)ama::plugin::copy_reason("no options", error, error_size, 1);
    return nullptr;
  }
  try {
    auto link = ama::sim::make_simulated_vehicle(*options);
    if (!link) {
      (void)ama::plugin::copy_reason(link.reason(), error, error_size, 1);
      return nullptr;
    }
    return std::move(link).value().release();
  } catch (const std::exception& e) {
    (void)ama::plugin::copy_reason(std::string("simulator: ") + e.what(), error, error_size, 1);
    return nullptr;
  }
}
