#include "ama/vehicle/dds_vehicle_link.hpp"

#include <cstring>
#include <thread>

#include "ama/dds/dds.hpp"
#include "ama/vehicle/vehicle_topics.hpp"
#include "ama/vehicle/vehicle_wire.hpp"

namespace ama::vehicle {

struct DdsVehicleLink::Dds {
  explicit Dds(std::uint32_t domain)
      : topics(domain),
        command_writer(topics.command),
        heartbeat_writer(topics.heartbeat),
        state_reader(topics.state),
        notification_reader(topics.notification),
        camera_reader(topics.camera) {}
  VehicleTopics topics;
  dds::Writer<ama_vehicle_wire_VehicleCommand> command_writer;
  dds::Writer<ama_vehicle_wire_VehicleHeartbeat> heartbeat_writer;
  dds::Reader<ama_vehicle_wire_VehicleState> state_reader;
  dds::Reader<ama_vehicle_wire_VehicleNotification> notification_reader;
  dds::Reader<ama_vehicle_wire_CameraFrame> camera_reader;
};

DdsVehicleLink::DdsVehicleLink(std::string vehicle_id, std::uint32_t domain)
    : vehicle_id_(std::move(vehicle_id)), dds_(std::make_unique<Dds>(domain)) {}

DdsVehicleLink::~DdsVehicleLink() = default;

void DdsVehicleLink::send(const vehicle::VehicleCommand& command) {
  const auto m = wire::to_wire(command, vehicle_id_);
  dds_->command_writer.write(m);
}

void DdsVehicleLink::send_heartbeat() {
  ama_vehicle_wire_VehicleHeartbeat m{};
  m.vehicle_id = const_cast<char*>(vehicle_id_.c_str());
  m.schema_version = wire::kSchemaVersion;
  m.counter = heartbeat_counter_++;
  dds_->heartbeat_writer.write(m);
}

void DdsVehicleLink::poll() {
  const auto mine = [&](const char* id) { return id && vehicle_id_ == id; };
  dds_->state_reader.take(
      [&](const ama_vehicle_wire_VehicleState& m) {
        if (!mine(m.vehicle_id)) return;
        auto s = wire::from_wire(m);
        if (!s) {
          ++rejected_;
          return;
        }
        state_ = s.value();
        connected_ = true;
      },
      64);
  dds_->notification_reader.take(
      [&](const ama_vehicle_wire_VehicleNotification& m) {
        if (!mine(m.vehicle_id)) return;
        auto n = wire::from_wire(m);
        if (!n) {
          ++rejected_;
          return;
        }
        notifications_.push_back(std::move(n).value());
      },
      4096);
  dds_->camera_reader.take(
      [&](const ama_vehicle_wire_CameraFrame& m) {
        if (!mine(m.vehicle_id)) return;
        auto f = wire::from_wire(m);
        if (!f) {
          ++rejected_;
          return;
        }
        frame_ = std::move(f).value();
      },
      4);
}

void DdsVehicleLink::advance(double dt) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(dt);
  poll();
  while (true) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) break;
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(left);
    if (ms.count() <= 0) {
      std::this_thread::sleep_until(deadline);
    } else {
      (void)dds_->state_reader.wait(ms);
    }
    poll();
  }
}

std::vector<vehicle::VehicleNotification> DdsVehicleLink::take_notifications() {
  poll();
  return std::exchange(notifications_, {});
}

std::optional<vehicle::CameraFrame> DdsVehicleLink::take_frame() {
  poll();
  return std::exchange(frame_, std::nullopt);
}

bool DdsVehicleLink::wait_for_vehicle(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    poll();
    if (connected_ && dds_->command_writer.matched_readers() > 0) return true;
    (void)dds_->state_reader.wait(std::chrono::milliseconds(20));
  }
  poll();
  return connected_ && dds_->command_writer.matched_readers() > 0;
}

}  // namespace ama::vehicle
