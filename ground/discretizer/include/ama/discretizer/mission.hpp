#pragma once
/// The Discretizer: a mission file (map, cell size, regions, no-fly zones, goals) to an MTSA model
/// of the drone on a grid of cells, with the mission's controller and, when the file has one, the
/// updates of the mission as `updatingController`s, each chained on the one before (docs/discretizer.md).

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "ama/common/result.hpp"

namespace ama::discretizer {

/// Goals of one mission: a patrol (regions to visit again and again, regions never to enter), a
/// cover (every cell of one region visited once, with the iterator, then back to launch) or a
/// lookout (the posts of some regions flown to in turn, again and again, with a 360-degree spin at
/// each).
struct MissionGoals {
  std::string controller;            ///< name of the controller definition
  std::vector<std::string> patrol;   ///< regions, each visited infinitely often
  std::vector<std::string> no_fly;   ///< regions never entered
  std::string cover;                 ///< the region covered (a cover mission; patrol and no_fly empty)
  std::vector<std::string> lookout;  ///< regions whose posts are looked out from (a lookout mission)
  bool spin = true;                  ///< lookout: a 360-degree spin at each post before leaving it
  std::string survey;                ///< every cell of this region visited again and again, high (a survey)
  std::string search;                ///< an update of a survey: every cell of this region looked at, low,
                                     ///< the camera down and the red detector on; land on finding it
  /// A delivery: each payload type picked up at the post of its `from` region and dropped at the
  /// post of its `to` region, again and again, with the gripper.
  struct Delivery {
    std::string payload, from, to;
  };
  std::vector<Delivery> deliver;
  bool no_empty_trips = false;  ///< delivery: never fly without a package
};

struct MissionUpdate {
  std::string name = "Update";  ///< name of the updatingController
  MissionGoals goals;
  /// Regions not to enter between stopOldSpec and startNewSpec.
  std::vector<std::string> transition_no_fly;
  /// Theta_empty ([](!StopOldSpec || StartNewSpec)) in addition.
  bool always_under_a_mission = false;
  /// Cover missions: reconfigure only while no region sensor is answering ([](reconfigure -> !Sensing_R)).
  bool reconfigure_when_sensors_idle = true;
  /// Cover missions: startNewSpec only right after the iterator was reset (the new region covered
  /// from the first location on).
  bool reset_iterator = false;
  /// Cover missions: nothing moves nor senses between stopOldSpec and startNewSpec.
  bool hold_in_transition = false;
  /// Cover missions: the new mission starts before the next move (go.next, return_to_launch) after
  /// the hot swap, rather than whenever the update controller likes (e.g. after the old mission).
  bool prompt = true;
  /// Cover missions: reconfigure only after startNewSpec (Theta_2 of S3).
  bool reconfigure_after_start = false;
  /// Cover missions: a gimbal module bound at the reconfigure points the camera straight down.
  bool camera_down = false;
  /// Search: the height [m] and speed [m/s, 0: the airframe's default] the search flies at.
  double search_altitude = 4;
  double search_speed = 0;
};

struct Mission {
  std::string name;
  double origin_x = 0, origin_y = 0;  ///< [m] ENU corner of the grid
  double cell_size = 10;              ///< [m]
  std::uint32_t columns = 1, rows = 1;
  double altitude = 10;     ///< [m] flight altitude
  double speed = 0;         ///< [m/s] cruise speed for the motion module (0: airframe default)
  std::uint32_t start = 0;  ///< cell the drone takes off from
  bool takeoff = true;      ///< model the takeoff (takeoff, takeoff_done)
  std::vector<bool> free;   ///< per cell: part of the workspace (default all)
  /// Cover missions: below this charge [%] (battery_low from a battery_monitor module) no more
  /// location is flown to; the vehicle returns to launch (0: no threshold).
  double return_below_pct = 0;
  std::map<std::string, std::vector<std::uint32_t>> regions;
  MissionGoals mission;
  /// The mission changes, in the order they are flown: each an update of the one before (the
  /// first of the mission). `"update": {...}` in the file is a list of one.
  std::vector<MissionUpdate> updates;

  [[nodiscard]] std::uint32_t cells() const { return columns * rows; }
  [[nodiscard]] std::size_t free_cells() const;
  /// A cover mission (and its updates): iterator-based, go.next to the iterator's next location.
  [[nodiscard]] bool covers() const { return !mission.cover.empty(); }
  /// A lookout mission (its update, if any, a cover mission).
  [[nodiscard]] bool looks_out() const { return !mission.lookout.empty(); }
  /// A survey mission (its update, if any, a search).
  [[nodiscard]] bool surveys() const { return !mission.survey.empty(); }
  /// A delivery mission (its updates deliveries).
  [[nodiscard]] bool delivers() const { return !mission.deliver.empty(); }
  /// Delivery: the payload types of the mission and its updates, in order of first appearance
  /// (grab[k], release[k] for the k-th, from 1).
  [[nodiscard]] std::vector<std::string> payloads() const;
  /// The post of a region: its free cell nearest to the region's centre (the first such cell).
  [[nodiscard]] std::uint32_t post_of(const std::string& region) const;
  /// The iterator's locations: the cells of the regions covered (the mission's and its update's),
  /// row by row in alternating directions (serpentine).
  [[nodiscard]] std::vector<std::uint32_t> iterator_locations() const;
};

/// Reads a mission file (JSON). Errors name the offending field.
[[nodiscard]] Result<Mission> mission_from_json(std::string_view text);

/// The MTSA model of the mission (FSP with fluents, ltl_property, controllerSpec, controller and,
/// with updates, the mapping environment and one updatingController per update: the first with
/// oldController the mission's controlled system, each later one with oldController the update
/// before it and oldGoal that update's newGoal).
[[nodiscard]] std::string mission_model(const Mission& m);

/// The hybrid modules the model's actions need, with their bindings (patterns), as JSON text:
/// {"modules": [{"id", "kind", "parameters", "actions"}], "update_modules": {"bind", "unbind"}}.
[[nodiscard]] std::string mission_modules(const Mission& m);

}  // namespace ama::discretizer
