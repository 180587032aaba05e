#pragma once
/// The built-in hybrid modules. Each performs a few actions through the vehicle link and reports
/// the matching events; the vocabulary of each is listed on its class (docs/onboard.md has them all).

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ama/onboard/module.hpp"

namespace ama::onboard {

/// A rectangular grid of square cells, numbered row-major from the origin corner:
/// cell = row * columns + column; cell (r, c) spans [origin + c*size, origin + (c+1)*size) in x.
struct GridGeometry {
  double origin_x = 0.0;    ///< [m] ENU x of the grid corner
  double origin_y = 0.0;    ///< [m] ENU y of the grid corner
  double cell_size = 10.0;  ///< [m]
  std::uint32_t columns = 1;
  std::uint32_t rows = 1;
  double altitude = 10.0;  ///< flight altitude above the origin [m]
  /// Cells given one by one (cell -> centre x, y [m]) instead of a regular grid: a workspace
  /// discretised unevenly (the paper's Example 2 splits a cell in two). Empty: the regular grid.
  std::map<std::uint32_t, std::array<double, 2>> explicit_centres;

  /// Cells of the regular grid (with explicit centres: one more than the largest cell number).
  [[nodiscard]] std::uint32_t cells() const;
  /// Whether `cell` is a cell of this workspace.
  [[nodiscard]] bool has_cell(std::uint32_t cell) const;
  /// Centre of `cell` at the flight altitude, ENU [m].
  [[nodiscard]] std::array<double, 3> centre(std::uint32_t cell) const;
  /// The cell containing (x, y), if inside the grid (with explicit centres: the nearest centre
  /// closer than cell_size).
  [[nodiscard]] std::optional<std::uint32_t> cell_at(double x, double y) const;
};
/// Reads {origin: [x, y], cell_size, columns, rows, altitude} or, for explicit cells,
/// {cells: {"5": [x, y], ...}, cell_size, altitude}.
[[nodiscard]] Result<GridGeometry> grid_geometry_from_json(const nlohmann::json& j);

/// grid_motion: `go[i]` (or `go[r][c]`, or `go[next]` for the iterator's next location) flies to
/// the cell centre; reports `arrived[i]` when the autopilot reports the waypoint reached.
/// Parameters: the grid geometry, `speed` [m/s] (0: airframe default).
class GridMotionModule final : public Module {
 public:
  GridMotionModule(GridGeometry grid, double speed) : grid_(grid), speed_(speed) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;
  [[nodiscard]] const GridGeometry& grid() const { return grid_; }

 private:
  GridGeometry grid_;
  double speed_;
  std::optional<vehicle::CommandId> command_;
  std::string pending_event_;
  std::string pending_action_;
};

/// flight: `takeoff` (arms if needed) -> `takeoff_done`; `land` -> `landed`;
/// `height[k]` (climb or descend to heights[k] above the origin) -> `height_reached[k]`.
/// Parameters: `takeoff_altitude` [m], `heights` [m] list.
class FlightModule final : public Module {
 public:
  FlightModule(double takeoff_altitude, std::vector<double> heights)
      : takeoff_altitude_(takeoff_altitude), heights_(std::move(heights)) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;

 private:
  double takeoff_altitude_;
  std::vector<double> heights_;
  std::optional<vehicle::CommandId> arm_;
  std::optional<vehicle::CommandId> command_;
  std::string pending_event_;
};

/// spin: `spin` turns a full 360 degrees (or `turns`) at `rate_deg_s` -> `spin_done`.
class SpinModule final : public Module {
 public:
  SpinModule(double rate_deg_s, double turns) : rate_deg_s_(rate_deg_s), turns_(turns) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;

 private:
  double rate_deg_s_;
  double turns_;
  std::optional<vehicle::CommandId> command_;
};

/// gimbal: `camera_down` -> `camera_is_down`, `camera_forward` -> `camera_is_forward`,
/// `tilt[k]` (angles_deg[k], 0 forward, -90 down) -> `tilted[k]`.
/// With `on_bind_deg` the camera is pointed there when the module is bound (e.g. -90 when an
/// update's reconfigure brings in image processing), without an event.
class GimbalModule final : public Module {
 public:
  explicit GimbalModule(std::vector<double> angles_deg, std::optional<double> on_bind_deg = std::nullopt)
      : angles_deg_(std::move(angles_deg)), on_bind_deg_(on_bind_deg) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;
  void on_bind(ModuleContext& context) override;

 private:
  std::vector<double> angles_deg_;
  std::optional<double> on_bind_deg_;
  std::optional<vehicle::CommandId> command_;
  std::string pending_event_;
};

/// gripper: `grab` / `grab[p]` -> `grabbed[p]`, `release` / `release[p]` -> `released[p]`.
/// With a `pick_height`, the vehicle descends to that height (above the launch point) over the
/// pick point, closes or opens the gripper there and climbs back to the height it came from
/// before the event is reported; without, it acts where it is. The pick point is the centre of
/// the `grid` cell the vehicle is in when a grid is given, else the vehicle's position.
/// `types` maps an index to the payload type a grab asks for and a release drops
/// ("grab[1]" -> "letter"); an index not in `types` takes any payload (drops the last picked).
struct GripperOptions {
  std::map<std::string, std::string> types;  ///< index -> payload type (absent: any payload)
  std::optional<double> pick_height;         ///< [m] above the launch point; none: act in place
  std::optional<GridGeometry> grid;          ///< pick at the centre of the cell below
  double tolerance = 0.25;                   ///< [m] how close to the pick point before acting
  double timeout_s = 30.0;                   ///< descent longer than this is a fault
};

class GripperModule final : public Module {
 public:
  explicit GripperModule(GripperOptions options = {}) : options_(std::move(options)) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;

 private:
  enum class Phase : std::uint8_t { idle, descending, acting, climbing };
  void act(ModuleContext& context);

  GripperOptions options_;
  Phase phase_ = Phase::idle;
  bool grab_ = true;
  std::string payload_type_;
  std::array<double, 3> pick_point_{};
  double cruise_z_ = 0.0;
  double deadline_ = 0.0;
  std::optional<vehicle::CommandId> command_;
  std::string pending_event_;
  std::string pending_action_;
};

/// iterator: over a list of locations (cells). `has_next` -> `yes_next` | `no_next`;
/// `remove_next` and `reset_iterator` complete at once. The next location is published in the
/// shared IteratorCursor.
class IteratorModule final : public Module {
 public:
  explicit IteratorModule(std::vector<std::uint32_t> locations)
      : locations_(std::move(locations)), remaining_(locations_.begin(), locations_.end()) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;
  void on_bind(ModuleContext& context) override { publish(context); }
  void on_unbind(ModuleContext& context) override { context.cursor().next.reset(); }
  [[nodiscard]] std::size_t remaining() const { return remaining_.size(); }

 private:
  void publish(ModuleContext& context) const;
  std::vector<std::uint32_t> locations_;
  std::deque<std::uint32_t> remaining_;
};

/// region_sensor: is the iterator's next location in region R? `is_next_in_R` ->
/// `yes_next_in_R` | `no_next_in_R`. Parameters: `region` (R), `cells` (the region's cells).
class RegionSensorModule final : public Module {
 public:
  RegionSensorModule(std::string region, std::vector<std::uint32_t> cells);
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& /*context*/, ModuleOutput& /*out*/) override {}

 private:
  std::string region_;
  std::vector<bool> member_;
};

/// battery_monitor: reports `battery_low` once when the charge falls to `threshold_pct`.
class BatteryMonitorModule final : public Module {
 public:
  explicit BatteryMonitorModule(double threshold_pct) : threshold_pct_(threshold_pct) {}
  [[nodiscard]] bool performs(std::string_view /*action*/) const override { return false; }
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;

 private:
  double threshold_pct_;
  bool reported_ = false;
};

/// safety (used by the fallback controller): `hold` -> `held` after `hold_time_s` [s];
/// `return_to_launch` -> `landed`; `land` -> `landed` (also when an autopilot failsafe does the
/// landing instead). On the ground every action completes at once.
class SafetyModule final : public Module {
 public:
  explicit SafetyModule(double hold_time_s) : hold_time_s_(hold_time_s) {}
  [[nodiscard]] bool performs(std::string_view action) const override;
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;

 private:
  double hold_time_s_;
  std::optional<double> hold_until_;
  std::optional<vehicle::CommandId> command_;
  bool awaiting_landing_ = false;
};

}  // namespace ama::onboard
