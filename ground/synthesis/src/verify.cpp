#include "ama/synthesis/verify.hpp"

namespace ama::synthesis {

verify::ClosedLoop closed_loop(const GameSpec& spec, const Controller& controller) {
  verify::ClosedLoop loop;
  loop.alphabet = spec.alphabet;
  loop.controllable = spec.controllable;
  loop.controllable.resize(spec.alphabet.size(), false);
  loop.environment = spec.plant;
  loop.environment_parts = spec.plant_parts;
  loop.environment_tau = spec.tau;
  loop.controller = controller;
  for (const auto& m : spec.monitors) loop.properties.push_back({m.name, m.kind == Monitor::Kind::constraint, m.lts});
  loop.fluents = spec.fluents;
  for (const auto& a : spec.assumptions) loop.assumptions.push_back({a.name, a.formula.to_formula()});
  for (const auto& g : spec.guarantees) loop.guarantees.push_back({g.name, g.formula.to_formula()});
  return loop;
}

VerifyReport verify(const GameSpec& spec, const Controller& controller) {
  return verify::verify(closed_loop(spec, controller));
}

bool verified(const std::optional<VerifyReport>& report) { return report.has_value() && report->ok(); }

std::string describe(const std::optional<VerifyReport>& report) {
  if (!report) return "not verified";
  if (report->ok()) return "all checks hold (" + std::to_string(report->product_states) + " states)";
  return std::string(to_string(report->failed)) + ": " + report->message;
}

}  // namespace ama::synthesis
