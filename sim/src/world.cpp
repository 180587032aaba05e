#include "ama/sim/world.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "ama/common/controller_file.hpp"
#include "ama/common/json_input.hpp"
#include "ama/vehicle/vehicle_link.hpp"
#include "json_fields.hpp"

namespace ama::sim {

namespace {

using detail::JsonAt;
using detail::kMaxCoordinate;
using detail::kMaxSize;
using detail::read;
using detail::read_position;
using detail::read_vec3;

/// The fields each object kind has; any other known field is an error on that kind.
const std::vector<std::string>& fields_of(ObjectKind k) {
  static const std::vector<std::string> red{"kind", "id", "position", "radius"};
  static const std::vector<std::string> obstacle{"kind", "id", "position", "size"};
  static const std::vector<std::string> no_fly{"kind", "id", "polygon"};
  static const std::vector<std::string> payload{"kind", "id", "position", "size", "mass", "type", "count"};
  switch (k) {
    case ObjectKind::red_object:
      return red;
    case ObjectKind::obstacle:
      return obstacle;
    case ObjectKind::no_fly:
      return no_fly;
    case ObjectKind::payload:
      return payload;
  }
  return red;
}

void read_object(const JsonAt& o, std::vector<WorldObject>& out) {
  o.keys({"kind", "id", "position", "radius", "size", "mass", "type", "polygon", "count"});
  WorldObject obj;
  const auto kind_at = o.at("kind");
  const std::string kind = kind_at.string();
  static const std::vector<std::string> kinds{"red_object", "obstacle", "no_fly", "payload"};
  if (kind == "red_object")
    obj.kind = ObjectKind::red_object;
  else if (kind == "obstacle")
    obj.kind = ObjectKind::obstacle;
  else if (kind == "no_fly")
    obj.kind = ObjectKind::no_fly;
  else if (kind == "payload")
    obj.kind = ObjectKind::payload;
  else {
    const auto c = json_input::closest_key(kind, kinds);
    kind_at.fail("unknown object kind '" + kind + "'" + (c ? "; did you mean '" + *c + "'?" : "") +
                 " (red_object, obstacle, no_fly, payload)");
  }
  read(o, "id", obj.id);
  const auto& fields = fields_of(obj.kind);
  for (const auto& [key, value] : o.members())
    if (std::find(fields.begin(), fields.end(), key) == fields.end()) {
      if (key == "count") value.fail("only payloads have a count (a depot)");
      value.fail("objects of kind " + kind + " have no '" + key + "'");
    }
  read_position(o, "position", obj.position);
  read(o, "radius", obj.radius, 1e-3, kMaxSize);
  read_vec3(o, "size", obj.size, 1e-3, kMaxSize);
  read(o, "mass", obj.mass, 1e-6, 1e4);
  read(o, "type", obj.type);
  if (obj.type.size() > vehicle::kMaxPayloadTypeLength)
    o.at("type").fail("a payload type has at most " + std::to_string(vehicle::kMaxPayloadTypeLength) + " characters");
  if (auto p = o.find("polygon"))
    for (const auto& corner : p->elements())
      obj.polygon.push_back(detail::vec2(corner, -kMaxCoordinate, kMaxCoordinate));
  if (obj.kind == ObjectKind::no_fly && obj.polygon.size() < 3)
    o.fail("no_fly '" + obj.id + "' needs a polygon of at least 3 corners");
  if (obj.kind == ObjectKind::payload && !o.has("size")) obj.size = Eigen::Vector3d(0.3, 0.3, 0.2);
  const int count = static_cast<int>(o.integer_or("count", 1, 1, 10000));
  if (count == 1) {
    out.push_back(std::move(obj));
    return;
  }
  for (int k = 0; k < count; ++k) {  // a depot: `count` payloads at one place, ids <id>_<k>
    WorldObject one = obj;
    one.id = obj.id + "_" + std::to_string(k);
    out.push_back(std::move(one));
  }
}

}  // namespace

Result<WorldSpec> parse_world(const std::string& json_text) {
  try {
    const auto parsed = json_input::parse(json_text);
    const JsonAt j(parsed);
    j.keys({"ground", "wind", "objects", "vehicles"});
    WorldSpec w;
    if (auto g = j.find("ground")) {
      g->keys({"size", "centre", "min", "max", "texture_seed", "texture_resolution"});
      if (g->has("size") && (g->has("min") || g->has("max")))
        g->fail("the ground is given either by size (and centre) or by min and max, not both");
      if (g->has("centre") && !g->has("size")) g->at("centre").fail("a centre goes with a size");
      if (g->has("size")) {
        const Eigen::Vector2d size = detail::vec2(g->at("size"), 1.0, kMaxSize);
        Eigen::Vector2d centre(0.0, 0.0);
        detail::read_vec2(*g, "centre", centre, -kMaxCoordinate, kMaxCoordinate);
        w.ground_min = centre - 0.5 * size;
        w.ground_max = centre + 0.5 * size;
      }
      detail::read_vec2(*g, "min", w.ground_min, -kMaxCoordinate, kMaxCoordinate);
      detail::read_vec2(*g, "max", w.ground_max, -kMaxCoordinate, kMaxCoordinate);
      if ((w.ground_max - w.ground_min).minCoeff() <= 0.0) g->fail("the ground must have a positive size (max > min)");
      if ((w.ground_max - w.ground_min).maxCoeff() > kMaxSize)
        g->fail("the ground is at most " + std::to_string(static_cast<int>(kMaxSize / 1000)) + " km a side");
      if (auto s = g->find("texture_seed")) w.texture_seed = static_cast<std::uint64_t>(s->integer(0));
      read(*g, "texture_resolution", w.texture_resolution, 1e-3, 1e3);
    }
    if (auto wd = j.find("wind")) detail::read_wind(*wd, w.wind);
    if (auto objects = j.find("objects"))
      for (const auto& o : objects->elements()) read_object(o, w.objects);
    std::set<std::string> ids;
    if (auto vehicles = j.find("vehicles"))
      for (const auto& v : vehicles->elements()) {
        v.keys({"id", "airframe", "home", "yaw_deg"});
        VehicleSpec s;
        read(v, "id", s.id);
        if (s.id.empty()) v.at("id").fail("a vehicle id is not empty");
        if (!ids.insert(s.id).second) v.fail("vehicle '" + s.id + "' listed twice");
        read(v, "airframe", s.airframe);
        read_position(v, "home", s.home);
        detail::read_deg(v, "yaw_deg", s.yaw, -360.0, 360.0);
        w.vehicles.push_back(std::move(s));
      }
    return w;
  } catch (const std::exception& e) {
    return Failure{std::string("world: ") + e.what()};
  }
}

Result<WorldSpec> load_world(const std::string& path) {
  auto text = read_file(path);
  if (!text) return Failure{"world file: " + text.reason()};
  auto r = parse_world(text.value());
  if (!r) return Failure{path + ": " + r.reason()};
  return r;
}

}  // namespace ama::sim
