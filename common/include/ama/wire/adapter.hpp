#pragma once
/// The one adapter between the wire (idlc-generated C types of idl/ama.idl) and common value types.
/// Outgoing messages own the storage their C struct points into; incoming messages are
/// validated and converted, never trusted.

#include <cstdint>
#include <string>
#include <vector>

#include "ama.h"
#include "ama/common/controller.hpp"
#include "ama/common/result.hpp"
#include "ama/common/vehicle_messages.hpp"

namespace ama::wire {

inline constexpr std::uint32_t kSchemaVersion = ama_wire_SCHEMA_VERSION;
/// Upper bounds a received package must respect before anything is allocated for it.
/// (Controller sizes: ama::check_controller_size, the same check as for controller files.)
inline constexpr std::uint64_t kMaxStates = kMaxControllerStates;
inline constexpr std::uint32_t kMaxModulePayload = 1u << 26;  ///< [bytes]

/// Points a wire string field at a std::string that outlives the message.
inline char* wire_str(const std::string& s) { return const_cast<char*>(s.c_str()); }
/// A wire string as std::string (null treated as empty).
inline std::string from_wire_str(const char* s) { return s ? std::string(s) : std::string(); }

/// A controller body as stated by a document, not validated (for sending content as it is,
/// e.g. to test a vehicle's own checks).
struct RawBody {
  std::string id, name, hash;
  std::vector<std::pair<std::string, bool>> actions;
  std::uint32_t num_states = 0;
  std::uint32_t initial_state = 0;
  std::vector<ama_wire_Transition> transitions;
};

/// Storage behind one ama_wire_ControllerBody.
class BodyStorage {
 public:
  BodyStorage() = default;
  explicit BodyStorage(const Controller& c);
  explicit BodyStorage(RawBody raw);
  BodyStorage(const BodyStorage&) = delete;
  BodyStorage& operator=(const BodyStorage&) = delete;
  [[nodiscard]] const ama_wire_ControllerBody& body() const { return body_; }

 private:
  std::string id_, name_, hash_;
  std::vector<std::string> action_names_;
  std::vector<ama_wire_Action> actions_;
  std::vector<ama_wire_Transition> transitions_;
  std::vector<std::string> binding_strings_;
  std::vector<ama_wire_Binding> bindings_;
  ama_wire_ControllerBody body_{};
};

/// Storage behind a sequence<string>.
class StringSeq {
 public:
  StringSeq() = default;
  explicit StringSeq(std::vector<std::string> v);
  StringSeq(const StringSeq&) = delete;
  StringSeq& operator=(const StringSeq&) = delete;
  [[nodiscard]] dds_sequence_string seq() const;

 private:
  std::vector<std::string> values_;
  std::vector<char*> ptrs_;
};

class OutgoingControllerPackage {
 public:
  OutgoingControllerPackage(const Controller& c, std::string vehicle_id, std::uint64_t sequence_number,
                            std::vector<std::string> modules = {}, bool replace = false);
  OutgoingControllerPackage(RawBody raw, std::string vehicle_id, std::uint64_t sequence_number);
  [[nodiscard]] const ama_wire_ControllerPackage& message() const { return msg_; }

 private:
  void fill(std::uint64_t sequence_number);
  std::string vehicle_id_;
  BodyStorage body_;
  StringSeq modules_;
  ama_wire_ControllerPackage msg_{};
};

struct ReceivedControllerPackage {
  std::string vehicle_id;
  std::uint64_t sequence_number = 0;
  Controller controller;
  std::vector<std::string> modules;
  /// Replace the controller in flight: the vehicle hands over to the fallback (hold, return to
  /// launch, land) and starts this one from its initial state on the ground.
  bool replace = false;
};

/// Validates a received controller package: schema version, sizes, every index in range,
/// hash equal to the content's hash.
[[nodiscard]] Result<ReceivedControllerPackage> from_wire(const ama_wire_ControllerPackage& m);

class OutgoingUpdatePackage {
 public:
  OutgoingUpdatePackage(const ControllerUpdate& u, std::string vehicle_id, std::uint64_t sequence_number);
  [[nodiscard]] const ama_wire_UpdatePackage& message() const { return msg_; }

 private:
  std::string vehicle_id_, update_id_, old_id_, old_hash_;
  BodyStorage body_;
  std::vector<std::uint32_t> state_map_;
  StringSeq bind_, unbind_;
  ama_wire_UpdatePackage msg_{};
};

struct ReceivedUpdatePackage {
  std::string vehicle_id;
  std::uint64_t sequence_number = 0;
  ControllerUpdate update;
};

[[nodiscard]] Result<ReceivedUpdatePackage> from_wire(const ama_wire_UpdatePackage& m);

class OutgoingModulePackage {
 public:
  OutgoingModulePackage(ModuleContent m, std::string vehicle_id, std::uint64_t sequence_number);
  OutgoingModulePackage(const OutgoingModulePackage&) = delete;
  OutgoingModulePackage& operator=(const OutgoingModulePackage&) = delete;
  [[nodiscard]] const ama_wire_ModulePackage& message() const { return msg_; }
  [[nodiscard]] const ModuleContent& content() const { return content_; }

 private:
  std::string vehicle_id_;
  ModuleContent content_;
  ama_wire_ModulePackage msg_{};
};

struct ReceivedModulePackage {
  std::string vehicle_id;
  std::uint64_t sequence_number = 0;
  ModuleContent module;
};

/// Validates a received module package: schema version, a non-empty id and kind, bounded sizes.
[[nodiscard]] Result<ReceivedModulePackage> from_wire(const ama_wire_ModulePackage& m);

// ------------------------------------------------------------------ status, events, telemetry, acks, commands
// One conversion each way per topic. Incoming samples are checked: schema version first (a
// vehicle or station of another version is named in the failure), then the content.

/// "schema version N (this side speaks M)" when `version` is not kSchemaVersion, else empty.
[[nodiscard]] std::string schema_problem(std::uint32_t version);

class OutgoingStatus {
 public:
  explicit OutgoingStatus(VehicleStatus s);
  OutgoingStatus(const OutgoingStatus&) = delete;
  OutgoingStatus& operator=(const OutgoingStatus&) = delete;
  [[nodiscard]] const ama_wire_OnboardStatus& message() const { return msg_; }

 private:
  VehicleStatus value_;
  StringSeq bound_;
  ama_wire_OnboardStatus msg_{};
};
[[nodiscard]] Result<VehicleStatus> from_wire(const ama_wire_OnboardStatus& m);

class OutgoingEvent {
 public:
  explicit OutgoingEvent(VehicleEvent e);
  OutgoingEvent(const OutgoingEvent&) = delete;
  OutgoingEvent& operator=(const OutgoingEvent&) = delete;
  [[nodiscard]] const ama_wire_DiscreteEvent& message() const { return msg_; }

 private:
  VehicleEvent value_;
  ama_wire_DiscreteEvent msg_{};
};
[[nodiscard]] Result<VehicleEvent> from_wire(const ama_wire_DiscreteEvent& m);

class OutgoingTelemetry {
 public:
  explicit OutgoingTelemetry(VehicleTelemetry t);
  OutgoingTelemetry(const OutgoingTelemetry&) = delete;
  OutgoingTelemetry& operator=(const OutgoingTelemetry&) = delete;
  [[nodiscard]] const ama_wire_Telemetry& message() const { return msg_; }

 private:
  VehicleTelemetry value_;
  ama_wire_Telemetry msg_{};
};
[[nodiscard]] Result<VehicleTelemetry> from_wire(const ama_wire_Telemetry& m);

class OutgoingPackageAck {
 public:
  explicit OutgoingPackageAck(PackageAnswer a);
  OutgoingPackageAck(const OutgoingPackageAck&) = delete;
  OutgoingPackageAck& operator=(const OutgoingPackageAck&) = delete;
  [[nodiscard]] const ama_wire_PackageAck& message() const { return msg_; }

 private:
  PackageAnswer value_;
  ama_wire_PackageAck msg_{};
};
[[nodiscard]] Result<PackageAnswer> from_wire(const ama_wire_PackageAck& m);

class OutgoingCommandAck {
 public:
  explicit OutgoingCommandAck(CommandAnswer a);
  OutgoingCommandAck(const OutgoingCommandAck&) = delete;
  OutgoingCommandAck& operator=(const OutgoingCommandAck&) = delete;
  [[nodiscard]] const ama_wire_CommandAck& message() const { return msg_; }

 private:
  CommandAnswer value_;
  ama_wire_CommandAck msg_{};
};
[[nodiscard]] Result<CommandAnswer> from_wire(const ama_wire_CommandAck& m);

/// An outgoing command; the sample is mutable so that it can be numbered and signed
/// (ama/wire/signing.hpp) before it is written.
class OutgoingCommand {
 public:
  explicit OutgoingCommand(CommandMessage c);
  OutgoingCommand(const OutgoingCommand&) = delete;
  OutgoingCommand& operator=(const OutgoingCommand&) = delete;
  [[nodiscard]] ama_wire_Command& message() { return msg_; }

 private:
  CommandMessage value_;
  ama_wire_Command msg_{};
};
/// Checks schema version and kind (signature and sequence number are the receiver's guard's).
[[nodiscard]] Result<CommandMessage> from_wire(const ama_wire_Command& m);

/// Reads a controller document's fields without validating them (see RawBody).
[[nodiscard]] Result<RawBody> raw_body_from_json(std::string_view text);

/// Converts a received controller body (shared by controller and update packages).
[[nodiscard]] Result<Controller> body_from_wire(const ama_wire_ControllerBody& b);

}  // namespace ama::wire
