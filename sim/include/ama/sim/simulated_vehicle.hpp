#pragma once
/// The in-process simulator as a vehicle link: what a program that flies "a vehicle" needs of the
/// simulator, without its physics or images in the program's own dependencies.
///
/// make_simulated_vehicle (library ama_sim) builds it directly; load_simulated_vehicle (library
/// ama_sim_vehicle_loader, no Bullet, no OpenCV) gets it from the plugin libama_sim_vehicle.so
/// beside the executable, so that ama-onboard loads the physics only when it flies the simulator.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "ama/common/result.hpp"
#include "ama/vehicle/vehicle_link.hpp"

namespace ama::sim {

struct SimulatedVehicleOptions {
  std::string vehicle_id = "uav1";
  std::filesystem::path world_file;           ///< world JSON (empty: the default world)
  std::uint64_t seed = 1;                     ///< wind and everything random
  std::optional<std::array<double, 2>> home;  ///< launch point, ENU [m] (default: the world's entry for the vehicle)
  bool camera = true;                         ///< render the gimbal camera (for image-processing modules)
};

/// A simulated world holding the one vehicle `vehicle_id` (its entry in the world file, else the
/// default vehicle at the origin), behind a lockstep link that owns the simulation: advance(dt)
/// steps the physics. A failure names the world or airframe file that could not be read.
[[nodiscard]] Result<std::unique_ptr<vehicle::VehicleLink>> make_simulated_vehicle(
    const SimulatedVehicleOptions& options);

/// The version of the plugin's entry points; program and plugin must agree.
inline constexpr int kVehiclePluginInterface = 1;
/// The plugin's file name, beside the executable.
inline constexpr const char* kVehiclePluginFile = "libama_sim_vehicle.so";

/// make_simulated_vehicle through the plugin `plugin` (default: beside the executable). A missing
/// or mismatched plugin is a failure that names the file.
[[nodiscard]] Result<std::unique_ptr<vehicle::VehicleLink>> load_simulated_vehicle(
    const SimulatedVehicleOptions& options, const std::filesystem::path& plugin = {});

}  // namespace ama::sim
