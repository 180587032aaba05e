// Test tool: checks a vehicle's own flight record (flight.json, written by ama-onboard at exit)
// against its mission file: the no-fly zones of the mission in force are never entered, and the
// new mission's goals are reached after the update started it.
//
// The mission in force follows the record's log: a deployed controller's mission (mission.no_fly)
// from "deployed" on; the transition's (update.transition_no_fly) from the update's phase
// "old_stopped"; the new mission's (update.no_fly) from "new_started". Every trajectory sample and
// every logged position is classified into its grid cell.
//
// usage: ama_test_check_flight MISSION.json FLIGHT.json [--updates N]
//   --updates N   at least N updates started their new mission in the record (default 1), and the
//                 new mission's patrol regions were each reached after the last one
// Prints what it checked; exit 0 when everything holds, 1 otherwise, 2 on bad input.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "ama/discretizer/mission.hpp"

namespace {

using ama::discretizer::Mission;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::uint32_t> cells_of(const Mission& m, const std::vector<std::string>& regions) {
  std::set<std::uint32_t> out;
  for (const auto& r : regions) {
    const auto it = m.regions.find(r);
    if (it == m.regions.end()) throw std::runtime_error("the mission names an unknown region " + r);
    out.insert(it->second.begin(), it->second.end());
  }
  return out;
}

/// The cell under a position, or -1 outside the grid.
long cell_at(const Mission& m, const nlohmann::json& pos) {
  const double cx = std::floor((pos.at(0).get<double>() - m.origin_x) / m.cell_size);
  const double cy = std::floor((pos.at(1).get<double>() - m.origin_y) / m.cell_size);
  if (cx < 0 || cy < 0 || cx >= m.columns || cy >= m.rows) return -1;
  return static_cast<long>(cy) * m.columns + static_cast<long>(cx);
}

enum class InForce { none, old_mission, transition, new_mission };
const char* name(InForce f) {
  switch (f) {
    case InForce::none:
      return "none";
    case InForce::old_mission:
      return "old mission";
    case InForce::transition:
      return "transition";
    case InForce::new_mission:
      return "new mission";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << "usage: ama_test_check_flight MISSION.json FLIGHT.json [--updates N]\n";
    return 0;
  }
  if (args.size() != 2 && !(args.size() == 4 && args[2] == "--updates")) {
    std::cerr << "usage: ama_test_check_flight MISSION.json FLIGHT.json [--updates N]\n";
    return 2;
  }
  const int want_updates = args.size() == 4 ? std::stoi(args[3]) : 1;
  Mission m;
  nlohmann::json record;
  try {
    auto parsed = ama::discretizer::mission_from_json(read_text(args[0]));
    if (!parsed) throw std::runtime_error(args[0] + ": " + parsed.reason());
    m = std::move(parsed).value();
    record = nlohmann::json::parse(read_text(args[1]));
  } catch (const std::exception& e) {
    std::cerr << "ama_test_check_flight: " << e.what() << "\n";
    return 2;
  }
  if (m.updates.empty()) {
    std::cerr << "ama_test_check_flight: the mission has no update\n";
    return 2;
  }
  const std::map<InForce, std::set<std::uint32_t>> no_fly{
      {InForce::old_mission, cells_of(m, m.mission.no_fly)},
      {InForce::transition, cells_of(m, m.updates.front().transition_no_fly)},
      {InForce::new_mission, cells_of(m, m.updates.front().goals.no_fly)}};

  // The timeline of the mission in force, from the log.
  std::vector<std::pair<double, InForce>> timeline{{-1e300, InForce::none}};
  int updates_started = 0;
  double last_start_new = -1;
  std::vector<std::pair<double, std::uint32_t>> arrivals;
  std::vector<std::string> failures;
  const auto& log = record.at("log");
  for (const auto& e : log) {
    const std::string kind = e.at("kind");
    const std::string label = e.at("label");
    const double t = e.at("time");
    if (kind == "deployed") timeline.emplace_back(t, InForce::old_mission);
    if (kind == "phase" && label == "old_stopped") timeline.emplace_back(t, InForce::transition);
    if (kind == "phase" && label == "new_started") {
      timeline.emplace_back(t, InForce::new_mission);
      ++updates_started;
      last_start_new = t;
    }
    if (kind == "event" && label.rfind("arrived[", 0) == 0)
      arrivals.emplace_back(t, static_cast<std::uint32_t>(std::stoul(label.substr(8))));
  }
  const auto in_force_at = [&](double t) {
    InForce f = InForce::none;
    for (const auto& [at, what] : timeline)
      if (at <= t) f = what;
    return f;
  };
  std::map<InForce, std::size_t> samples;
  const auto check_position = [&](double t, const nlohmann::json& pos, const char* what) {
    const InForce f = in_force_at(t);
    ++samples[f];
    if (f == InForce::none) return;
    const long c = cell_at(m, pos);
    if (c >= 0 && no_fly.at(f).count(static_cast<std::uint32_t>(c))) {
      std::ostringstream s;
      s << what << " at t=" << t << " s in cell " << c << ", a no-fly cell of the " << name(f);
      failures.push_back(s.str());
    }
  };
  for (const auto& s : record.at("trajectory")) check_position(s.at("time"), s.at("position"), "trajectory sample");
  for (const auto& e : log) check_position(e.at("time"), e.at("position"), "logged position");

  if (updates_started < want_updates) {
    failures.push_back("only " + std::to_string(updates_started) + " update(s) started a new mission, expected " +
                       std::to_string(want_updates));
  } else if (want_updates > 0) {
    for (const auto& region : m.updates.front().goals.patrol) {
      const auto goal = cells_of(m, {region});
      bool reached = false;
      for (const auto& [t, c] : arrivals) reached = reached || (t >= last_start_new && goal.count(c));
      if (!reached) failures.push_back("new goal " + region + " not reached after the update started the new mission");
    }
  }
  std::cout << "flight record of " << record.value("vehicle", std::string("?")) << ": " << log.size()
            << " log entries, " << record.at("trajectory").size() << " trajectory samples (old mission "
            << samples[InForce::old_mission] << ", transition " << samples[InForce::transition] << ", new mission "
            << samples[InForce::new_mission] << "), " << arrivals.size() << " arrivals, " << updates_started
            << " update(s) started\n";
  for (const auto& f : failures) std::cout << "FAIL: " << f << "\n";
  if (failures.empty())
    std::cout << "no-fly zones of the mission in force never entered"
              << (want_updates > 0 ? "; the new goals reached after the update" : "") << "\n";
  return failures.empty() ? 0 : 1;
}
