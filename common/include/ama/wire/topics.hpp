#pragma once
/// Topic names and their QoS profiles (ARCHITECTURE.md, "DDS topics"). One domain per fleet;
/// every topic is keyed by vehicle id.

#include <string>

#include "ama.h"
#include "ama/dds/dds.hpp"

namespace ama::wire {

struct TopicSpec {
  const char* name;
  dds::Profile profile;
};

inline constexpr TopicSpec kControllerTopic{"ama_controller", dds::Profile::package};
inline constexpr TopicSpec kUpdateTopic{"ama_update", dds::Profile::package};
inline constexpr TopicSpec kModuleTopic{"ama_module", dds::Profile::package};
inline constexpr TopicSpec kPackageAckTopic{"ama_package_ack", dds::Profile::package};
inline constexpr TopicSpec kCommandTopic{"ama_command", dds::Profile::command};
inline constexpr TopicSpec kCommandAckTopic{"ama_command_ack", dds::Profile::command};
inline constexpr TopicSpec kStatusTopic{"ama_status", dds::Profile::state};
inline constexpr TopicSpec kEventTopic{"ama_event", dds::Profile::log};
inline constexpr TopicSpec kTelemetryTopic{"ama_telemetry", dds::Profile::stream};

/// The DDS partition of one vehicle: every topic to and from vehicle `vehicle_id` is written and
/// read there, so that DDS Security permissions can name what each identity may publish
/// (deploy/security/make-pki.sh).
inline std::string vehicle_partition(const std::string& vehicle_id) { return "vehicle." + vehicle_id; }

/// Whether `id` can name a vehicle: 1 to 64 of [A-Za-z0-9_-] (it becomes part of a partition name,
/// where `*`, `?` and `.` would mean something else).
inline bool valid_vehicle_id(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return false;
  return true;
}

/// Creates the topic `spec` of type T on `p`.
template <class T>
dds::Topic<T> make_topic(dds::Participant& p, const TopicSpec& spec, const dds_topic_descriptor_t& desc) {
  return dds::Topic<T>(p, spec.name, desc, spec.profile);
}

/// Every topic of the fleet on one participant: what the ground station and the onboard process
/// (each end reading some and writing the others) create before their readers and writers.
struct FleetTopics {
  explicit FleetTopics(std::uint32_t domain)
      : participant(domain),
        controller(
            make_topic<ama_wire_ControllerPackage>(participant, kControllerTopic, ama_wire_ControllerPackage_desc)),
        update(make_topic<ama_wire_UpdatePackage>(participant, kUpdateTopic, ama_wire_UpdatePackage_desc)),
        module(make_topic<ama_wire_ModulePackage>(participant, kModuleTopic, ama_wire_ModulePackage_desc)),
        command(make_topic<ama_wire_Command>(participant, kCommandTopic, ama_wire_Command_desc)),
        command_ack(make_topic<ama_wire_CommandAck>(participant, kCommandAckTopic, ama_wire_CommandAck_desc)),
        package_ack(make_topic<ama_wire_PackageAck>(participant, kPackageAckTopic, ama_wire_PackageAck_desc)),
        status(make_topic<ama_wire_OnboardStatus>(participant, kStatusTopic, ama_wire_OnboardStatus_desc)),
        event(make_topic<ama_wire_DiscreteEvent>(participant, kEventTopic, ama_wire_DiscreteEvent_desc)),
        telemetry(make_topic<ama_wire_Telemetry>(participant, kTelemetryTopic, ama_wire_Telemetry_desc)) {}
  dds::Participant participant;
  dds::Topic<ama_wire_ControllerPackage> controller;
  dds::Topic<ama_wire_UpdatePackage> update;
  dds::Topic<ama_wire_ModulePackage> module;
  dds::Topic<ama_wire_Command> command;
  dds::Topic<ama_wire_CommandAck> command_ack;
  dds::Topic<ama_wire_PackageAck> package_ack;
  dds::Topic<ama_wire_OnboardStatus> status;
  dds::Topic<ama_wire_DiscreteEvent> event;
  dds::Topic<ama_wire_Telemetry> telemetry;
};

}  // namespace ama::wire
