#pragma once
// Shared set-up for runtime flights: the patrol's modules and log queries.

#include <algorithm>
#include <string>
#include <vector>

#include "ama/onboard/builtin_modules.hpp"
#include "ama/onboard/onboard_runtime.hpp"

namespace ama::onboard::test {

/// A 3 x 2 grid of 10 m cells from the origin at 6 m.
inline nlohmann::json grid_params(double altitude = 6.0) {
  return nlohmann::json{
      {"origin", {0.0, 0.0}}, {"cell_size", 10.0}, {"columns", 3}, {"rows", 2}, {"altitude", altitude}};
}

inline void store_patrol_modules(OnboardRuntime& rt, double altitude = 6.0) {
  auto ok = rt.store_module(ModulePackage{"motion", "grid_motion", grid_params(altitude), {}});
  if (!ok) throw std::runtime_error(ok.reason());
  ok = rt.store_module(ModulePackage{"flight", "flight", nlohmann::json{{"takeoff_altitude", altitude}}, {}});
  if (!ok) throw std::runtime_error(ok.reason());
  ok = rt.store_module(ModulePackage{"spin", "spin", nlohmann::json{{"rate_deg_s", 120.0}}, {}});
  if (!ok) throw std::runtime_error(ok.reason());
}

inline std::vector<const LogEntry*> entries(const OnboardRuntime& rt, LogKind kind) {
  std::vector<const LogEntry*> v;
  for (const auto& e : rt.log())
    if (e.kind == kind) v.push_back(&e);
  return v;
}

inline std::vector<std::string> labels(const OnboardRuntime& rt, LogKind kind) {
  std::vector<std::string> v;
  for (const auto* e : entries(rt, kind)) v.push_back(e->label);
  return v;
}

inline std::size_t index_of(const OnboardRuntime& rt, LogKind kind, const std::string& label) {
  for (std::size_t i = 0; i < rt.log().size(); ++i)
    if (rt.log()[i].kind == kind && rt.log()[i].label == label) return i;
  return rt.log().size();
}

/// Cells of go[] actions after log index `from`, in order.
inline std::vector<int> go_targets(const OnboardRuntime& rt, std::size_t from = 0) {
  std::vector<int> v;
  for (std::size_t i = from; i < rt.log().size(); ++i) {
    const auto& e = rt.log()[i];
    if (e.kind == LogKind::action && e.label.rfind("go[", 0) == 0) v.push_back(std::stoi(e.label.substr(3)));
  }
  return v;
}

}  // namespace ama::onboard::test
