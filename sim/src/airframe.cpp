#include "ama/sim/airframe.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "builtin_airframes.hpp"
#include "json_fields.hpp"

namespace ama::sim {
namespace {

using detail::JsonAt;
using detail::read;
using detail::read_deg;

constexpr double kBig = 1e6;

void read_fc(const JsonAt& j, FlightControllerConfig& c) {
  j.keys({"position_p",           "velocity_p",        "velocity_i",        "velocity_i_limit", "accel_max",
          "max_tilt_deg",         "climb_speed_max",   "descent_speed_max", "attitude_p_tilt",  "attitude_p_yaw",
          "rate_p_tilt",          "rate_i_tilt",       "rate_p_yaw",        "rate_max_tilt",    "yaw_rate_max_deg_s",
          "waypoint_speed",       "waypoint_radius",   "reached_speed",     "takeoff_speed",    "land_speed",
          "land_speed_high",      "land_slow_height",  "rtl_altitude",      "yaw_reached_deg",  "battery_low_pct",
          "battery_critical_pct", "link_hold_timeout", "link_rtl_timeout"});
  read(j, "position_p", c.position_p, 0.0, kBig);
  read(j, "velocity_p", c.velocity_p, 0.0, kBig);
  read(j, "velocity_i", c.velocity_i, 0.0, kBig);
  read(j, "velocity_i_limit", c.velocity_i_limit, 0.0, kBig);
  read(j, "accel_max", c.accel_max, 1e-3, 1000.0);
  read_deg(j, "max_tilt_deg", c.max_tilt, 1.0, 89.0);
  read(j, "climb_speed_max", c.climb_speed_max, 1e-3, 100.0);
  read(j, "descent_speed_max", c.descent_speed_max, 1e-3, 100.0);
  read(j, "attitude_p_tilt", c.attitude_p_tilt, 0.0, kBig);
  read(j, "attitude_p_yaw", c.attitude_p_yaw, 0.0, kBig);
  read(j, "rate_p_tilt", c.rate_p_tilt, 0.0, kBig);
  read(j, "rate_i_tilt", c.rate_i_tilt, 0.0, kBig);
  read(j, "rate_p_yaw", c.rate_p_yaw, 0.0, kBig);
  read(j, "rate_max_tilt", c.rate_max_tilt, 1e-3, 1000.0);
  read_deg(j, "yaw_rate_max_deg_s", c.yaw_rate_max, 1e-3, 3600.0);
  read(j, "waypoint_speed", c.waypoint_speed, 1e-3, 100.0);
  read(j, "waypoint_radius", c.waypoint_radius, 1e-3, 1000.0);
  read(j, "reached_speed", c.reached_speed, 1e-3, 100.0);
  read(j, "takeoff_speed", c.takeoff_speed, 1e-3, 100.0);
  read(j, "land_speed", c.land_speed, 1e-3, 100.0);
  read(j, "land_speed_high", c.land_speed_high, 1e-3, 100.0);
  read(j, "land_slow_height", c.land_slow_height, 0.0, detail::kMaxSize);
  read(j, "rtl_altitude", c.rtl_altitude, 0.0, detail::kMaxSize);
  read_deg(j, "yaw_reached_deg", c.yaw_reached, 1e-3, 180.0);
  read(j, "battery_low_pct", c.battery_low_pct, 0.0, 100.0);
  read(j, "battery_critical_pct", c.battery_critical_pct, 0.0, 100.0);
  read(j, "link_hold_timeout", c.link_hold_timeout, 0.0, 1e6);
  read(j, "link_rtl_timeout", c.link_rtl_timeout, 0.0, 1e6);
}

}  // namespace

void detail::apply_airframe(Airframe& a, const JsonAt& j) {
  j.keys({"name", "description", "body", "rotors", "battery", "camera", "grab_reach", "payload_capacity",
          "flight_controller"});
  read(j, "name", a.name);
  if (auto v = j.find("description")) (void)v->string();
  if (auto b = j.find("body")) {
    b->keys({"mass", "inertia", "size", "drag_linear", "drag_area", "angular_drag"});
    read(*b, "mass", a.model.mass, 1e-4, 1e4);
    detail::read_vec3(*b, "inertia", a.model.inertia, 1e-12, 1e6);
    detail::read_vec3(*b, "size", a.body_size, 1e-3, 100.0);
    read(*b, "drag_linear", a.drag_linear, 0.0, kBig);
    read(*b, "drag_area", a.drag_area, 0.0, kBig);
    read(*b, "angular_drag", a.angular_drag, 0.0, kBig);
  }
  if (auto r = j.find("rotors")) {
    r->keys({"arm_length", "kf", "km", "omega_min", "omega_max", "time_constant", "radius", "ground_effect"});
    read(*r, "arm_length", a.model.arm_length, 1e-4, 100.0);
    read(*r, "kf", a.model.kf, 1e-15, 1e3);
    read(*r, "km", a.model.km, 1e-15, 1e3);
    read(*r, "omega_min", a.model.omega_min, 0.0, 1e6);
    read(*r, "omega_max", a.model.omega_max, 1e-3, 1e6);
    read(*r, "time_constant", a.motor_time_constant, 1e-5, 100.0);
    read(*r, "radius", a.rotor_radius, 1e-4, 100.0);
    read(*r, "ground_effect", a.ground_effect);
  }
  if (auto b = j.find("battery")) {
    b->keys({"capacity_mah", "cells", "cell_full_v", "cell_empty_v", "internal_resistance", "avionics_power",
             "propulsion_efficiency"});
    read(*b, "capacity_mah", a.battery.capacity_mah, 1e-3, 1e8);
    read(*b, "cells", a.battery.cells, 1, 100);
    read(*b, "cell_full_v", a.battery.cell_full_v, 0.1, 100.0);
    read(*b, "cell_empty_v", a.battery.cell_empty_v, 0.0, 100.0);
    read(*b, "internal_resistance", a.battery.internal_resistance, 0.0, 1e3);
    read(*b, "avionics_power", a.battery.avionics_power, 0.0, 1e6);
    read(*b, "propulsion_efficiency", a.battery.propulsion_efficiency, 1e-3, 1.0);
  }
  if (auto c = j.find("camera")) {
    c->keys({"enabled", "width", "height", "horizontal_fov_deg", "rate", "initial_pitch_deg", "gimbal_rate_deg_s"});
    read(*c, "enabled", a.camera.enabled);
    read(*c, "width", a.camera.width, 8, 8192);
    read(*c, "height", a.camera.height, 8, 8192);
    read_deg(*c, "horizontal_fov_deg", a.camera.horizontal_fov, 1.0, 179.0);
    read(*c, "rate", a.camera.rate, 1e-3, 1000.0);
    read_deg(*c, "initial_pitch_deg", a.camera.initial_pitch, -90.0, 30.0);
    read_deg(*c, "gimbal_rate_deg_s", a.camera.gimbal_rate, 1e-3, 3600.0);
  }
  read(j, "grab_reach", a.grab_reach, 0.0, 100.0);
  if (auto p = j.find("payload_capacity")) a.payload_capacity = static_cast<std::uint32_t>(p->integer(0, 1000));
  if (auto f = j.find("flight_controller")) read_fc(*f, a.fc);
}

std::vector<std::string> builtin_airframes() {
  std::vector<std::string> names;
  for (const auto& a : detail::kBuiltinAirframes) names.emplace_back(a.name);
  return names;
}

Result<Airframe> parse_airframe(const std::string& json_text) { return override_airframe(Airframe{}, json_text); }

Result<Airframe> override_airframe(Airframe a, const std::string& json_text) {
  try {
    const auto parsed = json_input::parse(json_text);
    detail::apply_airframe(a, JsonAt(parsed));
    const auto& m = a.model;
    if (!(m.mass > 0.0) || !(m.kf > 0.0) || !(m.km > 0.0) || !(m.arm_length > 0.0) || !(m.omega_max > m.omega_min) ||
        m.inertia.minCoeff() <= 0.0)
      return Failure{"airframe: mass, kf, km, arm_length, inertia must be positive and omega_max > omega_min"};
    if (4.0 * m.kf * m.omega_max * m.omega_max <= m.mass * 9.80665)
      return Failure{"airframe: the rotors cannot lift the mass (4 kf omega_max^2 <= m g)"};
    if (!(a.motor_time_constant > 0.0) || !(a.rotor_radius > 0.0) || a.battery.cells < 1 ||
        !(a.battery.capacity_mah > 0.0) || !(a.battery.propulsion_efficiency > 0.0) ||
        a.battery.propulsion_efficiency > 1.0)
      return Failure{"airframe: time_constant, radius, cells, capacity must be positive, efficiency in (0, 1]"};
    if (a.camera.width < 8 || a.camera.height < 8 || !(a.camera.horizontal_fov > 0.0) || !(a.camera.rate > 0.0))
      return Failure{"airframe: camera width/height >= 8, fov and rate positive"};
    return a;
  } catch (const std::exception& e) {
    return Failure{std::string("airframe: ") + e.what()};
  }
}

Result<Airframe> load_airframe(const std::string& name_or_path) {
  for (const auto& a : detail::kBuiltinAirframes)
    if (name_or_path == a.name) return parse_airframe(std::string(a.json));
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec))
    return Failure{"unknown airframe '" + name_or_path + "' (built in: small_quad, large_quad; or a JSON file)"};
  auto text = read_file(name_or_path);
  if (!text) return Failure{"airframe: " + text.reason()};
  return parse_airframe(text.value());
}

}  // namespace ama::sim
