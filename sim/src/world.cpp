#include "ama/sim/world.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ama/common/json_input.hpp"
#include "json_fields.hpp"

namespace ama::sim {

using detail::read;
using detail::read_deg;
using detail::read_vec2;
using detail::read_vec3;

Result<WorldSpec> parse_world(const std::string& json_text) {
  try {
    const auto j = json_input::parse(json_text);
    WorldSpec w;
    if (j.contains("ground")) {
      const auto& g = j.at("ground");
      if (g.contains("size")) {
        Eigen::Vector2d size(500.0, 500.0), centre(0.0, 0.0);
        read_vec2(g, "size", size);
        read_vec2(g, "centre", centre);
        w.ground_min = centre - 0.5 * size;
        w.ground_max = centre + 0.5 * size;
      }
      read_vec2(g, "min", w.ground_min);
      read_vec2(g, "max", w.ground_max);
      read(g, "texture_seed", w.texture_seed);
      read(g, "texture_resolution", w.texture_resolution);
    }
    if ((w.ground_max - w.ground_min).minCoeff() <= 0.0) return Failure{"world: ground must have positive size"};
    if (!(w.texture_resolution > 0.0)) return Failure{"world: texture_resolution must be positive"};
    if (j.contains("wind")) {
      const auto& wd = j.at("wind");
      read_vec3(wd, "mean", w.wind.mean);
      read(wd, "gust_std", w.wind.gust_std);
      read(wd, "gust_time_constant", w.wind.gust_time_constant);
    }
    if (j.contains("objects")) {
      for (const auto& o : j.at("objects")) {
        WorldObject obj;
        const std::string kind = o.at("kind").get<std::string>();
        if (kind == "red_object")
          obj.kind = ObjectKind::red_object;
        else if (kind == "obstacle")
          obj.kind = ObjectKind::obstacle;
        else if (kind == "no_fly")
          obj.kind = ObjectKind::no_fly;
        else if (kind == "payload")
          obj.kind = ObjectKind::payload;
        else
          return Failure{"world: unknown object kind '" + kind + "'"};
        read(o, "id", obj.id);
        read_vec3(o, "position", obj.position);
        read(o, "radius", obj.radius);
        read_vec3(o, "size", obj.size);
        read(o, "mass", obj.mass);
        read(o, "type", obj.type);
        if (o.contains("polygon"))
          for (const auto& p : o.at("polygon")) obj.polygon.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
        if (obj.kind == ObjectKind::no_fly && obj.polygon.size() < 3)
          return Failure{"world: no_fly '" + obj.id + "' needs a polygon of at least 3 corners"};
        if (obj.kind == ObjectKind::payload && obj.size == Eigen::Vector3d(1.0, 1.0, 1.0) && !o.contains("size"))
          obj.size = Eigen::Vector3d(0.3, 0.3, 0.2);
        int count = 1;
        read(o, "count", count);
        if (count < 1 || count > 10000) return Failure{"world: object '" + obj.id + "': count must be in [1, 10000]"};
        if (count > 1 && obj.kind != ObjectKind::payload)
          return Failure{"world: object '" + obj.id + "': only payloads have a count (a depot)"};
        if (count == 1) {
          w.objects.push_back(std::move(obj));
        } else {
          for (int k = 0; k < count; ++k) {  // a depot: `count` payloads at one place, ids <id>_<k>
            WorldObject one = obj;
            one.id = obj.id + "_" + std::to_string(k);
            w.objects.push_back(std::move(one));
          }
        }
      }
    }
    if (j.contains("vehicles")) {
      for (const auto& v : j.at("vehicles")) {
        VehicleSpec s;
        read(v, "id", s.id);
        read(v, "airframe", s.airframe);
        read_vec3(v, "home", s.home);
        read_deg(v, "yaw_deg", s.yaw);
        w.vehicles.push_back(std::move(s));
      }
    }
    return w;
  } catch (const std::exception& e) {
    return Failure{std::string("world: ") + e.what()};
  }
}

Result<WorldSpec> load_world(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Failure{"cannot open world file '" + path + "'"};
  std::stringstream ss;
  ss << in.rdbuf();
  auto r = parse_world(ss.str());
  if (!r) return Failure{path + ": " + r.reason()};
  return r;
}

}  // namespace ama::sim
