#pragma once
/// The world: a flat ground plane (z = 0) with a generated texture, placed objects, wind, and the
/// vehicles that start in it. Loaded from a JSON world file (`sim/worlds/*.json`).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/sim/wind.hpp"

namespace ama::sim {

enum class ObjectKind {
  red_object,  ///< a red disk on the ground (search and rescue target)
  obstacle,    ///< a grey box standing on the ground; collides
  no_fly,      ///< a marked polygon painted on the ground
  payload,     ///< a small blue box the gripper can pick up
};

struct WorldObject {
  std::string id;
  ObjectKind kind = ObjectKind::red_object;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre of the base, ENU [m]
  double radius = 1.0;                                 ///< red_object [m]
  Eigen::Vector3d size{1.0, 1.0, 1.0};                 ///< obstacle / payload box [m]
  double mass = 0.2;                                   ///< payload [kg]
  std::string type;                                    ///< payload type a grab can ask for
  std::vector<Eigen::Vector2d> polygon;                ///< no_fly corners, ENU [m]
};

struct VehicleSpec {
  std::string id = "uav1";
  std::string airframe = "large_quad";
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  ///< launch point on the ground, ENU [m]
  double yaw = 0.0;                                ///< initial heading [rad]
};

struct WorldSpec {
  Eigen::Vector2d ground_min{-250.0, -250.0};  ///< ground rectangle, ENU [m]
  Eigen::Vector2d ground_max{250.0, 250.0};
  std::uint64_t texture_seed = 1;
  double texture_resolution = 0.5;  ///< [m/px]; coarsened so the texture stays <= 2048 px a side
  WindSpec wind;
  std::vector<WorldObject> objects;
  std::vector<VehicleSpec> vehicles;  ///< may be empty: the caller adds vehicles
};

/// Parses a world file. Fields: see docs/simulator.md.
[[nodiscard]] Result<WorldSpec> parse_world(const std::string& json_text);
[[nodiscard]] Result<WorldSpec> load_world(const std::string& path);

}  // namespace ama::sim
