#pragma once
/// The onboard process's DDS side: receives controller, update and module packages and operator
/// commands for its vehicle, hands them to the OnboardCore (with or without a vehicle attached) and
/// acknowledges each one; publishes status (2 Hz and on change), every executed discrete action
/// and event, and telemetry (10 Hz of vehicle time). Never throws out of its loop for a bad message;
/// keeps flying when the ground is gone.

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/dds/dds.hpp"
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
  std::string world_file;                         ///< --sim: world JSON (empty: the default world)
  std::uint64_t seed = 1;                         ///< --sim: simulation seed
  std::optional<std::array<double, 2>> home;      ///< --sim: launch point, ENU [m] (default: the world's)
  double rate = 1.0;                              ///< --sim: times real time; 0 = as fast as possible
  bool camera = true;                             ///< --sim: render the gimbal camera (--no-camera: off)
  std::uint32_t vehicle_domain = 0;               ///< --vehicle-link dds: the vehicle's DDS domain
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
  // What the flight loop does with a checked, decoded package (apply it, answer).
  using Applied = std::function<void()>;
  void handle_inputs();
  void intake_loop();
  bool wait_for_packages(std::chrono::milliseconds timeout);
  /// The answer to a package the guard did not admit (signature, sequence number, rate).
  Applied refusal(const char* what, std::uint64_t seq, std::string id, std::string hash, std::string reason);
  Applied intake_controller(const ama_wire_ControllerPackage& m);
  Applied intake_update(const ama_wire_UpdatePackage& m);
  Applied intake_module(const ama_wire_ModulePackage& m);
  bool admitted_rate(const dds::Publisher& from);
  template <class M, class Fn>
  auto guarded(Fn fn);
  template <class M>
  Result<bool> admit(const M& m, std::uint64_t seq) {
    const std::lock_guard lock(guard_mutex_);
    return guard_.admit(m, seq);
  }
  template <class M>
  bool authentic(const M& m) {
    const std::lock_guard lock(guard_mutex_);
    return guard_.authentic(m);
  }
  void handle_command(const ama_wire_Command& m);
  void send_ack(std::uint64_t seq, const std::string& id, const std::string& hash, const Reply& r);
  void send_command_ack(std::uint64_t id, const Reply& r);
  // The answer to a message whose handling threw (malformed content): refused, with the reason.
  void refuse(const ama_wire_ControllerPackage& m, const std::string& reason);
  void refuse(const ama_wire_UpdatePackage& m, const std::string& reason);
  void refuse(const ama_wire_ModulePackage& m, const std::string& reason);
  void refuse(const ama_wire_Command& m, const std::string& reason);
  void publish_status();
  void publish_events();
  void publish_telemetry();
  void write_flight_record() const;
  void track_ground_link();
  [[nodiscard]] CoreStatus current_status() const;
  void log(const std::string& line) const;

  OnboardOptions options_;
  PackageGuard guard_;  // shared by the intake thread and the loop, under guard_mutex_
  std::mutex guard_mutex_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Applied> decoded_;  // from the intake thread to the loop, in arrival order
  std::atomic<bool> intake_stop_{false};
  std::string last_error_;
  std::unique_ptr<Dds> dds_;
  std::unique_ptr<vehicle::VehicleLink> vehicle_;  ///< none: no vehicle attached
  std::unique_ptr<OnboardCore> core_;
  double start_time_ = 0;
  std::unique_ptr<class FlightRecord> record_;  ///< this run's flight record (with a vehicle)
  std::size_t log_cursor_ = 0;
  std::uint64_t event_number_ = 0;
  double next_telemetry_ = 0;
  std::optional<CoreStatus> last_published_;
  std::uint64_t last_command_id_ = 0;
  std::optional<Reply> last_command_ack_;
  std::map<std::string, std::uint64_t> dropped_;  // messages over the rate limit, by participant (guard_mutex_)
  bool ground_present_ = false;
};

}  // namespace ama::onboard
