// ama-sim serve --vehicle ID: the simulator as its own process behind the DDS vehicle link.

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "ama/common/cli.hpp"
#include "ama/sim/vehicle_server.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

int run_serve(const std::vector<std::string>& argv) {
  const ama::cli::Args args(argv,
                            {"--vehicle", "--domain", "--rate", "--world", "--airframe", "--seed", "--state-rate",
                             "--duration", "--camera-rate", "--camera-pitch-deg", "--battery-pct", "--consumption"},
                            {"--camera", "--quiet"});
  if (!args.positionals().empty()) throw ama::cli::UsageError("unexpected argument " + args.positionals()[0]);
  // One vehicle, or several of the world file's (comma-separated ids), all in one world.
  std::vector<std::string> ids;
  {
    std::stringstream ss(args.required("--vehicle"));
    for (std::string id; std::getline(ss, id, ',');)
      if (!id.empty()) ids.push_back(id);
  }
  if (ids.empty()) throw ama::cli::UsageError("--vehicle needs at least one id");
  ama::sim::WorldSpec world;
  if (auto w = args.value("--world")) {
    auto loaded = ama::sim::load_world(*w);
    if (!loaded) {
      std::cerr << "ama-sim serve: " << loaded.reason() << "\n";
      return 1;
    }
    world = loaded.value();
  }
  std::vector<std::pair<ama::sim::VehicleSpec, ama::sim::Airframe>> served;
  for (const auto& id : ids) {
    ama::sim::VehicleSpec spec;
    spec.id = id;
    bool found = false;
    for (const auto& v : world.vehicles)
      if (v.id == id) {
        spec = v;
        found = true;
      }
    if (!found && ids.size() > 1) {
      std::cerr << "ama-sim serve: vehicle " << id
                << " is not in the world file (several vehicles are taken from it)\n";
      return 1;
    }
    for (const auto& [other, af] : served)
      if (other.id == id) throw ama::cli::UsageError("vehicle " + id + " is listed twice");
    if (auto a = args.value("--airframe")) spec.airframe = *a;
    auto airframe = ama::sim::load_airframe(spec.airframe);
    if (!airframe) {
      std::cerr << "ama-sim serve: " << airframe.reason() << "\n";
      return 1;
    }
    ama::sim::Airframe af = airframe.value();
    if (args.flag("--camera")) af.camera.enabled = true;
    af.camera.rate = args.number_or("--camera-rate", af.camera.rate);
    if (auto p = args.value("--camera-pitch-deg"))
      af.camera.initial_pitch = std::stod(*p) * 3.14159265358979323846 / 180.0;
    served.emplace_back(spec, af);
  }
  world.vehicles.clear();
  ama::sim::SimulationOptions so;
  so.seed = static_cast<std::uint64_t>(args.number_or("--seed", 1.0));
  ama::sim::Simulation sim(world, so);
  std::vector<std::size_t> vs;
  for (const auto& [spec, af] : served) vs.push_back(sim.add_vehicle(spec, af));

  ama::sim::ServeOptions options;
  options.domain = ama::cli::dds_domain(args);
  options.rate = args.number_or("--rate", 1.0);
  options.state_rate = args.number_or("--state-rate", 50.0);
  options.duration = args.number_or("--duration", 0.0);
  if (auto b = args.value("--battery-pct"))
    for (auto v : vs) sim.set_battery_pct(v, std::stod(*b));
  if (auto c = args.value("--consumption")) {
    // "T=F[,T=F...]": from simulated time T [s] on, consumption factor F.
    std::stringstream ss(*c);
    for (std::string item; std::getline(ss, item, ',');) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) throw ama::cli::UsageError("--consumption expects T=F[,T=F...]");
      options.consumption_schedule.emplace_back(std::stod(item.substr(0, eq)), std::stod(item.substr(eq + 1)));
    }
    std::sort(options.consumption_schedule.begin(), options.consumption_schedule.end());
  }
  ama::sim::VehicleServer server(sim, vs, options);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const bool quiet = args.flag("--quiet");
  if (!quiet) {
    std::string list;
    for (const auto& [spec, af] : served) list += (list.empty() ? "" : ", ") + spec.id + " (" + af.name + ")";
    std::printf("ama-sim: serving vehicle%s %s on domain %u at %s\n", served.size() > 1 ? "s" : "", list.c_str(),
                options.domain,
                options.rate > 0.0 ? (std::to_string(options.rate) + "x real time").c_str() : "full speed");
    std::fflush(stdout);
  }
  const auto stats = server.run(g_stop);
  if (!quiet)
    std::printf(
        "ama-sim: served %.1f s simulated in %.1f s: %llu commands, %llu heartbeats, %llu states, "
        "%llu notifications, %llu frames, %llu rejected\n",
        stats.sim_time, stats.wall_time, static_cast<unsigned long long>(stats.commands),
        static_cast<unsigned long long>(stats.heartbeats), static_cast<unsigned long long>(stats.states),
        static_cast<unsigned long long>(stats.notifications), static_cast<unsigned long long>(stats.frames),
        static_cast<unsigned long long>(stats.rejected));
  return 0;
}

const ama::cli::Registration kServe{ama::cli::Command{
    "serve", "run simulated vehicles of one world behind the DDS vehicle link",
    "serve --vehicle ID[,ID...] [--domain N] [--rate X] [--world W.json] [--airframe NAME|FILE] [--seed S] "
    "[--state-rate HZ] [--duration S] [--camera] [--camera-rate HZ] [--camera-pitch-deg P] [--battery-pct P]\n"
    "[--consumption T=F[,T=F...]] [--quiet]\n\n"
    "--vehicle uav1,uav2,uav3 serves several vehicles of the world file (their homes and airframes) in\n"
    "one world; one id not in the world is a large_quad at the origin.\n"
    "--domain N: the DDS domain (default $AMA_DDS_DOMAIN, else 0).\n"
    "--rate X paces simulated time at X times real time (default 1; 0: as fast as possible).\n"
    "--consumption 120=3 raises the battery consumption factor to 3 at simulated time 120 s.\n"
    "Topics: ama_vehicle_command, ama_vehicle_heartbeat (in); ama_vehicle_state, ama_vehicle_notification,\n"
    "ama_vehicle_camera (out), keyed by vehicle id (idl/vehicle.idl).",
    run_serve}};

}  // namespace
