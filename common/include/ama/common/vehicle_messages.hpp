#pragma once
/// The messages between a ground station and a vehicle as plain values: one type per topic of
/// idl/ama.idl (besides the controller and update packages, ama/common/controller.hpp), the same
/// on both sides. ama/wire/adapter.hpp converts each to and from its DDS sample; nothing here
/// depends on DDS.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ama {

/// What the onboard is doing (topic OnboardStatus).
enum class VehicleMode : std::uint8_t { idle, launching, running, updating, fallback, done };
/// The latest phase of the update in progress or done (none: no update).
enum class UpdatePhase : std::uint8_t { none, hot_swapped, old_stopped, reconfigured, new_started };
/// An operator command (topic Command).
enum class OperatorCommand : std::uint8_t { start, abort, hold, land, rtl, resume };
/// The answer to a package or command.
enum class AckResult : std::uint8_t { accepted, rejected, in_progress, failed };

[[nodiscard]] const char* to_string(VehicleMode m);
[[nodiscard]] const char* to_string(UpdatePhase p);
[[nodiscard]] const char* to_string(OperatorCommand c);
[[nodiscard]] const char* to_string(AckResult r);
/// "start", "abort", "hold", "land", "rtl", "resume".
[[nodiscard]] std::optional<OperatorCommand> operator_command_from_string(std::string_view s);
/// An update phase by name: to_string's names, and the names older flight records use
/// ("stopped_old", "started_new").
[[nodiscard]] std::optional<UpdatePhase> update_phase_from_string(std::string_view s);

/// Topic OnboardStatus.
struct VehicleStatus {
  std::string vehicle_id;
  double time = 0;  ///< [s] since the onboard started
  VehicleMode mode = VehicleMode::idle;
  std::string controller_id;  ///< running controller, else the stored one
  std::string controller_hash;
  std::uint32_t controller_state = 0;
  std::string update_id;  ///< last update hot-swapped, empty if none
  UpdatePhase update_phase = UpdatePhase::none;
  std::vector<std::string> bound_modules;
  std::string last_error;
  std::uint64_t last_sequence = 0;  ///< highest package or command sequence number accepted (0: none)
  friend bool operator==(const VehicleStatus&, const VehicleStatus&) = default;
};

/// Topic DiscreteEvent: one executed discrete action or event.
struct VehicleEvent {
  std::string vehicle_id;
  std::uint64_t number = 0;  ///< 0, 1, 2, ... per onboard run
  double time = 0;           ///< [s]
  std::string controller_id;
  std::uint32_t state_before = 0;
  std::uint32_t state_after = 0;
  std::string action;
  bool controllable = false;
  std::array<double, 3> position{};  ///< world frame [m] (x east, y north, z up)
  friend bool operator==(const VehicleEvent&, const VehicleEvent&) = default;
};

/// Topic Telemetry.
struct VehicleTelemetry {
  std::string vehicle_id;
  double time = 0;                             ///< [s]
  std::array<double, 3> position{};            ///< world frame [m]
  std::array<double, 3> velocity{};            ///< world frame [m/s]
  std::array<double, 4> attitude{1, 0, 0, 0};  ///< quaternion w, x, y, z (body to world)
  double battery_pct = 0;                      ///< [%]
  double battery_voltage = 0;                  ///< [V]
  std::string flight_mode;                     ///< e.g. "guided", "rtl", "land"
  bool armed = false;
  bool landed = true;
  friend bool operator==(const VehicleTelemetry&, const VehicleTelemetry&) = default;
};

/// Topic PackageAck: the outcome of a controller, update or module package.
struct PackageAnswer {
  std::string vehicle_id;
  std::uint64_t sequence_number = 0;  ///< of the package answered
  std::string package_id;             ///< controller id, update id or module id
  std::string package_hash;
  AckResult result = AckResult::rejected;
  std::string reason;                ///< why it was rejected; empty when accepted
  std::string detail;                ///< what was done, e.g. the hot-swap's state mapping
  std::uint32_t swap_old_state = 0;  ///< update accepted: the running controller's state at the swap
  std::uint32_t swap_new_state = 0;  ///< update accepted: the update controller's state after beginUpdate
  friend bool operator==(const PackageAnswer&, const PackageAnswer&) = default;
};

/// Topic Command (its signature travels beside it, ama/wire/signing.hpp).
struct CommandMessage {
  std::string vehicle_id;
  std::uint64_t command_id = 0;  ///< the per-vehicle sequence number
  OperatorCommand kind = OperatorCommand::hold;
  std::string argument;
  friend bool operator==(const CommandMessage&, const CommandMessage&) = default;
};

/// Topic CommandAck.
struct CommandAnswer {
  std::string vehicle_id;
  std::uint64_t command_id = 0;
  AckResult result = AckResult::rejected;
  std::string reason;  ///< why it was rejected, or what was done
  friend bool operator==(const CommandAnswer&, const CommandAnswer&) = default;
};

/// A hybrid module package's content: the module's id, its kind, its parameters (a JSON
/// document, SI units) and an optional payload. The onboard checks kind and parameters itself.
struct ModuleContent {
  std::string module_id;
  std::string kind;
  std::string parameters_json = "{}";
  std::vector<std::uint8_t> payload;
  friend bool operator==(const ModuleContent&, const ModuleContent&) = default;
};

/// The content hash of a module package ("sha256:" + hex over id, kind, parameters, payload).
[[nodiscard]] std::string module_content_hash(const ModuleContent& m);

}  // namespace ama
