#pragma once
/// The adapter between the vehicle link's value types and the idlc-generated C types of
/// idl/vehicle.idl. Outgoing messages point into the values they were made from (which must
/// outlive them); incoming messages are validated, never trusted.

#include <cstdint>
#include <string>

#include "ama/common/result.hpp"
#include "ama/vehicle/vehicle_link.hpp"
#include "vehicle.h"

namespace ama::vehicle::wire {

inline constexpr std::uint32_t kSchemaVersion = ama_vehicle_wire_SCHEMA_VERSION;
inline constexpr std::uint32_t kMaxFrameSide = 8192;  ///< [px]

inline constexpr const char* kCommandTopic = "ama_vehicle_command";
inline constexpr const char* kHeartbeatTopic = "ama_vehicle_heartbeat";
inline constexpr const char* kStateTopic = "ama_vehicle_state";
inline constexpr const char* kNotificationTopic = "ama_vehicle_notification";
inline constexpr const char* kCameraTopic = "ama_vehicle_camera";

[[nodiscard]] ama_vehicle_wire_VehicleCommand to_wire(const vehicle::VehicleCommand& c, const std::string& vehicle_id);
[[nodiscard]] Result<vehicle::VehicleCommand> from_wire(const ama_vehicle_wire_VehicleCommand& m);

[[nodiscard]] ama_vehicle_wire_VehicleState to_wire(const vehicle::VehicleState& s, const std::string& vehicle_id);
[[nodiscard]] Result<vehicle::VehicleState> from_wire(const ama_vehicle_wire_VehicleState& m);

[[nodiscard]] ama_vehicle_wire_VehicleNotification to_wire(const vehicle::VehicleNotification& n,
                                                           const std::string& vehicle_id, std::uint64_t number);
[[nodiscard]] Result<vehicle::VehicleNotification> from_wire(const ama_vehicle_wire_VehicleNotification& m);

[[nodiscard]] ama_vehicle_wire_CameraFrame to_wire(const vehicle::CameraFrame& f, const std::string& vehicle_id);
[[nodiscard]] Result<vehicle::CameraFrame> from_wire(const ama_vehicle_wire_CameraFrame& m);

}  // namespace ama::vehicle::wire
