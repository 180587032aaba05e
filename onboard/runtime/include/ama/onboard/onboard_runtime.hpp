#pragma once
/// The onboard runtime: Enactor + Update Manager + Fallback Manager + Module Loader over one
/// VehicleLink, advanced by step() in fixed ticks of vehicle time (in lockstep with a simulator,
/// or paced by the wall clock of a real vehicle link). Records the event log and the trajectory.
/// No DDS, no threads; deterministic for a deterministic vehicle link.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/onboard/enactor.hpp"
#include "ama/onboard/fallback_manager.hpp"
#include "ama/onboard/module_loader.hpp"
#include "ama/onboard/update_manager.hpp"
#include "ama/vehicle/vehicle_link.hpp"

namespace ama::onboard {

enum class LogKind : std::uint8_t {
  deployed,          ///< a controller was deployed
  action,            ///< a controllable action was issued
  event,             ///< an uncontrollable event was taken
  unexpected_event,  ///< an event the current state does not enable
  ignored_event,     ///< a module event with no binding to that module in the running controller
  completed,         ///< a module ended an action whose end the controller does not model
  hot_swap,          ///< an update was accepted and beginUpdate applied
  update_rejected,   ///< an update was refused (detail: the reason)
  phase,             ///< stopOldSpec / reconfigure / startNewSpec happened (label: the phase)
  reconfigured,      ///< the Module Loader bound / unbound modules (detail: which)
  module_fault,      ///< a module could not perform its action
  fallback,          ///< the fallback controller took over (detail: why)
  vehicle_failsafe,  ///< the autopilot reported a failsafe
  finished,          ///< the controller has no transition left and the vehicle is on the ground
};
[[nodiscard]] const char* to_string(LogKind k);

struct LogEntry {
  double time = 0.0;  ///< [s] vehicle time
  LogKind kind = LogKind::action;
  std::string controller_id;
  StateId state_before = 0;
  StateId state_after = 0;
  std::string label;   ///< action or event name, phase name
  std::string module;  ///< module involved, if any
  std::string detail;
  std::array<double, 3> position{};  ///< ENU [m]
};

/// Which part of the mission a trajectory sample belongs to (for the three-colour plot).
enum class Segment : std::uint8_t { old_mission, update, new_mission, fallback };
[[nodiscard]] const char* to_string(Segment s);

struct TrajectorySample {
  double time = 0.0;                 ///< [s]
  std::array<double, 3> position{};  ///< ENU [m]
  Segment segment = Segment::old_mission;
  double battery_pct = 100.0;  ///< remaining charge [%]
};

struct RuntimeOptions {
  double tick_s = 0.05;                       ///< simulated time per step() [s]
  std::size_t max_transitions_per_tick = 64;  ///< bound on enactor steps in one tick
  double trajectory_period_s = 0.25;          ///< [s] between trajectory samples
  /// Zero-time loop guard: more discrete steps (actions and events) than this within one second of
  /// simulated time, with no command completed by the vehicle in that second, hand over to the
  /// fallback (a controller cycling through actions that take no time). 0 turns the guard off.
  std::size_t max_steps_per_second = 200;
  EnactorOptions enactor;
  UpdateVocabulary vocabulary;
};

/// The default fallback's module: the safety module, holding 3 s.
[[nodiscard]] std::vector<ModulePackage> default_fallback_modules();

struct RuntimeStatus {
  double time = 0.0;  ///< [s]
  bool deployed = false;
  ControllerId controller_id;
  StateId state = 0;
  bool finished = false;
  std::optional<FallbackActivation> fallback;
  std::optional<UpdateProgress> update;
  Segment segment = Segment::old_mission;
  std::vector<std::string> bound_modules;
  /// Modules performing an action whose end the controller does not model: until they report
  /// it, no controllable action is issued (events are still taken).
  std::vector<std::string> awaited_modules;
  std::string last_error;
};

class OnboardRuntime {
 public:
  OnboardRuntime(vehicle::VehicleLink& link, ModuleRegistry registry = builtin_module_registry(),
                 RuntimeOptions options = {}, Controller fallback = default_fallback_controller(),
                 std::vector<ModulePackage> fallback_modules = default_fallback_modules());

  /// Stores a module package for later binding (deploy or reconfigure).
  Result<bool> store_module(ModulePackage package);
  /// The checks of store_module() without storing.
  [[nodiscard]] Result<bool> check_module(const ModulePackage& package) const { return loader_.check(package); }
  /// Starts `controller` at its initial state with the modules its bindings name (all must be
  /// stored); replaces whatever ran, fallback included. Fails, changing nothing, otherwise.
  Result<bool> deploy(Controller controller);
  /// An update accepted against the running controller: validated, C_u's binding table built.
  struct AcceptedRuntimeUpdate {
    AcceptedUpdate update;
    BindingTable table;
  };
  struct RuntimeAcceptance {
    UpdateDecision decision;
    std::optional<AcceptedRuntimeUpdate> update;
  };
  /// Validates `update` against the running controller, once and completely (work proportional
  /// to the sizes); a refusal is logged, nothing else changes.
  RuntimeAcceptance accept_update(ControllerUpdate update);
  /// Hot-swaps an accepted update in (O(1): pointers and one state; step() is never in the middle
  /// of an event when this is called). Refused, logged, when the running controller changed since
  /// the acceptance.
  UpdateDecision apply_update(AcceptedRuntimeUpdate update);
  /// accept_update() then apply_update().
  UpdateDecision submit_update(ControllerUpdate update);
  /// Operator abort: the fallback controller takes over.
  void abort(std::string why);

  /// One tick: observe the vehicle, poll modules, queue their events, enact until nothing is left
  /// to do, send the heartbeat, advance the vehicle by tick_s.
  void step();
  /// Steps for `seconds` of simulated time.
  void run_for(double seconds);
  /// Steps until `done()` holds (checked after each step) or `timeout` [s] passes; returns done().
  template <class F>
  bool run_until(F&& done, double timeout) {
    const double until = time_ + timeout;
    while (time_ < until) {
      step();
      if (done()) return true;
    }
    return false;
  }

  [[nodiscard]] const std::vector<LogEntry>& log() const { return log_; }
  [[nodiscard]] const std::vector<TrajectorySample>& trajectory() const { return trajectory_; }
  [[nodiscard]] RuntimeStatus status() const;
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] const Enactor* enactor() const { return enactor_.get(); }
  [[nodiscard]] const ModuleLoader& loader() const { return loader_; }
  [[nodiscard]] const IteratorCursor& cursor() const { return cursor_; }

 private:
  void observe();
  void accept_event(const std::string& module, const std::string& name);
  void enact();
  void dispatch(const EnactorStep& s);
  void engage_fallback(FallbackReason reason, std::string detail);
  /// Counts one discrete step for the zero-time loop guard; true when the guard engaged the fallback.
  bool count_step();
  void add_log(LogKind kind, StateId before, StateId after, std::string label, std::string module = {},
               std::string detail = {});

  vehicle::VehicleLink& link_;
  RuntimeOptions options_;
  ModuleLoader loader_;
  FallbackManager fallback_;
  UpdateManager updates_;
  std::unique_ptr<Enactor> enactor_;
  BindingTable table_;
  vehicle::CommandId next_command_id_ = 1;
  IteratorCursor cursor_;
  ModuleContext context_;
  std::vector<ModuleReport> reports_;
  std::vector<LogEntry> log_;
  std::vector<TrajectorySample> trajectory_;
  double time_ = 0.0;
  double next_sample_ = 0.0;
  /// Times of the discrete steps since the vehicle last completed a command (zero-time loop guard).
  std::vector<double> burst_;
  Segment segment_ = Segment::old_mission;
  bool finished_ = false;
  std::string last_error_;
  /// module -> the events that will end its current action, for actions whose end the running
  /// controller does not model.
  std::map<std::string, std::vector<std::string>> awaited_;
};

/// JSON forms of the log and trajectory (for files and the status topic).
[[nodiscard]] nlohmann::json to_json(const LogEntry& e);
[[nodiscard]] nlohmann::json to_json(const TrajectorySample& s);
/// One readable line: "12.350 action go[3] 4->5 (Patrol@..) motion at (10.0, 20.0, 5.0)".
[[nodiscard]] std::string format_log_entry(const LogEntry& e);

}  // namespace ama::onboard
