#pragma once
/// The vehicle link: how the onboard process flies a vehicle through its autopilot's guided mode.
/// Commands go in, state, notifications and camera frames come out. Header-only value types and one
/// abstract class; implementations live elsewhere (the in-process simulator, the DDS client).
///
/// Frame convention: ENU local frame, origin at the world origin (x east, y north, z up) [m];
/// yaw is measured from the x (east) axis, counter-clockwise positive [rad]; the attitude
/// quaternion rotates body (x forward, y left, z up) into ENU.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ama::vehicle {

/// Chosen by the sender; echoed in every notification about that command.
using CommandId = std::uint64_t;

enum class CommandKind : std::uint8_t {
  arm,               ///< spin the motors up to idle; only on the ground
  disarm,            ///< stop the motors; only on the ground
  takeoff,           ///< climb vertically to `altitude` above the launch point
  go_to,             ///< fly to (x, y, z) at `speed` (<= 0: the airframe's default waypoint speed)
  set_yaw,           ///< turn to `yaw` [rad] (absolute heading) when `yaw_rate` is 0; otherwise spin
                     ///< at `yaw_rate` [rad/s] (sign gives direction) for `turns` full turns
  hold,              ///< stop and hold the current position
  land,              ///< descend vertically at the land speed and disarm on touchdown
  return_to_launch,  ///< climb to the RTL altitude, fly home, land
  set_gimbal_pitch,  ///< camera pitch [rad]: 0 forward, -pi/2 straight down
  gripper_grab,      ///< close the gripper (picks up a payload within reach, of type `payload` if set)
  gripper_release,   ///< open the gripper (drops the payload of type `payload` if set, else the last one)
};

/// The longest payload type a grab can name (the wire's bound).
inline constexpr std::size_t kMaxPayloadTypeLength = 32;

/// One guided-mode command. Fields that do not apply to a kind are ignored.
struct VehicleCommand {
  CommandId id = 0;
  CommandKind kind = CommandKind::hold;
  double altitude = 0.0;           ///< takeoff [m] above launch
  std::array<double, 3> target{};  ///< go_to position, ENU [m]
  double speed = 0.0;              ///< go_to horizontal speed [m/s]
  double yaw = 0.0;                ///< set_yaw heading [rad]
  double yaw_rate = 0.0;           ///< set_yaw spin rate [rad/s]
  double turns = 0.0;              ///< set_yaw spin: number of full turns
  double gimbal_pitch = 0.0;       ///< set_gimbal_pitch [rad]
  std::string payload;             ///< gripper grab / release: a payload of this type (empty: any);
                                   ///< at most kMaxPayloadTypeLength characters

  static VehicleCommand arm(CommandId id) { return simple(id, CommandKind::arm); }
  static VehicleCommand disarm(CommandId id) { return simple(id, CommandKind::disarm); }
  static VehicleCommand hold(CommandId id) { return simple(id, CommandKind::hold); }
  static VehicleCommand land(CommandId id) { return simple(id, CommandKind::land); }
  static VehicleCommand return_to_launch(CommandId id) { return simple(id, CommandKind::return_to_launch); }
  static VehicleCommand gripper_grab(CommandId id, std::string payload_type = {}) {
    VehicleCommand c = simple(id, CommandKind::gripper_grab);
    c.payload = std::move(payload_type);
    return c;
  }
  static VehicleCommand gripper_release(CommandId id, std::string payload_type = {}) {
    VehicleCommand c = simple(id, CommandKind::gripper_release);
    c.payload = std::move(payload_type);
    return c;
  }
  static VehicleCommand takeoff(CommandId id, double altitude_m) {
    VehicleCommand c = simple(id, CommandKind::takeoff);
    c.altitude = altitude_m;
    return c;
  }
  static VehicleCommand go_to(CommandId id, double x_m, double y_m, double z_m, double speed_m_s = 0.0) {
    VehicleCommand c = simple(id, CommandKind::go_to);
    c.target = {x_m, y_m, z_m};
    c.speed = speed_m_s;
    return c;
  }
  static VehicleCommand set_yaw(CommandId id, double yaw_rad) {
    VehicleCommand c = simple(id, CommandKind::set_yaw);
    c.yaw = yaw_rad;
    return c;
  }
  static VehicleCommand spin(CommandId id, double rate_rad_s, double turns) {
    VehicleCommand c = simple(id, CommandKind::set_yaw);
    c.yaw_rate = rate_rad_s;
    c.turns = turns;
    return c;
  }
  static VehicleCommand set_gimbal_pitch(CommandId id, double pitch_rad) {
    VehicleCommand c = simple(id, CommandKind::set_gimbal_pitch);
    c.gimbal_pitch = pitch_rad;
    return c;
  }

 private:
  static VehicleCommand simple(CommandId id, CommandKind k) {
    VehicleCommand c;
    c.id = id;
    c.kind = k;
    return c;
  }
};

enum class FlightMode : std::uint8_t {
  disarmed,  ///< motors off
  idle,      ///< armed on the ground, motors at idle
  takeoff,
  guided,  ///< flying to or holding a guided target
  land,
  rtl,
};

/// The vehicle's state as the autopilot estimates it.
struct VehicleState {
  double time = 0.0;                           ///< [s] since the vehicle started
  std::array<double, 3> position{};            ///< ENU [m]
  std::array<double, 3> velocity{};            ///< ENU [m/s]
  std::array<double, 4> attitude{1, 0, 0, 0};  ///< quaternion w, x, y, z (body to ENU)
  double yaw = 0.0;                            ///< heading [rad] from east, counter-clockwise
  double battery_pct = 100.0;                  ///< remaining charge [%]
  double battery_voltage = 0.0;                ///< [V]
  FlightMode mode = FlightMode::disarmed;
  bool armed = false;
  bool landed = true;
  bool payload_held = false;
  double gimbal_pitch = 0.0;     ///< [rad]
  std::array<double, 3> home{};  ///< launch point, ENU [m]
};

enum class NotificationKind : std::uint8_t {
  accepted,   ///< the command was taken up
  rejected,   ///< the command cannot run now (see `reason`)
  completed,  ///< the command's goal was reached (e.g. "reached", "landed", "spin done")
  aborted,    ///< a later command or a failsafe replaced it before completion
  failsafe,   ///< a failsafe fired (reason: "battery_low", "battery_critical", "link_lost", ...)
};

struct VehicleNotification {
  double time = 0.0;  ///< [s]
  NotificationKind kind = NotificationKind::accepted;
  CommandId command_id = 0;  ///< 0 for failsafes
  std::string reason;
};

/// One camera image: 8-bit BGR, row-major, `width * height * 3` bytes, plus the pose it was taken at.
struct CameraFrame {
  double time = 0.0;  ///< [s]
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> bgr;
  std::array<double, 3> camera_position{};  ///< ENU [m]
  double camera_yaw = 0.0;                  ///< [rad]
  double camera_pitch = 0.0;                ///< [rad], 0 forward, -pi/2 down
  double focal_px = 0.0;                    ///< pinhole focal length [px]
};

/// A vehicle the onboard process flies. Implementations: the in-process simulator (lockstep) and
/// the DDS client of `ama-sim serve`. Methods never throw for flight outcomes; they report them
/// as notifications.
class VehicleLink {
 public:
  virtual ~VehicleLink() = default;
  VehicleLink() = default;
  VehicleLink(const VehicleLink&) = delete;
  VehicleLink& operator=(const VehicleLink&) = delete;

  /// The id of the vehicle behind the link.
  [[nodiscard]] virtual std::string vehicle_id() const = 0;
  /// Queues a command; its outcome arrives as notifications carrying `command.id`.
  virtual void send(const VehicleCommand& command) = 0;
  /// Tells the autopilot the onboard process is alive (the link-loss failsafe watches this).
  virtual void send_heartbeat() = 0;
  /// Lets `dt` [s] pass: in-process, simulated time advances by exactly dt (lockstep);
  /// over DDS, waits up to dt of wall time while taking what arrives.
  virtual void advance(double dt) = 0;
  /// The latest state.
  [[nodiscard]] virtual VehicleState state() const = 0;
  /// Notifications since the last call, oldest first.
  virtual std::vector<VehicleNotification> take_notifications() = 0;
  /// The newest camera frame since the last call, if any.
  virtual std::optional<CameraFrame> take_frame() = 0;
};

[[nodiscard]] inline const char* to_string(CommandKind k) {
  switch (k) {
    case CommandKind::arm:
      return "arm";
    case CommandKind::disarm:
      return "disarm";
    case CommandKind::takeoff:
      return "takeoff";
    case CommandKind::go_to:
      return "goto";
    case CommandKind::set_yaw:
      return "set_yaw";
    case CommandKind::hold:
      return "hold";
    case CommandKind::land:
      return "land";
    case CommandKind::return_to_launch:
      return "rtl";
    case CommandKind::set_gimbal_pitch:
      return "set_gimbal_pitch";
    case CommandKind::gripper_grab:
      return "gripper_grab";
    case CommandKind::gripper_release:
      return "gripper_release";
  }
  return "?";
}

[[nodiscard]] inline const char* to_string(FlightMode m) {
  switch (m) {
    case FlightMode::disarmed:
      return "disarmed";
    case FlightMode::idle:
      return "idle";
    case FlightMode::takeoff:
      return "takeoff";
    case FlightMode::guided:
      return "guided";
    case FlightMode::land:
      return "land";
    case FlightMode::rtl:
      return "rtl";
  }
  return "?";
}

[[nodiscard]] inline const char* to_string(NotificationKind k) {
  switch (k) {
    case NotificationKind::accepted:
      return "accepted";
    case NotificationKind::rejected:
      return "rejected";
    case NotificationKind::completed:
      return "completed";
    case NotificationKind::aborted:
      return "aborted";
    case NotificationKind::failsafe:
      return "failsafe";
  }
  return "?";
}

}  // namespace ama::vehicle
