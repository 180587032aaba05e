#include "ama/onboard/builtin_modules.hpp"

namespace ama::onboard {

namespace {

using Made = Result<std::unique_ptr<Module>>;

template <class F>
ModuleFactory guarded(F make) {
  return [make](const ModulePackage& p) -> Made {
    try {
      return make(p.parameters);
    } catch (const nlohmann::json::exception& e) {
      return Failure{"module '" + p.id + "' (" + p.kind + "): bad parameters: " + e.what()};
    }
  };
}

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) ? j.at(key).get<double>() : fallback;
}

std::vector<std::uint32_t> cells_of(const nlohmann::json& j, const char* key) {
  return j.contains(key) ? j.at(key).get<std::vector<std::uint32_t>>() : std::vector<std::uint32_t>{};
}

}  // namespace

ModuleRegistry builtin_module_registry() {
  ModuleRegistry r;
  r.add("grid_motion", guarded([](const nlohmann::json& j) -> Made {
          auto g = grid_geometry_from_json(j);
          if (!g) return Failure{g.reason()};
          const double speed = number_or(j, "speed", 0.0);
          if (speed < 0.0) return Failure{"grid_motion: speed must not be negative"};
          return std::unique_ptr<Module>(std::make_unique<GridMotionModule>(g.value(), speed));
        }));
  r.add("flight", guarded([](const nlohmann::json& j) -> Made {
          const double alt = number_or(j, "takeoff_altitude", 10.0);
          if (!(alt > 0.0)) return Failure{"flight: takeoff_altitude must be positive"};
          std::vector<double> heights;
          if (j.contains("heights")) heights = j.at("heights").get<std::vector<double>>();
          return std::unique_ptr<Module>(std::make_unique<FlightModule>(alt, std::move(heights)));
        }));
  r.add("spin", guarded([](const nlohmann::json& j) -> Made {
          const double rate = number_or(j, "rate_deg_s", 45.0);
          const double turns = number_or(j, "turns", 1.0);
          if (rate == 0.0 || !(turns > 0.0)) return Failure{"spin: rate_deg_s must be non-zero and turns positive"};
          return std::unique_ptr<Module>(std::make_unique<SpinModule>(rate, turns));
        }));
  r.add("gimbal", guarded([](const nlohmann::json& j) -> Made {
          std::vector<double> angles;
          if (j.contains("angles_deg")) angles = j.at("angles_deg").get<std::vector<double>>();
          std::optional<double> on_bind;
          if (j.contains("on_bind_deg")) on_bind = j.at("on_bind_deg").get<double>();
          if (on_bind && (*on_bind < -90.0 || *on_bind > 30.0))
            return Failure{"gimbal: on_bind_deg must be in [-90, 30]"};
          return std::unique_ptr<Module>(std::make_unique<GimbalModule>(std::move(angles), on_bind));
        }));
  r.add("gripper", guarded([](const nlohmann::json& j) -> Made {
          GripperOptions o;
          if (j.contains("types")) {
            if (!j.at("types").is_object()) return Failure{"gripper: 'types' must map indices to payload types"};
            for (const auto& [index, type] : j.at("types").items()) {
              o.types[index] = type.get<std::string>();
              if (o.types[index].size() > vehicle::kMaxPayloadTypeLength)
                return Failure{"gripper: payload type '" + o.types[index] + "' longer than " +
                               std::to_string(vehicle::kMaxPayloadTypeLength) + " characters"};
            }
          }
          if (j.contains("pick_height")) {
            o.pick_height = j.at("pick_height").get<double>();
            if (!(*o.pick_height > 0.0)) return Failure{"gripper: pick_height must be positive"};
          }
          if (j.contains("grid")) {
            auto g = grid_geometry_from_json(j.at("grid"));
            if (!g) return Failure{"gripper: " + g.reason()};
            o.grid = g.value();
          }
          o.tolerance = number_or(j, "tolerance", o.tolerance);
          o.timeout_s = number_or(j, "timeout_s", o.timeout_s);
          if (!(o.tolerance > 0.0) || !(o.timeout_s > 0.0))
            return Failure{"gripper: tolerance and timeout_s must be positive"};
          return std::unique_ptr<Module>(std::make_unique<GripperModule>(std::move(o)));
        }));
  r.add("iterator", guarded([](const nlohmann::json& j) -> Made {
          return std::unique_ptr<Module>(std::make_unique<IteratorModule>(cells_of(j, "locations")));
        }));
  r.add("region_sensor", guarded([](const nlohmann::json& j) -> Made {
          if (!j.contains("region") || !j.at("region").is_string()) return Failure{"region_sensor: 'region' required"};
          return std::unique_ptr<Module>(
              std::make_unique<RegionSensorModule>(j.at("region").get<std::string>(), cells_of(j, "cells")));
        }));
  r.add("battery_monitor", guarded([](const nlohmann::json& j) -> Made {
          const double t = number_or(j, "threshold_pct", 30.0);
          if (t < 0.0 || t > 100.0) return Failure{"battery_monitor: threshold_pct must be in [0, 100]"};
          return std::unique_ptr<Module>(std::make_unique<BatteryMonitorModule>(t));
        }));
  r.add("safety", guarded([](const nlohmann::json& j) -> Made {
          const double h = number_or(j, "hold_time_s", 3.0);
          if (h < 0.0) return Failure{"safety: hold_time_s must not be negative"};
          return std::unique_ptr<Module>(std::make_unique<SafetyModule>(h));
        }));
  return r;
}

}  // namespace ama::onboard
