#pragma once
// Strict reading of the simulator's JSON files (internal to ama_sim): every field through a
// json_input::JsonAt, so that unknown keys, wrong types and out-of-range values name their path.

#include <Eigen/Core>
#include <string>

#include "ama/common/json_input.hpp"

namespace ama::sim {
struct Airframe;
}

namespace ama::sim::detail {

using json_input::JsonAt;

/// Applies the fields of an airframe object (airframe file, plan's airframe_overrides) on `a`;
/// throws json_input::InputError naming the path of a bad field.
void apply_airframe(Airframe& a, const JsonAt& j);

/// Bounds of the files' quantities: positions within 1000 km of the origin, sizes up to 100 km.
inline constexpr double kMaxCoordinate = 1e6;  ///< [m]
inline constexpr double kMaxSize = 1e5;        ///< [m]
inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// `out = j.key` when present, within [lo, hi].
inline void read(const JsonAt& j, const char* key, double& out, double lo, double hi) {
  if (auto v = j.find(key)) out = v->number(lo, hi);
}
inline void read(const JsonAt& j, const char* key, int& out, int lo, int hi) {
  if (auto v = j.find(key)) out = static_cast<int>(v->integer(lo, hi));
}
inline void read(const JsonAt& j, const char* key, bool& out) {
  if (auto v = j.find(key)) out = v->boolean();
}
inline void read(const JsonAt& j, const char* key, std::string& out) {
  if (auto v = j.find(key)) out = v->string();
}

inline Eigen::Vector3d vec3(const JsonAt& a, double lo, double hi) {
  a.array_size(3);
  return {a[0].number(lo, hi), a[1].number(lo, hi), a[2].number(lo, hi)};
}
inline Eigen::Vector2d vec2(const JsonAt& a, double lo, double hi) {
  a.array_size(2);
  return {a[0].number(lo, hi), a[1].number(lo, hi)};
}
inline void read_vec3(const JsonAt& j, const char* key, Eigen::Vector3d& out, double lo, double hi) {
  if (auto v = j.find(key)) out = vec3(*v, lo, hi);
}
inline void read_vec2(const JsonAt& j, const char* key, Eigen::Vector2d& out, double lo, double hi) {
  if (auto v = j.find(key)) out = vec2(*v, lo, hi);
}

/// Angles are written in degrees in the files (`*_deg`); converts when present.
inline void read_deg(const JsonAt& j, const char* key, double& out_rad, double lo_deg, double hi_deg) {
  if (auto v = j.find(key)) out_rad = v->number(lo_deg, hi_deg) * kDeg;
}

/// A "position" / "home" [x, y, z] on or above the ground [m].
inline void read_position(const JsonAt& j, const char* key, Eigen::Vector3d& out) {
  if (auto v = j.find(key)) {
    v->array_size(3);
    out = {(*v)[0].number(-kMaxCoordinate, kMaxCoordinate), (*v)[1].number(-kMaxCoordinate, kMaxCoordinate),
           (*v)[2].number(0.0, kMaxSize)};
  }
}

/// The wind block of a world or a plan: `mean` [m/s] (each axis within 100 m/s), `gust_std` [0, 50] m/s,
/// `gust_time_constant` (0, 3600] s.
template <class Wind>
void read_wind(const JsonAt& wd, Wind& w) {
  wd.keys({"mean", "gust_std", "gust_time_constant"});
  read_vec3(wd, "mean", w.mean, -100.0, 100.0);
  read(wd, "gust_std", w.gust_std, 0.0, 50.0);
  read(wd, "gust_time_constant", w.gust_time_constant, 1e-3, 3600.0);
}

}  // namespace ama::sim::detail
