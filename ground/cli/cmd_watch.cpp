// ama-ground watch --vehicle ID [--duration S]: live status, discrete events and position of a vehicle;
// optionally the trajectory picture (old / update / new segments) at the end.
// It runs in the station plugin; its help is in station_commands.cpp.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include "ama/common/cli.hpp"
#include "ama/dds/dds.hpp"
#include "ama/station/station.hpp"
#include "ama/viewer/plugin.hpp"
#include "domain.hpp"
#include "plot_setup.hpp"
#include "station_plugin.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

int run_watch(const std::vector<std::string>& argv) {
  ama::cli::Args args(argv,
                      {"--vehicle", "--duration", "--domain", "--png", "--mission", "--modules", "--no-fly-old",
                       "--no-fly-new", "--position-period", "--marks"},
                      {"--quiet-position", "--until-done"});
  if (!args.positionals().empty()) throw ama::cli::UsageError("unexpected argument " + args.positionals()[0]);
  const std::string vehicle = args.required("--vehicle");
  const double duration = args.number_or("--duration", 0.0);
  if (duration < 0) throw ama::cli::UsageError("--duration must not be negative");
  const double position_period = args.number_or("--position-period", 1.0);
  const auto png = args.value("--png");
  ama::viewer::TrajectoryPlot plot;
  std::set<std::string> marks;
  if (png) {
    auto set = ama::cli::setup_plot(args, plot);
    if (!set) {
      std::cerr << "ama-ground watch: " << set.reason() << "\n";
      return 1;
    }
    marks = std::move(set).value();
    plot.title = "vehicle " + vehicle;
  }

  ama::station::VehicleMonitor monitor(ama::cli_domain(args), vehicle);
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  ama::viewer::PathSegment segment = ama::viewer::PathSegment::old_mission;
  std::optional<ama::VehicleStatus> last;
  double next_position = 0.0;
  bool done = false;
  ama::station::VehicleMonitor::Handlers h;
  bool heard = false;
  h.on_status = [&](const ama::VehicleStatus& s) {
    heard = true;
    if (s.mode == ama::VehicleMode::fallback) segment = ama::viewer::PathSegment::fallback;
    if (s.mode == ama::VehicleMode::done) done = true;
    const bool changed = !last || last->mode != s.mode || last->controller_id != s.controller_id ||
                         last->update_phase != s.update_phase || last->bound_modules != s.bound_modules ||
                         last->last_error != s.last_error || last->update_id != s.update_id;
    if (changed) {
      std::printf("%9.2f status   %s controller %s state %u update %s phase %s modules [%s]%s%s\n", s.time,
                  ama::to_string(s.mode), s.controller_id.empty() ? "-" : s.controller_id.c_str(), s.controller_state,
                  s.update_id.empty() ? "-" : s.update_id.c_str(), ama::to_string(s.update_phase),
                  join(s.bound_modules).c_str(), s.last_error.empty() ? "" : " error: ", s.last_error.c_str());
      std::fflush(stdout);
    }
    last = s;
  };
  h.on_event = [&](const ama::VehicleEvent& e) {
    heard = true;
    if (e.action == "beginUpdate") segment = ama::viewer::PathSegment::update;
    if (e.action == "startNewSpec") segment = ama::viewer::PathSegment::new_mission;
    if (png && marks.count(ama::cli::mark_base(e.action)))
      plot.marks.push_back({e.position[0], e.position[1], e.action, segment, e.time});
    // The update's markers: the hot swap (beginUpdate is the update controller's first action) and its phases.
    if (png && (e.action == "beginUpdate" || e.action == "stopOldSpec" || e.action == "reconfigure" ||
                e.action == "startNewSpec"))
      plot.marks.push_back(
          {e.position[0], e.position[1], e.action == "beginUpdate" ? "hot-swap" : e.action, segment, e.time});
    std::printf("%9.2f event    #%llu %-14s %s %u->%u (%s) at (%.1f, %.1f, %.1f)\n", e.time,
                static_cast<unsigned long long>(e.number), e.action.c_str(), e.controllable ? "action" : "event ",
                e.state_before, e.state_after, e.controller_id.c_str(), e.position[0], e.position[1], e.position[2]);
    std::fflush(stdout);
  };
  std::uint64_t lost = 0;
  h.on_gap = [&](std::uint64_t first, std::uint64_t last_lost) {
    lost += last_lost - first + 1;
    std::printf("          gap      events #%llu..#%llu lost: older than the last %d events the vehicle keeps\n",
                static_cast<unsigned long long>(first), static_cast<unsigned long long>(last_lost),
                static_cast<int>(ama::dds::kLogDepth));
    std::fflush(stdout);
  };
  h.on_new_log = [&] {
    std::printf("          new log  (the onboard process restarted; its events are numbered from #0)\n");
    std::fflush(stdout);
  };
  h.on_unreadable = [&](const std::string& problem) {
    heard = true;
    std::printf("          unreadable %s\n", problem.c_str());
    std::fflush(stdout);
  };
  h.on_telemetry = [&](const ama::VehicleTelemetry& t) {
    heard = true;
    if (png) plot.path.push_back({t.position[0], t.position[1], segment, t.time, t.position[2], t.battery_pct});
    if (args.flag("--quiet-position") || t.time < next_position) return;
    next_position = t.time + position_period;
    std::printf("%9.2f position (%.1f, %.1f, %.1f) speed %.1f m/s battery %.0f%% %s%s\n", t.time, t.position[0],
                t.position[1], t.position[2], std::hypot(t.velocity[0], t.velocity[1]), t.battery_pct,
                t.flight_mode.c_str(), t.landed ? " landed" : "");
    std::fflush(stdout);
  };
  // SIGINT / SIGTERM end the watch normally (the picture is still written).
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  bool told_unheard = false;
  while (!g_stop.load() && (duration == 0.0 || elapsed() < duration)) {
    monitor.poll(std::chrono::milliseconds(100), h);
    if (!heard && !told_unheard && elapsed() >= 10.0) {  // watching until interrupted: say so once
      std::cerr << "ama-ground watch: no vehicle " << vehicle << " heard yet (10 s); still listening\n";
      told_unheard = true;
    }
    if (done && args.flag("--until-done")) break;
  }
  if (png) {
    auto w = ama::viewer::write_trajectory_picture(plot, *png);
    if (!w) {
      std::cerr << "ama-ground watch: " << w.reason() << "\n";
      return 1;
    }
    std::cout << "trajectory picture (" << plot.path.size() << " samples): " << *png << "\n";
  }
  if (lost > 0) std::cerr << "ama-ground watch: " << lost << " events could not be recovered (see the gap lines)\n";
  if (!heard) {
    std::cerr << "ama-ground watch: no vehicle " << vehicle << " heard in " << std::fixed << std::setprecision(1)
              << elapsed() << " s (no status, event or position on domain " << ama::cli_domain(args) << ")\n";
    return 4;
  }
  return 0;
}

const ama::cli::station_plugin::Registration reg{"watch", run_watch};

}  // namespace
