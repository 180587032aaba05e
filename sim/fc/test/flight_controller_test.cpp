// The flight controller alone: mixer, command rules, and closed loop on a rigid body integrated
// here (no physics engine).

#include "ama/sim/flight_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ama::sim {
namespace {

using vehicle::CommandKind;
using vehicle::NotificationKind;
using vehicle::VehicleCommand;

MultirotorModel model() {
  MultirotorModel m;
  m.mass = 2.0;
  m.inertia = Eigen::Vector3d(0.045, 0.045, 0.08);
  m.arm_length = 0.275;
  m.kf = 1e-5;
  m.km = 1.6e-7;
  m.omega_min = 100.0;
  m.omega_max = 1050.0;
  return m;
}

struct Body {
  // Thrust and torques from motor speeds, as the physics computes them.
  static std::pair<double, Eigen::Vector3d> wrench(const MultirotorModel& m, const std::array<double, 4>& w) {
    const auto p = motor_positions(m.arm_length);
    double t = 0.0;
    Eigen::Vector3d tau = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const double f = m.kf * w[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(i)];
      t += f;
      tau += p.col(i).cross(Eigen::Vector3d(0, 0, f));
      tau.z() += -motor_spin(i) * m.km * w[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(i)];
    }
    return {t, tau};
  }
};

TEST(Mixer, HoverThrustSplitsEvenlyAndTorquesComeBack) {
  const FlightController fc(model(), {});
  const double hover = 2.0 * 9.80665;
  const auto w = fc.mix(hover, Eigen::Vector3d::Zero());
  for (double x : w) EXPECT_NEAR(x, w[0], 1e-9);
  auto [t, tau] = Body::wrench(model(), w);
  EXPECT_NEAR(t, hover, 1e-9);
  EXPECT_NEAR(tau.norm(), 0.0, 1e-9);
  const Eigen::Vector3d want(0.3, -0.2, 0.05);
  const auto w2 = fc.mix(hover, want);
  std::tie(t, tau) = Body::wrench(model(), w2);
  EXPECT_NEAR(t, hover, 1e-6);
  EXPECT_NEAR((tau - want).norm(), 0.0, 1e-6);
}

TEST(Mixer, SaturationKeepsRollAndPitchOverYaw) {
  const FlightController fc(model(), {});
  const double hover = 2.0 * 9.80665;
  const Eigen::Vector3d want(1.0, 0.0, 3.0);  // far more yaw torque than the motors can give
  const auto w = fc.mix(hover, want);
  for (double x : w) {
    EXPECT_GE(x, 100.0 - 1e-9);
    EXPECT_LE(x, 1050.0 + 1e-9);
  }
  const auto [t, tau] = Body::wrench(model(), w);
  EXPECT_NEAR(tau.x(), 1.0, 1e-6);
  EXPECT_GT(tau.z(), 0.0);
  EXPECT_LT(tau.z(), 3.0);
  EXPECT_NEAR(t, hover, 1e-6);
}

TEST(Commands, GuidedModeRules) {
  FlightController fc(model(), {});
  FcInput s;
  const auto last = [&]() {
    auto n = fc.take_notifications();
    return n.empty() ? vehicle::VehicleNotification{} : n.back();
  };
  fc.handle(VehicleCommand::takeoff(1, 5.0), s);
  EXPECT_EQ(last().kind, NotificationKind::rejected);
  fc.handle(VehicleCommand::go_to(2, 1, 1, 1), s);
  EXPECT_EQ(last().kind, NotificationKind::rejected);
  fc.handle(VehicleCommand::arm(3), s);
  EXPECT_EQ(last().kind, NotificationKind::completed);
  EXPECT_EQ(fc.mode(), vehicle::FlightMode::idle);
  fc.handle(VehicleCommand::arm(4), s);
  EXPECT_EQ(last().reason, "already armed");
  fc.handle(VehicleCommand::takeoff(5, -1.0), s);
  EXPECT_EQ(last().kind, NotificationKind::rejected);
  fc.handle(VehicleCommand::set_gimbal_pitch(6, 0.0), s);
  EXPECT_EQ(last().kind, NotificationKind::rejected);
  fc.handle(VehicleCommand::takeoff(7, 5.0), s);
  EXPECT_EQ(last().kind, NotificationKind::accepted);
  EXPECT_EQ(fc.mode(), vehicle::FlightMode::takeoff);
  EXPECT_NEAR(fc.position_target().z(), 5.0, 1e-12);
  s.battery_pct = 5.0;
  FlightController low(model(), {});
  low.handle(VehicleCommand::arm(1), s);
  EXPECT_EQ(low.take_notifications().back().reason, "battery critical");
}

TEST(ClosedLoop, TakesOffAndHoldsOnAnIdealRigidBody) {
  const MultirotorModel m = model();
  FlightController fc(m, {});
  FcInput s;
  fc.handle(VehicleCommand::arm(1), s);
  fc.handle(VehicleCommand::takeoff(2, 10.0), s);
  const double dt = 1.0 / 400.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  bool reached = false;
  for (int k = 0; k < 400 * 30; ++k) {
    s.time = k * dt;
    s.position = p;
    s.velocity = v;
    s.attitude = q;
    s.body_rates = w;
    const FcOutput out = fc.update(s, dt);
    for (const auto& n : fc.take_notifications()) reached |= n.command_id == 2 && n.kind == NotificationKind::completed;
    const auto [t, tau] = Body::wrench(m, out.omega);
    Eigen::Vector3d a = q * Eigen::Vector3d(0, 0, t / m.mass) - Eigen::Vector3d(0, 0, 9.80665);
    if (p.z() <= 0.0 && a.z() < 0.0) a.setZero();  // resting on the ground
    v += a * dt;
    p += v * dt;
    if (p.z() < 0.0) {
      p.z() = 0.0;
      v.z() = std::max(0.0, v.z());
    }
    const Eigen::Vector3d jw = m.inertia.cwiseProduct(w);
    w += (tau - w.cross(jw)).cwiseQuotient(m.inertia) * dt;
    const Eigen::Vector3d dth = w * dt;
    if (dth.norm() > 0.0) q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(dth.norm(), dth.normalized()))).normalized();
  }
  EXPECT_TRUE(reached);
  EXPECT_NEAR(p.z(), 10.0, 0.02);
  EXPECT_LT(p.head<2>().norm(), 0.01);
  EXPECT_EQ(fc.mode(), vehicle::FlightMode::guided);
}

TEST(Cascade, PositionLoopFollowsTheLineWithinItsLimits) {
  const FlightControllerConfig c;
  const Eigen::Vector3d at(0.0, 0.0, 10.0);
  // Far along a horizontal line: the horizontal limit.
  const Eigen::Vector3d v = line_velocity(c, at, at, Eigen::Vector3d(100.0, 0.0, 10.0), 5.0, c.climb_speed_max);
  EXPECT_NEAR(v.x(), 5.0, 1e-9);
  EXPECT_NEAR(v.y(), 0.0, 1e-9);
  EXPECT_NEAR(v.z(), 0.0, 1e-9);
  // Off the line: pulled back across it at the position gain.
  const Eigen::Vector3d off(50.0, 1.0, 10.0);
  EXPECT_NEAR(line_velocity(c, off, at, Eigen::Vector3d(100.0, 0.0, 10.0), 5.0, c.climb_speed_max).y(), -c.position_p,
              1e-9);
  // Straight up: the climb limit.
  EXPECT_NEAR(line_velocity(c, at, at, Eigen::Vector3d(0.0, 0.0, 100.0), 5.0, 1.5).z(), 1.5, 1e-9);
  // At the target: nothing.
  EXPECT_EQ(line_velocity(c, at, at, at, 5.0, 1.5), Eigen::Vector3d::Zero());
}

TEST(Cascade, VelocityLoopIsBoundedAndFreezesItsIntegralOnTheGround) {
  FlightControllerConfig c;
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  const Eigen::Vector3d a = velocity_to_acceleration(c, Eigen::Vector3d(100.0, 0.0, -100.0), Eigen::Vector3d::Zero(),
                                                     Eigen::Vector3d::Zero(), 0.01, true, integral);
  EXPECT_NEAR(a.head<2>().norm(), 9.80665 * std::tan(c.max_tilt), 1e-9);
  EXPECT_NEAR(a.z(), -c.accel_down_max_g * 9.80665, 1e-9);
  EXPECT_EQ(integral, Eigen::Vector3d::Zero());
  (void)velocity_to_acceleration(c, Eigen::Vector3d(100.0, 0.0, 0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                 0.01, false, integral);
  EXPECT_NEAR(integral.x(), c.velocity_i * 100.0 * 0.01, 1e-12);
  c.accel_up_max_g = 0.5;
  EXPECT_NEAR(velocity_to_acceleration(c, Eigen::Vector3d(0.0, 0.0, 100.0), Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d::Zero(), 0.01, true, integral)
                  .z(),
              0.5 * 9.80665, 1e-9);
}

TEST(Cascade, AttitudeSetpointPointsTheThrustWithTheHeading) {
  const FlightControllerConfig c;
  const ThrustSetpoint hover = acceleration_to_attitude(c, 2.0, Eigen::Vector3d::Zero(), std::numbers::pi / 2);
  EXPECT_NEAR((hover.force - Eigen::Vector3d(0.0, 0.0, 2.0 * 9.80665)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((hover.attitude.col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((hover.attitude.col(0) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9);  // heading north
  // Falling as fast as asked is bounded by the least thrust; tilt by max_tilt.
  const ThrustSetpoint sideways = acceleration_to_attitude(c, 2.0, Eigen::Vector3d(100.0, 0.0, -9.80665), 0.0);
  EXPECT_NEAR(sideways.force.z(), c.thrust_min_weight * 2.0 * 9.80665, 1e-9);
  EXPECT_NEAR(std::atan2(sideways.force.head<2>().norm(), sideways.force.z()), c.max_tilt, 1e-9);
}

TEST(Cascade, AttitudeAndRateLoopsCorrectTheError) {
  const FlightControllerConfig c;
  const Eigen::Matrix3d level = Eigen::Matrix3d::Identity();
  EXPECT_NEAR((attitude_to_rates(c, level, level, 0.5) - Eigen::Vector3d(0.0, 0.0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(attitude_to_rates(c, level, level, 100.0).z(), c.yaw_rate_headroom * c.yaw_rate_max, 1e-12);
  // Rolled right (negative about x): a positive roll rate back, bounded by rate_max_tilt.
  const Eigen::Matrix3d rolled = Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(attitude_to_rates(c, level, rolled, 0.0).x(), c.attitude_p_tilt * std::sin(0.1), 1e-9);
  EXPECT_NEAR(
      attitude_to_rates(c, level, Eigen::AngleAxisd(-1.5, Eigen::Vector3d::UnitX()).toRotationMatrix(), 0.0).x(),
      c.rate_max_tilt, 1e-12);
  const Eigen::Vector3d inertia(0.045, 0.045, 0.08);
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  EXPECT_EQ(rates_to_torque(c, inertia, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.01, false, integral),
            Eigen::Vector3d::Zero());
  const Eigen::Vector3d tau =
      rates_to_torque(c, inertia, Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.01, true, integral);
  EXPECT_NEAR(tau.x(), inertia.x() * c.rate_p_tilt, 1e-12);
  EXPECT_EQ(integral, Eigen::Vector3d::Zero());
}

TEST(Angles, WrapAndYaw) {
  EXPECT_NEAR(wrap_angle(3.0 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-12);
  EXPECT_NEAR(yaw_of(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()))), 1.0, 1e-12);
}

}  // namespace
}  // namespace ama::sim
