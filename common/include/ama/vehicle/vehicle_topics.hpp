#pragma once
/// The vehicle link's DDS topics on one participant: what both ends (the simulator's server and the
/// onboard's client) create before their readers and writers.

#include <cstdint>

#include "ama/dds/dds.hpp"
#include "ama/vehicle/vehicle_wire.hpp"

namespace ama::vehicle {

struct VehicleTopics {
  explicit VehicleTopics(std::uint32_t domain)
      : participant(domain),
        command(participant, wire::kCommandTopic, ama_vehicle_wire_VehicleCommand_desc, dds::Profile::command),
        heartbeat(participant, wire::kHeartbeatTopic, ama_vehicle_wire_VehicleHeartbeat_desc, dds::Profile::stream),
        state(participant, wire::kStateTopic, ama_vehicle_wire_VehicleState_desc, dds::Profile::stream),
        notification(participant, wire::kNotificationTopic, ama_vehicle_wire_VehicleNotification_desc,
                     dds::Profile::log),
        camera(participant, wire::kCameraTopic, ama_vehicle_wire_CameraFrame_desc, dds::Profile::stream) {}
  dds::Participant participant;
  dds::Topic<ama_vehicle_wire_VehicleCommand> command;
  dds::Topic<ama_vehicle_wire_VehicleHeartbeat> heartbeat;
  dds::Topic<ama_vehicle_wire_VehicleState> state;
  dds::Topic<ama_vehicle_wire_VehicleNotification> notification;
  dds::Topic<ama_vehicle_wire_CameraFrame> camera;
};

}  // namespace ama::vehicle
