#pragma once
/// Hybrid modules: the layer between the controller's discrete actions and events and the vehicle.
/// A module performs the actions bound to it (through the vehicle link only) and reports events.
/// Modules are created from packages (kind + JSON parameters + optional payload) by a registry.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/vehicle/vehicle_link.hpp"

namespace ama::onboard {

/// The location an iterator module offers next (a cell number); shared by the iterator, the
/// region sensors and the motion module (`go[next]`).
struct IteratorCursor {
  std::optional<std::uint32_t> next;
};

/// What a module sees and uses during one tick of the runtime.
class ModuleContext {
 public:
  ModuleContext(vehicle::VehicleLink& link, vehicle::CommandId& next_command_id, IteratorCursor& cursor)
      : link_(&link), next_command_id_(&next_command_id), cursor_(&cursor) {}

  [[nodiscard]] double time() const { return state_.time; }
  [[nodiscard]] const vehicle::VehicleState& state() const { return state_; }
  [[nodiscard]] const std::vector<vehicle::VehicleNotification>& notifications() const { return notifications_; }
  /// The camera frame that arrived this tick, if any.
  [[nodiscard]] const std::optional<vehicle::CameraFrame>& frame() const { return frame_; }
  [[nodiscard]] IteratorCursor& cursor() { return *cursor_; }
  /// Sends `command` with a fresh id and returns the id.
  vehicle::CommandId send(vehicle::VehicleCommand command) {
    command.id = (*next_command_id_)++;
    link_->send(command);
    return command.id;
  }

  /// The runtime refreshes the observations at the start of every tick.
  void observe(vehicle::VehicleState state, std::vector<vehicle::VehicleNotification> notifications,
               std::optional<vehicle::CameraFrame> frame) {
    state_ = state;
    notifications_ = std::move(notifications);
    frame_ = std::move(frame);
  }

  /// The notification about `id` of kind `kind` received this tick, if any.
  [[nodiscard]] const vehicle::VehicleNotification* find(vehicle::CommandId id, vehicle::NotificationKind kind) const;

 private:
  vehicle::VehicleLink* link_;
  vehicle::CommandId* next_command_id_;
  IteratorCursor* cursor_;
  vehicle::VehicleState state_;
  std::vector<vehicle::VehicleNotification> notifications_;
  std::optional<vehicle::CameraFrame> frame_;
};

/// What a module reports from one poll: events (in the module's vocabulary) and faults.
struct ModuleOutput {
  std::vector<std::string> events;
  std::vector<std::string> faults;
};

/// Outcome of starting an action.
struct StartResult {
  bool ok = true;
  std::string fault;  ///< why not, when !ok
  /// Events known at once (e.g. an iterator answering has_next); reported like polled ones.
  std::vector<std::string> events;
  /// The events one of which poll() will report when the action ends (empty: the action ends at
  /// once, or its end is not reported). The runtime uses them to wait for an action whose end
  /// the controller does not model (see docs/onboard.md, "Actions that take time").
  std::vector<std::string> completions;
  static StartResult started() { return {}; }
  static StartResult until(std::vector<std::string> completions) { return {true, {}, {}, std::move(completions)}; }
  static StartResult failed(std::string why) { return {false, std::move(why), {}, {}}; }
  static StartResult answered(std::string event) { return {true, {}, {std::move(event)}, {}}; }
};

/// A hybrid module. Never throws for flight outcomes; faults are reported.
class Module {
 public:
  virtual ~Module() = default;
  Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  /// Whether `action` (module vocabulary, e.g. "go[3]") is one this module performs.
  [[nodiscard]] virtual bool performs(std::string_view action) const = 0;
  /// Starts `action`; completion is reported later by poll() as an event.
  virtual StartResult start(std::string_view action, ModuleContext& context) = 0;
  /// Observes the tick's state, notifications and frame; appends events and faults.
  virtual void poll(ModuleContext& context, ModuleOutput& out) = 0;
  /// Called when the module joins / leaves the hybrid control layer.
  virtual void on_bind(ModuleContext& /*context*/) {}
  virtual void on_unbind(ModuleContext& /*context*/) {}
};

/// A module package as stored ahead of time: `id` is the name bindings use, `kind` selects the
/// implementation, `parameters` configure it.
struct ModulePackage {
  std::string id;
  std::string kind;
  nlohmann::json parameters = nlohmann::json::object();
  std::vector<std::uint8_t> payload;
};

/// {"id", "kind", "parameters", "payload" (optional, base64 not supported: array of bytes)}.
[[nodiscard]] Result<ModulePackage> module_package_from_json(std::string_view text);
[[nodiscard]] std::string module_package_to_json(const ModulePackage& p);

/// Creates a module from its package; fails on bad parameters.
using ModuleFactory = std::function<Result<std::unique_ptr<Module>>(const ModulePackage&)>;

/// Module kinds by name.
class ModuleRegistry {
 public:
  void add(std::string kind, ModuleFactory factory) { factories_[std::move(kind)] = std::move(factory); }
  [[nodiscard]] bool has(const std::string& kind) const { return factories_.count(kind) != 0; }
  [[nodiscard]] Result<std::unique_ptr<Module>> create(const ModulePackage& p) const;
  [[nodiscard]] std::vector<std::string> kinds() const;

 private:
  std::map<std::string, ModuleFactory> factories_;
};

/// The built-in kinds: grid_motion, flight, spin, gimbal, gripper, iterator, region_sensor,
/// battery_monitor, safety. (red_detector is added by register_vision_modules, ama_onboard_vision.)
[[nodiscard]] ModuleRegistry builtin_module_registry();

/// Names like "go[3]", "go[2][5]", "go.3", "grab.p1": the base and its indices.
struct IndexedName {
  std::string base;
  std::vector<std::string> indices;
  bool dotted = false;  ///< "a.b" rather than "a[b]"
};
[[nodiscard]] IndexedName parse_indexed(std::string_view name);
/// `base` with `indices` in the same notation as `like`.
[[nodiscard]] std::string format_indexed(const std::string& base, const std::vector<std::string>& indices, bool dotted);

}  // namespace ama::onboard
