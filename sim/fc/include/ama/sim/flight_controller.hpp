#pragma once
/// The multirotor flight controller: guided-mode command handling, cascaded
/// position -> velocity -> attitude -> rate loops, a quad-X mixer with motor saturation, and the
/// battery and link-loss failsafes. Pure C++ with Eigen: no physics engine inside. It reads the
/// vehicle's estimated state and returns motor speed commands.
///
/// Frames: ENU world (x east, y north, z up) [m]; body x forward, y left, z up.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

#include "ama/vehicle/vehicle_link.hpp"

namespace ama::sim {

inline constexpr int kMotorCount = 4;

/// The rigid-body and rotor parameters the controller (and the physics) use.
struct MultirotorModel {
  double mass = 1.0;                          ///< [kg]
  Eigen::Vector3d inertia{0.01, 0.01, 0.02};  ///< principal moments [kg m^2]
  double arm_length = 0.2;                    ///< centre to rotor axis [m]
  double kf = 1e-6;                           ///< thrust per motor = kf * w^2 [N/(rad/s)^2]
  double km = 1e-8;                           ///< reaction torque = km * w^2 [N m/(rad/s)^2]
  double omega_min = 0.0;                     ///< idle motor speed when armed [rad/s]
  double omega_max = 1000.0;                  ///< [rad/s]
};

/// Quad-X layout: rotor positions in the body frame [m], motor i at column i:
/// 0 front-left, 1 rear-left, 2 rear-right, 3 front-right.
[[nodiscard]] Eigen::Matrix<double, 3, kMotorCount> motor_positions(double arm_length);
/// Spin direction of motor i: +1 counter-clockwise seen from above (reaction torque -km w^2 about z).
[[nodiscard]] double motor_spin(int motor);

/// Gains, limits and guided-mode behaviour. Gains are on accelerations, so they do not depend
/// on the airframe's mass or inertia.
struct FlightControllerConfig {
  double position_p = 0.8;            ///< [1/s]
  double velocity_p = 1.8;            ///< [1/s]
  double velocity_i = 0.4;            ///< [1/s^2]
  double velocity_i_limit = 3.0;      ///< integral term bound [m/s^2]
  double accel_max = 4.0;             ///< setpoint acceleration bound [m/s^2]
  double max_tilt = 0.6;              ///< [rad]
  double climb_speed_max = 2.5;       ///< [m/s]
  double descent_speed_max = 2.0;     ///< [m/s]
  double attitude_p_tilt = 5.0;       ///< [1/s]
  double attitude_p_yaw = 2.5;        ///< [1/s]
  double rate_p_tilt = 18.0;          ///< [1/s]
  double rate_i_tilt = 10.0;          ///< [1/s^2]
  double rate_p_yaw = 8.0;            ///< [1/s]
  double rate_max_tilt = 3.0;         ///< [rad/s]
  double yaw_rate_max = 1.5;          ///< [rad/s]
  double waypoint_speed = 10.0;       ///< default goto speed [m/s]
  double waypoint_radius = 2.0;       ///< "reached" within this distance [m] ...
  double reached_speed = 1.0;         ///< ... and below this speed [m/s]
  double takeoff_speed = 2.5;         ///< [m/s]
  double land_speed = 0.5;            ///< final descent [m/s]
  double land_speed_high = 2.0;       ///< descent above land_slow_height [m/s]
  double land_slow_height = 10.0;     ///< above launch [m]
  double rtl_altitude = 15.0;         ///< minimum return altitude above launch [m]
  double yaw_reached = 0.05;          ///< heading tolerance for set_yaw completion [rad]
  double battery_low_pct = 20.0;      ///< below: return to launch (0 disables) [%]
  double battery_critical_pct = 8.0;  ///< below: land where it is (0 disables) [%]
  double link_hold_timeout = 2.0;     ///< no heartbeat for this long: hold (0 disables) [s]
  double link_rtl_timeout = 10.0;     ///< no heartbeat for this long: return to launch [s]
  // The cascade's bounds and the land detector.
  double brake_decel_fraction = 0.5;  ///< braking deceleration of the position loop, of accel_max
  double rtl_descent_speed = 2.0;     ///< horizontal approach to home during the RTL descent [m/s]
  double accel_up_max_g = 1.0;        ///< upward acceleration setpoint bound [g]
  double accel_down_max_g = 0.8;      ///< downward acceleration setpoint bound [g]
  double thrust_min_weight = 0.1;     ///< least vertical thrust, a fraction of the weight
  double yaw_rate_headroom = 1.5;     ///< body yaw-rate setpoint bound, a multiple of yaw_rate_max
  double rate_i_limit = 2.0;          ///< rate integral term bound [rad/s^2]
  double yaw_reached_rate = 0.1;      ///< set_yaw completes below this yaw rate [rad/s]
  double land_detect_time = 0.6;      ///< stalled in the descent this long: touchdown [s]
  double land_thrust_cut = 0.6;       ///< collective reduction over land_detect_time, a fraction
  double land_thrust_floor = 0.5;     ///< ... down to this fraction of the commanded collective
};

/// The control cascade, PX4-style: position -> velocity -> acceleration -> attitude -> rate ->
/// torque, each stage a pure function of its inputs, the configuration and the integrator it is
/// given. Frames as above.

/// Position -> velocity [m/s] on the straight line from `origin` to `target`: speed along the line
/// (braking curve, bounded so that neither `speed_limit` horizontally nor `climb_limit` /
/// descent_speed_max vertically is exceeded), position gain across it.
[[nodiscard]] Eigen::Vector3d line_velocity(const FlightControllerConfig& c, const Eigen::Vector3d& position,
                                            const Eigen::Vector3d& origin, const Eigen::Vector3d& target,
                                            double speed_limit, double climb_limit);
/// Velocity -> acceleration setpoint [m/s^2]: PI on the velocity error plus the setpoint's change
/// `dv_sp` over `dt` as feed-forward, bounded by max_tilt horizontally and by accel_up_max_g /
/// accel_down_max_g vertically. The integral does not grow while `frozen` (on the ground).
[[nodiscard]] Eigen::Vector3d velocity_to_acceleration(const FlightControllerConfig& c, const Eigen::Vector3d& v_sp,
                                                       const Eigen::Vector3d& dv_sp, const Eigen::Vector3d& v,
                                                       double dt, bool frozen, Eigen::Vector3d& integral);
/// The thrust vector [N] for an acceleration setpoint and the attitude (body to ENU) that points
/// the body z axis along it with heading `yaw` [rad].
struct ThrustSetpoint {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();
};
[[nodiscard]] ThrustSetpoint acceleration_to_attitude(const FlightControllerConfig& c, double mass,
                                                      const Eigen::Vector3d& accel, double yaw);
/// Attitude -> body rate setpoint [rad/s]: the geometric attitude error of `attitude` against
/// `attitude_sp` times the attitude gains, `yaw_rate_ff` added about z, bounded.
[[nodiscard]] Eigen::Vector3d attitude_to_rates(const FlightControllerConfig& c, const Eigen::Matrix3d& attitude_sp,
                                                const Eigen::Matrix3d& attitude, double yaw_rate_ff);
/// Rates -> body torque [N m]: P on the rate error (and I on roll and pitch, not growing while
/// `frozen`) to an angular acceleration, times `inertia`, plus the gyroscopic term.
[[nodiscard]] Eigen::Vector3d rates_to_torque(const FlightControllerConfig& c, const Eigen::Vector3d& inertia,
                                              const Eigen::Vector3d& rate_sp, const Eigen::Vector3d& rates, double dt,
                                              bool frozen, Eigen::Vector3d& integral);

/// The estimated state the controller flies on.
struct FcInput {
  double time = 0.0;                                             ///< [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            ///< ENU [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();            ///< ENU [m/s]
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  ///< body to ENU
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();          ///< body frame [rad/s]
  double battery_pct = 100.0;                                    ///< [%]
};

/// Motor speed commands [rad/s], plus what the controller asked for (for logs and the land detector).
struct FcOutput {
  std::array<double, kMotorCount> omega{};
  double collective_thrust = 0.0;  ///< [N]
  bool motors_on = false;
};

/// Yaw of a body-to-ENU quaternion [rad], counter-clockwise from east.
[[nodiscard]] double yaw_of(const Eigen::Quaterniond& q);
/// Wraps an angle to (-pi, pi].
[[nodiscard]] double wrap_angle(double a);

class FlightController {
 public:
  FlightController(MultirotorModel model, FlightControllerConfig config);

  /// Handles one guided-mode command (arm, disarm, takeoff, go_to, set_yaw, hold, land,
  /// return_to_launch). Other kinds are rejected here; the vehicle handles its payload and gimbal.
  void handle(const vehicle::VehicleCommand& command, const FcInput& state);
  /// Marks the onboard process alive at `time` [s].
  void heartbeat(double time);
  /// One control step: runs the mode logic, failsafes and loops; `dt` [s] since the last step.
  [[nodiscard]] FcOutput update(const FcInput& state, double dt);
  /// Notifications produced since the last call.
  std::vector<vehicle::VehicleNotification> take_notifications();

  [[nodiscard]] vehicle::FlightMode mode() const { return mode_; }
  [[nodiscard]] bool armed() const { return mode_ != vehicle::FlightMode::disarmed; }
  [[nodiscard]] bool landed() const { return landed_; }
  [[nodiscard]] const Eigen::Vector3d& home() const { return home_; }
  [[nodiscard]] const Eigen::Vector3d& position_target() const { return position_target_; }
  [[nodiscard]] double yaw_target() const { return yaw_setpoint_; }
  [[nodiscard]] const MultirotorModel& model() const { return model_; }
  [[nodiscard]] const FlightControllerConfig& config() const { return config_; }
  /// Sets the launch point used by return_to_launch before arming (otherwise the arm position).
  void set_home(const Eigen::Vector3d& home) {
    home_ = home;
    home_set_ = true;
  }

  /// The quad-X mixer: desired collective thrust [N] and body torques [N m] to motor speeds
  /// [rad/s], keeping roll/pitch over yaw when motors saturate.
  [[nodiscard]] std::array<double, kMotorCount> mix(double thrust, const Eigen::Vector3d& torque) const;

 private:
  enum class RtlPhase { climb, cruise, descend };
  void notify(double time, vehicle::NotificationKind kind, vehicle::CommandId id, std::string reason);
  void abort_position_command(double time, const char* why);
  void abort_yaw_command(double time, const char* why);
  void start_land(double time, const FcInput& s);
  void start_rtl(double time, const FcInput& s);
  void start_hold(const FcInput& s);
  void run_failsafes(const FcInput& s);
  void run_mode_logic(const FcInput& s, double dt);
  Eigen::Vector3d velocity_setpoint(const FcInput& s, double dt);
  void reset_integrators();

  MultirotorModel model_;
  FlightControllerConfig config_;
  Eigen::Matrix4d allocation_inverse_;
  double thrust_min_ = 0.0, thrust_max_ = 0.0;

  vehicle::FlightMode mode_ = vehicle::FlightMode::disarmed;
  bool landed_ = true;
  bool home_set_ = false;
  Eigen::Vector3d home_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d path_origin_ = Eigen::Vector3d::Zero();
  double speed_limit_ = 0.0;  // horizontal, current position command [m/s]
  double vertical_speed_limit_ = 0.0;
  Eigen::Vector3d velocity_sp_ = Eigen::Vector3d::Zero();  // slew-limited setpoint
  Eigen::Vector3d velocity_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_integral_ = Eigen::Vector3d::Zero();
  double yaw_setpoint_ = 0.0;
  double yaw_goal_ = 0.0;
  double spin_rate_ = 0.0;       // 0: turning to yaw_goal_
  double spin_remaining_ = 0.0;  // [rad]
  bool yaw_command_active_ = false;
  vehicle::CommandId yaw_command_id_ = 0;
  std::optional<vehicle::CommandId> position_command_id_;
  vehicle::CommandKind position_command_kind_ = vehicle::CommandKind::hold;
  bool reached_reported_ = true;
  RtlPhase rtl_phase_ = RtlPhase::climb;
  double rtl_altitude_abs_ = 0.0;
  double land_still_time_ = 0.0;
  double last_collective_ = 0.0;
  bool failsafe_battery_low_ = false;
  bool failsafe_battery_critical_ = false;
  bool failsafe_link_hold_ = false;
  bool failsafe_link_rtl_ = false;
  bool heartbeat_seen_ = false;
  double last_heartbeat_ = 0.0;
  std::vector<vehicle::VehicleNotification> notifications_;
};

}  // namespace ama::sim
