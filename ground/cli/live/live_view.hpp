#pragma once
// The live view of `ama-ground serve`: what the ground station knows of every vehicle heard on the
// domain (status, position and trail, battery, discrete events, update phases, the operator's
// actions and their answers) and the map of each vehicle's mission, as the JSON the page draws.
// No DDS and no HTTP here: the serve command feeds it from the station's readers and the HTTP
// server (live_server.hpp) reads it; every member is safe to call from several threads.

#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ama/common/result.hpp"
#include "ama/common/vehicle_messages.hpp"
#include "ama/station/modules_file.hpp"

namespace ama::live {

/// A mission the operator can deploy from the page: a mission file (docs/discretizer.md)
/// discretised into a model and a modules file, or a model with a modules file.
struct KnownMission {
  std::string name;                  ///< how the page and the API name it
  std::string source;                ///< the file it came from
  std::string model;                 ///< the MTSA model file
  std::string modules;               ///< the modules file (may be empty)
  std::string controller;            ///< the controller `deploy` synthesises
  std::vector<std::string> updates;  ///< the updatingControllers, in the order they are flown
  nlohmann::json map;                ///< the map (map_json), null when no grid is known
};

/// The map of a grid: {"origin": [x, y], "cell_size", "columns", "rows", "blocked": [cells],
/// "layers": [{"name", "kind" (no_fly_old, no_fly_new, goal_old, goal_new, start), "cells"}]}.
/// From the grid_motion module of a modules file (no layers); null without one.
[[nodiscard]] nlohmann::json map_of_modules(const station::ModulesFile& modules);

/// Reads the mission file `file` and writes its model and modules into `work_dir` (as
/// `ama-ground discretize`); errors name the file and the offending field.
[[nodiscard]] Result<KnownMission> mission_from_file(const std::filesystem::path& file,
                                                     const std::filesystem::path& work_dir);

/// How many entries of the event log and trail points are kept per vehicle.
inline constexpr std::size_t kLogKept = 2000;
inline constexpr std::size_t kTrailKept = 4000;

class FleetView {
 public:
  explicit FleetView(std::uint32_t domain = 0) : domain_(domain) {}

  void on_status(const VehicleStatus& s);
  void on_event(const std::string& vehicle, const VehicleEvent& e);
  void on_telemetry(const VehicleTelemetry& t);
  /// A line of the vehicle's log that is no discrete event: `kind` is one of status, phase,
  /// hot_swap, fallback, gap, operator, ack, refused, unreadable.
  void note(const std::string& vehicle, const std::string& kind, const std::string& text);
  /// The mission a vehicle flies (from a deploy through the page, or matched by controller name).
  void set_mission(const std::string& vehicle, const std::string& mission);
  void add_mission(KnownMission m);
  /// An update published from the page for the known mission of model file `model`: offered for
  /// that mission from now on (a mission file lists its own).
  void add_update(const std::string& model, const std::string& controller);
  [[nodiscard]] std::optional<KnownMission> mission(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> mission_names() const;

  /// {"domain", "missions": [{"name", "controller", "updates", "source"}], "vehicles": [...]}: each
  /// vehicle {"id", "status", "telemetry", "trail", "log", "phases", "mission", "map"}; the log's
  /// last `log_entries` entries (all kept when 0).
  [[nodiscard]] nlohmann::json state(std::size_t log_entries = 400) const;

 private:
  struct Vehicle {
    std::optional<VehicleStatus> status;
    std::optional<VehicleTelemetry> telemetry;
    std::deque<std::array<double, 3>> trail;  ///< x, y, segment (0 old, 1 update, 2 new, 3 fallback)
    int segment = 0;
    std::deque<nlohmann::json> log;
    std::uint64_t next_entry = 0;
    nlohmann::json phases = nlohmann::json::array();  ///< the DCU steps of the last update, as flown
    std::string mission;
    double time = 0;  ///< [s] the vehicle's latest time
  };
  Vehicle& vehicle(const std::string& id);
  void add(Vehicle& v, double time, const std::string& kind, const std::string& text);
  /// The known mission whose controller or update is the controller `controller_id`, or "".
  [[nodiscard]] std::string mission_of(const std::string& controller_id) const;

  std::uint32_t domain_;
  mutable std::mutex mutex_;
  std::map<std::string, Vehicle> vehicles_;
  std::map<std::string, KnownMission> missions_;
};

}  // namespace ama::live
