#pragma once
/// The simulated world: Bullet rigid bodies for every vehicle on a ground plane, each vehicle with
/// its flight controller, motors, battery, gimbal camera and gripper, advanced in lockstep at a
/// fixed physics step. Bit-for-bit deterministic for a given world, vehicles, seed and command
/// sequence.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/sim/airframe.hpp"
#include "ama/sim/world.hpp"
#include "ama/vehicle/vehicle_link.hpp"

namespace ama::sim {

struct SimulationOptions {
  double physics_rate = 240.0;  ///< fixed physics and control rate [Hz]
  std::uint64_t seed = 1;       ///< wind and everything random
  bool cameras = true;          ///< render frames for vehicles whose airframe enables the camera
};

/// Ground truth of one vehicle, for traces and tests (the link's VehicleState is what the autopilot reports).
struct VehicleTruth {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< ENU [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< ENU [m/s]
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();  ///< [rad/s]
  std::array<double, 4> motor_omega{};                   ///< [rad/s]
  bool ground_contact = false;
  double battery_current = 0.0;  ///< [A]
  double power = 0.0;            ///< electrical [W]
};

class Simulation {
 public:
  explicit Simulation(WorldSpec world, SimulationOptions options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Adds a vehicle standing at `spec.home`; returns its index. Vehicles listed in the world spec
  /// are added by the constructor, loading their airframes by name (failures: see load_errors()).
  std::size_t add_vehicle(const VehicleSpec& spec, const Airframe& airframe);
  [[nodiscard]] const std::vector<std::string>& load_errors() const { return load_errors_; }

  /// One physics step of 1 / physics_rate [s].
  void step();
  /// Steps until simulated time reaches `time` [s] (to the step at or before it).
  void advance_to(double time);
  void advance(double dt) { advance_to(this->time() + dt); }
  [[nodiscard]] double time() const;
  [[nodiscard]] double step_size() const;
  [[nodiscard]] std::uint64_t steps() const { return steps_; }

  [[nodiscard]] std::size_t vehicle_count() const;
  [[nodiscard]] std::optional<std::size_t> find_vehicle(const std::string& id) const;
  [[nodiscard]] const std::string& vehicle_id(std::size_t v) const;
  [[nodiscard]] const Airframe& airframe(std::size_t v) const;

  /// Queues a command; it takes effect at the next step.
  void send(std::size_t v, const vehicle::VehicleCommand& command);
  void heartbeat(std::size_t v);
  [[nodiscard]] vehicle::VehicleState state(std::size_t v) const;
  [[nodiscard]] VehicleTruth truth(std::size_t v) const;
  std::vector<vehicle::VehicleNotification> take_notifications(std::size_t v);
  /// The newest camera frame rendered since the last call.
  std::optional<vehicle::CameraFrame> take_frame(std::size_t v);
  /// Renders the current view of vehicle v's camera now (any size), regardless of its rate.
  [[nodiscard]] vehicle::CameraFrame render_now(std::size_t v) const;

  /// The battery's consumption factor (1 = nominal); raise it to model unexpected consumption.
  void set_consumption_factor(std::size_t v, double factor);
  /// Sets the state of charge [%].
  void set_battery_pct(std::size_t v, double pct);
  [[nodiscard]] Eigen::Vector3d wind() const;
  [[nodiscard]] const WorldSpec& world() const;
  /// The world's objects as currently placed (payloads move when picked up and released).
  [[nodiscard]] const std::vector<WorldObject>& objects() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t steps_ = 0;
  std::vector<std::string> load_errors_;
};

/// The in-process vehicle link: lockstep, the caller advances simulated time. Several links may
/// share one Simulation (a fleet): each advance moves the shared clock to the link's own time,
/// so links advanced by the same dt stay in step.
class SimVehicleLink final : public vehicle::VehicleLink {
 public:
  SimVehicleLink(Simulation& sim, std::size_t vehicle) : sim_(sim), vehicle_(vehicle), time_(sim.time()) {}
  [[nodiscard]] std::string vehicle_id() const override { return sim_.vehicle_id(vehicle_); }
  void send(const vehicle::VehicleCommand& command) override { sim_.send(vehicle_, command); }
  void send_heartbeat() override { sim_.heartbeat(vehicle_); }
  void advance(double dt) override {
    time_ += dt;
    if (time_ > sim_.time()) sim_.advance_to(time_);
  }
  [[nodiscard]] vehicle::VehicleState state() const override { return sim_.state(vehicle_); }
  std::vector<vehicle::VehicleNotification> take_notifications() override { return sim_.take_notifications(vehicle_); }
  std::optional<vehicle::CameraFrame> take_frame() override { return sim_.take_frame(vehicle_); }

 private:
  Simulation& sim_;
  std::size_t vehicle_;
  double time_;
};

}  // namespace ama::sim
