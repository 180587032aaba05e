#include "ama/sim/vehicle_server.hpp"

#include <chrono>
#include <optional>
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
    : VehicleServer(sim, std::vector<std::size_t>{v}, options) {}

VehicleServer::VehicleServer(Simulation& sim, std::vector<std::size_t> vs, ServeOptions options)
    : sim_(sim),
      vehicles_(std::move(vs)),
      options_(options),
      dds_(std::make_unique<Dds>(options.domain)),
      next_state_(sim.time()),
      notifications_(vehicles_.size(), 0) {
  for (auto v : vehicles_) vehicle_ids_.push_back(sim.vehicle_id(v));
}

VehicleServer::~VehicleServer() = default;

void VehicleServer::step() {
  // The served vehicle a message is for (its index in vehicles_), or none.
  const auto which = [&](const char* id) -> std::optional<std::size_t> {
    if (!id) return std::nullopt;
    for (std::size_t i = 0; i < vehicle_ids_.size(); ++i)
      if (vehicle_ids_[i] == id) return i;
    return std::nullopt;
  };
  dds_->command_reader.take([&](const ama_vehicle_wire_VehicleCommand& m) {
    const auto i = which(m.vehicle_id);
    if (!i) return;
    auto c = vehicle::wire::from_wire(m);
    if (!c) {
      ++stats_.rejected;
      return;
    }
    ++stats_.commands;
    sim_.send(vehicles_[*i], c.value());
  });
  dds_->heartbeat_reader.take([&](const ama_vehicle_wire_VehicleHeartbeat& m) {
    const auto i = which(m.vehicle_id);
    if (!i || m.schema_version != vehicle::wire::kSchemaVersion) return;
    ++stats_.heartbeats;
    sim_.heartbeat(vehicles_[*i]);
  });
  const auto& schedule = options_.consumption_schedule;
  while (next_consumption_ < schedule.size() && schedule[next_consumption_].first <= sim_.time() + 1e-9) {
    for (auto v : vehicles_) sim_.set_consumption_factor(v, schedule[next_consumption_].second);
    ++next_consumption_;
  }
  sim_.step();
  const bool state_due = sim_.time() + 1e-9 >= next_state_;
  if (state_due) next_state_ += options_.state_rate > 0.0 ? 1.0 / options_.state_rate : 0.0;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const auto v = vehicles_[i];
    for (const auto& n : sim_.take_notifications(v)) {
      dds_->notification_writer.write(vehicle::wire::to_wire(n, vehicle_ids_[i], notifications_[i]++));
      ++stats_.notifications;
    }
    if (state_due) {
      dds_->state_writer.write(vehicle::wire::to_wire(sim_.state(v), vehicle_ids_[i]));
      ++stats_.states;
    }
    if (auto f = sim_.take_frame(v)) {
      dds_->camera_writer.write(vehicle::wire::to_wire(*f, vehicle_ids_[i]));
      ++stats_.frames;
    }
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
