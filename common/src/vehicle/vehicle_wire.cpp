#include "ama/vehicle/vehicle_wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "ama/wire/enum_field.hpp"

namespace ama::vehicle::wire {
namespace {

char* str(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <std::size_t N>
bool finite(const double (&a)[N]) {
  return std::all_of(std::begin(a), std::end(a), [](double x) { return std::isfinite(x); });
}

template <std::size_t N>
void copy_to(const std::array<double, N>& from, double (&to)[N]) {
  std::copy(from.begin(), from.end(), to);
}

template <std::size_t N>
std::array<double, N> copy_from(const double (&from)[N]) {
  std::array<double, N> a{};
  std::copy(std::begin(from), std::end(from), a.begin());
  return a;
}

Failure bad_version(std::uint32_t v) {
  return Failure{"schema version " + std::to_string(v) + ", expected " + std::to_string(kSchemaVersion)};
}

}  // namespace

ama_vehicle_wire_VehicleCommand to_wire(const vehicle::VehicleCommand& c, const std::string& vehicle_id) {
  ama_vehicle_wire_VehicleCommand m{};
  m.vehicle_id = str(vehicle_id);
  m.schema_version = kSchemaVersion;
  m.command_id = c.id;
  m.kind = static_cast<ama_vehicle_wire_VehicleCommandKind>(static_cast<int>(c.kind));
  m.altitude = c.altitude;
  copy_to(c.target, m.target);
  m.speed = c.speed;
  m.yaw = c.yaw;
  m.yaw_rate = c.yaw_rate;
  m.turns = c.turns;
  m.gimbal_pitch = c.gimbal_pitch;
  // At most kMaxPayloadTypeLength characters (the gripper module refuses longer types).
  static_assert(sizeof m.payload == vehicle::kMaxPayloadTypeLength + 1);
  std::strncpy(m.payload, c.payload.c_str(), sizeof m.payload - 1);
  m.payload[sizeof m.payload - 1] = '\0';
  return m;
}

Result<vehicle::VehicleCommand> from_wire(const ama_vehicle_wire_VehicleCommand& m) {
  if (m.schema_version != kSchemaVersion) return bad_version(m.schema_version);
  const int k = static_cast<int>(::ama::wire::enum_field(m.kind));
  if (k < 0 || k > static_cast<int>(vehicle::CommandKind::gripper_release)) return Failure{"unknown command kind"};
  if (!finite(m.target) || !std::isfinite(m.altitude) || !std::isfinite(m.speed) || !std::isfinite(m.yaw) ||
      !std::isfinite(m.yaw_rate) || !std::isfinite(m.turns) || !std::isfinite(m.gimbal_pitch))
    return Failure{"command field not finite"};
  vehicle::VehicleCommand c;
  c.id = m.command_id;
  c.kind = static_cast<vehicle::CommandKind>(k);
  c.altitude = m.altitude;
  c.target = copy_from(m.target);
  c.speed = m.speed;
  c.yaw = m.yaw;
  c.yaw_rate = m.yaw_rate;
  c.turns = m.turns;
  c.gimbal_pitch = m.gimbal_pitch;
  const std::size_t n = ::strnlen(m.payload, sizeof m.payload);
  if (n == sizeof m.payload) return Failure{"payload type not terminated"};
  c.payload.assign(m.payload, n);
  return c;
}

ama_vehicle_wire_VehicleState to_wire(const vehicle::VehicleState& s, const std::string& vehicle_id) {
  ama_vehicle_wire_VehicleState m{};
  m.vehicle_id = str(vehicle_id);
  m.schema_version = kSchemaVersion;
  m.time = s.time;
  copy_to(s.position, m.position);
  copy_to(s.velocity, m.velocity);
  copy_to(s.attitude, m.attitude);
  m.yaw = s.yaw;
  m.battery_pct = s.battery_pct;
  m.battery_voltage = s.battery_voltage;
  m.mode = static_cast<ama_vehicle_wire_VehicleFlightMode>(static_cast<int>(s.mode));
  m.armed = s.armed;
  m.landed = s.landed;
  m.payload_held = s.payload_held;
  m.gimbal_pitch = s.gimbal_pitch;
  copy_to(s.home, m.home);
  return m;
}

Result<vehicle::VehicleState> from_wire(const ama_vehicle_wire_VehicleState& m) {
  if (m.schema_version != kSchemaVersion) return bad_version(m.schema_version);
  const int mode = static_cast<int>(::ama::wire::enum_field(m.mode));
  if (mode < 0 || mode > static_cast<int>(vehicle::FlightMode::rtl)) return Failure{"unknown flight mode"};
  if (!finite(m.position) || !finite(m.velocity) || !finite(m.attitude) || !std::isfinite(m.time))
    return Failure{"state field not finite"};
  vehicle::VehicleState s;
  s.time = m.time;
  s.position = copy_from(m.position);
  s.velocity = copy_from(m.velocity);
  s.attitude = copy_from(m.attitude);
  s.yaw = m.yaw;
  s.battery_pct = m.battery_pct;
  s.battery_voltage = m.battery_voltage;
  s.mode = static_cast<vehicle::FlightMode>(mode);
  s.armed = m.armed;
  s.landed = m.landed;
  s.payload_held = m.payload_held;
  s.gimbal_pitch = m.gimbal_pitch;
  s.home = copy_from(m.home);
  return s;
}

ama_vehicle_wire_VehicleNotification to_wire(const vehicle::VehicleNotification& n, const std::string& vehicle_id,
                                             std::uint64_t number) {
  ama_vehicle_wire_VehicleNotification m{};
  m.vehicle_id = str(vehicle_id);
  m.schema_version = kSchemaVersion;
  m.notification_number = number;
  m.time = n.time;
  m.kind = static_cast<ama_vehicle_wire_VehicleNotificationKind>(static_cast<int>(n.kind));
  m.command_id = n.command_id;
  m.reason = str(n.reason);
  return m;
}

Result<vehicle::VehicleNotification> from_wire(const ama_vehicle_wire_VehicleNotification& m) {
  if (m.schema_version != kSchemaVersion) return bad_version(m.schema_version);
  const int k = static_cast<int>(::ama::wire::enum_field(m.kind));
  if (k < 0 || k > static_cast<int>(vehicle::NotificationKind::failsafe)) return Failure{"unknown notification kind"};
  vehicle::VehicleNotification n;
  n.time = m.time;
  n.kind = static_cast<vehicle::NotificationKind>(k);
  n.command_id = m.command_id;
  n.reason = m.reason ? m.reason : "";
  return n;
}

ama_vehicle_wire_CameraFrame to_wire(const vehicle::CameraFrame& f, const std::string& vehicle_id) {
  ama_vehicle_wire_CameraFrame m{};
  m.vehicle_id = str(vehicle_id);
  m.schema_version = kSchemaVersion;
  m.time = f.time;
  m.width = f.width;
  m.height = f.height;
  m.bgr._maximum = static_cast<std::uint32_t>(f.bgr.size());
  m.bgr._length = static_cast<std::uint32_t>(f.bgr.size());
  m.bgr._buffer = const_cast<std::uint8_t*>(f.bgr.data());
  m.bgr._release = false;
  copy_to(f.camera_position, m.camera_position);
  m.camera_yaw = f.camera_yaw;
  m.camera_pitch = f.camera_pitch;
  m.focal_px = f.focal_px;
  return m;
}

Result<vehicle::CameraFrame> from_wire(const ama_vehicle_wire_CameraFrame& m) {
  if (m.schema_version != kSchemaVersion) return bad_version(m.schema_version);
  if (m.width == 0 || m.height == 0 || m.width > kMaxFrameSide || m.height > kMaxFrameSide)
    return Failure{"frame size out of range"};
  if (static_cast<std::uint64_t>(m.bgr._length) != static_cast<std::uint64_t>(m.width) * m.height * 3U)
    return Failure{"frame bytes do not match width * height * 3"};
  vehicle::CameraFrame f;
  f.time = m.time;
  f.width = m.width;
  f.height = m.height;
  f.bgr.assign(m.bgr._buffer, m.bgr._buffer + m.bgr._length);
  f.camera_position = copy_from(m.camera_position);
  f.camera_yaw = m.camera_yaw;
  f.camera_pitch = m.camera_pitch;
  f.focal_px = m.focal_px;
  return f;
}

}  // namespace ama::vehicle::wire
