#include "ama/synthesis/explain.hpp"

#include <algorithm>
#include <map>

#include "ama/synthesis/synthesise.hpp"

namespace ama::synthesis {

namespace {

/// Actions for people: a block of up to 8 actions repeated 3 times or more in a row becomes
/// "(block) x N"; past 60 items, the middle is left out with its count.
std::string join_actions(const std::vector<std::string>& v) {
  auto plain = [](auto first, auto last) {
    std::string out;
    for (auto it = first; it != last; ++it) out += (out.empty() ? "" : ", ") + *it;
    return out;
  };
  std::vector<std::string> items;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t best_len = 0, best_reps = 0;
    for (std::size_t len = 1; len <= 8 && i + 3 * len <= v.size(); ++len) {
      std::size_t reps = 1;
      while (i + (reps + 1) * len <= v.size() &&
             std::equal(v.begin() + static_cast<std::ptrdiff_t>(i), v.begin() + static_cast<std::ptrdiff_t>(i + len),
                        v.begin() + static_cast<std::ptrdiff_t>(i + reps * len)))
        ++reps;
      if (reps >= 3 && reps * len > best_reps * best_len) {
        best_len = len;
        best_reps = reps;
      }
    }
    if (best_len == 0) {
      items.push_back(v[i++]);
      continue;
    }
    const auto from = v.begin() + static_cast<std::ptrdiff_t>(i);
    items.push_back("(" + plain(from, from + static_cast<std::ptrdiff_t>(best_len)) + ") x " +
                    std::to_string(best_reps));
    i += best_len * best_reps;
  }
  constexpr std::size_t kShown = 60, kEnds = 20;
  if (items.size() > kShown) {
    const std::size_t left_out = items.size() - 2 * kEnds;
    items.erase(items.begin() + kEnds, items.end() - kEnds);
    items.insert(items.begin() + kEnds, "... (" + std::to_string(left_out) + " more) ...");
  }
  const std::string out = plain(items.begin(), items.end());
  return out.empty() ? std::string("(no action)") : out;
}

}  // namespace

std::string Unrealizability::summary() const {
  const auto join = join_actions;
  if (kind == LossKind::safety)
    return (culprits.empty() ? std::string() : culprits + "; ") + "safety: the environment can force " + ending +
           " from the initial state: " + join(trace) + " -> " + ending;
  if (kind == LossKind::liveness) {
    std::string play = trace.empty() ? "from the start, (" + join(cycle) + ") forever"
                                     : join(trace) + ", then (" + join(cycle) + ") forever";
    return (culprits.empty() ? std::string() : culprits + "; ") + "liveness: the environment can avoid guarantee " +
           failed_part + " forever while meeting the assumptions, e.g. " + play;
  }
  return "realizable";
}

namespace {

/// The monitor or plant that makes `label` from game state `from` reach ERROR; `monitor` is set to
/// the monitor's index.
std::string error_cause(const BuiltGame& built, const GameSpec* spec, StateId from, LabelId label,
                        std::optional<std::size_t>& monitor) {
  if (!spec || from == built.error_state) return "ERROR";
  const auto info = built.info(*spec, from);
  if (spec->plant_parts.empty()) {
    if (auto t = spec->plant.successor(info.plant, label); t && spec->plant.is_error(*t)) return "ERROR (plant)";
  } else {
    for (std::size_t i = 0; i < spec->plant_parts.size(); ++i) {
      const Lts& part = spec->plant_parts[i];
      if (auto t = part.successor(info.parts[i], label); t && part.is_error(*t)) return "ERROR (plant)";
    }
  }
  for (std::size_t k = 0; k < spec->monitors.size(); ++k) {
    const auto& m = spec->monitors[k];
    if (m.kind != Monitor::Kind::safety || !m.lts.has_label(label)) continue;
    if (auto t = m.lts.successor(info.monitors[k], label); t && m.lts.is_error(*t)) {
      monitor = k;
      return "ERROR (property " + m.name + " violated)";
    }
  }
  return "ERROR";
}

/// The attractor of `player` to the states `target` (never through states `excluded`): each state's
/// rank, the order it joined in (kInfinite outside). A state of `player` joins by one move into the
/// attractor, one of the other player by all of its moves.
template <class Target, class Excluded>
std::vector<std::uint32_t> attractor(const Game& g, Owner player, const Target& target, const Excluded& excluded) {
  const std::size_t n = g.num_states();
  std::vector<std::uint32_t> rank(n, Gr1Solution::kInfinite), remaining(n);
  std::vector<StateId> queue;
  for (StateId s = 0; s < n; ++s) {
    remaining[s] = static_cast<std::uint32_t>(g.out(s).size());
    if (!excluded(s) && target(s)) {
      rank[s] = static_cast<std::uint32_t>(queue.size());
      queue.push_back(s);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (StateId p : g.in(queue[q])) {
      if (rank[p] != Gr1Solution::kInfinite || excluded(p)) continue;
      if (g.owner(p) == player || --remaining[p] == 0) {
        rank[p] = static_cast<std::uint32_t>(queue.size());
        queue.push_back(p);
      }
    }
  return rank;
}

}  // namespace

Unrealizability explain_unrealizable(const BuiltGame& built, const Gr1Solution& solution, const GameSpec* spec) {
  const Game& g = built.game;
  Unrealizability u;
  const StateId s0 = g.initial();
  if (solution.winning.test(s0)) return u;
  const std::size_t n = g.num_states();
  const auto& names = g.alphabet();
  if (solution.loss[s0] == LossKind::safety) {
    u.kind = LossKind::safety;
    u.failed_part = "safety";
    // Attractor ranks of the environment to ERROR / dead ends.
    const auto rank = attractor(
        g, Owner::environment, [&](StateId s) { return g.is_error(s) || g.is_dead_end(s); },
        [](StateId) { return false; });
    StateId s = s0, prev = s0;
    LabelId last = 0;
    bool moved = false;
    while (!g.is_error(s) && !g.is_dead_end(s)) {
      const Edge* pick = nullptr;
      for (const auto& e : g.out(s))
        if (!pick || rank[e.target] < rank[pick->target]) pick = &e;
      if (!pick) break;
      u.trace.push_back(names.name(pick->label));
      prev = s;
      last = pick->label;
      moved = true;
      s = pick->target;
    }
    if (g.is_error(s))
      u.ending = moved ? error_cause(built, spec, prev, last, u.error_monitor) : "ERROR (initial state)";
    else
      u.ending = "a dead end (no action enabled)";
    return u;
  }
  // Liveness: keep the play outside Z, steering towards the assumptions in turn.
  u.kind = LossKind::liveness;
  const std::uint32_t j = solution.failed_guarantee[s0];
  u.failed_part = j < g.guarantee_names().size() ? g.guarantee_names()[j] : "guarantee";
  const auto& assumptions = g.assumptions();
  const std::size_t na = assumptions.size();
  std::vector<std::vector<std::uint32_t>> dist(na, std::vector<std::uint32_t>(n, Gr1Solution::kInfinite));
  for (std::size_t i = 0; i < na; ++i) {
    std::vector<StateId> queue;
    for (StateId s = 0; s < n; ++s)
      if (solution.loss[s] == LossKind::liveness && assumptions[i].test(s)) {
        dist[i][s] = 0;
        queue.push_back(s);
      }
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (StateId p : g.in(queue[q]))
        if (solution.loss[p] == LossKind::liveness && dist[i][p] == Gr1Solution::kInfinite) {
          dist[i][p] = dist[i][queue[q]] + 1;
          queue.push_back(p);
        }
  }
  // The states from which the controller can force the failed guarantee (its attractor): the
  // environment's moves keep out of them where they can, so the play avoids the guarantee.
  std::vector<std::uint32_t> forced(n, Gr1Solution::kInfinite);
  if (j < g.guarantees().size())
    forced = attractor(
        g, Owner::controller, [&](StateId v) { return g.guarantees()[j].test(v); },
        [&](StateId v) { return g.is_error(v); });
  std::map<std::pair<StateId, std::size_t>, std::size_t> seen;
  std::vector<std::string> steps;
  StateId s = s0;
  std::size_t next_assumption = 0;
  for (std::size_t step = 0; step < 100000; ++step) {
    if (na && assumptions[next_assumption].test(s)) next_assumption = (next_assumption + 1) % na;
    auto [it, fresh] = seen.try_emplace({s, next_assumption}, steps.size());
    if (!fresh) {
      u.trace.assign(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(it->second));
      u.cycle.assign(steps.begin() + static_cast<std::ptrdiff_t>(it->second), steps.end());
      return u;
    }
    const Edge* pick = nullptr;
    auto score = [&](const Edge& e) -> std::uint64_t {
      const auto t = e.target;
      if (solution.loss[t] == LossKind::none) return ~std::uint64_t{0};
      if (solution.loss[t] == LossKind::safety) return ~std::uint64_t{0} - 1;
      return (forced[t] != Gr1Solution::kInfinite ? std::uint64_t{1} << 32 : 0) + (na ? dist[next_assumption][t] : 0);
    };
    for (const auto& e : g.out(s)) {
      if (g.owner(s) == Owner::controller) {
        // Every controller move stays outside Z; take the first that keeps the play safe (one
        // does: the state is lost by liveness, not safety), so that the play shows the liveness.
        if (!pick || (solution.loss[pick->target] == LossKind::safety && solution.loss[e.target] != LossKind::safety))
          pick = &e;
        continue;
      }
      if (!pick || score(e) < score(*pick)) pick = &e;
    }
    if (!pick) break;
    steps.push_back(names.name(pick->label));
    s = pick->target;
    if (g.is_error(s) || g.is_dead_end(s)) break;
  }
  u.trace = steps;
  return u;
}

std::string diagnose_unrealizable(const GameSpec& spec, std::size_t max_games, std::size_t max_states) {
  return diagnose(spec, max_games, max_states).text;
}

Diagnosis diagnose(const GameSpec& spec, std::size_t max_games, std::size_t max_states) {
  Diagnosis out;
  std::size_t games = 0;
  bool gave_up = false;  // a game was not solved: "none of them" findings are not made
  auto realizable = [&](const GameSpec& s) -> std::optional<bool> {
    if (gave_up || games++ >= max_games) {
      gave_up = true;
      return std::nullopt;
    }
    if (!s.plant_parts.empty()) {
      SynthesisOptions o;
      o.verify = false;
      o.diagnose = false;
      o.max_states = max_states;
      auto r = synthesise_on_the_fly(s, o);
      if (!r) {
        gave_up = true;
        return std::nullopt;
      }
      return r.value().realizable;
    }
    auto built = build_game(s);
    if (!built) {
      gave_up = true;
      return std::nullopt;
    }
    return solve_gr1(built.value().game).realizable(built.value().game);
  };
  std::vector<std::string> fluent_names;
  for (const auto& f : spec.fluents) fluent_names.push_back(f.name);
  auto goal_text = [&](const NamedFormula& g) {
    const std::string f = g.formula.to_string(fluent_names);
    return f == g.name ? g.name : g.name + " (" + f + ")";
  };
  auto without_monitor = [&](const GameSpec& s, std::size_t k) {
    GameSpec t = s;
    t.monitors.erase(t.monitors.begin() + static_cast<std::ptrdiff_t>(k));
    return t;
  };
  // The safety properties whose removal alone makes `s` realizable.
  // (Every game tried keeps the monitors of `spec`, so an index of `s` is one of `spec`.)
  auto conflicting = [&](const GameSpec& s) {
    std::vector<std::string> names;
    std::vector<std::size_t> blamed;
    for (std::size_t k = 0; k < s.monitors.size(); ++k) {
      if (s.monitors[k].kind != Monitor::Kind::safety) continue;
      const auto r = realizable(without_monitor(s, k));
      if (r && *r) {  // a property split into conjuncts is named once
        if (std::find(names.begin(), names.end(), s.monitors[k].name) == names.end())
          names.push_back(s.monitors[k].name);
        blamed.push_back(k);
      }
    }
    if (!blamed.empty()) out.safety.push_back(std::move(blamed));
    return names;
  };
  auto join = [](const std::vector<std::string>& v, const char* last) {
    std::string text;
    for (std::size_t i = 0; i < v.size(); ++i) text += (i == 0 ? "" : i + 1 == v.size() ? last : ", ") + v[i];
    return text;
  };
  // Without safety properties and with one goal at most there is nothing to name beyond the
  // explanation's play (an ERROR of the plant, or that goal).
  const bool has_safety = std::any_of(spec.monitors.begin(), spec.monitors.end(),
                                      [](const Monitor& m) { return m.kind == Monitor::Kind::safety; });
  if (!has_safety && spec.guarantees.size() < 2) return {};
  if (const auto whole = realizable(spec); !whole || *whole) return {};
  GameSpec safety_only = spec;
  safety_only.guarantees.clear();
  safety_only.assumptions.clear();
  const auto safe = realizable(safety_only);
  if (!safe) return {};
  if (!*safe) {
    const auto names = conflicting(safety_only);
    if (names.empty() && (gave_up || !has_safety)) return {};
    if (names.empty()) {
      // No one property to blame: they conflict together, or the plant's ERROR cannot be avoided
      // even without them (the play says that).
      GameSpec plant_only = safety_only;
      std::erase_if(plant_only.monitors, [](const Monitor& m) { return m.kind == Monitor::Kind::safety; });
      const auto r = realizable(plant_only);
      if (!r || !*r) return {};
    }
    out.text = names.empty()
                   ? "the safety requirements cannot be kept together"
                   : "safety " + join(names, " or ") + " cannot be kept (without it a safe controller exists)";
    return out;
  }
  std::vector<std::string> failing;
  for (std::size_t j = 0; j < spec.guarantees.size(); ++j) {
    const auto& g = spec.guarantees[j];
    GameSpec one = spec;
    one.guarantees = {g};
    // With one goal, that game is the whole one, known to be lost.
    const auto r = spec.guarantees.size() == 1 ? std::optional<bool>(false) : realizable(one);
    if (!r) break;
    if (*r) continue;
    out.goals.push_back(j);
    const auto names = conflicting(one);
    std::string why = "the liveness goal " + goal_text(g) + " cannot be met";
    if (!names.empty()) why += " under safety " + join(names, " and ") + " (without it, it can)";
    failing.push_back(why);
  }
  // Each goal alone can be met: try each with the first one (in an update game, the update's own
  // completion, which brings the new mission's safety into force).
  for (std::size_t j = 1; failing.empty() && j < spec.guarantees.size(); ++j) {
    GameSpec two = spec;
    two.guarantees = {spec.guarantees[0], spec.guarantees[j]};
    const auto r = realizable(two);
    if (!r) break;
    if (*r) continue;
    out.goals.push_back(j);
    const auto names = conflicting(two);
    std::string why = "the liveness goal " + goal_text(spec.guarantees[j]) + " cannot be met together with " +
                      spec.guarantees[0].name;
    if (!names.empty()) why += " under safety " + join(names, " and ") + " (without it, it can)";
    failing.push_back(why);
  }
  if (failing.empty()) {
    if (spec.guarantees.size() < 2 || gave_up) return {};
    std::vector<std::string> goals;
    for (const auto& g : spec.guarantees) goals.push_back(goal_text(g));
    out.text = "each liveness goal can be met alone, but not all of " + join(goals, " and ") + " together";
    out.goals_together = true;
    return out;
  }
  out.text = join(failing, "; ");
  return out;
}

}  // namespace ama::synthesis
