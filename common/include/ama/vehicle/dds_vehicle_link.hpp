#pragma once
/// The vehicle link over DDS: the client side of `ama-sim serve` (or of any autopilot bridge that
/// speaks idl/vehicle.idl). Commands and heartbeats go out; state, notifications and camera frames
/// of the named vehicle come in. No threads: samples are taken in advance() and the take_* calls.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ama/vehicle/vehicle_link.hpp"

namespace ama::vehicle {

class DdsVehicleLink final : public vehicle::VehicleLink {
 public:
  /// Joins `domain` (the vehicle's local domain) for vehicle `vehicle_id`. Throws ama::dds::DdsError.
  DdsVehicleLink(std::string vehicle_id, std::uint32_t domain);
  ~DdsVehicleLink() override;

  [[nodiscard]] std::string vehicle_id() const override { return vehicle_id_; }
  void send(const vehicle::VehicleCommand& command) override;
  void send_heartbeat() override;
  /// Waits up to dt [s] of wall time, taking what arrives.
  void advance(double dt) override;
  [[nodiscard]] vehicle::VehicleState state() const override { return state_; }
  std::vector<vehicle::VehicleNotification> take_notifications() override;
  std::optional<vehicle::CameraFrame> take_frame() override;

  /// Waits until the vehicle's first state arrived and the command topic is matched; false on timeout.
  bool wait_for_vehicle(std::chrono::milliseconds timeout);
  /// True once any state sample arrived.
  [[nodiscard]] bool connected() const { return connected_; }
  /// Samples dropped as invalid (wrong schema, bad fields).
  [[nodiscard]] std::uint64_t rejected_samples() const { return rejected_; }

 private:
  void poll();
  struct Dds;
  std::string vehicle_id_;
  std::unique_ptr<Dds> dds_;
  vehicle::VehicleState state_;
  bool connected_ = false;
  std::vector<vehicle::VehicleNotification> notifications_;
  std::optional<vehicle::CameraFrame> frame_;
  std::uint64_t heartbeat_counter_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace ama::vehicle
