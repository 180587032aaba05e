#pragma once
/// Airframe parameter sets: rigid body, rotors, drag, battery, camera and flight controller tuning.
/// Loaded from JSON (`sim/airframes/*.json`, built in by name, or any file path). SI units.

#include <string>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/sim/flight_controller.hpp"

namespace ama::sim {

struct BatterySpec {
  double capacity_mah = 5000.0;        ///< [mAh]
  int cells = 4;                       ///< series cells
  double cell_full_v = 4.2;            ///< open-circuit cell voltage when full [V]
  double cell_empty_v = 3.3;           ///< open-circuit cell voltage when empty [V]
  double internal_resistance = 0.02;   ///< pack resistance [ohm]
  double avionics_power = 5.0;         ///< constant load besides the motors [W]
  double propulsion_efficiency = 0.5;  ///< ideal rotor power / electrical power, in (0, 1]
};

struct CameraSpec {
  bool enabled = false;
  int width = 320;                 ///< [px]
  int height = 240;                ///< [px]
  double horizontal_fov = 1.5708;  ///< [rad]
  double rate = 10.0;              ///< frames per second of simulated time [Hz]
  double initial_pitch = 0.0;      ///< gimbal pitch at start [rad], 0 forward, -pi/2 down
  double gimbal_rate = 1.5;        ///< gimbal slew rate [rad/s]
};

struct Airframe {
  std::string name;
  MultirotorModel model;
  double motor_time_constant = 0.03;          ///< first-order motor lag [s]
  double rotor_radius = 0.12;                 ///< [m] (ground effect, rotor power)
  Eigen::Vector3d body_size{0.5, 0.5, 0.15};  ///< collision box [m]
  double drag_linear = 0.1;                   ///< linear body drag [N s/m]
  double drag_area = 0.05;                    ///< Cd * A for quadratic drag [m^2]
  double angular_drag = 0.0;                  ///< [N m s/rad]
  bool ground_effect = true;
  double grab_reach = 1.5;             ///< gripper reach below the body [m]
  std::uint32_t payload_capacity = 1;  ///< payloads the gripper can hold at once
  BatterySpec battery;
  CameraSpec camera;
  FlightControllerConfig fc;
};

/// Names of the airframes built into the binary (the files of `sim/airframes/`).
[[nodiscard]] std::vector<std::string> builtin_airframes();
/// Parses an airframe from JSON text.
[[nodiscard]] Result<Airframe> parse_airframe(const std::string& json_text);
/// Applies the fields present in `json_text` (same format as an airframe file) on top of `base`.
[[nodiscard]] Result<Airframe> override_airframe(Airframe base, const std::string& json_text);
/// A built-in airframe by name, or else a JSON file at that path.
[[nodiscard]] Result<Airframe> load_airframe(const std::string& name_or_path);

}  // namespace ama::sim
