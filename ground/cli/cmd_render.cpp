// ama-ground render FLIGHT.json --modules modules.json -o OUT.png: the trajectory picture of a
// vehicle's flight record (written by ama-onboard at exit), after the fact.
#include <filesystem>
#include <iostream>

#include "ama/common/cli.hpp"
#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "ama/common/vehicle_messages.hpp"
#include "ama/viewer/plugin.hpp"
#include "plot_setup.hpp"

namespace {

using ama::json_input::InputError;
using ama::json_input::JsonAt;
using ama::viewer::PathSegment;

PathSegment segment_of(const JsonAt& j) {
  const std::string s = j.string();
  if (s == "old") return PathSegment::old_mission;
  if (s == "update") return PathSegment::update;
  if (s == "new") return PathSegment::new_mission;
  if (s == "fallback") return PathSegment::fallback;
  j.fail("unknown segment '" + s + "' (old, update, new or fallback)");
}

std::array<double, 3> xyz_of(const JsonAt& j) {
  j.array_size(3);
  return {j[0].number(), j[1].number(), j[2].number()};
}

/// The log entries the picture marks besides the --marks actions: the hot-swap, the update's
/// phases and the fallback, named as the operator knows them.
std::string phase_mark(const std::string& kind, const std::string& label) {
  if (kind == "hot_swap") return "hot-swap";
  if (kind == "fallback") return "fallback";
  if (kind != "phase") return {};
  switch (ama::update_phase_from_string(label).value_or(ama::UpdatePhase::none)) {
    case ama::UpdatePhase::old_stopped:
      return "stopOldSpec";
    case ama::UpdatePhase::reconfigured:
      return "reconfigure";
    case ama::UpdatePhase::new_started:
      return "startNewSpec";
    default:
      return {};
  }
}

/// A record as it went (flight-N.jsonl: a header line, then one {"log": ...} or {"trajectory": ...}
/// per line) as the document of flight-N.json. A last line cut short (the run was killed while
/// writing it) is left out and said.
nlohmann::json lines_to_document(const std::string& text, const std::string& file) {
  nlohmann::json doc{{"log", nlohmann::json::array()}, {"trajectory", nlohmann::json::array()}};
  std::size_t at = 0, line = 0;
  while (at < text.size()) {
    const auto end = text.find('\n', at);
    if (end == std::string::npos) {
      std::cerr << file << ":" << line + 1
                << ": note: last line cut short (the run ended while writing it); left out\n";
      break;
    }
    const std::string l = text.substr(at, end - at);
    at = end + 1;
    ++line;
    nlohmann::json j;
    try {
      j = ama::json_input::parse(l);
    } catch (const InputError& e) {
      throw InputError("line " + std::to_string(line) + ": " + e.what());
    }
    const JsonAt row(j, "line " + std::to_string(line));
    if (line == 1) {
      row.keys({"vehicle", "record"});
      doc["vehicle"] = row.at("vehicle").string();
      continue;
    }
    row.keys({"log", "trajectory"});
    if (j.contains("log")) doc["log"].push_back(j["log"]);
    if (j.contains("trajectory")) doc["trajectory"].push_back(j["trajectory"]);
  }
  return doc;
}

int run_render(const std::vector<std::string>& argv) {
  std::vector<std::string> options = ama::cli::kPlotOptions;
  options.push_back("-o");
  ama::cli::Args args(argv, options, {});
  if (args.positionals().empty()) throw ama::cli::UsageError("expected a FLIGHT.json (one per vehicle)");
  const std::string out = args.required("-o");

  ama::viewer::TrajectoryPlot plot;
  auto marks = ama::cli::setup_plot(args, plot);
  if (!marks) {
    std::cerr << "ama-ground render: " << marks.reason() << "\n";
    return 1;
  }
  std::size_t events = 0;
  std::vector<std::string> vehicles;
  for (const auto& record_file : args.positionals()) {
    auto text = ama::read_file(record_file);
    if (!text) {
      std::cerr << record_file << ": error: " << text.reason() << "\n";
      return 1;
    }
    const std::size_t first_sample = plot.path.size();
    try {
      const auto first = nlohmann::json::parse(text.value().substr(0, text.value().find('\n')), nullptr, false, false);
      const bool lines = first.is_object() && first.contains("record") && text.value().find('\n') != std::string::npos;
      const nlohmann::json doc =
          lines ? lines_to_document(text.value(), record_file) : ama::json_input::parse(text.value());
      const JsonAt root(doc);
      root.keys({"vehicle", "log", "trajectory"});
      vehicles.push_back(root.at("vehicle").string());
      for (const auto& s : root.at("trajectory").elements()) {
        s.keys({"time", "position", "segment", "battery"});
        const auto p = xyz_of(s.at("position"));
        const double battery = s.has("battery") ? s.at("battery").number() : ama::viewer::kUnknown;
        plot.path.push_back({p[0], p[1], segment_of(s.at("segment")), s.at("time").number(), p[2], battery});
      }
      PathSegment segment = PathSegment::old_mission;
      for (const auto& e : root.at("log").elements()) {
        e.keys({"time", "kind", "controller", "from", "to", "label", "position", "module", "detail"});
        const std::string kind = e.at("kind").string();
        const std::string label = e.at("label").string();
        if (kind == "hot_swap") segment = PathSegment::update;
        if (kind == "phase" && ama::update_phase_from_string(label) == ama::UpdatePhase::new_started)
          segment = PathSegment::new_mission;
        if (kind == "fallback") segment = PathSegment::fallback;
        if (kind == "deployed") segment = PathSegment::old_mission;
        std::string mark = phase_mark(kind, label);
        if (mark.empty() && (kind == "action" || kind == "event") && marks.value().count(ama::cli::mark_base(label)))
          mark = label;
        if (kind == "action" || kind == "event") ++events;
        if (mark.empty()) continue;
        const auto p = xyz_of(e.at("position"));
        // Several vehicles: each marker says whose it is.
        plot.marks.push_back({p[0], p[1], args.positionals().size() > 1 ? vehicles.back() + " " + mark : mark, segment,
                              e.at("time").number()});
      }
    } catch (const InputError& e) {
      std::cerr << record_file << ": error: " << e.what() << "\n";
      return 1;
    }
    if (plot.path.size() == first_sample) {
      std::cerr << record_file << ": error: the record has no trajectory sample (was the vehicle ever stepped?)\n";
      return 1;
    }
    plot.path[first_sample].break_before = first_sample > 0;
    const auto& last = plot.path.back();
    plot.names.push_back({last.x, last.y, vehicles.back(), last.segment, last.time});
  }
  if (vehicles.size() == 1) {
    plot.title = "vehicle " + vehicles.front() + " (" +
                 std::filesystem::path(args.positionals().front()).filename().string() + ")";
    plot.names.clear();
  } else {
    plot.title = "fleet:";
    for (const auto& v : vehicles) plot.title += " " + v;
  }
  auto w = ama::viewer::write_trajectory_picture(plot, out);
  if (!w) {
    std::cerr << "ama-ground render: " << w.reason() << "\n";
    return 1;
  }
  std::cout << "trajectory picture (" << plot.path.size() << " samples, " << events << " discrete steps, "
            << plot.marks.size() << " marks): " << out << "\n";
  return 0;
}

const ama::cli::Registration reg{ama::cli::Command{
    "render", "draw the trajectory picture of a vehicle's flight record",
    "render FLIGHT.json [FLIGHT.json ...] (--mission MISSION.json | --modules modules.json) -o OUT.png|OUT.svg\n"
    "                         [--no-fly-old CELLS] [--no-fly-new CELLS] [--marks NAMES]\n"
    "  Reads a flight record (DIR/flight-N.json, or DIR/flight.json for the latest, written by\n"
    "  ama-onboard at exit; or DIR/flight-N.jsonl, written as the flight goes, all a killed run leaves)\n"
    "  and draws what `watch --png` draws live: the path seen from above in its segments (old mission\n"
    "  / update / new mission / fallback in four colours, each kind a little apart so that a later\n"
    "  one leaves an earlier one visible, arrows for the direction, dots with the time) over the grid;\n"
    "  with --mission, the mission file's blocked cells, each mission's goals and no-fly zones, the\n"
    "  transition zone, lookout posts and other regions (named); with --modules, the grid of its\n"
    "  grid_motion module (and other workspaces dashed); the no-fly cells of --no-fly-old/new\n"
    "  (comma-separated lists) hatched; a marker with its time where the hot-swap, stopOldSpec,\n"
    "  reconfigure, startNewSpec and the fallback happened, a square where each action named in\n"
    "  --marks (default grab,release,red_found) did; below, height, battery and segment over time.\n"
    "  Several records (a fleet, one per vehicle) are drawn in one picture, each path named by its\n"
    "  vehicle at its end and each marker by its vehicle.\n"
    "  OUT.svg is a vector picture, any other name PNG.\n"
    "  Exit 0 written, 1 bad record / mission / modules file / cannot write, 2 usage.",
    run_render}};

}  // namespace
