#include "ama/synthesis/verify.hpp"

namespace ama::synthesis {

verify::ClosedLoop closed_loop(const GameSpec& spec, const Controller& controller) {
  verify::ClosedLoop loop;
  loop.alphabet = spec.alphabet;
  loop.controllable = spec.controllable;
  loop.controllable.resize(spec.alphabet.size(), false);
  loop.environment = spec.plant;
  loop.controller = controller;
  for (const auto& m : spec.monitors) loop.properties.push_back({m.name, m.kind == Monitor::Kind::kConstraint, m.lts});
  loop.fluents = spec.fluents;
  for (const auto& a : spec.assumptions) loop.assumptions.push_back({a.name, a.formula.to_formula()});
  for (const auto& g : spec.guarantees) loop.guarantees.push_back({g.name, g.formula.to_formula()});
  return loop;
}

VerifyReport verify(const GameSpec& spec, const Controller& controller) {
  return verify::verify(closed_loop(spec, controller));
}

}  // namespace ama::synthesis
