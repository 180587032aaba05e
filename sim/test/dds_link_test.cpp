#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "ama/sim/vehicle_server.hpp"
#include "ama/vehicle/dds_vehicle_link.hpp"
#include "ama/vehicle/vehicle_wire.hpp"

namespace ama::sim::test {
namespace {

using vehicle::DdsVehicleLink;
using vehicle::VehicleCommand;
namespace wire = vehicle::wire;

TEST(VehicleWire, RoundTripsEveryMessage) {
  const std::string id = "uav7";
  const VehicleCommand c = VehicleCommand::go_to(42, 1.5, -2.5, 30.0, 7.0);
  auto c2 = wire::from_wire(wire::to_wire(c, id));
  ASSERT_TRUE(c2.ok()) << c2.reason();
  EXPECT_EQ(c2.value().id, 42U);
  EXPECT_EQ(c2.value().kind, vehicle::CommandKind::go_to);
  EXPECT_EQ(c2.value().target, c.target);
  EXPECT_EQ(c2.value().speed, 7.0);
  auto g2 = wire::from_wire(wire::to_wire(VehicleCommand::gripper_grab(43, "letter"), id));
  ASSERT_TRUE(g2.ok()) << g2.reason();
  EXPECT_EQ(g2.value().kind, vehicle::CommandKind::gripper_grab);
  EXPECT_EQ(g2.value().payload, "letter");

  vehicle::VehicleState s;
  s.time = 3.25;
  s.position = {1, 2, 3};
  s.mode = vehicle::FlightMode::rtl;
  s.armed = true;
  s.landed = false;
  s.battery_pct = 55.5;
  auto s2 = wire::from_wire(wire::to_wire(s, id));
  ASSERT_TRUE(s2.ok());
  EXPECT_EQ(s2.value().position, s.position);
  EXPECT_EQ(s2.value().mode, vehicle::FlightMode::rtl);
  EXPECT_TRUE(s2.value().armed);
  EXPECT_EQ(s2.value().battery_pct, 55.5);

  const vehicle::VehicleNotification n{2.0, vehicle::NotificationKind::failsafe, 0, "battery_low"};
  auto n2 = wire::from_wire(wire::to_wire(n, id, 5));
  ASSERT_TRUE(n2.ok());
  EXPECT_EQ(n2.value().reason, "battery_low");
  EXPECT_EQ(n2.value().kind, vehicle::NotificationKind::failsafe);

  vehicle::CameraFrame f;
  f.width = 4;
  f.height = 2;
  f.bgr.assign(24, 7);
  auto f2 = wire::from_wire(wire::to_wire(f, id));
  ASSERT_TRUE(f2.ok());
  EXPECT_EQ(f2.value().bgr, f.bgr);
}

TEST(VehicleWire, RejectsBadMessages) {
  auto m = wire::to_wire(VehicleCommand::arm(1), "uav1");
  m.schema_version = 99;
  EXPECT_FALSE(wire::from_wire(m).ok());
  m = wire::to_wire(VehicleCommand::arm(1), "uav1");
  const std::int32_t foreign = 77;  // as another writer could put it on the wire
  std::memcpy(&m.kind, &foreign, sizeof foreign);
  EXPECT_FALSE(wire::from_wire(m).ok());
  m = wire::to_wire(VehicleCommand::go_to(1, 0, 0, 0), "uav1");
  m.target[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(wire::from_wire(m).ok());
  vehicle::CameraFrame f;
  f.width = 4;
  f.height = 2;
  f.bgr.assign(23, 0);  // one byte short
  EXPECT_FALSE(wire::from_wire(wire::to_wire(f, "uav1")).ok());
}

// The simulator behind DDS in a thread (as `ama-sim serve` runs it), flown through the client link.
TEST(DdsVehicleLink, FliesASimulatedVehicleOverDds) {
  const std::string id = "dds_test_" + std::to_string(::getpid());
  constexpr std::uint32_t kDomain = 37;
  Simulation sim(WorldSpec{});
  Airframe a = load_airframe("large_quad").value();
  a.camera.enabled = true;
  a.camera.width = 64;
  a.camera.height = 48;
  a.camera.rate = 2.0;
  // Wall-clock stalls of this test thread must not look like a lost link.
  a.fc.link_hold_timeout = 120.0;
  a.fc.link_rtl_timeout = 240.0;
  VehicleSpec spec;
  spec.id = id;
  const std::size_t v = sim.add_vehicle(spec, a);
  ServeOptions so;
  so.domain = kDomain;
  so.rate = 8.0;
  VehicleServer server(sim, v, so);
  std::atomic<bool> stop{false};
  std::thread serving([&] { server.run(stop); });

  DdsVehicleLink link(id, kDomain);
  ASSERT_TRUE(link.wait_for_vehicle(std::chrono::seconds(10)));
  EXPECT_EQ(link.vehicle_id(), id);
  EXPECT_TRUE(link.state().landed);
  const auto fly = [&](const VehicleCommand& c, double wall_timeout) {
    link.send(c);
    for (double t = 0.0; t < wall_timeout; t += 0.05) {
      link.advance(0.05);
      link.send_heartbeat();
      for (const auto& n : link.take_notifications())
        if (n.command_id == c.id && n.kind != vehicle::NotificationKind::accepted)
          return std::string(vehicle::to_string(n.kind));
    }
    return std::string("timeout");
  };
  EXPECT_EQ(fly(VehicleCommand::arm(1), 5.0), "completed");
  EXPECT_EQ(fly(VehicleCommand::takeoff(2, 6.0), 10.0), "completed");
  EXPECT_FALSE(link.state().landed);
  EXPECT_NEAR(link.state().position[2], link.state().home[2] + 6.0, 0.6);
  EXPECT_EQ(fly(VehicleCommand::go_to(3, 12.0, 0.0, 6.0, 5.0), 10.0), "completed");
  EXPECT_NEAR(link.state().position[0], 12.0, 2.0);
  auto frame = link.take_frame();
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->width, 64U);
  EXPECT_EQ(frame->bgr.size(), 64U * 48U * 3U);
  EXPECT_EQ(fly(VehicleCommand::land(4), 10.0), "completed");
  link.advance(0.2);
  EXPECT_TRUE(link.state().landed);
  EXPECT_FALSE(link.state().armed);
  EXPECT_EQ(link.rejected_samples(), 0U);
  stop = true;
  serving.join();
  EXPECT_GT(server.stats().heartbeats, 10U);
  EXPECT_EQ(server.stats().commands, 4U);
  EXPECT_EQ(server.stats().rejected, 0U);
}

}  // namespace
}  // namespace ama::sim::test

namespace ama::sim::test {
namespace {

TEST(VehicleServer, AppliesTheConsumptionSchedule) {
  Simulation sim(WorldSpec{});
  VehicleSpec spec;
  spec.id = "schedule_" + std::to_string(::getpid());
  const std::size_t v = sim.add_vehicle(spec, load_airframe("large_quad").value());
  ServeOptions so;
  so.domain = 40;
  so.rate = 0.0;
  so.duration = 5.0;
  so.consumption_schedule = {{5.0, 20.0}};
  VehicleServer server(sim, v, so);
  const std::atomic<bool> stop{false};
  const double p0 = sim.state(v).battery_pct;
  server.run(stop);
  const double p1 = sim.state(v).battery_pct;
  server.run(stop);
  const double p2 = sim.state(v).battery_pct;
  EXPECT_NEAR(sim.time(), 10.0, 1e-9);
  EXPECT_GT(p0 - p1, 0.0);
  EXPECT_NEAR((p1 - p2) / (p0 - p1), 20.0, 1.0);
  EXPECT_EQ(server.stats().states, 501U);  // 50 Hz over 10 s, and the first at t = 0
}

}  // namespace
}  // namespace ama::sim::test
