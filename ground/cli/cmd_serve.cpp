// ama-ground serve [--port 8080] [--domain N] [--bind ADDR] [--key KEY] [--mission M.json ...]: the
// live view in a browser: every vehicle heard on the domain, its map, status, update phases and
// event log, and the operator's deploy / update / command through the same code as the CLI.
// It runs in the station plugin; its help is in station_commands.cpp.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "ama/common/cli.hpp"
#include "ama/station/station.hpp"
#include "domain.hpp"
#include "live/live_server.hpp"
#include "live/live_view.hpp"
#include "station_actions.hpp"
#include "station_plugin.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

// A station command of station_actions.hpp, its output captured for the page.
ama::live::Action captured(int (*body)(const std::vector<std::string>&, std::ostream&, std::ostream&)) {
  return [body](const std::vector<std::string>& argv) {
    std::ostringstream report, notes;
    ama::live::ActionResult r;
    r.status = body(argv, report, notes);
    r.report = report.str();
    r.notes = notes.str();
    return r;
  };
}

// Feeds the view from one vehicle's monitor.
ama::station::VehicleMonitor::Handlers handlers_for(ama::live::FleetView& view, const std::string& id) {
  ama::station::VehicleMonitor::Handlers h;
  h.on_status = [&view](const ama::VehicleStatus& s) { view.on_status(s); };
  h.on_event = [&view, id](const ama::VehicleEvent& e) { view.on_event(id, e); };
  h.on_telemetry = [&view](const ama::VehicleTelemetry& t) { view.on_telemetry(t); };
  h.on_gap = [&view, id](std::uint64_t first, std::uint64_t last) {
    view.note(id, "gap",
              "events #" + std::to_string(first) + "..#" + std::to_string(last) +
                  " lost: older than the last events the vehicle keeps");
  };
  h.on_new_log = [&view, id] { view.note(id, "status", "the onboard process restarted; its events start at #0"); };
  h.on_unreadable = [&view, id](const std::string& problem) { view.note(id, "unreadable", problem); };
  return h;
}

int run_serve(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv, {"--port", "--domain", "--bind", "--key", "--mission", "--cache", "--timeout"}, {});
  if (!args.positionals().empty()) throw ama::cli::UsageError("unexpected argument " + args.positionals()[0]);
  const double port_number = args.number_or("--port", 8080);
  if (port_number < 0 || port_number > 65535 || port_number != static_cast<int>(port_number))
    throw ama::cli::UsageError("--port must be a port number (0 to 65535; 0: any free port)");
  const std::string address = args.value_or("--bind", "127.0.0.1");
  const double timeout_s = args.number_or("--timeout", 20.0);
  if (timeout_s <= 0) throw ama::cli::UsageError("--timeout must be positive");
  const std::uint32_t domain = ama::cli_domain(args);

  ama::live::FleetView view(domain);
  // Mission files are discretised once, at start, into a directory of this process.
  const auto work = std::filesystem::temp_directory_path() / ("ama-serve-" + std::to_string(::getpid()));
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{work};
  for (const auto& file : args.values("--mission")) {
    auto m = ama::live::mission_from_file(file, work);
    if (!m) {
      std::cerr << "ama-ground serve: " << m.reason() << "\n";
      return 1;
    }
    if (view.mission(m.value().name)) {
      std::cerr << "ama-ground serve: " << file << ": a mission named '" << m.value().name << "' is already given\n";
      return 1;
    }
    std::cerr << "mission " << m.value().name << ": controller " << m.value().controller << ", "
              << m.value().updates.size() << " update(s) (" << file << ")\n";
    view.add_mission(std::move(m).value());
  }

  ama::live::ServerOptions options;
  options.domain = domain;
  options.signing_key = args.value_or("--key", "");
  options.cache = args.value_or("--cache", "");
  options.timeout_s = timeout_s;
  if (options.signing_key.empty() && std::getenv("AMA_SIGNING_KEY") == nullptr)
    std::cerr << "ama-ground serve: no signing key (--key or $AMA_SIGNING_KEY): the page shows the vehicles, but "
                 "vehicles refuse its deploys, updates and commands\n";
  ama::live::LiveServer server(
      view, {captured(ama::cli::deploy), captured(ama::cli::update), captured(ama::cli::command)}, options);
  auto bound = server.bind(address, static_cast<int>(port_number));
  if (!bound) {
    std::cerr << "ama-ground serve: " << bound.reason() << "\n";
    return 1;
  }
  std::thread http([&server] { server.run(); });
  struct Joiner {
    ama::live::LiveServer& s;
    std::thread& t;
    ~Joiner() {
      s.stop();
      if (t.joinable()) t.join();
    }
  } joiner{server, http};

  ama::station::VehicleDiscovery discovery(domain);
  std::map<std::string, std::unique_ptr<ama::station::VehicleMonitor>> monitors;
  std::map<std::string, ama::station::VehicleMonitor::Handlers> handlers;
  std::cout << "serving the live view of DDS domain " << domain << " on http://" << address << ":" << bound.value()
            << "/ (Ctrl-C ends)" << std::endl;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  while (!g_stop.load()) {
    for (const auto& id : discovery.poll(std::chrono::milliseconds(monitors.empty() ? 100 : 10)))
      if (!monitors.count(id)) {
        std::cerr << "vehicle " << id << " heard\n";
        monitors.emplace(id, std::make_unique<ama::station::VehicleMonitor>(domain, id));
        handlers.emplace(id, handlers_for(view, id));
      }
    for (auto& [id, monitor] : monitors)
      monitor->poll(std::chrono::milliseconds(monitors.size() > 4 ? 5 : 20), handlers.at(id));
  }
  std::cerr << "ama-ground serve: stopped\n";
  return 0;
}

const ama::cli::station_plugin::Registration reg{"serve", run_serve};

}  // namespace
