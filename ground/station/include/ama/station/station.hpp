#pragma once
/// The ground station's DDS side: publishes packages and commands to vehicles and reads their
/// acks, status, discrete events and telemetry.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/controller.hpp"
#include "ama/common/signing.hpp"
#include "ama/common/vehicle_messages.hpp"
#include "ama/wire/adapter.hpp"

namespace ama::station {

enum class UploadResult { accepted, rejected, timeout };

struct UploadOutcome {
  UploadResult result = UploadResult::timeout;
  std::string reason;                ///< the vehicle's reason on rejection, or what timed out
  std::string detail;                ///< what the vehicle did (e.g. the hot-swap's state mapping)
  std::uint32_t swap_old_state = 0;  ///< update accepted: running controller's state at the swap
  std::uint32_t swap_new_state = 0;  ///< update accepted: update controller's state after beginUpdate
};

/// Every package and command is signed with `key` (none: sent unsigned, which vehicles refuse;
/// for tests of that refusal) and numbered above the vehicle's last accepted sequence number.
/// Endpoints live in the vehicle's partition (wire::vehicle_partition).
class Station {
 public:
  explicit Station(std::uint32_t domain = 0, std::shared_ptr<const signing::PrivateKey> key = nullptr);
  ~Station();
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

  /// Publishes `c` (with the ids of the modules to bind at start) to `vehicle_id` and waits for its
  /// acknowledgement. A vehicle in flight refuses it unless `replace` (then it hands over to the
  /// fallback, lands at its launch point and starts `c` from there).
  UploadOutcome upload(const Controller& c, const std::string& vehicle_id, std::chrono::milliseconds timeout,
                       std::vector<std::string> modules = {}, bool replace = false);
  /// Publishes a controller document as it stands, unvalidated (the vehicle's checks decide).
  UploadOutcome upload_unchecked(wire::RawBody body, const std::string& vehicle_id, std::chrono::milliseconds timeout);
  /// Publishes a hybrid module package and waits for its acknowledgement.
  UploadOutcome upload_module(const ModuleContent& m, const std::string& vehicle_id, std::chrono::milliseconds timeout);
  /// Publishes an update package and waits for its acknowledgement (accepted: hot-swapped).
  UploadOutcome upload_update(const ControllerUpdate& u, const std::string& vehicle_id,
                              std::chrono::milliseconds timeout);
  /// Sends an operator command and waits for its CommandAck.
  UploadOutcome command(OperatorCommand kind, const std::string& vehicle_id, std::chrono::milliseconds timeout,
                        const std::string& argument = {});
  /// The latest status of `vehicle_id`, waiting up to `timeout` for one.
  std::optional<VehicleStatus> status(const std::string& vehicle_id, std::chrono::milliseconds timeout);

 private:
  struct Dds;
  struct Endpoints;
  Endpoints& endpoints(const std::string& vehicle_id);
  /// A sequence number above the vehicle's last accepted one and every one this station used.
  std::uint64_t next_sequence(const std::string& vehicle_id, std::chrono::milliseconds timeout);
  template <class M>
  UploadOutcome publish(M& message, const std::string& vehicle_id, std::chrono::milliseconds timeout);
  UploadOutcome wait_for_ack(Endpoints& e, std::uint64_t seq, const std::string& vehicle_id,
                             std::chrono::milliseconds timeout, const std::function<bool()>& matched);
  std::unique_ptr<Dds> dds_;
  std::shared_ptr<const signing::PrivateKey> key_;
  std::uint64_t last_used_ = 0;
};

/// Live view of one vehicle: its status, discrete events and telemetry (for `ama-ground watch`).
class VehicleMonitor {
 public:
  VehicleMonitor(std::uint32_t domain, std::string vehicle_id);
  ~VehicleMonitor();
  VehicleMonitor(const VehicleMonitor&) = delete;
  VehicleMonitor& operator=(const VehicleMonitor&) = delete;

  struct Handlers {
    std::function<void(const VehicleStatus&)> on_status;
    std::function<void(const VehicleEvent&)> on_event;
    std::function<void(const VehicleTelemetry&)> on_telemetry;
    /// Events `first`..`last` (inclusive) of the vehicle's log will never arrive: they were older
    /// than the last dds::kLogDepth events the vehicle keeps when the link came back.
    std::function<void(std::uint64_t first, std::uint64_t last)> on_gap;
    /// A new vehicle process (its log numbered from 0 again).
    std::function<void()> on_new_log;
    /// A sample of this vehicle that cannot be read (another schema version, an unknown mode,
    /// ...): what it was, once per distinct reason.
    std::function<void(const std::string& problem)> on_unreadable;
  };
  /// Waits up to `timeout` for samples and hands every one of this vehicle to the handlers.
  /// Events arrive in order, each exactly once: the ones the vehicle replays after a link cut
  /// (its last dds::kLogDepth, see docs/wire.md) and already seen are not handed on again.
  void poll(std::chrono::milliseconds timeout, const Handlers& handlers);

 private:
  struct Dds;
  std::string vehicle_id_;
  std::unique_ptr<Dds> dds_;
};

/// The vehicles heard on a domain (for `ama-ground serve`): a status reader in every vehicle
/// partition at once (the partition pattern `vehicle.*`).
class VehicleDiscovery {
 public:
  explicit VehicleDiscovery(std::uint32_t domain);
  ~VehicleDiscovery();
  VehicleDiscovery(const VehicleDiscovery&) = delete;
  VehicleDiscovery& operator=(const VehicleDiscovery&) = delete;

  /// Waits up to `timeout` for statuses; the valid vehicle ids of those that arrived, each once.
  std::vector<std::string> poll(std::chrono::milliseconds timeout);

 private:
  struct Dds;
  std::unique_ptr<Dds> dds_;
};

}  // namespace ama::station
