#pragma once
// Helpers for tests and benchmarks: small specs written as transition lists, and patrol grids.

#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "ama/synthesis/game_spec.hpp"

namespace ama::synthesis::test {

struct T {
  int from;
  std::string label;
  int to;
};

/// Builds an Lts over spec.alphabet from transitions; `error` (if >= 0) is the ERROR state.
inline Lts make_lts(GameSpec& spec, int states, const std::vector<T>& transitions, int error = -1, int initial = 0) {
  LtsBuilder b(static_cast<std::size_t>(states));
  for (const auto& t : transitions)
    b.add_transition(static_cast<StateId>(t.from), spec.alphabet.intern(t.label), static_cast<StateId>(t.to));
  if (error >= 0) b.set_error_state(static_cast<StateId>(error));
  b.set_initial(static_cast<StateId>(initial));
  return std::move(b).build();
}

inline void set_controllable(GameSpec& spec, const std::vector<std::string>& labels) {
  for (const auto& l : labels) {
    const auto id = spec.alphabet.intern(l);
    if (spec.controllable.size() <= id) spec.controllable.resize(id + 1, false);
    spec.controllable[id] = true;
  }
}

inline std::vector<LabelId> ids(GameSpec& spec, const std::vector<std::string>& labels) {
  std::vector<LabelId> out;
  for (const auto& l : labels) out.push_back(spec.alphabet.intern(l));
  return out;
}

/// Adds fluent <{on}, {off}> and returns its index.
inline std::uint32_t add_fluent(GameSpec& spec, const std::string& name, const std::vector<std::string>& on,
                                const std::vector<std::string>& off, bool initially = false) {
  spec.fluents.push_back(logic::Fluent{name, ids(spec, on), ids(spec, off), initially});
  return static_cast<std::uint32_t>(spec.fluents.size() - 1);
}

/// Adds the fluent "just after `label`": <{label}, every other plant label>.
inline std::uint32_t add_action_fluent(GameSpec& spec, const std::string& label) {
  std::vector<LabelId> off;
  const auto on = spec.alphabet.intern(label);
  for (auto l : spec.plant.alphabet())
    if (l != on) off.push_back(l);
  spec.fluents.push_back(logic::Fluent{"F_" + label, {on}, off, false});
  return static_cast<std::uint32_t>(spec.fluents.size() - 1);
}

inline void add_guarantee(GameSpec& spec, const std::string& name, FluentFormula f) {
  spec.guarantees.push_back(NamedFormula{name, std::move(f)});
}
inline void add_assumption(GameSpec& spec, const std::string& name, FluentFormula f) {
  spec.assumptions.push_back(NamedFormula{name, std::move(f)});
}

/// A rectangular-ish grid of exactly `cells` cells (row-major, `width` columns, last row partial),
/// with short no-fly bars, start cell 0 and two patrol cells far apart.
struct GridLayout {
  int cells = 0;
  int width = 0;
  std::vector<char> no_fly;
  int patrol_a = 0;
  int patrol_b = 0;
  int base = 0;  ///< the obstacle's base

  explicit GridLayout(int n) : cells(n) {
    width = 1;
    while (width * width < n) ++width;
    no_fly.assign(static_cast<std::size_t>(n), 0);
    const int height = (n + width - 1) / width;
    for (int c = 0; c < n; ++c) {
      const int x = c % width, y = c / width;
      if (x % 5 == 2 && y % 5 >= 1 && y % 5 <= 3 && y < height - 1) no_fly[static_cast<std::size_t>(c)] = 1;
    }
    patrol_a = width - 1;                     // top right
    patrol_b = ((n - 1) / width) * width;     // bottom left
    base = (height / 2) * width + width / 2;  // the middle
    for (int c : {0, patrol_a, patrol_b, base}) no_fly[static_cast<std::size_t>(c)] = 0;
  }
  [[nodiscard]] std::vector<int> neighbours(int c) const {
    std::vector<int> out;
    const int x = c % width;
    if (c - width >= 0) out.push_back(c - width);
    if (x > 0) out.push_back(c - 1);
    if (x + 1 < width && c + 1 < cells) out.push_back(c + 1);
    if (c + width < cells) out.push_back(c + width);
    return out;
  }
  [[nodiscard]] int free_cells() const {
    int k = 0;
    for (char f : no_fly) k += f ? 0 : 1;
    return k;
  }
};

inline std::string cell_label(const char* base, int c) { return std::string(base) + "[" + std::to_string(c) + "]"; }

/// (a) Patrol: at[i] --go[j]--> flying[j] --arrived[j]--> at[j]; go[no-fly] is a safety violation;
/// liveness []<> arrived at each of the two patrol cells.
inline GameSpec patrol_grid(const GridLayout& grid) {
  GameSpec spec;
  spec.name = "Patrol";
  const int n = grid.cells;
  std::vector<LabelId> go(static_cast<std::size_t>(n)), arrived(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c) {
    go[static_cast<std::size_t>(c)] = spec.alphabet.intern(cell_label("go", c));
    arrived[static_cast<std::size_t>(c)] = spec.alphabet.intern(cell_label("arrived", c));
  }
  spec.controllable.assign(spec.alphabet.size(), false);
  for (auto l : go) spec.controllable[l] = true;
  LtsBuilder plant(static_cast<std::size_t>(2 * n));
  for (int c = 0; c < n; ++c) {
    for (int d : grid.neighbours(c))
      plant.add_transition(static_cast<StateId>(c), go[static_cast<std::size_t>(d)], static_cast<StateId>(n + d));
    plant.add_transition(static_cast<StateId>(n + c), arrived[static_cast<std::size_t>(c)], static_cast<StateId>(c));
  }
  spec.plant = std::move(plant).build();
  LtsBuilder monitor(2);
  for (int c = 0; c < n; ++c) {
    monitor.add_label(go[static_cast<std::size_t>(c)]);
    if (grid.no_fly[static_cast<std::size_t>(c)])
      monitor.add_transition(0, go[static_cast<std::size_t>(c)], 1);
    else
      monitor.add_transition(0, go[static_cast<std::size_t>(c)], 0);
  }
  monitor.set_error_state(1);
  spec.monitors.push_back(Monitor{"NoFly", Monitor::Kind::safety, std::move(monitor).build()});
  for (int k = 0; k < 2; ++k) {
    const int cell = k == 0 ? grid.patrol_a : grid.patrol_b;
    logic::Fluent f{cell_label("At", cell), {arrived[static_cast<std::size_t>(cell)]}, {}, false};
    for (auto l : go) f.terminating.push_back(l);
    spec.fluents.push_back(std::move(f));
    spec.guarantees.push_back(
        NamedFormula{k == 0 ? "PatrolA" : "PatrolB", FluentFormula::fluent(static_cast<std::uint32_t>(k))});
  }
  return spec;
}

/// (b) Patrol with a moving obstacle. Environment turn: the obstacle moves to a free 4-neighbour
/// or stays (obs[k]), never onto the drone. Controller turn: the drone moves (go[j]); moving onto
/// the obstacle is ERROR, onto a no-fly cell violates the NoFly property. Assumption: the obstacle
/// is at its base infinitely often. Guarantees: the drone is at each patrol cell infinitely often.
inline GameSpec obstacle_grid(const GridLayout& grid) {
  GameSpec spec;
  spec.name = "PatrolObstacle";
  const int n = grid.cells;
  std::vector<LabelId> go(static_cast<std::size_t>(n)), obs(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c) {
    go[static_cast<std::size_t>(c)] = spec.alphabet.intern(cell_label("go", c));
    obs[static_cast<std::size_t>(c)] = spec.alphabet.intern(cell_label("obs", c));
  }
  spec.controllable.assign(spec.alphabet.size(), false);
  for (auto l : go) spec.controllable[l] = true;
  const auto nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  auto env_state = [&](int d, int o) { return static_cast<StateId>(static_cast<std::size_t>(d) * n + o); };
  auto ctrl_state = [&](int d, int o) { return static_cast<StateId>(nn + static_cast<std::size_t>(d) * n + o); };
  const auto error = static_cast<StateId>(2 * nn);
  LtsBuilder plant(2 * nn + 1);
  for (int d = 0; d < n; ++d) {
    if (grid.no_fly[static_cast<std::size_t>(d)]) continue;
    for (int o = 0; o < n; ++o) {
      if (o == d || grid.no_fly[static_cast<std::size_t>(o)]) continue;
      plant.add_transition(env_state(d, o), obs[static_cast<std::size_t>(o)], ctrl_state(d, o));
      for (int k : grid.neighbours(o))
        if (k != d && !grid.no_fly[static_cast<std::size_t>(k)])
          plant.add_transition(env_state(d, o), obs[static_cast<std::size_t>(k)], ctrl_state(d, k));
      for (int j : grid.neighbours(d))
        plant.add_transition(ctrl_state(d, o), go[static_cast<std::size_t>(j)], j == o ? error : env_state(j, o));
    }
  }
  plant.set_error_state(error);
  plant.set_initial(env_state(0, grid.base));
  spec.plant = std::move(plant).build();
  LtsBuilder monitor(2);
  for (int c = 0; c < n; ++c) {
    monitor.add_label(go[static_cast<std::size_t>(c)]);
    monitor.add_transition(0, go[static_cast<std::size_t>(c)], grid.no_fly[static_cast<std::size_t>(c)] ? 1 : 0);
  }
  monitor.set_error_state(1);
  spec.monitors.push_back(Monitor{"NoFly", Monitor::Kind::safety, std::move(monitor).build()});
  logic::Fluent at_base{"ObstacleAtBase", {obs[static_cast<std::size_t>(grid.base)]}, {}, true};
  for (int c = 0; c < n; ++c)
    if (c != grid.base) at_base.terminating.push_back(obs[static_cast<std::size_t>(c)]);
  spec.fluents.push_back(std::move(at_base));
  spec.assumptions.push_back(NamedFormula{"ObstacleReturns", FluentFormula::fluent(0)});
  for (int k = 0; k < 2; ++k) {
    const int cell = k == 0 ? grid.patrol_a : grid.patrol_b;
    logic::Fluent f{cell_label("At", cell), {go[static_cast<std::size_t>(cell)]}, {}, false};
    for (int c = 0; c < n; ++c)
      if (c != cell) f.terminating.push_back(go[static_cast<std::size_t>(c)]);
    spec.fluents.push_back(std::move(f));
    spec.guarantees.push_back(
        NamedFormula{k == 0 ? "PatrolA" : "PatrolB", FluentFormula::fluent(static_cast<std::uint32_t>(k + 1))});
  }
  return spec;
}

/// (b) as a user writes it: the same game as obstacle_grid(grid), as an FSP model with indexed
/// local processes, `when` guards and `def`s (the no-fly cells by their rule, not listed), the
/// no-fly property as an `ltl_property`, and `controller ||Controller = Grid~{Goal}.`.
inline std::string obstacle_grid_fsp(const GridLayout& grid) {
  const int height = (grid.cells + grid.width - 1) / grid.width;
  std::string no_fly_go;
  for (int c = 0; c < grid.cells; ++c)
    if (grid.no_fly[static_cast<std::size_t>(c)])
      no_fly_go += (no_fly_go.empty() ? "go[" : ", go[") + std::to_string(c) + "]";
  std::string t;
  auto line = [&](const std::string& s) { t += s + "\n"; };
  line("// Patrol with a moving obstacle on a grid of " + std::to_string(grid.cells) + " cells (" +
       std::to_string(grid.width) + " columns).");
  line("const N = " + std::to_string(grid.cells));
  line("const W = " + std::to_string(grid.width));
  line("const H = " + std::to_string(height));
  line("const PatrolA = " + std::to_string(grid.patrol_a));
  line("const PatrolB = " + std::to_string(grid.patrol_b));
  line("const Base = " + std::to_string(grid.base));
  line("range Cell = 0..N-1");
  line("");
  line("def Special(c) = c == 0 || c == PatrolA || c == PatrolB || c == Base");
  line("def NoFly(c) = !Special(c) && (c % W) % 5 == 2 && (c / W) % 5 >= 1 && (c / W) % 5 <= 3 && c / W < H - 1");
  line("def Free(c) = c >= 0 && c < N && !NoFly(c)");
  line("def Up(c) = c >= W");
  line("def Left(c) = c % W > 0");
  line("def Right(c) = c % W + 1 < W && c + 1 < N");
  line("def Down(c) = c + W < N");
  line("");
  line("// The obstacle moves to a free neighbour or stays, never onto the drone; then the drone moves.");
  line("Grid = ObstacleTurn[0][Base],");
  line("ObstacleTurn[d:Cell][o:Cell] =");
  line("  ( obs[o] -> DroneTurn[d][o]");
  line("  | when (Up(o) && o - W != d && Free(o - W)) obs[o - W] -> DroneTurn[d][o - W]");
  line("  | when (Left(o) && o - 1 != d && Free(o - 1)) obs[o - 1] -> DroneTurn[d][o - 1]");
  line("  | when (Right(o) && o + 1 != d && Free(o + 1)) obs[o + 1] -> DroneTurn[d][o + 1]");
  line("  | when (Down(o) && o + W != d && Free(o + W)) obs[o + W] -> DroneTurn[d][o + W]),");
  line("DroneTurn[d:Cell][o:Cell] =");
  line("  ( when (Up(d)) go[d - W] -> Moved[d - W][o]");
  line("  | when (Left(d)) go[d - 1] -> Moved[d - 1][o]");
  line("  | when (Right(d)) go[d + 1] -> Moved[d + 1][o]");
  line("  | when (Down(d)) go[d + W] -> Moved[d + W][o]),");
  line("Moved[d:Cell][o:Cell] = if (d == o) then ERROR else ObstacleTurn[d][o].");
  line("");
  line("ltl_property NoFly = [](!{" + no_fly_go + "})");
  line("fluent ObstacleAtBase = <obs[Base], {obs[Cell]} \\ {obs[Base]}> initially 1");
  line("fluent AtA = <go[PatrolA], {go[Cell]} \\ {go[PatrolA]}>");
  line("fluent AtB = <go[PatrolB], {go[Cell]} \\ {go[PatrolB]}>");
  line("assert ObstacleReturns = ObstacleAtBase");
  line("assert PatrolA = AtA");
  line("assert PatrolB = AtB");
  line("controllerSpec Goal = {");
  line("  safety = {NoFly}");
  line("  assumption = {ObstacleReturns}");
  line("  liveness = {PatrolA, PatrolB}");
  line("  controllable = {go[Cell]}");
  line("}");
  line("controller ||Controller = Grid~{Goal}.");
  return t;
}

/// A monitor over labels 0 and 1 that lets them only alternate (0 first): the other order is its
/// ERROR (a safety property) or is removed (a constraint).
inline Monitor alternation_monitor(Monitor::Kind kind) {
  LtsBuilder m(3);
  m.add_transition(0, 0, 1);
  m.add_transition(1, 1, 0);
  m.add_transition(0, 1, 2);
  m.add_transition(1, 0, 2);
  m.set_error_state(2);
  return Monitor{"M", kind, std::move(m).build()};
}

/// A random formula over fluents 0..fluents-1 of nesting depth at most `depth`.
inline FluentFormula random_formula(std::mt19937& rng, std::uint32_t fluents, int depth) {
  std::uniform_int_distribution<int> pick(0, depth > 0 ? 5 : 1);
  const int k = pick(rng);
  auto leaf = [&] {
    if (fluents == 0) return FluentFormula::constant(rng() % 2 == 0);
    return FluentFormula::fluent(static_cast<std::uint32_t>(rng() % fluents));
  };
  switch (k) {
    case 0:
    case 1:
      return leaf();
    case 2:
      return FluentFormula::negation(random_formula(rng, fluents, depth - 1));
    case 3:
      return FluentFormula::conjunction(random_formula(rng, fluents, depth - 1),
                                        random_formula(rng, fluents, depth - 1));
    case 4:
      return FluentFormula::disjunction(random_formula(rng, fluents, depth - 1),
                                        random_formula(rng, fluents, depth - 1));
    default:
      return FluentFormula::implication(random_formula(rng, fluents, depth - 1),
                                        random_formula(rng, fluents, depth - 1));
  }
}

}  // namespace ama::synthesis::test
