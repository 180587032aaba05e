#include "ama/sim/flight_controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace ama::sim {
namespace {

using vehicle::CommandKind;
using vehicle::FlightMode;
using vehicle::NotificationKind;

constexpr double kGravity = 9.80665;  // [m/s^2]

Eigen::Vector3d vee(const Eigen::Matrix3d& m) { return {m(2, 1), m(0, 2), m(1, 0)}; }

/// Speed that brings an error of `distance` to zero: linear near zero, then the braking curve
/// of deceleration `decel`, bounded by `limit`.
double approach_speed(double distance, double gain, double decel, double limit) {
  return std::min({gain * distance, std::sqrt(2.0 * decel * distance), limit});
}

Eigen::Vector2d clamp_norm(const Eigen::Vector2d& v, double limit) {
  const double n = v.norm();
  return n > limit && n > 0.0 ? Eigen::Vector2d(v * (limit / n)) : v;
}

}  // namespace

Eigen::Matrix<double, 3, kMotorCount> motor_positions(double arm_length) {
  const double d = arm_length / std::numbers::sqrt2;
  Eigen::Matrix<double, 3, kMotorCount> p;
  p.col(0) << d, d, 0.0;    // front-left
  p.col(1) << -d, d, 0.0;   // rear-left
  p.col(2) << -d, -d, 0.0;  // rear-right
  p.col(3) << d, -d, 0.0;   // front-right
  return p;
}

double motor_spin(int motor) { return motor % 2 == 0 ? 1.0 : -1.0; }

double yaw_of(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

double wrap_angle(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a <= 0.0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

FlightController::FlightController(MultirotorModel model, FlightControllerConfig config)
    : model_(std::move(model)), config_(config) {
  const auto p = motor_positions(model_.arm_length);
  const double c = model_.km / model_.kf;
  Eigen::Matrix4d a;
  for (int i = 0; i < kMotorCount; ++i) {
    a(0, i) = 1.0;
    a(1, i) = p(1, i);
    a(2, i) = -p(0, i);
    a(3, i) = -motor_spin(i) * c;
  }
  allocation_inverse_ = a.inverse();
  thrust_min_ = model_.kf * model_.omega_min * model_.omega_min;
  thrust_max_ = model_.kf * model_.omega_max * model_.omega_max;
}

std::array<double, kMotorCount> FlightController::mix(double thrust, const Eigen::Vector3d& torque) const {
  const Eigen::Vector4d tilt = allocation_inverse_ * Eigen::Vector4d(0.0, torque.x(), torque.y(), 0.0);
  const Eigen::Vector4d yaw = allocation_inverse_ * Eigen::Vector4d(0.0, 0.0, 0.0, torque.z());
  const double span = thrust_max_ - thrust_min_;
  Eigen::Vector4d r = tilt;
  const double r_span = r.maxCoeff() - r.minCoeff();
  if (r_span > span) r *= span / r_span;  // roll/pitch alone exceed the motor range: scale them
  // Collective per motor, moved so roll/pitch fit (roll/pitch win over collective).
  double base = std::clamp(thrust / kMotorCount, thrust_min_ - r.minCoeff(), thrust_max_ - r.maxCoeff());
  if (thrust_min_ - r.minCoeff() > thrust_max_ - r.maxCoeff()) base = 0.5 * (thrust_min_ + thrust_max_);
  Eigen::Vector4d t = Eigen::Vector4d::Constant(base) + r;
  // The largest share of the yaw torque that still fits.
  double k = 1.0;
  for (int i = 0; i < kMotorCount; ++i) {
    if (yaw(i) > 0.0) k = std::min(k, std::max(0.0, (thrust_max_ - t(i)) / yaw(i)));
    if (yaw(i) < 0.0) k = std::min(k, std::max(0.0, (thrust_min_ - t(i)) / yaw(i)));
  }
  t += k * yaw;
  std::array<double, kMotorCount> omega{};
  for (int i = 0; i < kMotorCount; ++i)
    omega[static_cast<std::size_t>(i)] = std::sqrt(std::clamp(t(i), thrust_min_, thrust_max_) / model_.kf);
  return omega;
}

void FlightController::notify(double time, NotificationKind kind, vehicle::CommandId id, std::string reason) {
  notifications_.push_back(vehicle::VehicleNotification{time, kind, id, std::move(reason)});
}

std::vector<vehicle::VehicleNotification> FlightController::take_notifications() {
  return std::exchange(notifications_, {});
}

void FlightController::heartbeat(double time) {
  heartbeat_seen_ = true;
  last_heartbeat_ = time;
  failsafe_link_hold_ = false;
  failsafe_link_rtl_ = false;
}

void FlightController::reset_integrators() {
  velocity_integral_.setZero();
  rate_integral_.setZero();
}

void FlightController::abort_position_command(double time, const char* why) {
  if (position_command_id_) notify(time, NotificationKind::aborted, *position_command_id_, why);
  position_command_id_.reset();
}

void FlightController::abort_yaw_command(double time, const char* why) {
  if (yaw_command_active_) notify(time, NotificationKind::aborted, yaw_command_id_, why);
  yaw_command_active_ = false;
  spin_rate_ = 0.0;
  yaw_goal_ = yaw_setpoint_;
}

void FlightController::start_hold(const FcInput& s) {
  // Hold at the stopping point: where braking at the controller's deceleration ends.
  const double decel = config_.brake_decel_fraction * config_.accel_max;
  const Eigen::Vector3d v = s.velocity;
  mode_ = FlightMode::guided;
  position_target_ = s.position + v * (v.norm() / (2.0 * decel));
  path_origin_ = position_target_;
  speed_limit_ = config_.waypoint_speed;
  vertical_speed_limit_ = config_.climb_speed_max;
  position_command_kind_ = CommandKind::hold;
  reached_reported_ = false;
}

void FlightController::start_land(double /*time*/, const FcInput& s) {
  mode_ = FlightMode::land;
  position_target_ = s.position;
  speed_limit_ = config_.waypoint_speed;
  land_still_time_ = 0.0;
  position_command_kind_ = CommandKind::land;
}

void FlightController::start_rtl(double /*time*/, const FcInput& s) {
  mode_ = FlightMode::rtl;
  rtl_phase_ = RtlPhase::climb;
  rtl_altitude_abs_ = std::max(s.position.z(), home_.z() + config_.rtl_altitude);
  position_target_ = Eigen::Vector3d(s.position.x(), s.position.y(), rtl_altitude_abs_);
  path_origin_ = s.position;
  speed_limit_ = config_.waypoint_speed;
  vertical_speed_limit_ = config_.climb_speed_max;
  land_still_time_ = 0.0;
  position_command_kind_ = CommandKind::return_to_launch;
}

void FlightController::handle(const vehicle::VehicleCommand& c, const FcInput& s) {
  const double t = s.time;
  const auto reject = [&](const char* why) { notify(t, NotificationKind::rejected, c.id, why); };
  const bool airborne = armed() && !landed_;
  const bool battery_failsafe = failsafe_battery_low_ || failsafe_battery_critical_;
  switch (c.kind) {
    case CommandKind::arm:
      if (armed()) return reject("already armed");
      if (!landed_) return reject("not on the ground");
      if (config_.battery_critical_pct > 0.0 && s.battery_pct <= config_.battery_critical_pct)
        return reject("battery critical");
      mode_ = FlightMode::idle;
      if (!home_set_) home_ = s.position;
      yaw_setpoint_ = yaw_goal_ = yaw_of(s.attitude);
      reset_integrators();
      failsafe_battery_low_ = failsafe_battery_critical_ = false;
      notify(t, NotificationKind::accepted, c.id, "");
      notify(t, NotificationKind::completed, c.id, "armed");
      return;
    case CommandKind::disarm:
      if (!armed()) return reject("not armed");
      if (!landed_) return reject("airborne");
      mode_ = FlightMode::disarmed;
      notify(t, NotificationKind::accepted, c.id, "");
      notify(t, NotificationKind::completed, c.id, "disarmed");
      return;
    case CommandKind::takeoff:
      if (!armed()) return reject("not armed");
      if (!landed_ || mode_ != FlightMode::idle) return reject("not on the ground");
      if (!(c.altitude > 0.0)) return reject("altitude must be positive");
      if (battery_failsafe) return reject("battery failsafe active");
      mode_ = FlightMode::takeoff;
      position_target_ = Eigen::Vector3d(s.position.x(), s.position.y(), home_.z() + c.altitude);
      path_origin_ = s.position;
      speed_limit_ = config_.waypoint_speed;
      vertical_speed_limit_ = config_.takeoff_speed;
      velocity_sp_.setZero();
      reset_integrators();
      position_command_id_ = c.id;
      position_command_kind_ = CommandKind::takeoff;
      reached_reported_ = false;
      notify(t, NotificationKind::accepted, c.id, "");
      return;
    case CommandKind::go_to:
      if (!airborne) return reject("not flying");
      if (battery_failsafe) return reject("battery failsafe active");
      if (!std::isfinite(c.target[0]) || !std::isfinite(c.target[1]) || !std::isfinite(c.target[2]))
        return reject("target not finite");
      abort_position_command(t, "superseded");
      // Fly the line from the previous target when the vehicle is there, else from where it is.
      path_origin_ =
          (position_target_ - s.position).norm() < 1.5 * config_.waypoint_radius ? position_target_ : s.position;
      mode_ = FlightMode::guided;
      position_target_ = Eigen::Vector3d(c.target[0], c.target[1], c.target[2]);
      speed_limit_ = c.speed > 0.0 ? c.speed : config_.waypoint_speed;
      vertical_speed_limit_ = config_.climb_speed_max;
      position_command_id_ = c.id;
      position_command_kind_ = CommandKind::go_to;
      reached_reported_ = false;
      if (heartbeat_seen_) heartbeat(t);
      notify(t, NotificationKind::accepted, c.id, "");
      return;
    case CommandKind::hold:
      if (!airborne) return reject("not flying");
      if (failsafe_battery_critical_) return reject("battery failsafe active");
      abort_position_command(t, "superseded");
      start_hold(s);
      position_command_id_ = c.id;
      if (heartbeat_seen_) heartbeat(t);
      notify(t, NotificationKind::accepted, c.id, "");
      return;
    case CommandKind::land:
      if (!armed()) return reject("not armed");
      if (landed_) {
        mode_ = FlightMode::disarmed;
        notify(t, NotificationKind::accepted, c.id, "");
        notify(t, NotificationKind::completed, c.id, "landed");
        return;
      }
      abort_position_command(t, "superseded");
      start_land(t, s);
      position_command_id_ = c.id;
      notify(t, NotificationKind::accepted, c.id, "");
      return;
    case CommandKind::return_to_launch:
      if (!airborne) return reject("not flying");
      if (failsafe_battery_critical_) return reject("battery failsafe active");
      abort_position_command(t, "superseded");
      start_rtl(t, s);
      position_command_id_ = c.id;
      notify(t, NotificationKind::accepted, c.id, "");
      return;
    case CommandKind::set_yaw:
      if (!airborne) return reject("not flying");
      if (c.yaw_rate != 0.0 && !(c.turns > 0.0 && std::isfinite(c.turns) && std::isfinite(c.yaw_rate)))
        return reject("turns must be positive");
      if (c.yaw_rate == 0.0 && !std::isfinite(c.yaw)) return reject("yaw not finite");
      abort_yaw_command(t, "superseded");
      if (c.yaw_rate != 0.0) {
        spin_rate_ = std::clamp(c.yaw_rate, -config_.yaw_rate_max, config_.yaw_rate_max);
        spin_remaining_ = c.turns * 2.0 * std::numbers::pi;
      } else {
        spin_rate_ = 0.0;
        yaw_goal_ = wrap_angle(c.yaw);
      }
      yaw_command_active_ = true;
      yaw_command_id_ = c.id;
      notify(t, NotificationKind::accepted, c.id, "");
      return;
    case CommandKind::set_gimbal_pitch:
    case CommandKind::gripper_grab:
    case CommandKind::gripper_release:
      return reject("not a flight controller command");
  }
}

void FlightController::run_failsafes(const FcInput& s) {
  if (!armed() || landed_) return;
  const double t = s.time;
  if (config_.battery_critical_pct > 0.0 && s.battery_pct <= config_.battery_critical_pct &&
      !failsafe_battery_critical_) {
    failsafe_battery_critical_ = true;
    notify(t, NotificationKind::failsafe, 0, "battery_critical");
    if (mode_ != FlightMode::land) {
      abort_position_command(t, "failsafe");
      start_land(t, s);
    }
    return;
  }
  if (config_.battery_low_pct > 0.0 && s.battery_pct <= config_.battery_low_pct && !failsafe_battery_low_) {
    failsafe_battery_low_ = true;
    notify(t, NotificationKind::failsafe, 0, "battery_low");
    if (mode_ != FlightMode::land && mode_ != FlightMode::rtl) {
      abort_position_command(t, "failsafe");
      start_rtl(t, s);
    }
    return;
  }
  if (config_.link_hold_timeout > 0.0 && heartbeat_seen_) {
    const double gap = t - last_heartbeat_;
    if (gap > config_.link_rtl_timeout && !failsafe_link_rtl_) {
      failsafe_link_rtl_ = true;
      notify(t, NotificationKind::failsafe, 0, "link_lost_rtl");
      if (mode_ != FlightMode::land && mode_ != FlightMode::rtl) {
        abort_position_command(t, "failsafe");
        start_rtl(t, s);
      }
    } else if (gap > config_.link_hold_timeout && !failsafe_link_hold_) {
      failsafe_link_hold_ = true;
      notify(t, NotificationKind::failsafe, 0, "link_lost");
      if (mode_ != FlightMode::land && mode_ != FlightMode::rtl) {
        abort_position_command(t, "failsafe");
        start_hold(s);
      }
    }
  }
}

void FlightController::run_mode_logic(const FcInput& s, double dt) {
  const double t = s.time;
  const double speed = s.velocity.norm();
  switch (mode_) {
    case FlightMode::disarmed:
    case FlightMode::idle:
      return;
    case FlightMode::takeoff:
      if (landed_ && s.position.z() > home_.z() + 0.1 && s.velocity.z() > 0.05) landed_ = false;
      if (landed_ && s.position.z() > position_target_.z() - 0.5) landed_ = false;
      if (!landed_ && s.position.z() >= position_target_.z() - std::min(config_.waypoint_radius, 0.5) &&
          speed < config_.reached_speed) {
        if (position_command_id_) notify(t, NotificationKind::completed, *position_command_id_, "reached");
        position_command_id_.reset();
        mode_ = FlightMode::guided;
        position_command_kind_ = CommandKind::hold;
        vertical_speed_limit_ = config_.climb_speed_max;
        reached_reported_ = true;
      }
      return;
    case FlightMode::guided:
      if (!reached_reported_ && (position_target_ - s.position).norm() < config_.waypoint_radius &&
          speed < config_.reached_speed) {
        reached_reported_ = true;
        if (position_command_id_) notify(t, NotificationKind::completed, *position_command_id_, "reached");
        position_command_id_.reset();
      }
      return;
    case FlightMode::rtl:
      if (rtl_phase_ == RtlPhase::climb && std::abs(s.position.z() - rtl_altitude_abs_) < 1.0) {
        rtl_phase_ = RtlPhase::cruise;
        path_origin_ = s.position;
        position_target_ = Eigen::Vector3d(home_.x(), home_.y(), rtl_altitude_abs_);
      } else if (rtl_phase_ == RtlPhase::cruise &&
                 (position_target_ - s.position).head<2>().norm() < std::max(0.3, 0.25 * config_.waypoint_radius) &&
                 speed < config_.reached_speed) {
        rtl_phase_ = RtlPhase::descend;
        land_still_time_ = 0.0;
      }
      if (rtl_phase_ != RtlPhase::descend) return;
      [[fallthrough]];
    case FlightMode::land: {
      // Land detector: descent commanded but the vehicle does not move; the thrust is then ramped
      // down (see update). In the air that makes it sink again and resets the detector; on the
      // ground it stays still and touchdown is declared.
      if (speed < 0.2) {
        land_still_time_ += dt;
      } else {
        land_still_time_ = 0.0;
      }
      if (land_still_time_ >= config_.land_detect_time) {
        landed_ = true;
        mode_ = FlightMode::disarmed;
        reset_integrators();
        abort_yaw_command(t, "landed");
        if (position_command_id_) notify(t, NotificationKind::completed, *position_command_id_, "landed");
        position_command_id_.reset();
      }
      return;
    }
  }
}

Eigen::Vector3d line_velocity(const FlightControllerConfig& c, const Eigen::Vector3d& position,
                              const Eigen::Vector3d& origin, const Eigen::Vector3d& target, double speed_limit,
                              double climb_limit) {
  const double decel = c.brake_decel_fraction * c.accel_max;
  const Eigen::Vector3d e = target - position;
  const Eigen::Vector3d seg = target - origin;
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  double along = 0.0;
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  if (seg.norm() > 1e-6) {
    dir = seg.normalized();
    along = e.dot(dir);
    across = e - along * dir;
  } else if (e.norm() > 1e-9) {
    dir = e.normalized();
    along = e.norm();
  }
  if (dir.squaredNorm() == 0.0) return Eigen::Vector3d::Zero();
  const double h = dir.head<2>().norm();
  const double vlim = dir.z() * along > 0.0 ? climb_limit : c.descent_speed_max;
  double limit = 1e9;
  if (h > 1e-9) limit = std::min(limit, speed_limit / h);
  if (std::abs(dir.z()) > 1e-9) limit = std::min(limit, vlim / std::abs(dir.z()));
  const double speed = std::copysign(approach_speed(std::abs(along), c.position_p, decel, limit), along);
  const Eigen::Vector3d v = dir * speed + c.position_p * across;
  return {v.x(), v.y(), std::clamp(v.z(), -c.descent_speed_max, climb_limit)};
}

Eigen::Vector3d velocity_to_acceleration(const FlightControllerConfig& c, const Eigen::Vector3d& v_sp,
                                         const Eigen::Vector3d& dv_sp, const Eigen::Vector3d& v, double dt, bool frozen,
                                         Eigen::Vector3d& integral) {
  const Eigen::Vector3d v_error = v_sp - v;
  if (!frozen) {
    integral += c.velocity_i * v_error * dt;
    integral = integral.cwiseMax(-c.velocity_i_limit).cwiseMin(c.velocity_i_limit);
  }
  Eigen::Vector3d accel =
      c.velocity_p * v_error + integral + (dt > 0.0 ? Eigen::Vector3d(dv_sp / dt) : Eigen::Vector3d::Zero());
  const double accel_h_max = kGravity * std::tan(c.max_tilt);
  accel.head<2>() = clamp_norm(accel.head<2>(), accel_h_max);
  accel.z() = std::clamp(accel.z(), -c.accel_down_max_g * kGravity, c.accel_up_max_g * kGravity);
  return accel;
}

ThrustSetpoint acceleration_to_attitude(const FlightControllerConfig& c, double mass, const Eigen::Vector3d& accel,
                                        double yaw) {
  ThrustSetpoint out;
  Eigen::Vector3d& force = out.force;
  force = mass * (accel + Eigen::Vector3d(0.0, 0.0, kGravity));
  force.z() = std::max(force.z(), c.thrust_min_weight * mass * kGravity);
  force.head<2>() = clamp_norm(force.head<2>(), force.z() * std::tan(c.max_tilt));
  const Eigen::Vector3d zb = force.normalized();
  const Eigen::Vector3d xc(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d yb = zb.cross(xc).normalized();
  const Eigen::Vector3d xb = yb.cross(zb);
  out.attitude.col(0) = xb;
  out.attitude.col(1) = yb;
  out.attitude.col(2) = zb;
  return out;
}

Eigen::Vector3d attitude_to_rates(const FlightControllerConfig& c, const Eigen::Matrix3d& attitude_sp,
                                  const Eigen::Matrix3d& attitude, double yaw_rate_ff) {
  const Eigen::Matrix3d& r_des = attitude_sp;
  const Eigen::Matrix3d& r = attitude;
  const Eigen::Vector3d e_r = 0.5 * vee(r_des.transpose() * r - r.transpose() * r_des);
  Eigen::Vector3d rate_sp(-c.attitude_p_tilt * e_r.x(), -c.attitude_p_tilt * e_r.y(), -c.attitude_p_yaw * e_r.z());
  rate_sp.z() += yaw_rate_ff;
  rate_sp.x() = std::clamp(rate_sp.x(), -c.rate_max_tilt, c.rate_max_tilt);
  rate_sp.y() = std::clamp(rate_sp.y(), -c.rate_max_tilt, c.rate_max_tilt);
  rate_sp.z() = std::clamp(rate_sp.z(), -c.yaw_rate_headroom * c.yaw_rate_max, c.yaw_rate_headroom * c.yaw_rate_max);
  return rate_sp;
}

Eigen::Vector3d rates_to_torque(const FlightControllerConfig& c, const Eigen::Vector3d& inertia,
                                const Eigen::Vector3d& rate_sp, const Eigen::Vector3d& rates, double dt, bool frozen,
                                Eigen::Vector3d& integral) {
  const Eigen::Vector3d rate_error = rate_sp - rates;
  if (!frozen) {
    integral.head<2>() += c.rate_i_tilt * rate_error.head<2>() * dt;
    integral = integral.cwiseMax(-c.rate_i_limit).cwiseMin(c.rate_i_limit);
  }
  const Eigen::Vector3d alpha(c.rate_p_tilt * rate_error.x() + integral.x(),
                              c.rate_p_tilt * rate_error.y() + integral.y(), c.rate_p_yaw * rate_error.z());
  const Eigen::Vector3d j_w = inertia.cwiseProduct(rates);
  return inertia.cwiseProduct(alpha) + rates.cross(j_w);
}

Eigen::Vector3d FlightController::velocity_setpoint(const FcInput& s, double dt) {
  const double decel = config_.brake_decel_fraction * config_.accel_max;
  const Eigen::Vector2d eh = (position_target_ - s.position).head<2>();
  const double dist = eh.norm();
  Eigen::Vector2d vh = Eigen::Vector2d::Zero();
  if (dist > 1e-9) vh = eh * (approach_speed(dist, config_.position_p, decel, speed_limit_) / dist);
  double vz = 0.0;
  const bool descending = mode_ == FlightMode::land || (mode_ == FlightMode::rtl && rtl_phase_ == RtlPhase::descend);
  if (descending) {
    const double height = s.position.z() - home_.z();
    vz = -(height > config_.land_slow_height ? config_.land_speed_high : config_.land_speed);
    if (mode_ == FlightMode::rtl) {
      const Eigen::Vector2d eh_home = (home_ - s.position).head<2>();
      const double d_home = eh_home.norm();
      vh = d_home > 1e-9
               ? Eigen::Vector2d(
                     eh_home * (approach_speed(d_home, config_.position_p, decel, config_.rtl_descent_speed) / d_home))
               : Eigen::Vector2d::Zero();
    }
  } else {
    const Eigen::Vector3d v =
        line_velocity(config_, s.position, path_origin_, position_target_, speed_limit_, vertical_speed_limit_);
    vh = v.head<2>();
    vz = v.z();
  }
  // Slew the setpoint so that it never asks for more than accel_max.
  const double dv_max = config_.accel_max * dt;
  const Eigen::Vector2d dvh = clamp_norm(vh - velocity_sp_.head<2>(), dv_max);
  const double dvz = std::clamp(vz - velocity_sp_.z(), -dv_max, dv_max);
  const Eigen::Vector3d previous = velocity_sp_;
  velocity_sp_.head<2>() += dvh;
  velocity_sp_.z() += dvz;
  return velocity_sp_ - previous;
}

FcOutput FlightController::update(const FcInput& s, double dt) {
  run_failsafes(s);
  run_mode_logic(s, dt);
  FcOutput out;
  if (mode_ == FlightMode::disarmed) {
    velocity_sp_.setZero();
    last_collective_ = 0.0;
    return out;
  }
  out.motors_on = true;
  if (mode_ == FlightMode::idle) {
    out.omega.fill(model_.omega_min);
    velocity_sp_.setZero();
    last_collective_ = 0.0;
    return out;
  }

  // Yaw setpoint: a spin advances it at the commanded rate, a heading slews toward the goal.
  if (spin_rate_ != 0.0) {
    const double step = spin_rate_ * dt;
    if (std::abs(step) >= spin_remaining_) {
      yaw_setpoint_ = wrap_angle(yaw_setpoint_ + std::copysign(spin_remaining_, spin_rate_));
      spin_remaining_ = 0.0;
      spin_rate_ = 0.0;
      yaw_goal_ = yaw_setpoint_;
    } else {
      yaw_setpoint_ = wrap_angle(yaw_setpoint_ + step);
      spin_remaining_ -= std::abs(step);
    }
  } else {
    const double d = wrap_angle(yaw_goal_ - yaw_setpoint_);
    yaw_setpoint_ = wrap_angle(yaw_setpoint_ + std::clamp(d, -config_.yaw_rate_max * dt, config_.yaw_rate_max * dt));
  }
  const double yaw = yaw_of(s.attitude);
  if (yaw_command_active_ && spin_rate_ == 0.0 && std::abs(wrap_angle(yaw_goal_ - yaw)) < config_.yaw_reached &&
      std::abs(s.body_rates.z()) < config_.yaw_reached_rate) {
    yaw_command_active_ = false;
    notify(s.time, NotificationKind::completed, yaw_command_id_, "yaw reached");
  }

  // Position -> velocity -> acceleration -> attitude -> rates -> torque.
  const Eigen::Vector3d dv_sp = velocity_setpoint(s, dt);
  const bool on_ground = landed_;
  const Eigen::Vector3d accel =
      velocity_to_acceleration(config_, velocity_sp_, dv_sp, s.velocity, dt, on_ground, velocity_integral_);
  const ThrustSetpoint thrust = acceleration_to_attitude(config_, model_.mass, accel, yaw_setpoint_);
  const Eigen::Matrix3d r = s.attitude.toRotationMatrix();
  double collective = std::max(0.0, thrust.force.dot(r.col(2)));
  const bool descending = mode_ == FlightMode::land || (mode_ == FlightMode::rtl && rtl_phase_ == RtlPhase::descend);
  if (descending && land_still_time_ > 0.0)
    collective *= std::max(config_.land_thrust_floor,
                           1.0 - config_.land_thrust_cut * land_still_time_ / config_.land_detect_time);
  last_collective_ = collective;
  const Eigen::Vector3d rate_sp = attitude_to_rates(config_, thrust.attitude, r, spin_rate_);
  const Eigen::Vector3d torque =
      rates_to_torque(config_, model_.inertia, rate_sp, s.body_rates, dt, on_ground, rate_integral_);

  out.collective_thrust = collective;
  out.omega = mix(collective, torque);
  return out;
}

}  // namespace ama::sim
