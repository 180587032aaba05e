#include "ama/dcu/update.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <set>
#include <span>

#include "ama/common/progress.hpp"
#include "ama/common/sha256.hpp"
#include "ama/logic/automata.hpp"
#include "ama/lts/operators.hpp"
#include "ama/synthesis/determinise.hpp"
#include "ama/verify/update_loop.hpp"

namespace ama::dcu {
namespace {

using logic::Formula;
using logic::FormulaPtr;
using logic::Op;

constexpr const char* kOldPrefix = "old:";

/// The action a copy `old:<a>` of the old run stands for, or nothing for any other name.
std::optional<std::string> original_of_copy(const std::string& name) {
  if (name.rfind(kOldPrefix, 0) != 0) return std::nullopt;
  return name.substr(std::char_traits<char>::length(kOldPrefix));
}

FormulaPtr node(Op op, FormulaPtr a = nullptr, FormulaPtr b = nullptr) {
  auto f = std::make_shared<Formula>();
  f->op = op;
  f->lhs = std::move(a);
  f->rhs = std::move(b);
  return f;
}
FormulaPtr fluent_atom(std::uint32_t i) {
  auto f = std::make_shared<Formula>();
  f->op = Op::fluent;
  f->fluent_index = i;
  return f;
}
/// [](guard -> body), where body is phi without its leading [] (MTSA's reading of the safety goals of an
/// update game: a formula that is not [] is read as [] of it, `[]A && []B` as `[](A && B)`).
FormulaPtr guarded_invariant(const FormulaPtr& guard, const FormulaPtr& phi) {
  const FormulaPtr body = logic::invariant_body(phi);
  return node(Op::always, guard ? node(Op::implies, guard, body) : body);
}

bool sorted_contains(const std::vector<LabelId>& v, LabelId l) { return std::binary_search(v.begin(), v.end(), l); }

struct PlantBuilder {
  // Phase 1: (old system state, m); phase 2: (m, stop_old done, start_new done).
  struct Key {
    std::uint8_t phase;
    StateId a, b, c;
    auto operator<=>(const Key&) const = default;
  };
  std::map<Key, StateId> index;
  std::vector<Key> keys;
  std::deque<StateId> queue;
  LtsBuilder lts;
  std::optional<StateId> error;

  StateId get(const Key& k) {
    auto [it, fresh] = index.emplace(k, static_cast<StateId>(keys.size()));
    if (fresh) {
      keys.push_back(k);
      lts.add_state();
      queue.push_back(it->second);
    }
    return it->second;
  }
  StateId error_state() {
    if (!error) {
      error = static_cast<StateId>(keys.size());
      keys.push_back({3, 0, 0, 0});
      lts.add_state();
    }
    return *error;
  }
};

constexpr StateId kNoSwap = 0xFFFFFFFFU;

/// The old run the update game follows before the hot swap (H): C || E for an update of the first
/// controller; for an update of a running update, the whole chain: the first controller with E,
/// then each earlier update hot-swapped at any state (the second and later ones once the update
/// before completed), its C' from f's state in its mapping environment, which has followed the run
/// from the start (but not an earlier update's own actions). Labels are model labels.
struct OldSystem {
  Lts lts;
  std::vector<StateId>
      swap_from;  ///< per state: the running controller's state when this update may be hot-swapped there, or kNoSwap
};

Result<OldSystem> build_old_system(const UpdateProblem& p, Alphabet& alpha, const std::vector<LabelId>& dcu,
                                   std::vector<std::string>& warnings) {
  const auto stages = p.earlier.size() + 1;
  auto controller = [&](std::size_t s) -> const Controller& {
    return s < p.earlier.size() ? p.earlier[s].controller : p.old_controller;
  };
  auto environment = [&](std::size_t s) -> const Lts& {
    return s < p.earlier.size() ? p.earlier[s].environment : p.old_environment;
  };
  const LabelId begin = dcu[0];
  std::vector<std::vector<LabelId>> c_label(stages);
  std::vector<std::map<LabelId, LabelId>> c_local(stages);
  for (std::size_t s = 0; s < stages; ++s) {
    const auto& a = controller(s).alphabet();
    for (LabelId l = 0; l < a.size(); ++l) {
      c_label[s].push_back(alpha.intern(a.name(l)));
      c_local[s].emplace(c_label[s].back(), l);
    }
  }
  auto is_dcu = [&](LabelId l) { return std::find(dcu.begin(), dcu.end(), l) != dcu.end(); };
  // Key: stage, controller state, completion flags of the stage's update (stop, reconfigure, start),
  // then the states of the environments of this stage and the later ones.
  using Key = std::vector<StateId>;
  std::map<Key, StateId> index;
  std::vector<Key> keys;
  std::deque<StateId> queue;
  LtsBuilder b;
  std::optional<StateId> error;
  OldSystem out;
  auto get = [&](Key k) {
    auto [it, fresh] = index.emplace(std::move(k), static_cast<StateId>(keys.size()));
    if (fresh) {
      keys.push_back(it->first);
      b.add_state();
      queue.push_back(it->second);
    }
    return it->second;
  };
  auto error_state = [&]() {
    if (!error) {
      error = static_cast<StateId>(keys.size());
      keys.push_back({});
      b.add_state();
    }
    return *error;
  };
  {
    Key k0{0, controller(0).lts().initial(), 0};
    for (std::size_t s = 0; s < stages; ++s) k0.push_back(environment(s).initial());
    b.set_initial(get(std::move(k0)));
  }
  std::vector<LabelId> labels;
  std::vector<std::vector<StateId>> options;
  while (!queue.empty()) {
    const StateId h = queue.front();
    queue.pop_front();
    const Key key = keys[h];
    const std::size_t stage = key[0];
    const StateId c = key[1], flags = key[2];
    const Lts& c_lts = controller(stage).lts();
    const Lts& e_lts = environment(stage);
    // envs: key[3 + j - stage] is the state of environment(j), j >= stage.
    labels.clear();
    for (const auto& edge : c_lts.out(c)) labels.push_back(c_label[stage][edge.label]);
    for (const auto& edge : e_lts.out(key[3])) labels.push_back(edge.label);
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
    for (const LabelId l : labels) {
      std::vector<StateId> cs;
      if (auto it = c_local[stage].find(l); it != c_local[stage].end()) {
        for (const auto& edge : c_lts.out(c))
          if (edge.label == it->second) cs.push_back(edge.target);
      } else if (!sorted_contains(p.controllable, l) && !is_dcu(l)) {
        cs.push_back(c);  // an action the controller does not name happens freely, unless only controllers issue it
      }
      options.assign(stages - stage, {});
      bool enabled = !cs.empty();
      for (std::size_t j = stage; j < stages && enabled; ++j) {
        const Lts& ej = environment(j);
        auto& o = options[j - stage];
        const StateId e = key[3 + j - stage];
        const bool follows = sorted_contains(ej.alphabet(), l) && (j == stage || !is_dcu(l));
        if (!follows) {
          o.push_back(e);
          continue;
        }
        for (const auto& edge : ej.out(e))
          if (edge.label == l) o.push_back(edge.target);
        if (o.empty()) {
          if (j == stage) {
            enabled = false;  // not enabled in the running controller || its environment
          } else {
            return Failure{"the mapping environment of the update that follows controller " +
                           controller(j - 1).id().value + " cannot follow the old run: '" + alpha.name(l) +
                           "' is possible there but not in it (state " + std::to_string(e) + ")"};
          }
        }
      }
      if (!enabled) continue;
      if (cs.size() > 1 || options[0].size() > 1)
        warnings.push_back("nondeterministic move '" + alpha.name(l) +
                           "' in the old system: the state map takes the first");
      StateId f2 = flags;
      if (stage > 0) {
        if (l == dcu[1]) f2 |= 1U;
        if (l == dcu[3]) f2 |= 2U;
        if (l == dcu[2]) f2 |= 4U;
      }
      // Every combination of the environments' targets.
      std::vector<std::size_t> pick(options.size(), 0);
      for (StateId c2 : cs)
        while (true) {
          Key next{static_cast<StateId>(stage), c2, f2};
          bool err = false;
          for (std::size_t j = 0; j < options.size(); ++j) {
            const StateId e2 = options[j][pick[j]];
            err = err || environment(stage + j).is_error(e2);
            next.push_back(e2);
          }
          b.add_transition(h, l, err ? error_state() : get(std::move(next)));
          std::size_t j = 0;
          for (; j < pick.size(); ++j) {
            if (++pick[j] < options[j].size()) break;
            pick[j] = 0;
          }
          if (j == pick.size()) break;
        }
    }
    const bool complete = stage == 0 || flags == 7U;
    // An earlier update, hot-swapped here: its C' continues from f's state in its mapping environment.
    if (stage + 1 < stages && complete) {
      const auto& f = p.earlier[stage].to_next;
      if (c >= f.size())
        return Failure{"the state map of the update after " + controller(stage).id().value +
                       " has no entry for state " + std::to_string(c)};
      Key next{static_cast<StateId>(stage + 1), f.at(c), 0};
      next.insert(next.end(), key.begin() + 4, key.end());
      b.add_transition(h, begin, get(std::move(next)));
    }
  }
  if (error) b.set_error_state(*error);
  out.lts = std::move(b).build();
  out.swap_from.assign(keys.size(), kNoSwap);
  for (StateId h = 0; h < keys.size(); ++h)
    if (!keys[h].empty() && keys[h][0] == stages - 1 && (stages == 1 || keys[h][2] == 7U))
      out.swap_from[h] = keys[h][1];
  return out;
}

struct UpdateGame {
  using Warnings = std::vector<std::string>;
  synthesis::GameSpec spec;
  PlantBuilder pb;                            // plant states' keys (phase, components)
  std::vector<std::vector<StateId>> members;  // game plant state -> plant states
  std::map<LabelId, LabelId> twin;            // model label -> its copy for the old controller's moves
  OldSystem old;                              // the old run (H): phase 1 follows it
  LabelId begin = 0;
  std::size_t old_system_states = 0;
  bool theta_given = false;
  Warnings warnings;
};

Result<UpdateGame> build_update_game(const UpdateProblem& p);

/// The update game played on what the vehicle knows at the hot swap. The vehicle maps only its old
/// controller's state c with f, so after beginUpdate the update controller must win from every state
/// of the full game that follows beginUpdate from a reachable state with old controller state c (the
/// fluent values and monitor states the old controller does not track may differ between them).
/// Phase-1 states are kept as they are (the update controller commands nothing there); beginUpdate
/// leads to the set B_c; from a set, the moves follow the subset construction: an uncontrollable label
/// is possible when one member offers it, a controllable one only when every member offers it; a set
/// whose members disagree on who moves loses (the controller cannot tell whether it must act). An
/// assumption holds in a set when it holds in some member, a guarantee when it holds in every member.
struct KnowledgeGame {
  synthesis::BuiltGame built;
  std::vector<std::uint32_t> phase1_of;  ///< knowledge state -> full game state (phase 1), or kNoState
  std::size_t sets = 0;                  ///< knowledge states of phase 2 with more than one member
  std::size_t undecided_sets = 0;        ///< sets lost because their members disagree on the owner
  std::size_t largest_set = 0;
  std::vector<std::vector<StateId>> swap_sets;  ///< the sets B_c the hot swap enters (full game states)
};
constexpr std::uint32_t kNoState = 0xFFFFFFFFU;

Result<KnowledgeGame> knowledge_game(const synthesis::BuiltGame& full, const std::vector<char>& phase1,
                                     const std::vector<std::vector<StateId>>& old_states, LabelId begin,
                                     std::size_t max_states = 20'000'000) {
  using synthesis::Owner;
  const synthesis::Game& g = full.game;
  const std::size_t n = g.num_states();
  // B_c for every old controller state c, from every reachable phase-1 state.
  std::map<StateId, std::vector<StateId>> b_of;
  for (StateId s = 0; s < n; ++s) {
    if (!phase1[s]) continue;
    for (const auto& e : g.out(s))
      if (e.label == begin)
        for (StateId c : old_states[s]) b_of[c].push_back(e.target);
  }
  KnowledgeGame kg;
  for (auto& [c, v] : b_of) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    if (v.size() > 1) kg.swap_sets.push_back(v);
  }
  std::vector<bool> flags(g.alphabet().size());
  for (LabelId l = 0; l < flags.size(); ++l) flags[l] = g.controllable(l);
  synthesis::GameBuilder b(g.alphabet(), std::move(flags), g.assumption_names(), g.guarantee_names());
  // Knowledge states: kind 0 = a phase-1 state of the full game, 1 = a set of phase-2 states, 2 = ERROR.
  std::vector<std::uint8_t> kind;
  std::vector<std::uint32_t> first, count;  // members in `arena`
  std::vector<StateId> arena;
  std::vector<StateId> as_phase1(n, kNoState), as_single(n, kNoState);
  std::map<std::vector<StateId>, StateId> as_set;
  std::optional<StateId> error;
  auto add = [&](std::uint8_t k, std::span<const StateId> members, Owner owner, bool lost) -> Result<StateId> {
    if (kind.size() >= max_states)
      return Failure{"the update game on the controller's knowledge exceeds " + std::to_string(max_states) + " states"};
    const StateId id = b.add_state(owner, lost);
    kind.push_back(k);
    first.push_back(static_cast<std::uint32_t>(arena.size()));
    count.push_back(static_cast<std::uint32_t>(members.size()));
    arena.insert(arena.end(), members.begin(), members.end());
    kg.phase1_of.push_back(k == 0 ? members[0] : kNoState);
    return id;
  };
  auto error_state = [&]() -> Result<StateId> {
    if (!error) {
      auto e = add(2, {}, Owner::environment, true);
      if (!e) return e;
      error = e.value();
    }
    return *error;
  };
  auto phase1_state = [&](StateId s) -> Result<StateId> {
    if (g.is_error(s)) return error_state();
    if (as_phase1[s] != kNoState) return as_phase1[s];
    const StateId m[1] = {s};
    auto r = add(0, m, g.owner(s), false);
    if (r) as_phase1[s] = r.value();
    return r;
  };
  auto set_state = [&](std::vector<StateId> members) -> Result<StateId> {
    std::sort(members.begin(), members.end());
    members.erase(std::unique(members.begin(), members.end()), members.end());
    for (StateId m : members)
      if (g.is_error(m)) return error_state();
    if (members.size() == 1) {
      if (as_single[members[0]] != kNoState) return as_single[members[0]];
      auto r = add(1, members, g.owner(members[0]), false);
      if (r) as_single[members[0]] = r.value();
      return r;
    }
    if (auto it = as_set.find(members); it != as_set.end()) return it->second;
    bool lost = false;
    for (StateId m : members) lost = lost || g.owner(m) != g.owner(members[0]);
    auto r = add(1, members, g.owner(members[0]), lost);
    if (!r) return r;
    ++kg.sets;
    if (lost) ++kg.undecided_sets;
    kg.largest_set = std::max(kg.largest_set, members.size());
    as_set.emplace(std::move(members), r.value());
    return r;
  };
  {
    auto s0 = phase1_state(g.initial());
    if (!s0) return Failure{s0.reason()};
    b.set_initial(s0.value());
  }
  std::vector<StateId> members;
  std::map<LabelId, std::vector<StateId>> by_label;
  std::map<LabelId, std::size_t> offered_by;
  progress::Activity activity("building the update game on the controller's knowledge", "knowledge states");
  for (StateId k = 0; k < kind.size(); ++k) {
    activity.update(kind.size());
    if (kind[k] == 2) continue;
    members.assign(arena.begin() + first[k], arena.begin() + first[k] + count[k]);
    if (kind[k] == 0) {
      const StateId s = members[0];
      for (const auto& e : g.out(s)) {
        Result<StateId> t = Failure{""};
        if (e.label == begin) {
          std::vector<StateId> bc;
          for (StateId c : old_states[s]) bc.insert(bc.end(), b_of.at(c).begin(), b_of.at(c).end());
          t = set_state(std::move(bc));
        } else {
          t = phase1_state(e.target);
        }
        if (!t) return Failure{t.reason()};
        b.add_move(k, e.label, t.value());
      }
    } else if (members.size() == 1) {
      for (const auto& e : g.out(members[0])) {
        auto t = set_state({e.target});
        if (!t) return Failure{t.reason()};
        b.add_move(k, e.label, t.value());
      }
    } else if (!std::any_of(members.begin(), members.end(),
                            [&](StateId m) { return g.owner(m) != g.owner(members[0]); })) {
      const bool environment = g.owner(members[0]) == Owner::environment;
      by_label.clear();
      offered_by.clear();
      for (StateId m : members)
        for (const auto& e : g.out(m)) {  // one move per label (the full game is deterministic)
          by_label[e.label].push_back(e.target);
          ++offered_by[e.label];
        }
      for (auto& [label, targets] : by_label) {
        if (!environment && offered_by[label] != members.size()) continue;
        auto t = set_state(std::move(targets));
        if (!t) return Failure{t.reason()};
        b.add_move(k, label, t.value());
      }
    }
    for (std::size_t i = 0; i < g.assumptions().size(); ++i)
      if (std::any_of(members.begin(), members.end(), [&](StateId m) { return g.assumptions()[i].test(m); }))
        b.mark_assumption(i, k);
    for (std::size_t j = 0; j < g.guarantees().size(); ++j)
      if (std::all_of(members.begin(), members.end(), [&](StateId m) { return g.guarantees()[j].test(m); }))
        b.mark_guarantee(j, k);
  }
  // Tuples of a representative member, for explanations in model vocabulary.
  const std::size_t w = full.tuple_width;
  kg.built.tuple_width = w;
  kg.built.tuples.assign(kind.size() * w, 0U);
  for (StateId k = 0; k < kind.size() && w; ++k)
    if (kind[k] != 2 && arena[first[k]] != full.error_state)
      std::copy_n(full.tuples.data() + static_cast<std::size_t>(arena[first[k]]) * w, w,
                  kg.built.tuples.data() + std::size_t{k} * w);
  kg.built.error_state = error ? *error : static_cast<StateId>(kind.size());
  kg.built.game = std::move(b).build();
  return kg;
}

/// The controllable flags of `out.full_alphabet`, as the update game has them.
void set_full_controllable(const Alphabet& alpha, const synthesis::GameSpec& spec, UpdateOutcome& out) {
  out.full_controllable.assign(out.full_alphabet.size(), false);
  for (LabelId l = 0; l < out.full_alphabet.size(); ++l) {
    const auto ml = alpha.find(out.full_alphabet.name(l));
    out.full_controllable[l] = ml && spec.is_controllable(*ml);
  }
}

/// The whole update controller C_u (old part, beginUpdate, new part) with the old moves under their
/// own names: what MTSA's `||U = UpdCont.` denotes.
void whole_update_controller(const Controller& k, const Alphabet& alpha, const synthesis::GameSpec& spec,
                             UpdateOutcome& out) {
  const Lts& k_lts = k.lts();
  std::vector<LabelId> to_full(k.alphabet().size());
  for (LabelId l = 0; l < k.alphabet().size(); ++l) {
    const std::string& n = k.alphabet().name(l);
    to_full[l] = out.full_alphabet.intern(original_of_copy(n).value_or(n));
  }
  set_full_controllable(alpha, spec, out);
  LtsBuilder fb(k_lts.num_states());
  fb.set_initial(k_lts.initial());
  for (StateId s = 0; s < k_lts.num_states(); ++s)
    for (const auto& edge : k_lts.out(s)) fb.add_transition(s, to_full[edge.label], edge.target);
  out.full_controller = std::move(fb).build();
}

/// The update controller as the vehicle runs it: the old controller C (its moves under their own
/// names), beginUpdate from each of its states c to f(c), then C'. What `||U = UpdCont.` denotes for
/// a realizable update, so that asserts check the deployed object.
void deployed_update_controller(const Controller& old_c, const ControllerUpdate& u, LabelId begin,
                                const Alphabet& alpha, const synthesis::GameSpec& spec, UpdateOutcome& out) {
  out.full_alphabet = Alphabet{};
  std::vector<LabelId> from_old(old_c.alphabet().size()), from_new(u.update_controller.alphabet().size());
  for (LabelId l = 0; l < from_old.size(); ++l) from_old[l] = out.full_alphabet.intern(old_c.alphabet().name(l));
  for (LabelId l = 0; l < from_new.size(); ++l)
    from_new[l] = out.full_alphabet.intern(u.update_controller.alphabet().name(l));
  const LabelId b = out.full_alphabet.intern(alpha.name(begin));
  set_full_controllable(alpha, spec, out);
  const Lts& c = old_c.lts();
  const Lts& cn = u.update_controller.lts();
  const auto n = static_cast<StateId>(c.num_states());
  LtsBuilder fb(c.num_states() + cn.num_states());
  fb.set_initial(c.initial());
  for (StateId s = 0; s < n; ++s) {
    for (const auto& e : c.out(s)) fb.add_transition(s, from_old[e.label], e.target);
    fb.add_transition(s, b, n + u.state_map.at(s));
  }
  for (StateId s = 0; s < cn.num_states(); ++s)
    for (const auto& e : cn.out(s)) fb.add_transition(n + s, from_new[e.label], n + e.target);
  out.full_controller = std::move(fb).build();
}

/// Names of the model fluents whose values differ between the full game states of one knowledge set
/// that the hot swap enters: what the old controller's state does not tell.
void fluents_of(const logic::Formula& f, std::set<std::uint32_t>& out, std::set<const logic::Formula*>& seen) {
  if (!seen.insert(&f).second) return;
  if (f.op == Op::fluent) out.insert(f.fluent_index);
  if (f.lhs) fluents_of(*f.lhs, out, seen);
  if (f.rhs) fluents_of(*f.rhs, out, seen);
}

std::vector<std::string> untracked_fluents(const synthesis::BuiltGame& full, const KnowledgeGame& kg,
                                           const synthesis::GameSpec& spec, const UpdateProblem& p) {
  std::set<std::uint32_t> relevant;
  std::set<const logic::Formula*> seen;
  for (const auto* list : {&p.old_safety, &p.new_safety, &p.transition})
    for (const auto& s : *list) fluents_of(*s.formula, relevant, seen);
  std::set<std::string> names;
  for (const auto& members : kg.swap_sets) {
    if (members.size() < 2) continue;
    const auto first = full.info(spec, members[0]).fluents;
    for (std::size_t i = 1; i < members.size(); ++i) {
      const auto other = full.info(spec, members[i]).fluents;
      for (std::size_t f = 0; f < first.size() && f < other.size(); ++f)
        if (first[f] != other[f] && relevant.count(static_cast<std::uint32_t>(f))) names.insert(spec.fluents[f].name);
    }
  }
  return {names.begin(), names.end()};
}
}  // namespace

std::string UpdateOutcome::reason() const {
  if (realizable) return "realizable";
  std::string r = failed_part.empty() ? "unrealizable" : failed_part;
  if (explanation) r += ": " + explanation->summary();
  return r;
}

namespace {

// The labels of the update itself.
struct UpdateLabels {
  LabelId begin = 0, stop = 0, start = 0, reconf = 0;
  explicit UpdateLabels(Alphabet& alpha)
      : begin(alpha.intern(kBeginUpdate)),
        stop(alpha.intern(kStopOldSpec)),
        start(alpha.intern(kStartNewSpec)),
        reconf(alpha.intern(kReconfigure)) {}
  [[nodiscard]] bool is_dcu(LabelId l) const { return l == begin || l == stop || l == start || l == reconf; }
};

// The update game's fluents: the model's and the update fluents, with their indices.
struct UpdateFluents {
  std::vector<logic::Fluent> all;
  std::uint32_t stop = 0, start = 0, reconf = 0, hot = 0;
};

// The plant of the update game: the old system H followed by M, then M after beginUpdate; the old
// run's moves are copies (twins) of the actions they stand for.
Result<Lts> build_update_plant(const UpdateProblem& p, const UpdateLabels& u, UpdateGame& g) {
  Alphabet& alpha = g.spec.alphabet;
  UpdateGame::Warnings& warnings = g.warnings;
  const LabelId begin = u.begin, stop = u.stop, start = u.start;
  const auto is_dcu = [&u](LabelId l) { return u.is_dcu(l); };
  const Lts& m_lts = p.mapping_environment;
  const auto& m_alpha = m_lts.alphabet();
  auto old_system = build_old_system(p, alpha, {u.begin, u.stop, u.start, u.reconf}, warnings);
  if (!old_system) return Failure{old_system.reason()};
  g.old = std::move(old_system).value();
  const Lts& h_lts = g.old.lts;

  auto& twin = g.twin;
  auto twin_of = [&](LabelId l) {
    auto it = twin.find(l);
    if (it != twin.end()) return it->second;
    const LabelId t = alpha.intern(std::string(kOldPrefix) + alpha.name(l));
    twin.emplace(l, t);
    return t;
  };

  PlantBuilder& pb = g.pb;
  const StateId init = pb.get({1, h_lts.initial(), m_lts.initial(), 0});
  pb.lts.set_initial(init);
  std::vector<StateId> ms;
  progress::Activity activity("building the update game (old system, then the new plant)");
  while (!pb.queue.empty()) {
    activity.update(pb.lts.num_states());
    const StateId s = pb.queue.front();
    pb.queue.pop_front();
    const auto key = pb.keys[s];
    if (key.phase == 1) {
      ++g.old_system_states;
      const StateId h = key.a, m = key.b;
      for (const auto& edge : h_lts.out(h)) {
        const LabelId l = edge.label;
        const LabelId t = twin_of(l);
        if (h_lts.is_error(edge.target)) {
          pb.lts.add_transition(s, t, pb.error_state());
          continue;
        }
        ms.clear();
        // M follows the old run; an earlier update's own actions are not its moves.
        if (sorted_contains(m_alpha, l) && !is_dcu(l)) {
          for (const auto& me : m_lts.out(m))
            if (me.label == l) ms.push_back(me.target);
          if (ms.empty())
            return Failure{"the mapping environment cannot follow the old system: '" + alpha.name(l) +
                           "' is possible in the old controlled system but not in the mapping environment (state " +
                           std::to_string(m) + ")"};
        } else {
          ms.push_back(m);
        }
        if (ms.size() > 1)
          warnings.push_back("nondeterministic move '" + alpha.name(l) +
                             "' in the old system: the state map takes the first");
        for (auto m2 : ms)
          pb.lts.add_transition(s, t, m_lts.is_error(m2) ? pb.error_state() : pb.get({1, edge.target, m2, 0}));
      }
      if (g.old.swap_from[h] != kNoSwap) pb.lts.add_transition(s, begin, pb.get({2, m, 0, 0}));
    } else if (key.phase == 2) {
      const StateId m = key.a;
      for (const auto& edge : m_lts.out(m)) {
        const StateId target = m_lts.is_error(edge.target) ? pb.error_state() : pb.get({2, edge.target, key.b, key.c});
        pb.lts.add_transition(s, edge.label, target);
      }
      if (!key.b) pb.lts.add_transition(s, stop, pb.get({2, m, 1, key.c}));
      if (!key.c) pb.lts.add_transition(s, start, pb.get({2, m, key.b, 1}));
    }
  }
  if (pb.error) pb.lts.set_error_state(*pb.error);
  return std::move(pb.lts).build();
}

// The fluents: the model's, the update fluents, and HotSwapped; the old run's moves count as the
// actions they copy.
UpdateFluents build_update_fluents(const UpdateProblem& p, const UpdateLabels& u, UpdateGame& g) {
  UpdateFluents out;
  std::vector<logic::Fluent>& fluents = out.all;
  fluents = p.fluents;
  auto find_or_add = [&](const char* name, std::vector<LabelId> on, std::vector<LabelId> off) {
    for (std::uint32_t i = 0; i < fluents.size(); ++i)
      if (fluents[i].name == name) return i;
    fluents.push_back({name, std::move(on), std::move(off), false});
    return static_cast<std::uint32_t>(fluents.size() - 1);
  };
  out.stop = find_or_add("StopOldSpec", {u.stop}, {u.begin});
  out.start = find_or_add("StartNewSpec", {u.start}, {u.begin});
  out.reconf = find_or_add("Reconfigure", {u.reconf}, {u.begin});
  out.hot = find_or_add("@HotSwapped", {u.begin}, {});
  for (const auto& f : fluents) {
    logic::Fluent sf{f.name, f.initiating, f.terminating, f.initially};
    // The old run's moves count as the actions they copy, except an earlier update's own actions:
    // this update's fluents (StopOldSpec, ...) start from beginUpdate.
    for (auto l : f.initiating)
      if (auto it = g.twin.find(l); it != g.twin.end() && !u.is_dcu(l)) sf.initiating.push_back(it->second);
    for (auto l : f.terminating)
      if (auto it = g.twin.find(l); it != g.twin.end() && !u.is_dcu(l)) sf.terminating.push_back(it->second);
    std::sort(sf.initiating.begin(), sf.initiating.end());
    std::sort(sf.terminating.begin(), sf.terminating.end());
    g.spec.fluents.push_back(std::move(sf));
  }

  return out;
}

// The safety monitors over every label, the old moves read as the actions they copy: the old
// mission's safety until stopOldSpec, the transition requirement, the new mission's safety from
// startNewSpec, each tagged with its role.
Result<bool> add_update_monitors(const UpdateProblem& p, const UpdateLabels& u, const UpdateFluents& fl,
                                 UpdateGame& g) {
  const Alphabet& alpha = g.spec.alphabet;
  std::vector<LabelId> all_labels(alpha.size());
  for (LabelId l = 0; l < alpha.size(); ++l) all_labels[l] = l;
  logic::MonitorOptions mo;
  mo.labels = all_labels;
  mo.meaning = all_labels;
  mo.max_states = 1'000'000;
  for (auto [l, t] : g.twin)
    if (!u.is_dcu(l)) mo.meaning[t] = l;
  auto add_monitor = [&](const std::string& name, synthesis::Monitor::Role role, const FormulaPtr& f,
                         bool constraint) -> Result<bool> {
    mo.constraint = false;  // a constraint keeps its error state: the game removes the moves into it
    auto m = logic::build_safety_monitor(*f, fl.all, mo);
    if (!m) return Failure{name + ": " + m.reason()};
    g.spec.monitors.push_back({name,
                               constraint ? synthesis::Monitor::Kind::constraint : synthesis::Monitor::Kind::safety,
                               std::move(m).value(), role});
    return true;
  };
  // For an update of a running update the old run began with other missions: the old goals and
  // Theta are read from this update's hot swap on (the old run was checked by the earlier updates).
  const bool chained = !p.earlier.empty();
  const FormulaPtr swapped = chained ? fluent_atom(fl.hot) : nullptr;
  const FormulaPtr not_stopped =
      chained ? node(Op::and_, swapped, node(Op::not_, fluent_atom(fl.stop))) : node(Op::not_, fluent_atom(fl.stop));
  for (const auto& s : p.old_safety)
    if (auto r = add_monitor("old safety " + s.name + " (until stopOldSpec)", synthesis::Monitor::Role::old_safety,
                             guarded_invariant(not_stopped, s.formula), s.constraint);
        !r)
      return Failure{r.reason()};
  for (const auto& s : p.transition)
    if (auto r = add_monitor("transition requirement " + s.name, synthesis::Monitor::Role::transition,
                             guarded_invariant(swapped, s.formula), s.constraint);
        !r)
      return Failure{r.reason()};
  for (const auto& s : p.new_safety)
    if (auto r = add_monitor("new safety " + s.name + " (from startNewSpec)", synthesis::Monitor::Role::new_safety,
                             guarded_invariant(fluent_atom(fl.start), s.formula), s.constraint);
        !r)
      return Failure{r.reason()};
  g.theta_given = !p.transition.empty();

  return true;
}

// Who controls what (the old run's moves and beginUpdate are the environment's, the update's own
// actions the controller's), the plant the game is played on, and the GR(1) goals.
void set_update_control(const UpdateProblem& p, const UpdateLabels& u, const UpdateFluents& fl, UpdateGame& g) {
  synthesis::GameSpec& spec = g.spec;
  spec.controllable.assign(spec.alphabet.size(), false);
  for (auto l : p.controllable)
    if (l < spec.controllable.size()) spec.controllable[l] = true;
  for (auto l : {u.stop, u.start, u.reconf}) spec.controllable[l] = true;
  for (auto [l, t] : g.twin) spec.controllable[t] = false;
  spec.controllable[u.begin] = false;
  using synthesis::FluentFormula;
  spec.assumptions.push_back({"hot swap (beginUpdate) happened", FluentFormula::fluent(fl.hot)});
  for (const auto& a : p.new_assumptions)
    spec.assumptions.push_back(
        {a.name + " (from startNewSpec)", FluentFormula::implication(FluentFormula::fluent(fl.start), a.formula)});
  spec.guarantees.push_back({"update completes (stopOldSpec, startNewSpec and reconfigure)",
                             FluentFormula::conjunction(FluentFormula::conjunction(FluentFormula::fluent(fl.stop),
                                                                                   FluentFormula::fluent(fl.start)),
                                                        FluentFormula::fluent(fl.reconf))});
  for (const auto& ng : p.new_guarantees) spec.guarantees.push_back({ng.name, ng.formula});
}

Result<bool> set_update_goals(const UpdateProblem& p, const UpdateLabels& u, const UpdateFluents& fl, Lts plant,
                              UpdateGame& g) {
  synthesis::GameSpec& spec = g.spec;
  set_update_control(p, u, fl, g);
  // A nondeterministic plant (e.g. a reconfiguration whose target cell the controller cannot choose)
  // is played on the sets of states the controller knows the plant may be in.
  auto& members = g.members;
  if (synthesis::is_nondeterministic(plant)) {
    auto det = synthesis::determinise_plant(plant, spec.controllable);
    if (!det) return Failure{det.reason()};
    g.warnings.push_back("nondeterministic environment: played on the knowledge of the controller (" +
                         std::to_string(det.value().lts.num_states()) + " knowledge states)");
    members = std::move(det.value().members);
    spec.plant = std::move(det.value().lts);
  } else {
    members.resize(plant.num_states());
    for (StateId s = 0; s < plant.num_states(); ++s) members[s] = {s};
    spec.plant = std::move(plant);
  }
  return true;
}

Result<UpdateGame> build_update_game(const UpdateProblem& p) {
  UpdateGame g;
  g.spec.name = p.name;
  g.spec.alphabet = p.alphabet;
  const UpdateLabels u(g.spec.alphabet);
  auto plant = build_update_plant(p, u, g);
  if (!plant) return Failure{plant.reason()};
  const UpdateFluents fl = build_update_fluents(p, u, g);
  if (auto r = add_update_monitors(p, u, fl, g); !r) return Failure{r.reason()};
  g.theta_given = !p.transition.empty();
  if (auto r = set_update_goals(p, u, fl, std::move(plant).value(), g); !r) return Failure{r.reason()};
  g.begin = u.begin;
  return g;
}
}  // namespace

namespace {
// The requirement of an update a monitor of its game stands for, or nullptr for the model's own.
const char* update_part(synthesis::Monitor::Role role) {
  switch (role) {
    case synthesis::Monitor::Role::old_safety:
      return "(1) old safety until stopOldSpec";
    case synthesis::Monitor::Role::transition:
      return "(2) transition requirement";
    case synthesis::Monitor::Role::new_safety:
      return "(3) new mission safety from startNewSpec";
    case synthesis::Monitor::Role::requirement:
      break;
  }
  return nullptr;
}
}  // namespace

namespace {

// C' and f from the whole update controller K (a strategy of the update game) and f_k, the K state
// right after beginUpdate from each old controller state (empty where none was met); then the
// update as the vehicle runs it, checked by the verifier when asked.
Result<bool> finish_update(const UpdateProblem& p, const Controller& k, std::vector<std::optional<StateId>> f_k,
                           LabelId begin, const Alphabet& alpha, const synthesis::GameSpec& spec,
                           const UpdateOptions& options, UpdateOutcome& out) {
  const Controller& old_c = p.old_controller;
  const Lts& c_lts = old_c.lts();
  const Lts& k_lts = k.lts();
  // States of C never reached with E are mapped like the initial state; for an update of a running
  // update, the states where it may not be hot-swapped like the first state where it may.
  std::optional<StateId> like = f_k[c_lts.initial()];
  if (!p.earlier.empty())
    for (const auto& t : f_k)
      if (!like && t) like = t;
  if (!like)
    return Failure{p.earlier.empty() ? std::string("internal: no hot swap from the initial state")
                                     : "the running update " + p.old_controller.id().value +
                                           " never completes (stopOldSpec, reconfigure and "
                                           "startNewSpec), so it cannot be updated"};
  for (auto& t : f_k)
    if (!t) {
      ++(p.earlier.empty() ? out.unreachable_old_states : out.not_swappable_states);
      t = like;
    }

  // Renumber the new part breadth-first from f's images, in old-state order.
  std::map<StateId, StateId> renumber;
  std::vector<StateId> order;
  std::deque<StateId> q;
  for (const auto& t : f_k)
    if (renumber.emplace(*t, static_cast<StateId>(order.size())).second) {
      order.push_back(*t);
      q.push_back(*t);
    }
  std::vector<std::tuple<StateId, LabelId, StateId>> moves;
  while (!q.empty()) {
    const StateId s = q.front();
    q.pop_front();
    for (const auto& edge : k_lts.out(s)) {
      auto [it, fresh] = renumber.emplace(edge.target, static_cast<StateId>(order.size()));
      if (fresh) {
        order.push_back(edge.target);
        q.push_back(edge.target);
      }
      moves.emplace_back(renumber.at(s), edge.label, it->second);
    }
  }
  // C' alphabet: the labels K uses after the hot swap, in K's order.
  std::vector<char> used(k.alphabet().size(), 0);
  for (auto& [a, l, b] : moves) used[l] = 1;
  Alphabet new_alpha;
  std::vector<bool> new_ctrl;
  std::vector<LabelId> relabel(k.alphabet().size(), 0);
  for (LabelId l = 0; l < k.alphabet().size(); ++l)
    if (used[l]) {
      relabel[l] = new_alpha.intern(k.alphabet().name(l));
      new_ctrl.push_back(k.controllable(l));
    }
  LtsBuilder nb(order.size());
  nb.set_initial(renumber.at(*f_k[c_lts.initial()]));
  for (auto& [a, l, b] : moves) nb.add_transition(a, relabel[l], b);
  auto c_new = Controller::make(p.name, std::move(new_alpha), std::move(new_ctrl), std::move(nb).build());
  if (!c_new) return Failure{"internal: " + c_new.reason()};
  ControllerUpdate u;
  std::vector<StateId> f;
  f.reserve(f_k.size());
  for (const auto& t : f_k) f.push_back(renumber.at(*t));
  u.update_controller = std::move(c_new).value();
  u.state_map = StateMap(std::move(f));
  u.old_controller_id = old_c.id();
  u.old_controller_hash = old_c.hash();
  {
    Sha256 h;
    h.update(u.update_controller.hash());
    h.update(u.old_controller_hash);
    for (auto t : u.state_map.targets()) h.update(&t, sizeof t);
    u.update_id = p.name + "@" + h.hex_digest().substr(0, 12);
  }
  out.controller_states = u.update_controller.lts().num_states();
  out.controller_transitions = u.update_controller.lts().num_transitions();

  deployed_update_controller(old_c, u, begin, alpha, spec, out);
  // The update as the vehicle runs it (C', f and the old controller), checked by the verifier.
  if (options.verify) out.verification = verify_update(p, u);
  out.update = std::move(u);
  return true;
}

// Which of the four requirements of an update fails, read from the explanation; with `diagnose`,
// refined by the requirements to blame (smaller games, each within `max_states`; 0: no limit).
void name_failed_part(UpdateOutcome& out, const synthesis::GameSpec& spec, bool diagnose, std::size_t max_states) {
  if (!out.explanation) return;
  {
    const auto& x = *out.explanation;
    if (x.kind == synthesis::LossKind::safety) {
      out.failed_part = "safety of the environment (ERROR or a dead end)";
      if (x.error_monitor)
        if (const auto part = update_part(spec.monitors[*x.error_monitor].role)) out.failed_part = part;
    } else if (x.failed_part == spec.guarantees.front().name) {
      out.failed_part = "(4) update completion: stopOldSpec, startNewSpec and reconfigure";
    } else {
      out.failed_part = "(3) new mission liveness " + x.failed_part;
    }
  }
  if (!diagnose) return;
  // The requirements to blame, named on the full-information game (smaller games).
  const synthesis::Diagnosis d = synthesis::diagnose(spec, 64, max_states);
  out.explanation->culprits = d.text;
  // A finding that names a monitor of `role` first.
  const auto blamed = [&](synthesis::Monitor::Role role) {
    return std::any_of(d.safety.begin(), d.safety.end(),
                       [&](const auto& ks) { return spec.monitors[ks.front()].role == role; });
  };
  // The update's completion is the first guarantee; a failing goal other than it is the new mission's.
  const bool completion_fails = std::find(d.goals.begin(), d.goals.end(), std::size_t{0}) != d.goals.end();
  if ((!d.goals.empty() || d.goals_together) && !completion_fails)
    out.failed_part = "(3) new mission liveness";
  else if (blamed(synthesis::Monitor::Role::new_safety))
    out.failed_part = "(3) new mission safety from startNewSpec";
  else if (blamed(synthesis::Monitor::Role::transition))
    out.failed_part = "(2) transition requirement";
}

// The monolithic path: the whole update game over the composed E and mapping environment.
Result<UpdateOutcome> solve_whole_update(const UpdateProblem& p, const UpdateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  UpdateOutcome out;
  auto built = build_update_game(p);
  if (!built) return Failure{built.reason()};
  UpdateGame& g = built.value();
  synthesis::GameSpec& spec = g.spec;
  const Alphabet& alpha = spec.alphabet;
  const LabelId begin = g.begin;
  const auto& members = g.members;
  const PlantBuilder& pb = g.pb;
  const Controller& old_c = p.old_controller;
  const Lts& c_lts = old_c.lts();
  out.warnings = g.warnings;
  out.old_system_states = g.old_system_states;
  out.theta_given = g.theta_given;
  // The full-information game, then the game on the controller's knowledge at the hot swap.
  auto full = synthesis::build_game(spec, options.progress);
  if (!full) return Failure{full.reason()};
  const synthesis::Game& fg = full.value().game;
  std::vector<char> phase1(fg.num_states(), 0);
  std::vector<std::vector<StateId>> old_states(fg.num_states());
  for (StateId s = 0; s < fg.num_states(); ++s) {
    if (s == full.value().error_state || fg.is_error(s)) continue;
    const StateId plant_state = full.value().info(spec, s).plant;
    for (StateId member : members[plant_state])
      if (pb.keys[member].phase == 1) {
        phase1[s] = 1;
        if (const StateId c = g.old.swap_from[pb.keys[member].a]; c != kNoSwap) old_states[s].push_back(c);
      }
    std::sort(old_states[s].begin(), old_states[s].end());
    old_states[s].erase(std::unique(old_states[s].begin(), old_states[s].end()), old_states[s].end());
  }
  auto knowledge = knowledge_game(full.value(), phase1, old_states, begin);
  if (!knowledge) return Failure{knowledge.reason()};
  KnowledgeGame& kg = knowledge.value();
  if (kg.sets > 0)
    out.warnings.push_back(
        "the vehicle knows only its old controller's state at the hot swap: " + std::to_string(kg.sets) +
        " states of the update game stand for several states of the full game (up to " +
        std::to_string(kg.largest_set) + ")" +
        (kg.undecided_sets ? "; " + std::to_string(kg.undecided_sets) +
                                 " of them are lost because the controller cannot tell whether it must act"
                           : std::string{}));
  const synthesis::Game& game = kg.built.game;
  out.game_states = game.num_states();
  out.game_transitions = game.num_transitions();
  const synthesis::Gr1Solution solution = synthesis::solve_gr1(game, options.progress);
  out.realizable = solution.realizable(game);
  if (!out.realizable && kg.sets > 0) {
    // Would a controller that knew the whole old run (MTSA's C_u, fluents tracked from the start) exist?
    const synthesis::Gr1Solution with_history = synthesis::solve_gr1(fg, options.progress);
    if (with_history.realizable(fg)) {
      auto kf = synthesis::extract_controller(fg, with_history, spec.name, spec.plant.alphabet());
      if (!kf) return Failure{"internal: " + kf.reason()};
      whole_update_controller(kf.value().controller, alpha, spec, out);
      std::string names;
      for (const auto& n : untracked_fluents(full.value(), kg, spec, p)) names += (names.empty() ? "" : ", ") + n;
      out.failed_part = "no hot swap from the old controller's state";
      out.history_dependent = true;
      out.history_note =
          "no update from the old controller's state alone: that state does not determine " +
          (names.empty() ? std::string("the fluents the requirements depend on") : names) +
          ", on which the requirements depend (an update controller that tracks them over the whole old run "
          "exists: MTSA's C_u, defined in the model for asserts)";
    }
  }
  if (!out.realizable) {
    out.explanation = synthesis::explain_unrealizable(kg.built, solution, &spec);
    name_failed_part(out, spec, !out.history_dependent && fg.num_states() <= 1'000'000, 0);
    if (out.history_dependent) out.failed_part = out.history_note + "; from that state: " + out.failed_part;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  auto extracted = synthesis::extract_controller(game, solution, spec.name, spec.plant.alphabet());
  if (!extracted) return Failure{"internal: " + extracted.reason()};

  // --- C' and f from the whole update controller K.
  const Controller& k = extracted.value().controller;
  const Lts& k_lts = k.lts();
  auto k_id = [&](LabelId model_label) { return k.alphabet().find(alpha.name(model_label)); };
  const auto k_begin = k_id(begin);
  std::vector<std::optional<StateId>> f_k(c_lts.num_states());  // old state -> K state right after beginUpdate
  {
    std::vector<char> seen_k(k_lts.num_states(), 0);
    std::deque<std::pair<StateId, StateId>>
        q;  // (knowledge game state, K state); K is a strategy, so its state decides
    q.emplace_back(game.initial(), k_lts.initial());
    seen_k[k_lts.initial()] = 1;
    while (!q.empty()) {
      auto [s, ks] = q.front();
      q.pop_front();
      if (kg.phase1_of[s] == kNoState) continue;
      for (const auto& edge : game.out(s)) {
        const auto kl = k.alphabet().find(alpha.name(edge.label));
        if (!kl) continue;
        const auto k2 = k_lts.successor(ks, *kl);
        if (!k2) continue;
        if (edge.label == begin) {
          for (StateId c : old_states[kg.phase1_of[s]])
            if (!f_k[c]) f_k[c] = *k2;
          continue;
        }
        if (!seen_k[*k2]) {
          seen_k[*k2] = 1;
          q.emplace_back(edge.target, *k2);
        }
      }
    }
  }
  if (!k_begin) return Failure{"internal: the update controller has no beginUpdate"};
  if (auto r = finish_update(p, k, std::move(f_k), begin, alpha, spec, options, out); !r) return Failure{r.reason()};
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// --- On the fly.

// Why the update is not synthesised on the fly, or "".
std::string on_the_fly_refusal(const UpdateProblem& p, const UpdateLabels& u) {
  if (p.old_environment_parts.empty() || p.mapping_parts.empty()) return "the environments are not given as parts";
  if (!p.earlier.empty()) return "an update of a running update is played on the composed environments";
  const Alphabet& ca = p.old_controller.alphabet();
  for (LabelId l = 0; l < ca.size(); ++l)
    for (const char* n : {kBeginUpdate, kStopOldSpec, kStartNewSpec, kReconfigure})
      if (ca.name(l) == n) return "the old controller performs the update's own action " + ca.name(l);
  for (const auto& e : p.old_environment_parts)
    for (LabelId l : e.alphabet()) {
      if (l == p.tau) return "the old environment has hidden actions (tau)";
      if (u.is_dcu(l)) return "the old environment has the update's own action " + p.alphabet.name(l);
    }
  for (const auto& m : p.mapping_parts)
    for (LabelId l : m.alphabet()) {
      if (l == p.tau) return "the mapping environment has hidden actions (tau)";
      if (l == u.begin || l == u.stop || l == u.start)
        return "the mapping environment has the update's own action " + p.alphabet.name(l);
    }
  return {};
}

// The update game with its plant as parts: the old controller on copies of its actions (the old
// run's moves), with beginUpdate from each of its states into a sink; a phase part that lets the
// old run's moves the controller does not name (uncontrollable ones of E) happen before the hot
// swap and the mapping environment's own actions, stopOldSpec and startNewSpec (once each) after
// it; E's parts on the copies; the mapping environment's parts on both, so that they follow the old
// run and then play. Composed, this is the plant of build_update_plant.
// The update game's parts on the fly, in this order: the old controller, the phase part, E's parts,
// then M's parts.
constexpr std::size_t kOldControllerPart = 0, kPhasePart = 1, kFirstOldEnvironmentPart = 2;

Result<UpdateGame> build_update_game_on_the_fly(const UpdateProblem& p, std::string& refusal) {
  UpdateGame g;
  g.spec.name = p.name;
  g.spec.alphabet = p.alphabet;
  Alphabet& alpha = g.spec.alphabet;
  const UpdateLabels u(alpha);
  refusal = on_the_fly_refusal(p, u);
  if (!refusal.empty()) return g;
  const Controller& c = p.old_controller;
  const Lts& c_lts = c.lts();
  std::vector<LabelId> c_label(c.alphabet().size());
  for (LabelId l = 0; l < c_label.size(); ++l) c_label[l] = alpha.intern(c.alphabet().name(l));
  // The old run's labels (the old controller's and E's), each with its copy.
  std::set<LabelId> old_labels(c_label.begin(), c_label.end());
  for (const auto& e : p.old_environment_parts) old_labels.insert(e.alphabet().begin(), e.alphabet().end());
  for (LabelId l : old_labels) g.twin.emplace(l, alpha.intern(std::string(kOldPrefix) + alpha.name(l)));
  std::vector<char> in_c(alpha.size(), 0);
  for (LabelId l : c_label) in_c[l] = 1;
  const auto free_in_old_run = [&](LabelId l) { return !in_c[l] && !sorted_contains(p.controllable, l); };

  std::vector<Lts>& parts = g.spec.plant_parts;  // in the order of kOldControllerPart, kPhasePart, ...
  {
    const auto n = static_cast<StateId>(c_lts.num_states());
    LtsBuilder b(std::size_t{n} + 1);
    b.set_initial(c_lts.initial());
    for (StateId s = 0; s < n; ++s) {
      for (const auto& e : c_lts.out(s)) b.add_transition(s, g.twin.at(c_label[e.label]), e.target);
      b.add_transition(s, u.begin, n);
    }
    // The copies of the old run's actions it does not let happen freely: its own, and controllable ones.
    for (LabelId l : old_labels)
      if (!free_in_old_run(l)) b.add_label(g.twin.at(l));
    b.add_label(u.begin);
    parts.push_back(std::move(b).build());
  }
  {
    std::set<LabelId> m_labels;
    for (const auto& m : p.mapping_parts) m_labels.insert(m.alphabet().begin(), m.alphabet().end());
    LtsBuilder b(5);  // 0: before the hot swap; 1 + flags (1: stopOldSpec done, 2: startNewSpec done)
    b.set_initial(0);
    for (LabelId l : old_labels)
      if (free_in_old_run(l)) b.add_transition(0, g.twin.at(l), 0);
    b.add_transition(0, u.begin, 1);
    for (StateId f = 0; f < 4; ++f) {
      for (LabelId l : m_labels) b.add_transition(1 + f, l, 1 + f);
      if (!(f & 1U)) b.add_transition(1 + f, u.stop, 1 + (f | 1U));
      if (!(f & 2U)) b.add_transition(1 + f, u.start, 1 + (f | 2U));
    }
    parts.push_back(std::move(b).build());
  }
  // E's parts on the copies, each left for a state of its own at the hot swap (what E was then does
  // not matter after it: the mapping environment has followed it).
  for (const auto& e : p.old_environment_parts) {
    const auto n = static_cast<StateId>(e.num_states());
    LtsBuilder b(std::size_t{n} + 1);
    b.set_initial(e.initial());
    if (e.error_state()) b.set_error_state(*e.error_state());
    for (StateId s = 0; s < n; ++s) {
      for (const auto& x : e.out(s)) b.add_transition(s, g.twin.at(x.label), x.target);
      if (!e.is_error(s)) b.add_transition(s, u.begin, n);
    }
    for (LabelId l : e.alphabet()) b.add_label(g.twin.at(l));
    parts.push_back(std::move(b).build());
  }
  for (const auto& m : p.mapping_parts) {
    std::vector<std::pair<LabelId, LabelId>> both;
    for (LabelId l : m.alphabet())
      if (auto it = g.twin.find(l); it != g.twin.end() && !u.is_dcu(l)) {
        both.emplace_back(l, l);
        both.emplace_back(l, it->second);
      }
    parts.push_back(lts::relabel(m, both));
  }
  const UpdateFluents fl = build_update_fluents(p, u, g);
  if (auto r = add_update_monitors(p, u, fl, g); !r) return Failure{r.reason()};
  g.theta_given = !p.transition.empty();
  set_update_control(p, u, fl, g);
  g.begin = u.begin;
  return g;
}

// The old run on the fly with the mapping environment following it: "" when it always can, else
// the first action (after a trace of the old run) it cannot follow. Played as a safety game of the
// environment alone: the old controller and E's parts on the copies (their ERROR a state like any
// other), the mapping environment's parts on the copies, each with a move to ERROR on a copy it
// does not offer; an idle move keeps the old run's dead ends from losing.
Result<std::string> mapping_cannot_follow(const UpdateProblem& p, const UpdateGame& g, const UpdateLabels& u) {
  synthesis::GameSpec check;
  check.name = p.name + " (the mapping environment follows the old run)";
  check.alphabet = g.spec.alphabet;
  const LabelId idle = check.alphabet.intern("@idle");
  check.controllable.assign(check.alphabet.size(), false);
  const Lts& cpart = g.spec.plant_parts[kOldControllerPart];
  // A part without `drop` and without its moves into ERROR (where the old run ends, M need not follow).
  auto without = [](const Lts& l, LabelId drop) {
    LtsBuilder b(l.num_states());
    b.set_initial(l.initial());
    for (StateId s = 0; s < l.num_states(); ++s)
      for (const auto& e : l.out(s))
        if (e.label != drop && !l.is_error(e.target)) b.add_transition(s, e.label, e.target);
    for (LabelId x : l.alphabet())
      if (x != drop) b.add_label(x);
    return std::move(b).build();
  };
  check.plant_parts.push_back(without(cpart, u.begin));
  {
    LtsBuilder b(1);  // the phase part before the hot swap, and the idle move
    b.set_initial(0);
    for (const auto& e : g.spec.plant_parts[kPhasePart].out(0))
      if (e.label != u.begin) b.add_transition(0, e.label, 0);
    b.add_transition(0, idle, 0);
    check.plant_parts.push_back(std::move(b).build());
  }
  const std::size_t ne = p.old_environment_parts.size();
  for (std::size_t i = 0; i < ne; ++i)
    check.plant_parts.push_back(without(g.spec.plant_parts[kFirstOldEnvironmentPart + i], u.begin));
  for (const auto& m : p.mapping_parts) {
    const auto n = static_cast<StateId>(m.num_states());
    LtsBuilder b(std::size_t{n} + 1);
    b.set_initial(m.initial());
    b.set_error_state(n);
    std::vector<LabelId> copied;
    for (LabelId l : m.alphabet())
      if (auto it = g.twin.find(l); it != g.twin.end() && !u.is_dcu(l)) copied.push_back(l);
    for (LabelId l : copied) b.add_label(g.twin.at(l));
    std::set<LabelId> offered;
    for (StateId s = 0; s < n; ++s) {
      offered.clear();
      if (!m.is_error(s))  // where the old run ended, any move stays
        for (const auto& e : m.out(s))
          if (auto it = g.twin.find(e.label); it != g.twin.end() && !u.is_dcu(e.label)) {
            offered.insert(e.label);
            b.add_transition(s, it->second, e.target);
          }
      for (LabelId l : copied)
        if (!offered.count(l)) b.add_transition(s, g.twin.at(l), m.is_error(s) ? s : n);
    }
    check.plant_parts.push_back(std::move(b).build());
  }
  synthesis::SynthesisOptions so;
  so.verify = false;
  so.diagnose = false;
  so.symmetry = false;  // the explanation's trace is read on the copies' own actions
  auto r = synthesis::synthesise_on_the_fly(check, so);
  if (!r) return Failure{r.reason()};
  if (r.value().realizable || !r.value().explanation) return std::string{};
  auto name = [](const std::string& a) { return original_of_copy(a).value_or(a); };
  const auto& trace = r.value().explanation->trace;
  std::string after;
  for (std::size_t i = 0; i + 1 < trace.size(); ++i) after += (after.empty() ? "" : ", ") + name(trace[i]);
  return "the mapping environment cannot follow the old system: '" +
         (trace.empty() ? std::string("?") : name(trace.back())) +
         "' is possible in the old controlled system but not in the mapping environment" +
         (after.empty() ? std::string(" (from the start)") : " (after " + after + ")");
}

// The update on the fly, or nothing (with `note` saying why) when the monolithic path must answer.
Result<std::optional<UpdateOutcome>> solve_update_on_the_fly(const UpdateProblem& p, const UpdateOptions& options,
                                                             std::string& note) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string refusal;
  auto built = build_update_game_on_the_fly(p, refusal);
  if (!built) return Failure{built.reason()};
  if (!refusal.empty()) {
    note = "played on the composed environments: " + refusal;
    return std::optional<UpdateOutcome>{};
  }
  UpdateGame& g = built.value();
  const synthesis::GameSpec& spec = g.spec;
  synthesis::SynthesisOptions so;
  so.verify = false;  // the update is verified as the vehicle runs it, below
  so.diagnose = false;
  so.guided = options.guided;
  so.progress = options.progress;
  // The update strategy's region is a small part of what the mapping environment can reach: the
  // strategy's frontier alone finds it (the fleet update of 6 drones: 1,492 states expanded in
  // 617 solves, 0.4 s, where growing by an eighth each round expanded 1,373,383 in 30 s).
  so.focus_work = 256;
  so.symmetry = false;  // the state maps are read off the controller on the game's own states
  auto solved = synthesis::synthesise_on_the_fly(spec, so);
  if (!solved) {
    note = "played on the composed environments: on the fly, " + solved.reason();
    return std::optional<UpdateOutcome>{};
  }
  synthesis::SynthesisOutcome& o = solved.value();
  UpdateOutcome out;
  out.strategy = "on-the-fly";
  out.game_states = o.game_states;
  out.game_transitions = o.game_transitions;
  out.states_expanded = o.states_expanded;
  out.game_solves = o.game_solves;
  out.theta_given = g.theta_given;
  out.warnings = g.warnings;
  out.realizable = o.realizable;
  if (!o.realizable) {
    // A realizable answer is checked by the verifier, which refuses a mapping environment that
    // cannot follow the old run; an unrealizable one is checked here (the monolithic path refuses it).
    const UpdateLabels u(g.spec.alphabet);
    auto follows = mapping_cannot_follow(p, g, u);
    if (!follows) return Failure{follows.reason()};
    if (!follows.value().empty()) return Failure{follows.value()};
    out.explanation = std::move(o.explanation);
    name_failed_part(out, spec, o.game_states <= 1'000'000,
                     std::min<std::size_t>(1'000'000, std::max<std::size_t>(200'000, 4 * o.game_states)));
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::optional<UpdateOutcome>{std::move(out)};
  }
  // f_k: the strategy's state right after beginUpdate from each old controller state, found by
  // following the old run (the strategy's moves on the copies) beside the old controller.
  const Controller& k = *o.controller;
  const Lts& k_lts = k.lts();
  const Controller& old_c = p.old_controller;
  const Lts& c_lts = old_c.lts();
  constexpr LabelId kBegin = 0xFFFFFFFEU, kOther = 0xFFFFFFFFU;
  std::vector<LabelId> old_move(k.alphabet().size(), kOther);  // K label -> old controller label, kBegin, kOther
  for (LabelId l = 0; l < k.alphabet().size(); ++l) {
    const std::string& n = k.alphabet().name(l);
    if (n == kBeginUpdate) {
      old_move[l] = kBegin;
    } else if (const auto original = original_of_copy(n)) {
      const auto cl = old_c.alphabet().find(*original);
      old_move[l] = cl ? *cl : kOther - 1;  // kOther - 1: a move the old controller does not name
    }
  }
  std::vector<std::optional<StateId>> f_k(c_lts.num_states());
  std::set<std::pair<StateId, StateId>> seen{{k_lts.initial(), c_lts.initial()}};
  std::deque<std::pair<StateId, StateId>> queue{{k_lts.initial(), c_lts.initial()}};
  while (!queue.empty()) {
    const auto [ks, cs] = queue.front();
    queue.pop_front();
    for (const auto& e : k_lts.out(ks)) {
      const LabelId m = old_move[e.label];
      if (m == kOther) continue;
      if (m == kBegin) {
        if (f_k[cs] && *f_k[cs] != e.target) {
          note =
              "played on the composed environments: the strategy found on the fly enters different states at "
              "hot swaps from old controller state " +
              std::to_string(cs) + " (it uses more than that state)";
          return std::optional<UpdateOutcome>{};
        }
        f_k[cs] = e.target;
        continue;
      }
      std::optional<StateId> c2 = cs;
      if (m != kOther - 1) c2 = c_lts.successor(cs, m);
      if (c2 && seen.emplace(e.target, *c2).second) queue.emplace_back(e.target, *c2);
    }
  }
  if (auto r = finish_update(p, k, std::move(f_k), g.begin, spec.alphabet, spec, options, out); !r)
    return Failure{r.reason()};
  if (out.verification && !out.verification->ok()) {
    note = "played on the composed environments: the update found on the fly fails the verifier (" +
           std::string(synthesis::to_string(out.verification->failed)) + ": " + out.verification->message + ")";
    return std::optional<UpdateOutcome>{};
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return std::optional<UpdateOutcome>{std::move(out)};
}

}  // namespace

Result<UpdateOutcome> solve_update(const UpdateProblem& p, const UpdateOptions& options) {
  std::string note;
  if (options.strategy != synthesis::Strategy::monolithic &&
      !(p.old_environment_parts.empty() && p.mapping_parts.empty())) {
    auto r = solve_update_on_the_fly(p, options, note);
    if (!r) return Failure{r.reason()};
    if (r.value()) return std::move(*r.value());
  }
  auto q = with_composed_environments(p);
  if (!q) return Failure{q.reason()};
  auto r = solve_whole_update(q.value(), options);
  if (r) r.value().note = note;
  return r;
}

Result<UpdateProblem> with_composed_environments(const UpdateProblem& p) {
  UpdateProblem q = p;
  // lts::compose takes a label for tau: without one, a label no part uses.
  const LabelId tau = p.tau != 0xFFFFFFFFU ? p.tau : static_cast<LabelId>(p.alphabet.size());
  auto compose = [&](const std::vector<Lts>& parts, Lts& into, const char* what) -> Result<bool> {
    if (into.num_states() > 0 || parts.empty()) return true;
    std::vector<const Lts*> ptrs;
    for (const auto& part : parts) ptrs.push_back(&part);
    auto c = lts::compose(ptrs, tau, 20'000'000, what);
    if (!c) return Failure{c.reason()};
    into = std::move(c).value();
    return true;
  };
  if (auto r = compose(p.old_environment_parts, q.old_environment, "composing the old environment"); !r)
    return Failure{r.reason()};
  if (auto r = compose(p.mapping_parts, q.mapping_environment, "composing the mapping environment"); !r)
    return Failure{r.reason()};
  return q;
}

}  // namespace ama::dcu

namespace ama::dcu {

verify::UpdateRequirements update_requirements(const UpdateProblem& p) {
  verify::UpdateRequirements r;
  r.alphabet = p.alphabet;
  r.fluents = p.fluents;
  r.old_environment = p.old_environment;
  r.mapping_environment = p.mapping_environment;
  if (p.earlier.empty()) {  // a chain is checked on the environments its updates give
    r.old_environment_parts = p.old_environment_parts;
    r.mapping_parts = p.mapping_parts;
    r.tau = p.tau;
  }
  r.controllable = p.controllable;
  for (const auto& [from, to] : {std::pair{&p.old_safety, &r.old_safety}, std::pair{&p.new_safety, &r.new_safety},
                                 std::pair{&p.transition, &r.transition}})
    for (const auto& s : *from) to->push_back({s.name, s.formula, s.constraint});
  for (const auto& a : p.new_assumptions) r.new_assumptions.push_back({a.name, a.formula.to_formula()});
  for (const auto& g : p.new_guarantees) r.new_guarantees.push_back({g.name, g.formula.to_formula()});
  return r;
}

synthesis::VerifyReport verify_update(const UpdateProblem& p, const ControllerUpdate& u) {
  auto r = update_requirements(p);
  std::vector<verify::FlownUpdate> flown;
  const Controller* first = &p.old_controller;
  if (!p.earlier.empty()) {
    // The chain as the vehicle flew it: the first controller in E, then each update's C' in its mapping.
    first = &p.earlier.front().controller;
    r.old_environment = p.earlier.front().environment;
    for (std::size_t i = 0; i < p.earlier.size(); ++i) {
      const bool last = i + 1 == p.earlier.size();
      verify::FlownUpdate f;
      f.mapping = last ? p.old_environment : p.earlier[i + 1].environment;
      f.update.update_controller = last ? p.old_controller : p.earlier[i + 1].controller;
      f.update.old_controller_id = p.earlier[i].controller.id();
      f.update.old_controller_hash = p.earlier[i].controller.hash();
      f.update.state_map = p.earlier[i].to_next;
      f.update.update_id = f.update.update_controller.id().value;
      flown.push_back(std::move(f));
    }
  }
  auto loop = verify::update_loop(r, *first, flown, u);
  if (!loop) {
    synthesis::VerifyReport bad;
    bad.failed = synthesis::VerifyCheck::alphabet;
    bad.message = loop.reason();
    return bad;
  }
  return verify::verify(loop.value());
}

}  // namespace ama::dcu
