#include "ama/sim/vehicle_server.hpp"

#include <chrono>
#include <thread>

#include "ama/dds/dds.hpp"
#include "ama/vehicle/vehicle_topics.hpp"
#include "ama/vehicle/vehicle_wire.hpp"

namespace ama::sim {

struct VehicleServer::Dds {
  explicit Dds(std::uint32_t domain)
      : topics(domain),
        command_reader(topics.command),
        heartbeat_reader(topics.heartbeat),
        state_writer(topics.state),
        notification_writer(topics.notification),
        camera_writer(topics.camera) {}
  vehicle::VehicleTopics topics;
  dds::Reader<ama_vehicle_wire_VehicleCommand> command_reader;
  dds::Reader<ama_vehicle_wire_VehicleHeartbeat> heartbeat_reader;
  dds::Writer<ama_vehicle_wire_VehicleState> state_writer;
  dds::Writer<ama_vehicle_wire_VehicleNotification> notification_writer;
  dds::Writer<ama_vehicle_wire_CameraFrame> camera_writer;
};

VehicleServer::VehicleServer(Simulation& sim, std::size_t v, ServeOptions options)
    : sim_(sim),
      vehicle_(v),
      vehicle_id_(sim.vehicle_id(v)),
      options_(options),
      dds_(std::make_unique<Dds>(options.domain)),
      next_state_(sim.time()) {}

VehicleServer::~VehicleServer() = default;

void VehicleServer::step() {
  const auto mine = [&](const char* id) { return id && vehicle_id_ == id; };
  dds_->command_reader.take([&](const ama_vehicle_wire_VehicleCommand& m) {
    if (!mine(m.vehicle_id)) return;
    auto c = vehicle::wire::from_wire(m);
    if (!c) {
      ++stats_.rejected;
      return;
    }
    ++stats_.commands;
    sim_.send(vehicle_, c.value());
  });
  dds_->heartbeat_reader.take([&](const ama_vehicle_wire_VehicleHeartbeat& m) {
    if (!mine(m.vehicle_id) || m.schema_version != vehicle::wire::kSchemaVersion) return;
    ++stats_.heartbeats;
    sim_.heartbeat(vehicle_);
  });
  const auto& schedule = options_.consumption_schedule;
  while (next_consumption_ < schedule.size() && schedule[next_consumption_].first <= sim_.time() + 1e-9)
    sim_.set_consumption_factor(vehicle_, schedule[next_consumption_++].second);
  sim_.step();
  for (const auto& n : sim_.take_notifications(vehicle_)) {
    dds_->notification_writer.write(vehicle::wire::to_wire(n, vehicle_id_, stats_.notifications));
    ++stats_.notifications;
  }
  if (sim_.time() + 1e-9 >= next_state_) {
    next_state_ += options_.state_rate > 0.0 ? 1.0 / options_.state_rate : 0.0;
    dds_->state_writer.write(vehicle::wire::to_wire(sim_.state(vehicle_), vehicle_id_));
    ++stats_.states;
  }
  if (auto f = sim_.take_frame(vehicle_)) {
    dds_->camera_writer.write(vehicle::wire::to_wire(*f, vehicle_id_));
    ++stats_.frames;
  }
}

ServeStats VehicleServer::run(const std::atomic<bool>& stop) {
  using clock = std::chrono::steady_clock;
  const auto wall_start = clock::now();
  const double sim_start = sim_.time();
  while (!stop.load(std::memory_order_relaxed)) {
    if (options_.duration > 0.0 && sim_.time() - sim_start >= options_.duration - 1e-9) break;
    step();
    if (options_.rate > 0.0) {
      const auto due = wall_start + std::chrono::duration_cast<clock::duration>(
                                        std::chrono::duration<double>((sim_.time() - sim_start) / options_.rate));
      if (due > clock::now() + std::chrono::microseconds(500)) std::this_thread::sleep_until(due);
    }
  }
  stats_.sim_time = sim_.time() - sim_start;
  stats_.wall_time = std::chrono::duration<double>(clock::now() - wall_start).count();
  return stats_;
}

}  // namespace ama::sim
