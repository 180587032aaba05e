#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_test_util.hpp"

namespace ama::sim::test {
namespace {

using vehicle::VehicleCommand;

TEST(Flight, PositionStepSettlesWithoutLargeOvershoot) {
  OneVehicle f("large_quad");
  f.take_off(10.0);
  f.hold_for(5.0);
  const double z = f.position().z();
  double max_x = -1e9;
  ASSERT_EQ(f.run(VehicleCommand::go_to(f.next_id++, 5.0, 0.0, z, 10.0), 60.0,
                  [&] { max_x = std::max(max_x, f.position().x()); }),
            "completed");
  const double t_reached = f.sim.time();
  f.hold_for(10.0, [&] { max_x = std::max(max_x, f.position().x()); });
  EXPECT_LT(max_x - 5.0, 0.25) << "overshoot";
  EXPECT_NEAR(f.position().x(), 5.0, 0.05);
  EXPECT_NEAR(f.position().z(), z, 0.05);
  EXPECT_LT(t_reached, 20.0);
}

TEST(Flight, WaypointTrackingFliesStraightSegments) {
  OneVehicle f("large_quad");
  f.take_off(20.0);
  const double z = f.position().z();
  const std::array<Eigen::Vector3d, 5> wps{Eigen::Vector3d(60, 0, z), Eigen::Vector3d(60, 60, z + 10),
                                           Eigen::Vector3d(0, 60, z + 10), Eigen::Vector3d(0, 0, z),
                                           Eigen::Vector3d(30, 30, z)};
  Eigen::Vector3d from(f.sim.state(f.v).home[0], f.sim.state(f.v).home[1], f.sim.state(f.v).home[2] + 20.0);
  for (const auto& wp : wps) {
    double worst = 0.0;
    double top_speed = 0.0;
    const Eigen::Vector3d a = from;
    const auto outcome = f.run(VehicleCommand::go_to(f.next_id++, wp.x(), wp.y(), wp.z(), 8.0), 120.0, [&] {
      const Eigen::Vector3d p = f.position();
      const Eigen::Vector3d ab = wp - a;
      const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      worst = std::max(worst, (p - (a + t * ab)).norm());
      top_speed = std::max(top_speed, f.sim.truth(f.v).velocity.head<2>().norm());
    });
    ASSERT_EQ(outcome, "completed") << "to " << wp.transpose();
    EXPECT_LT((f.position() - wp).norm(), f.sim.airframe(f.v).fc.waypoint_radius);
    EXPECT_LT(worst, 1.0) << "cross-track error to " << wp.transpose();
    EXPECT_LT(top_speed, 8.3);
    EXPECT_GT(top_speed, 6.0);
    from = wp;  // the controller tracks the line from the previous waypoint
  }
}

TEST(Flight, CrossesSixtyMetreCellsAtSurveyAltitude) {
  OneVehicle f("large_quad");
  f.take_off(80.0);
  const double t0 = f.sim.time();
  ASSERT_EQ(f.run(VehicleCommand::go_to(f.next_id++, 60.0, 0.0, f.position().z(), 10.0)), "completed");
  EXPECT_LT(f.sim.time() - t0, 12.0);  // 60 m at up to 10 m/s, with acceleration and braking
}

TEST(Flight, TakeoffAndLandingWithLandedDetection) {
  OneVehicle f("large_quad");
  EXPECT_TRUE(f.sim.state(f.v).landed);
  EXPECT_FALSE(f.sim.state(f.v).armed);
  EXPECT_EQ(f.run(VehicleCommand::takeoff(f.next_id++, 5.0)), "rejected");  // not armed
  ASSERT_EQ(f.run(VehicleCommand::arm(f.next_id++)), "completed");
  f.hold_for(1.0);
  EXPECT_TRUE(f.sim.state(f.v).landed);
  EXPECT_TRUE(f.sim.truth(f.v).ground_contact);
  double max_z = 0.0;
  ASSERT_EQ(f.run(VehicleCommand::takeoff(f.next_id++, 5.0), 60.0, [&] { max_z = std::max(max_z, f.position().z()); }),
            "completed");
  EXPECT_FALSE(f.sim.state(f.v).landed);
  EXPECT_FALSE(f.sim.truth(f.v).ground_contact);
  EXPECT_EQ(f.sim.state(f.v).mode, vehicle::FlightMode::guided);
  EXPECT_EQ(f.run(VehicleCommand::disarm(f.next_id++)), "rejected");  // airborne
  f.hold_for(5.0, [&] { max_z = std::max(max_z, f.position().z()); });
  const double home_z = f.sim.state(f.v).home[2];
  EXPECT_LT(max_z - (home_z + 5.0), 0.2) << "takeoff overshoot";
  double min_vz = 0.0;
  ASSERT_EQ(
      f.run(VehicleCommand::land(f.next_id++), 60.0, [&] { min_vz = std::min(min_vz, f.sim.truth(f.v).velocity.z()); }),
      "completed");
  EXPECT_EQ(f.reason, "landed");
  EXPECT_GT(min_vz, -0.6) << "descends at the land speed below 10 m";
  const auto s = f.sim.state(f.v);
  EXPECT_TRUE(s.landed);
  EXPECT_FALSE(s.armed);
  EXPECT_TRUE(f.sim.truth(f.v).ground_contact);
  EXPECT_NEAR(s.position[2], home_z, 0.02);
  EXPECT_LT(Eigen::Vector2d(s.position[0], s.position[1]).norm(), 0.3);
}

TEST(Flight, SpinsThreeHundredSixtyDegrees) {
  OneVehicle f("large_quad");
  f.take_off(10.0);
  f.hold_for(3.0);
  const Eigen::Vector3d p0 = f.position();
  double previous = f.sim.state(f.v).yaw, turned = 0.0, drift = 0.0;
  const double t0 = f.sim.time();
  ASSERT_EQ(f.run(VehicleCommand::spin(f.next_id++, 45.0 * std::numbers::pi / 180.0, 1.0), 30.0,
                  [&] {
                    const double y = f.sim.state(f.v).yaw;
                    turned += wrap_angle(y - previous);
                    previous = y;
                    drift = std::max(drift, (f.position() - p0).norm());
                  }),
            "completed");
  EXPECT_NEAR(turned, 2.0 * std::numbers::pi, 0.06);
  EXPECT_GT(f.sim.time() - t0, 7.9);  // 360 deg at 45 deg/s
  EXPECT_LT(f.sim.time() - t0, 10.0);
  EXPECT_LT(drift, 0.1);
  // Heading command: turn to 90 degrees.
  ASSERT_EQ(f.run(VehicleCommand::set_yaw(f.next_id++, std::numbers::pi / 2), 30.0), "completed");
  EXPECT_NEAR(f.sim.state(f.v).yaw, std::numbers::pi / 2, 0.06);
}

TEST(Flight, RejectsWindAndHoldsPosition) {
  WindSpec wind;
  wind.mean = Eigen::Vector3d(6.0, -3.0, 0.0);
  wind.gust_std = 1.0;
  wind.gust_time_constant = 3.0;
  OneVehicle f("large_quad", wind, 7);
  f.take_off(30.0);
  f.hold_for(15.0);
  const auto home = f.sim.state(f.v).home;
  const Eigen::Vector3d target(home[0], home[1], home[2] + 30.0);
  double worst = 0.0, tilt = 0.0;
  f.hold_for(30.0, [&] {
    worst = std::max(worst, (f.position() - target).norm());
    const Eigen::Vector3d zb = f.sim.truth(f.v).attitude * Eigen::Vector3d::UnitZ();
    tilt = std::max(tilt, std::acos(std::clamp(zb.z(), -1.0, 1.0)));
  });
  EXPECT_LT(worst, 0.5);
  EXPECT_GT(tilt, 0.03) << "the vehicle must lean into the wind";
  // The same flight without the integral term drifts downwind, so the rejection is the controller's work.
  Airframe a = airframe_named("large_quad");
  a.fc.velocity_i = 0.0;
  OneVehicle g("large_quad", wind, 7, &a);
  g.take_off(30.0);
  g.hold_for(30.0);
  EXPECT_GT((g.position() - target).head<2>().norm(), 0.4);
}

TEST(Flight, ReturnToLaunchClimbsFliesHomeAndLands) {
  OneVehicle f("large_quad");
  f.take_off(10.0);
  ASSERT_EQ(f.run(VehicleCommand::go_to(f.next_id++, 80.0, 40.0, 12.0)), "completed");
  double max_z = 0.0;
  ASSERT_EQ(
      f.run(VehicleCommand::return_to_launch(f.next_id++), 300.0, [&] { max_z = std::max(max_z, f.position().z()); }),
      "completed");
  EXPECT_NEAR(max_z, 30.0 + f.sim.state(f.v).home[2], 0.5);  // rtl_altitude
  EXPECT_TRUE(f.sim.state(f.v).landed);
  EXPECT_LT(f.position().head<2>().norm(), 1.0);
}

TEST(Flight, LostHeartbeatHoldsThenReturnsToLaunch) {
  OneVehicle f("large_quad");
  f.sim.heartbeat(f.v);
  const auto beat = [&] {
    if (f.sim.steps() % 120 == 0) f.sim.heartbeat(f.v);  // 2 Hz
  };
  ASSERT_EQ(f.run(VehicleCommand::arm(f.next_id++), 1.0, beat), "completed");
  ASSERT_EQ(f.run(VehicleCommand::takeoff(f.next_id++, 10.0), 60.0, beat), "completed");
  f.sim.heartbeat(f.v);
  f.hold_for(0.1);
  f.sim.send(f.v, VehicleCommand::go_to(f.next_id++, 100.0, 0.0, 10.0));
  f.hold_for(1.5);  // heartbeat stops here, still within the hold timeout
  EXPECT_TRUE(f.failsafes.empty());
  f.hold_for(1.0);
  ASSERT_EQ(f.failsafes.size(), 1U);
  EXPECT_EQ(f.failsafes[0], "link_lost");
  const Eigen::Vector3d at_loss = f.position();
  const double v0 = f.sim.truth(f.v).velocity.norm();
  f.hold_for(6.0);
  const double braking = v0 * v0 / (2.0 * 0.5 * f.sim.airframe(f.v).fc.accel_max);
  EXPECT_LT((f.position() - at_loss).norm(), braking + 1.0) << "holds instead of flying on";
  EXPECT_LT(f.sim.truth(f.v).velocity.norm(), 0.3);
  f.hold_for(3.0);
  ASSERT_EQ(f.failsafes.size(), 2U);
  EXPECT_EQ(f.failsafes[1], "link_lost_rtl");
  EXPECT_EQ(f.sim.state(f.v).mode, vehicle::FlightMode::rtl);
  f.hold_for(120.0);
  EXPECT_TRUE(f.sim.state(f.v).landed);
  EXPECT_LT(f.position().head<2>().norm(), 1.0);
}

TEST(Flight, GimbalAndGripper) {
  WorldSpec w;
  WorldObject box;
  box.id = "parcel";
  box.kind = ObjectKind::payload;
  box.position = Eigen::Vector3d(10.0, 0.0, 0.0);
  box.size = Eigen::Vector3d(0.3, 0.3, 0.2);
  box.mass = 0.5;
  box.type = "parcel";
  w.objects.push_back(box);
  Simulation sim(w);
  const std::size_t v = sim.add_vehicle(VehicleSpec{}, airframe_named("large_quad"));
  const auto run = [&](const VehicleCommand& c, double timeout) {
    sim.send(v, c);
    const double deadline = sim.time() + timeout;
    while (sim.time() < deadline) {
      sim.step();
      for (const auto& n : sim.take_notifications(v))
        if (n.command_id == c.id && n.kind != vehicle::NotificationKind::accepted)
          return std::string(vehicle::to_string(n.kind));
    }
    return std::string("timeout");
  };
  ASSERT_EQ(run(VehicleCommand::set_gimbal_pitch(1, -std::numbers::pi / 2), 5.0), "completed");
  EXPECT_NEAR(sim.state(v).gimbal_pitch, -std::numbers::pi / 2, 1e-9);
  ASSERT_EQ(run(VehicleCommand::arm(2), 1.0), "completed");
  ASSERT_EQ(run(VehicleCommand::takeoff(3, 5.0), 60.0), "completed");
  EXPECT_EQ(run(VehicleCommand::gripper_grab(4), 1.0), "rejected");  // nothing below
  ASSERT_EQ(run(VehicleCommand::go_to(5, 10.0, 0.0, 1.2, 3.0), 60.0), "completed");
  sim.advance(5.0);
  EXPECT_EQ(run(VehicleCommand::gripper_grab(60, "letter"), 1.0), "rejected");  // not of that type
  EXPECT_FALSE(sim.state(v).payload_held);
  ASSERT_EQ(run(VehicleCommand::gripper_grab(6, "parcel"), 1.0), "completed");
  EXPECT_TRUE(sim.state(v).payload_held);
  EXPECT_GT(sim.objects()[0].position.z(), 0.5);  // carried under the body
  ASSERT_EQ(run(VehicleCommand::go_to(7, 20.0, 0.0, 5.0, 3.0), 60.0), "completed");
  sim.advance(20.0);
  EXPECT_NEAR(sim.truth(v).position.z(), 5.0, 0.1) << "holds altitude with the extra mass";
  ASSERT_EQ(run(VehicleCommand::gripper_release(8), 1.0), "completed");
  EXPECT_FALSE(sim.state(v).payload_held);
}

TEST(Flight, GripperHoldsUpToItsCapacityAndDropsTheTypeAsked) {
  WorldSpec w;
  for (const char* type : {"a", "b", "c", "d"}) {
    WorldObject box;
    box.id = std::string("box_") + type;
    box.kind = ObjectKind::payload;
    box.type = type;
    box.position = Eigen::Vector3d(0.0, 0.0, 0.0);
    box.size = Eigen::Vector3d(0.3, 0.3, 0.2);
    w.objects.push_back(box);
  }
  Simulation sim(w);
  const auto af = airframe_named("large_quad");
  ASSERT_EQ(af.payload_capacity, 3u);
  const std::size_t v = sim.add_vehicle(VehicleSpec{}, af);
  const auto run = [&](const VehicleCommand& c, double timeout) {
    sim.send(v, c);
    const double deadline = sim.time() + timeout;
    while (sim.time() < deadline) {
      sim.step();
      for (const auto& n : sim.take_notifications(v))
        if (n.command_id == c.id && n.kind != vehicle::NotificationKind::accepted)
          return std::string(vehicle::to_string(n.kind)) + " " + n.reason;
    }
    return std::string("timeout");
  };
  ASSERT_EQ(run(VehicleCommand::arm(1), 1.0).substr(0, 9), "completed");
  ASSERT_EQ(run(VehicleCommand::takeoff(2, 1.0), 60.0).substr(0, 9), "completed");
  sim.advance(5.0);
  EXPECT_EQ(run(VehicleCommand::gripper_grab(3, "a"), 1.0), "completed grabbed box_a");
  EXPECT_EQ(run(VehicleCommand::gripper_grab(4, "b"), 1.0), "completed grabbed box_b");
  EXPECT_EQ(run(VehicleCommand::gripper_grab(5, "c"), 1.0), "completed grabbed box_c");
  EXPECT_EQ(run(VehicleCommand::gripper_grab(6, "d"), 1.0).substr(0, 8), "rejected");  // full
  ASSERT_EQ(run(VehicleCommand::go_to(7, 6.0, 0.0, 1.0, 2.0), 60.0).substr(0, 9), "completed");
  sim.advance(5.0);
  EXPECT_EQ(run(VehicleCommand::gripper_release(8, "d"), 1.0).substr(0, 8), "rejected");  // not held
  EXPECT_EQ(run(VehicleCommand::gripper_release(9, "b"), 1.0), "completed released box_b");
  const auto& o = sim.objects();
  EXPECT_NEAR(o[1].position.x(), 6.0, 0.3);  // b dropped here
  EXPECT_EQ(o[1].position.z(), 0.0);
  EXPECT_NEAR(o[0].position.x(), sim.truth(v).position.x(), 1e-6);  // a and c still carried
  EXPECT_NEAR(o[2].position.x(), sim.truth(v).position.x(), 1e-6);
  EXPECT_EQ(o[3].position.x(), 0.0);  // d never moved
  EXPECT_TRUE(sim.state(v).payload_held);
}

TEST(Flight, FleetInOneWorldFliesIndependently) {
  WorldSpec w;
  Simulation sim(w);
  std::vector<std::unique_ptr<SimVehicleLink>> links;
  for (int i = 0; i < 3; ++i) {
    VehicleSpec s;
    s.id = "uav" + std::to_string(i + 1);
    s.home = Eigen::Vector3d(10.0 * i, 0.0, 0.0);
    links.push_back(std::make_unique<SimVehicleLink>(sim, sim.add_vehicle(s, airframe_named("large_quad"))));
  }
  for (std::size_t i = 0; i < links.size(); ++i) {
    links[i]->send(VehicleCommand::arm(1));
    links[i]->send(VehicleCommand::takeoff(2, 5.0 + 5.0 * static_cast<double>(i)));
  }
  for (int k = 0; k < 30 * 10; ++k)
    for (auto& l : links) l->advance(0.1);
  EXPECT_NEAR(sim.time(), 30.0, 1e-6);
  for (std::size_t i = 0; i < links.size(); ++i) {
    const auto s = links[i]->state();
    EXPECT_NEAR(s.position[0], 10.0 * static_cast<double>(i), 0.05);
    EXPECT_NEAR(s.position[2], s.home[2] + 5.0 + 5.0 * static_cast<double>(i), 0.05);
    bool reached = false;
    for (const auto& n : links[i]->take_notifications()) reached |= n.command_id == 2 && n.reason == "reached";
    EXPECT_TRUE(reached) << links[i]->vehicle_id();
  }
}

}  // namespace
}  // namespace ama::sim::test

namespace ama::sim::test {
namespace {

TEST(Flight, HoldStopsAtTheStoppingPointWithoutComingBack) {
  OneVehicle f("large_quad");
  f.take_off(20.0);
  f.sim.send(f.v, VehicleCommand::go_to(f.next_id++, 300.0, 0.0, 20.0, 10.0));
  while (f.sim.truth(f.v).velocity.norm() < 9.5) f.hold_for(0.1);
  const double x_at_hold = f.position().x();
  double max_x = x_at_hold;
  ASSERT_EQ(f.run(VehicleCommand::hold(f.next_id++), 60.0, [&] { max_x = std::max(max_x, f.position().x()); }),
            "completed");
  f.hold_for(10.0, [&] { max_x = std::max(max_x, f.position().x()); });
  EXPECT_GT(max_x - x_at_hold, 5.0) << "a vehicle at 10 m/s needs room to stop";
  EXPECT_LT(max_x - f.position().x(), 0.3) << "holds where it stopped instead of flying back";
  EXPECT_LT(f.sim.truth(f.v).velocity.norm(), 0.05);
}

}  // namespace
}  // namespace ama::sim::test
