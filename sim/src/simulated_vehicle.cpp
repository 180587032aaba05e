#include "ama/sim/simulated_vehicle.hpp"

#include "ama/sim/simulation.hpp"

namespace ama::sim {
namespace {

/// The simulation and the link to its one vehicle, as one object.
class OwningSimLink final : public vehicle::VehicleLink {
 public:
  OwningSimLink(std::unique_ptr<Simulation> sim, std::size_t v) : sim_(std::move(sim)), link_(*sim_, v) {}
  [[nodiscard]] std::string vehicle_id() const override { return link_.vehicle_id(); }
  void send(const vehicle::VehicleCommand& command) override { link_.send(command); }
  void send_heartbeat() override { link_.send_heartbeat(); }
  void advance(double dt) override { link_.advance(dt); }
  [[nodiscard]] vehicle::VehicleState state() const override { return link_.state(); }
  std::vector<vehicle::VehicleNotification> take_notifications() override { return link_.take_notifications(); }
  std::optional<vehicle::CameraFrame> take_frame() override { return link_.take_frame(); }

 private:
  std::unique_ptr<Simulation> sim_;
  SimVehicleLink link_;
};

}  // namespace

Result<std::unique_ptr<vehicle::VehicleLink>> make_simulated_vehicle(const SimulatedVehicleOptions& o) {
  WorldSpec world;
  if (!o.world_file.empty()) {
    auto w = load_world(o.world_file.string());
    if (!w) return Failure{w.reason()};
    world = std::move(w).value();
  }
  VehicleSpec spec;
  spec.id = o.vehicle_id;
  for (const auto& v : world.vehicles)
    if (v.id == o.vehicle_id) spec = v;
  world.vehicles.clear();  // only this vehicle flies here
  if (o.home) spec.home = Eigen::Vector3d((*o.home)[0], (*o.home)[1], 0.0);
  auto airframe = load_airframe(spec.airframe);
  if (!airframe) return Failure{airframe.reason()};
  airframe.value().camera.enabled = o.camera;
  SimulationOptions so;
  so.seed = o.seed;
  so.cameras = o.camera;
  auto sim = std::make_unique<Simulation>(std::move(world), so);
  const std::size_t v = sim->add_vehicle(spec, airframe.value());
  return std::unique_ptr<vehicle::VehicleLink>(std::make_unique<OwningSimLink>(std::move(sim), v));
}

}  // namespace ama::sim
