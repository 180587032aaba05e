#include "ama/sim/airframe.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "builtin_airframes.hpp"
#include "ama/common/json_input.hpp"
#include "json_fields.hpp"

namespace ama::sim {
namespace {

using detail::read;
using detail::read_deg;
using detail::read_vec3;

void read_fc(const nlohmann::json& j, FlightControllerConfig& c) {
  read(j, "position_p", c.position_p);
  read(j, "velocity_p", c.velocity_p);
  read(j, "velocity_i", c.velocity_i);
  read(j, "velocity_i_limit", c.velocity_i_limit);
  read(j, "accel_max", c.accel_max);
  read_deg(j, "max_tilt_deg", c.max_tilt);
  read(j, "climb_speed_max", c.climb_speed_max);
  read(j, "descent_speed_max", c.descent_speed_max);
  read(j, "attitude_p_tilt", c.attitude_p_tilt);
  read(j, "attitude_p_yaw", c.attitude_p_yaw);
  read(j, "rate_p_tilt", c.rate_p_tilt);
  read(j, "rate_i_tilt", c.rate_i_tilt);
  read(j, "rate_p_yaw", c.rate_p_yaw);
  read(j, "rate_max_tilt", c.rate_max_tilt);
  read_deg(j, "yaw_rate_max_deg_s", c.yaw_rate_max);
  read(j, "waypoint_speed", c.waypoint_speed);
  read(j, "waypoint_radius", c.waypoint_radius);
  read(j, "reached_speed", c.reached_speed);
  read(j, "takeoff_speed", c.takeoff_speed);
  read(j, "land_speed", c.land_speed);
  read(j, "land_speed_high", c.land_speed_high);
  read(j, "land_slow_height", c.land_slow_height);
  read(j, "rtl_altitude", c.rtl_altitude);
  read_deg(j, "yaw_reached_deg", c.yaw_reached);
  read(j, "battery_low_pct", c.battery_low_pct);
  read(j, "battery_critical_pct", c.battery_critical_pct);
  read(j, "link_hold_timeout", c.link_hold_timeout);
  read(j, "link_rtl_timeout", c.link_rtl_timeout);
}

}  // namespace

std::vector<std::string> builtin_airframes() {
  std::vector<std::string> names;
  for (const auto& a : detail::kBuiltinAirframes) names.emplace_back(a.name);
  return names;
}

Result<Airframe> parse_airframe(const std::string& json_text) { return override_airframe(Airframe{}, json_text); }

Result<Airframe> override_airframe(Airframe a, const std::string& json_text) {
  try {
    const auto j = json_input::parse(json_text);
    read(j, "name", a.name);
    if (j.contains("body")) {
      const auto& b = j.at("body");
      read(b, "mass", a.model.mass);
      read_vec3(b, "inertia", a.model.inertia);
      read_vec3(b, "size", a.body_size);
      read(b, "drag_linear", a.drag_linear);
      read(b, "drag_area", a.drag_area);
      read(b, "angular_drag", a.angular_drag);
    }
    if (j.contains("rotors")) {
      const auto& r = j.at("rotors");
      read(r, "arm_length", a.model.arm_length);
      read(r, "kf", a.model.kf);
      read(r, "km", a.model.km);
      read(r, "omega_min", a.model.omega_min);
      read(r, "omega_max", a.model.omega_max);
      read(r, "time_constant", a.motor_time_constant);
      read(r, "radius", a.rotor_radius);
      read(r, "ground_effect", a.ground_effect);
    }
    if (j.contains("battery")) {
      const auto& b = j.at("battery");
      read(b, "capacity_mah", a.battery.capacity_mah);
      read(b, "cells", a.battery.cells);
      read(b, "cell_full_v", a.battery.cell_full_v);
      read(b, "cell_empty_v", a.battery.cell_empty_v);
      read(b, "internal_resistance", a.battery.internal_resistance);
      read(b, "avionics_power", a.battery.avionics_power);
      read(b, "propulsion_efficiency", a.battery.propulsion_efficiency);
    }
    if (j.contains("camera")) {
      const auto& c = j.at("camera");
      read(c, "enabled", a.camera.enabled);
      read(c, "width", a.camera.width);
      read(c, "height", a.camera.height);
      read_deg(c, "horizontal_fov_deg", a.camera.horizontal_fov);
      read(c, "rate", a.camera.rate);
      read_deg(c, "initial_pitch_deg", a.camera.initial_pitch);
      read_deg(c, "gimbal_rate_deg_s", a.camera.gimbal_rate);
    }
    read(j, "grab_reach", a.grab_reach);
    read(j, "payload_capacity", a.payload_capacity);
    if (j.contains("flight_controller")) read_fc(j.at("flight_controller"), a.fc);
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
  std::ifstream in(name_or_path);
  if (!in) return Failure{"unknown airframe '" + name_or_path + "' (built in: small_quad, large_quad; or a JSON file)"};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_airframe(ss.str());
}

}  // namespace ama::sim
