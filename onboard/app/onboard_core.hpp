#pragma once
/// The onboard process without its DDS side: the lockstep runtime over a vehicle link, the
/// launch before a controller that does not take off by itself, durable storage of the accepted
/// controller, of the updates hot-swapped on top of it and of module packages, package handling
/// (deploy, update, module, command) with replies for the acks, and the status the node publishes.
/// One thread; deterministic for a deterministic vehicle link.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/vehicle_messages.hpp"
#include "ama/onboard/controller_store.hpp"
#include "ama/onboard/onboard_runtime.hpp"
#include "ama/vehicle/vehicle_link.hpp"

namespace ama::onboard {

/// The answer to one package or command (becomes a PackageAck or CommandAck).
struct Reply {
  bool accepted = false;
  std::string reason;  ///< why not, when rejected
  std::string detail;  ///< what was done
  StateId swap_old_state = 0;
  StateId swap_new_state = 0;
  static Reply ok(std::string detail = {}) { return {true, {}, std::move(detail), 0, 0}; }
  static Reply refused(std::string reason) { return {false, std::move(reason), {}, 0, 0}; }
};

struct CoreStatus {
  double time = 0.0;  ///< [s] vehicle time
  VehicleMode mode = VehicleMode::idle;
  std::string controller_id;  ///< running controller, else the stored one
  std::string controller_hash;
  StateId state = 0;
  std::string update_id;
  std::optional<UpdatePhase> update_phase;  ///< the latest phase of the update in progress or done
  std::vector<std::string> bound_modules;
  std::string last_error;
  friend bool operator==(const CoreStatus&, const CoreStatus&) = default;
};

struct CoreOptions {
  RuntimeOptions runtime;
  /// Launch altitude [m] when no grid_motion module of the controller gives one.
  double default_launch_altitude = 10.0;
};

/// The module kinds the onboard process knows: the built-in ones and the OpenCV red detector.
[[nodiscard]] ModuleRegistry onboard_module_registry();

class OnboardCore {
 public:
  /// `state_dir` holds controller.bin, the updates hot-swapped on top of it (update.bin,
  /// update-2.bin, ...) and modules/<id>.json (ControllerStore); all are loaded again.
  OnboardCore(vehicle::VehicleLink& link, std::filesystem::path state_dir, CoreOptions options = {});
  /// No vehicle attached: packages are checked and stored as with one (a deployed controller is
  /// stored, not started), updates and commands are refused, nothing flies.
  explicit OnboardCore(std::filesystem::path state_dir, CoreOptions options = {});
  ~OnboardCore();
  OnboardCore(const OnboardCore&) = delete;
  OnboardCore& operator=(const OnboardCore&) = delete;

  /// A validated controller: every module its bindings name must be stored. Refused while the
  /// vehicle is flying (airborne, or launching) unless `replace`: then it is stored and the vehicle
  /// hands over to the fallback (hold, return to launch, land) and starts it once on the ground.
  /// On the ground it is stored durably and started: at once when it takes off by itself (has a
  /// `takeoff` action), otherwise after a launch (arm, take off to the altitude of its grid_motion
  /// module); a grid_motion module with a `start_cell` refuses a launch point outside that cell.
  /// The stored updates, which belong to the controller it replaces, are removed.
  Reply deploy(Controller controller, bool replace = false);
  /// An update package: accepted only against the running controller (id, hash, f total) while
  /// its mission goes on (refused once the vehicle is back on the ground after flying it); then
  /// hot-swapped between two events and stored durably after the updates the running controller
  /// already has (a failure to store is reported; the swap stands). A rejected update keeps the
  /// running controller.
  Reply update(ControllerUpdate update);
  /// A module package: checked (kind known, parameters valid), stored durably, acked.
  Reply store_module(const ama::ModuleContent& module);
  /// START starts the stored controller (after a launch when needed) and, as soon as it runs,
  /// hot-swaps the stored updates in order from its initial state: the mission in force resumes.
  Reply command(OperatorCommand command, const std::string& argument = {});
  /// After a restart of the onboard process: flies the stored mission again (the stored controller
  /// and its updates, as START). On the ground at once; in the air (the vehicle flew on while the
  /// process was down, its state in the controller unknown) it first returns home and lands.
  Reply resume_stored();

  /// One tick of the runtime (and of the launch, when one is under way); nothing without a vehicle.
  void step();
  /// False when made without a vehicle.
  [[nodiscard]] bool attached() const { return attached_; }

  [[nodiscard]] CoreStatus status() const;
  [[nodiscard]] const OnboardRuntime& runtime() const { return *runtime_; }
  [[nodiscard]] vehicle::VehicleState vehicle_state() const;
  /// The stored controller found at start-up, if any (it is not flown until deployed again or START).
  [[nodiscard]] const std::optional<Controller>& stored_controller() const { return stored_; }
  /// The stored updates on top of the stored controller, in the order they were hot-swapped (each
  /// replaces the controller of the one before it); START resumes them all.
  [[nodiscard]] const std::vector<ControllerUpdate>& stored_updates() const { return updates_; }
  /// The last stored update (the mission in force), if any.
  [[nodiscard]] std::optional<ControllerUpdate> stored_update() const {
    return updates_.empty() ? std::nullopt : std::optional<ControllerUpdate>(updates_.back());
  }
  /// Why the stored controller, a stored update or a stored module could not be loaded at start-up
  /// (empty if fine).
  [[nodiscard]] const std::vector<std::string>& load_errors() const { return load_errors_; }
  /// What start-up cleaned away (not errors): temporary files of writes a kill interrupted, and the
  /// previous controller's updates left by an interrupted deploy.
  [[nodiscard]] const std::vector<std::string>& load_notes() const { return load_notes_; }

 private:
  class LaunchLink;
  class NoVehicle;
  OnboardCore(std::unique_ptr<vehicle::VehicleLink> own, vehicle::VehicleLink* link, std::filesystem::path state_dir,
              CoreOptions options);
  void load_stored();
  std::optional<std::string> missing_module(const Controller& c) const;
  /// What the vehicle is flying ("flying X (state s)", "launching X", ...), if it is airborne or launching.
  std::optional<std::string> flying() const;
  /// Why `c` cannot start from where the vehicle is (its grid_motion module's start_cell), if so.
  std::optional<std::string> launch_point_problem(const Controller& c) const;
  double launch_altitude(const Controller& c) const;
  /// Starts `c` (after a launch when it is on the ground and does not take off by itself); with
  /// `resume`, hot-swaps the stored updates once it runs.
  Reply start_controller(Controller c, bool resume);
  /// Hot-swaps the stored updates into the controller just started; says what was done.
  std::string resume_updates();

  std::filesystem::path state_dir_;
  CoreOptions options_;
  bool attached_ = true;
  std::unique_ptr<vehicle::VehicleLink> no_vehicle_;  ///< the link when none is attached
  std::unique_ptr<LaunchLink> link_;
  std::unique_ptr<OnboardRuntime> runtime_;
  ControllerStore store_;
  std::optional<Controller> stored_;
  std::vector<ControllerUpdate> updates_;  ///< as stored: update.bin, update-2.bin, ...
  /// How many of updates_ the running controller has on top of stored_; none when the running
  /// controller is not stored (nothing runs, or an update could not be stored).
  std::optional<std::size_t> running_updates_;
  bool resume_after_launch_ = false;
  /// The running controller has had the vehicle airborne: back on the ground, its mission is over.
  bool flew_ = false;
  /// The next stored update of the chain waits until the update before it completed.
  bool resume_waiting_ = false;
  std::map<std::string, ModulePackage> modules_;
  std::optional<Controller> pending_launch_;
  /// Deployed with replace while flying: started once the fallback has landed the vehicle.
  std::optional<Controller> pending_replace_;
  bool pending_resume_ = false;  ///< pending_replace_ is the stored controller: resume its updates
  std::vector<std::string> load_errors_;
  std::vector<std::string> load_notes_;
  std::string last_error_;
};

}  // namespace ama::onboard
