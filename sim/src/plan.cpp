#include "ama/sim/plan.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "json_fields.hpp"

namespace ama::sim {
namespace {

using detail::JsonAt;
using detail::kDeg;
using detail::kMaxCoordinate;
using detail::kMaxSize;
using detail::read;
using vehicle::CommandKind;
using vehicle::NotificationKind;
using vehicle::VehicleCommand;

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

/// The fields of each plan command besides "cmd" and "timeout".
const std::vector<std::pair<std::string, std::vector<std::string>>>& command_fields() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> k{
      {"arm", {}},
      {"disarm", {}},
      {"takeoff", {"altitude"}},
      {"goto", {"x", "y", "z", "speed"}},
      {"set_yaw", {"yaw_deg", "rate_deg_s", "turns"}},
      {"hold", {}},
      {"land", {}},
      {"rtl", {}},
      {"gimbal", {"pitch_deg"}},
      {"grab", {}},
      {"release", {}},
      {"wait", {"seconds"}},
      {"set_consumption", {"factor"}},
      {"set_battery", {"pct"}}};
  return k;
}

PlanStep parse_step(const JsonAt& c, vehicle::CommandId id) {
  PlanStep s;
  const auto cmd = c.at("cmd");
  s.name = cmd.string();
  const std::vector<std::string>* fields = nullptr;
  std::vector<std::string> names;
  for (const auto& [name, f] : command_fields()) {
    names.push_back(name);
    if (name == s.name) fields = &f;
  }
  if (!fields) {
    const auto near = json_input::closest_key(s.name, names);
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    cmd.fail("unknown command '" + s.name + "'" + (near ? "; did you mean '" + *near + "'?" : " (" + all + ")"));
  }
  std::vector<std::string> keys{"cmd", "timeout"};
  keys.insert(keys.end(), fields->begin(), fields->end());
  c.keys(keys);
  read(c, "timeout", s.timeout, 1e-3, 1e7);
  VehicleCommand& k = s.command;
  k.id = id;
  const std::string& n = s.name;
  if (n == "arm")
    k.kind = CommandKind::arm;
  else if (n == "disarm")
    k.kind = CommandKind::disarm;
  else if (n == "takeoff") {
    k.kind = CommandKind::takeoff;
    k.altitude = c.at("altitude").number(0.1, kMaxSize);
  } else if (n == "goto") {
    k.kind = CommandKind::go_to;
    k.target = {c.at("x").number(-kMaxCoordinate, kMaxCoordinate), c.at("y").number(-kMaxCoordinate, kMaxCoordinate),
                c.at("z").number(0.0, kMaxSize)};
    read(c, "speed", k.speed, 0.0, 100.0);
  } else if (n == "set_yaw") {
    k.kind = CommandKind::set_yaw;
    if (c.has("rate_deg_s") == c.has("yaw_deg")) c.fail("set_yaw takes either yaw_deg or rate_deg_s (with turns)");
    if (auto r = c.find("rate_deg_s")) {
      const double rate = r->number(-3600.0, 3600.0);
      if (rate == 0.0) r->fail("a spin rate is not zero");
      k.yaw_rate = rate * kDeg;
      k.turns = c.number_or("turns", 1.0, 1e-3, 1000.0);
    } else {
      if (c.has("turns")) c.at("turns").fail("turns go with rate_deg_s");
      k.yaw = c.at("yaw_deg").number(-360.0, 360.0) * kDeg;
    }
  } else if (n == "hold")
    k.kind = CommandKind::hold;
  else if (n == "land")
    k.kind = CommandKind::land;
  else if (n == "rtl")
    k.kind = CommandKind::return_to_launch;
  else if (n == "gimbal") {
    k.kind = CommandKind::set_gimbal_pitch;
    k.gimbal_pitch = c.at("pitch_deg").number(-90.0, 30.0) * kDeg;
  } else if (n == "grab")
    k.kind = CommandKind::gripper_grab;
  else if (n == "release")
    k.kind = CommandKind::gripper_release;
  else if (n == "wait") {
    s.kind = PlanStepKind::wait;
    s.value = c.at("seconds").number(0.0, 1e7);
  } else if (n == "set_consumption") {
    s.kind = PlanStepKind::set_consumption;
    s.value = c.at("factor").number(0.0, 1000.0);
  } else if (n == "set_battery") {
    s.kind = PlanStepKind::set_battery;
    s.value = c.at("pct").number(0.0, 100.0);
  }
  return s;
}

}  // namespace

Result<Plan> parse_plan(const std::string& json_text) {
  try {
    const auto parsed = json_input::parse(json_text);
    const JsonAt j(parsed);
    j.keys({"airframe", "vehicle", "home", "home_yaw_deg", "airframe_overrides", "physics_rate", "battery_pct", "wind",
            "camera", "commands"});
    Plan p;
    read(j, "airframe", p.airframe);
    read(j, "vehicle", p.vehicle_id);
    if (p.vehicle_id.empty()) j.at("vehicle").fail("a vehicle id is not empty");
    detail::read_position(j, "home", p.home);
    detail::read_deg(j, "home_yaw_deg", p.home_yaw, -360.0, 360.0);
    if (auto o = j.find("airframe_overrides")) {
      if (!o->json().is_object()) o->fail("airframe_overrides is an object in the airframe file format");
      Airframe checked;
      detail::apply_airframe(checked, *o);  // the fields and their ranges; the whole airframe is checked at fly time
      p.airframe_overrides = o->json().dump();
    }
    if (auto r = j.find("physics_rate")) p.physics_rate = r->number(10.0, 100'000.0);
    if (auto b = j.find("battery_pct")) p.battery_pct = b->number(0.0, 100.0);
    if (auto wd = j.find("wind")) {
      WindSpec w;
      detail::read_wind(*wd, w);
      p.wind = w;
    }
    if (auto cj = j.find("camera")) {
      cj->keys({"enabled", "width", "height", "horizontal_fov_deg", "rate", "pitch_deg"});
      CameraSpec c;
      c.enabled = true;
      read(*cj, "enabled", c.enabled);
      read(*cj, "width", c.width, 8, 8192);
      read(*cj, "height", c.height, 8, 8192);
      detail::read_deg(*cj, "horizontal_fov_deg", c.horizontal_fov, 1.0, 179.0);
      read(*cj, "rate", c.rate, 1e-3, 1000.0);
      detail::read_deg(*cj, "pitch_deg", c.initial_pitch, -90.0, 30.0);
      p.camera = c;
    }
    vehicle::CommandId id = 1;
    for (const auto& c : j.at("commands").elements()) p.steps.push_back(parse_step(c, id++));
    return p;
  } catch (const std::exception& e) {
    return Failure{std::string("plan: ") + e.what()};
  }
}

Result<Plan> load_plan(const std::string& path) {
  auto text = read_file(path);
  if (!text) return Failure{"plan: " + text.reason()};
  auto r = parse_plan(text.value());
  if (!r) return Failure{path + ": " + r.reason()};
  return r;
}

std::string trace_header() {
  return "time,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r,w0,w1,w2,w3,battery_pct,voltage,current,power,mode,armed,landed,"
         "contact,wind_x,wind_y,wind_z\n";
}

std::string trace_row(const TraceSample& s) {
  const auto& t = s.truth;
  const double roll = std::atan2(2.0 * (t.attitude.w() * t.attitude.x() + t.attitude.y() * t.attitude.z()),
                                 1.0 - 2.0 * (t.attitude.x() * t.attitude.x() + t.attitude.y() * t.attitude.y()));
  const double pitch =
      std::asin(std::clamp(2.0 * (t.attitude.w() * t.attitude.y() - t.attitude.z() * t.attitude.x()), -1.0, 1.0));
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%.6f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
                "%.9g,%.9g,%s,%d,%d,%d,%.9g,%.9g,%.9g\n",
                s.time, t.position.x(), t.position.y(), t.position.z(), t.velocity.x(), t.velocity.y(), t.velocity.z(),
                roll, pitch, s.state.yaw, t.body_rates.x(), t.body_rates.y(), t.body_rates.z(), t.motor_omega[0],
                t.motor_omega[1], t.motor_omega[2], t.motor_omega[3], s.state.battery_pct, s.state.battery_voltage,
                t.battery_current, t.power, vehicle::to_string(s.state.mode), s.state.armed ? 1 : 0,
                s.state.landed ? 1 : 0, t.ground_contact ? 1 : 0, s.wind.x(), s.wind.y(), s.wind.z());
  return buf;
}

Result<FlightReport> fly_plan(const Plan& plan, WorldSpec world, const FlyOptions& options) {
  auto airframe_r = load_airframe(plan.airframe);
  if (!airframe_r) return Failure{airframe_r.reason()};
  Airframe airframe = airframe_r.value();
  if (!plan.airframe_overrides.empty()) {
    auto o = override_airframe(airframe, plan.airframe_overrides);
    if (!o) return Failure{"airframe_overrides: " + o.reason()};
    airframe = o.value();
  }
  if (plan.camera) airframe.camera = *plan.camera;
  if (plan.wind) world.wind = *plan.wind;
  world.vehicles.clear();
  SimulationOptions so;
  so.seed = options.seed;
  if (plan.physics_rate) so.physics_rate = *plan.physics_rate;
  so.cameras = airframe.camera.enabled;
  Simulation sim(world, so);
  VehicleSpec spec;
  spec.id = plan.vehicle_id;
  spec.airframe = plan.airframe;
  spec.home = plan.home;
  spec.yaw = plan.home_yaw;
  const std::size_t v = sim.add_vehicle(spec, airframe);
  if (plan.battery_pct) sim.set_battery_pct(v, *plan.battery_pct);

  FlightReport report;
  const double start_battery = sim.state(v).battery_pct;
  const auto wall_start = std::chrono::steady_clock::now();
  const double trace_period = options.trace_rate > 0.0 ? 1.0 / options.trace_rate : 0.0;
  double next_trace = 0.0;
  bool failsafe_fired = false;

  // Segment the vehicle should follow while the current step runs (takeoff, goto).
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segment;
  std::optional<Eigen::Vector3d> last_target;

  const auto step_once = [&]() {
    const bool was_landed = sim.state(v).landed;
    sim.step();
    const vehicle::VehicleState st = sim.state(v);
    if (!was_landed || !st.landed) report.flight_time_s += sim.step_size();
    if (segment) {
      const Eigen::Vector3d p(st.position[0], st.position[1], st.position[2]);
      report.max_tracking_error_m =
          std::max(report.max_tracking_error_m, distance_to_segment(p, segment->first, segment->second));
    }
    if (auto f = sim.take_frame(v)) {
      ++report.frames;
      if (options.on_frame) options.on_frame(*f);
    }
    if (options.on_trace && sim.time() + 1e-9 >= next_trace) {
      next_trace += trace_period;
      options.on_trace(TraceSample{sim.time(), sim.truth(v), st, sim.wind()});
    }
  };

  std::vector<vehicle::VehicleNotification> backlog;
  const auto drain = [&]() {
    for (auto& n : sim.take_notifications(v)) {
      if (n.kind == NotificationKind::failsafe) {
        report.failsafes.push_back(n);
        failsafe_fired = true;
      }
      backlog.push_back(std::move(n));
    }
  };

  for (const PlanStep& step : plan.steps) {
    CommandOutcome out;
    out.name = step.name;
    out.id = step.command.id;
    out.start_time = sim.time();
    ++report.commands_total;
    if (failsafe_fired) {
      out.outcome = "skipped";
      out.reason = "failsafe active";
      out.end_time = sim.time();
      report.commands.push_back(out);
      continue;
    }
    if (step.kind == PlanStepKind::wait) {
      const double until = sim.time() + step.value;
      while (sim.time() + 1e-9 < until) {
        step_once();
        drain();
      }
      out.outcome = "done";
    } else if (step.kind == PlanStepKind::set_consumption) {
      sim.set_consumption_factor(v, step.value);
      out.outcome = "done";
    } else if (step.kind == PlanStepKind::set_battery) {
      sim.set_battery_pct(v, step.value);
      out.outcome = "done";
    } else {
      const vehicle::VehicleState st = sim.state(v);
      const Eigen::Vector3d p(st.position[0], st.position[1], st.position[2]);
      segment.reset();
      // The flight controller flies the line from the previous target when the vehicle is there.
      const Eigen::Vector3d origin =
          last_target && (*last_target - p).norm() < 1.5 * airframe.fc.waypoint_radius ? *last_target : p;
      if (step.command.kind == CommandKind::go_to) {
        segment.emplace(origin,
                        Eigen::Vector3d(step.command.target[0], step.command.target[1], step.command.target[2]));
        last_target = segment->second;
      }
      if (step.command.kind == CommandKind::takeoff) {
        segment.emplace(p, Eigen::Vector3d(p.x(), p.y(), st.home[2] + step.command.altitude));
        last_target = segment->second;
      }
      if (step.command.kind == CommandKind::hold || step.command.kind == CommandKind::land ||
          step.command.kind == CommandKind::return_to_launch)
        last_target.reset();
      sim.send(v, step.command);
      const double deadline = sim.time() + step.timeout;
      while (out.outcome.empty()) {
        step_once();
        drain();
        for (const auto& n : backlog) {
          if (n.command_id != step.command.id || n.kind == NotificationKind::accepted) continue;
          out.outcome = vehicle::to_string(n.kind);
          out.reason = n.reason;
        }
        backlog.clear();
        if (out.outcome.empty() && sim.time() >= deadline) out.outcome = "timeout";
      }
      segment.reset();
    }
    out.end_time = sim.time();
    if (out.outcome == "completed" || out.outcome == "done") ++report.commands_completed;
    report.commands.push_back(out);
    if (out.outcome == "rejected" || out.outcome == "timeout") break;
  }
  report.plan_finished = report.commands_completed == static_cast<int>(plan.steps.size());
  // A failsafe took over: let it finish (land) before reporting.
  if (failsafe_fired) {
    const double deadline = sim.time() + 1800.0;
    while (sim.state(v).armed && sim.time() < deadline) {
      step_once();
      drain();
    }
  }
  const auto wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const vehicle::VehicleState st = sim.state(v);
  report.final_position = st.position;
  report.landed = st.landed;
  report.armed = st.armed;
  report.sim_time_s = sim.time();
  report.wall_time_s = wall;
  report.real_time_factor = wall > 0.0 ? sim.time() / wall : 0.0;
  report.battery_remaining_pct = st.battery_pct;
  report.battery_used_pct = start_battery - st.battery_pct;
  return report;
}

std::string report_json(const FlightReport& r) {
  nlohmann::json j;
  j["final_position"] = r.final_position;
  j["landed"] = r.landed;
  j["armed"] = r.armed;
  j["flight_time_s"] = r.flight_time_s;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["real_time_factor"] = r.real_time_factor;
  j["max_tracking_error_m"] = r.max_tracking_error_m;
  j["battery_used_pct"] = r.battery_used_pct;
  j["battery_remaining_pct"] = r.battery_remaining_pct;
  j["commands_completed"] = r.commands_completed;
  j["commands_total"] = r.commands_total;
  j["plan_finished"] = r.plan_finished;
  j["frames"] = r.frames;
  auto& cs = j["commands"] = nlohmann::json::array();
  for (const auto& c : r.commands)
    cs.push_back({{"cmd", c.name},
                  {"id", c.id},
                  {"outcome", c.outcome},
                  {"reason", c.reason},
                  {"start_time_s", c.start_time},
                  {"end_time_s", c.end_time}});
  auto& fs = j["failsafes"] = nlohmann::json::array();
  for (const auto& f : r.failsafes) fs.push_back({{"time_s", f.time}, {"reason", f.reason}});
  return j.dump(2) + "\n";
}

}  // namespace ama::sim
