#pragma once
/// The onboard process's DDS side: receives controller, update and module packages and operator
/// commands for its vehicle, hands them to the OnboardCore (when a vehicle is attached) and
/// acknowledges each one; publishes status (2 Hz and on change), every executed discrete action
/// and event, and telemetry (10 Hz of vehicle time). Never throws out of its loop for a bad message;
/// keeps flying when the ground is gone.

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/onboard/controller_store.hpp"
#include "ama/vehicle/vehicle_link.hpp"
#include "onboard_core.hpp"
#include "package_guard.hpp"

namespace ama::onboard {

enum class VehicleLinkKind : std::uint8_t { none, sim, dds };

struct OnboardOptions {
  std::string vehicle_id;
  std::filesystem::path state_dir;
  std::uint32_t domain = 0;
  VehicleLinkKind link = VehicleLinkKind::none;
  std::string world_file;                     ///< --sim: world JSON (empty: the default world)
  std::uint64_t seed = 1;                     ///< --sim: simulation seed
  std::optional<std::array<double, 2>> home;  ///< --sim: launch point, ENU [m] (default: the world's)
  double rate = 1.0;                          ///< --sim: times real time; 0 = as fast as possible
  bool camera = true;                         ///< --sim: render the gimbal camera (--no-camera: off)
  std::uint32_t vehicle_domain = 0;           ///< --vehicle-link dds: the vehicle's DDS domain
  std::vector<std::filesystem::path> trust_keys;  ///< ground public keys to add to STATE/trusted_keys
  bool resume = false;  ///< fly the stored mission at start (a restart after a crash; --resume)
};

class OnboardNode {
 public:
  explicit OnboardNode(OnboardOptions options);
  ~OnboardNode();
  OnboardNode(const OnboardNode&) = delete;
  OnboardNode& operator=(const OnboardNode&) = delete;

  /// Runs until `stop` becomes true; returns the process exit code.
  int run(const std::atomic<bool>& stop);

 private:
  struct Dds;
  struct Vehicle;
  void handle_inputs();
  void handle_controller(const ama_wire_ControllerPackage& m);
  void handle_update(const ama_wire_UpdatePackage& m);
  void handle_module(const ama_wire_ModulePackage& m);
  void handle_command(const ama_wire_Command& m);
  void send_ack(std::uint64_t seq, const std::string& id, const std::string& hash, const Reply& r);
  void send_command_ack(std::uint64_t id, const Reply& r);
  void publish_status();
  void publish_events();
  void publish_telemetry();
  void write_flight_record() const;
  void track_ground_link();
  [[nodiscard]] CoreStatus current_status() const;
  void log(const std::string& line) const;

  OnboardOptions options_;
  ControllerStore store_;
  PackageGuard guard_;
  std::optional<Controller> controller_;  // without a vehicle: the last accepted controller
  std::string last_error_;
  std::unique_ptr<Dds> dds_;
  std::unique_ptr<Vehicle> vehicle_;
  std::unique_ptr<OnboardCore> core_;
  double start_time_ = 0;
  std::unique_ptr<class FlightRecord> record_;  ///< this run's flight record (with a vehicle)
  std::size_t log_cursor_ = 0;
  std::uint64_t event_number_ = 0;
  double next_telemetry_ = 0;
  std::optional<CoreStatus> last_published_;
  std::uint64_t last_command_id_ = 0;
  std::optional<Reply> last_command_ack_;
  std::map<std::string, std::uint64_t> dropped_;  // messages over the rate limit, by participant
  bool ground_present_ = false;
};

}  // namespace ama::onboard
