// Synthesis on the fly: the game over the composition of the plant's parts, explored from the
// initial state (best first towards the liveness goals) and solved on the explored part until the
// initial state's answer is known.
#include <algorithm>
#include <chrono>
#include <map>
#include <queue>
#include <string>

#include "ama/common/progress.hpp"
#include "ama/synthesis/determinise.hpp"
#include "ama/synthesis/extract.hpp"
#include "ama/synthesis/synthesise.hpp"
#include "game_detail.hpp"
#include "symmetry.hpp"

namespace ama::synthesis {
namespace {

constexpr StateId kNone = 0xFFFFFFFFU;
constexpr std::uint32_t kFar = 0xFFFFU;  ///< distance of a goal action a part can never offer
/// The controller states unfolded from a game explored with symmetry, unless the options say.
constexpr std::size_t kUnfoldLimit = std::size_t{1} << 22;

/// A state's estimate: its distance to a goal action (the high 16 bits), then the parts' waits
/// summed (the low 16 bits, to tell apart states whose distance is that of their slowest part).
constexpr std::uint32_t distance_of(std::uint32_t estimate) { return estimate >> 16; }

/// Room for `extra` more elements, grown geometrically on memory advised for huge pages.
template <class T>
void make_room(std::vector<T>& v, std::size_t extra) {
  if (v.size() + extra > v.capacity()) detail::reserve_huge(v, std::max(v.size() + extra, 2 * v.capacity() + 1024));
}

/// The one target of `label` from `s` in a deterministic Lts, or kNone.
StateId step_of(const Lts& lts, StateId s, LabelId label) { return lts.successor(s, label).value_or(kNone); }

/// The game over parts x monitors x fluent valuations, built state by state on demand.
/// A state's tuple: one word per part, one per monitor, then the fluent bits (32 per word).
class Exploration {
 public:
  Exploration(const GameSpec& spec, bool guided, bool symmetric)
      : spec_(spec),
        np_(spec.plant_parts.size()),
        nm_(spec.monitors.size()),
        fw_((spec.fluents.size() + 31) / 32),
        width_(np_ + nm_ + fw_),
        index_(arena_, width_),
        effects_(spec) {
    const std::size_t labels = spec.alphabet.size();
    participants_.resize(labels);
    for (std::uint32_t i = 0; i < np_; ++i)
      for (LabelId l : spec.plant_parts[i].alphabet())
        if (l < labels && l != spec.tau) participants_[l].push_back(i);
    monitors_of_.resize(labels);
    for (std::uint32_t k = 0; k < nm_; ++k)
      for (LabelId l : spec.monitors[k].lts.alphabet()) monitors_of_[l].push_back(k);
    if (guided) prepare_distances();
    if (symmetric) symmetry_ = detail::Symmetry::of(spec);
  }

  /// The classes of interchangeable parts the exploration keeps one state of (empty: none).
  [[nodiscard]] const detail::Symmetry& symmetry() const { return symmetry_; }

  /// The initial state (state 0).
  void start() {
    std::vector<std::uint32_t> t(width_, 0);
    bool error = false;
    for (std::size_t i = 0; i < np_; ++i) {
      const Lts& p = spec_.plant_parts[i];
      t[i] = p.initial();
      error = error || p.is_error(p.initial());
    }
    for (std::size_t k = 0; k < nm_; ++k) {
      const auto& m = spec_.monitors[k];
      t[np_ + k] = m.lts.initial();
      error = error || (m.kind == Monitor::Kind::safety && m.lts.is_error(m.lts.initial()));
    }
    for (std::size_t i = 0; i < spec_.fluents.size(); ++i)
      if (spec_.fluents[i].initially) t[np_ + nm_ + i / 32] |= std::uint32_t{1} << (i % 32);
    initial_ = t;
    if (error) {
      (void)error_state();
    } else {
      if (!symmetry_.empty()) symmetry_.canonicalise(t.data());
      (void)intern(t.data());
    }
  }

  [[nodiscard]] std::size_t num_states() const { return expanded_.size(); }
  [[nodiscard]] std::size_t num_moves() const { return edges_.size(); }
  [[nodiscard]] std::size_t num_expanded() const { return num_expanded_; }
  [[nodiscard]] bool frontier_empty() const { return num_expanded_ + (error_ != kNone ? 1 : 0) == expanded_.size(); }

  /// The frontier state to expand next (by distance estimate, then age), or kNone.
  StateId pop() {
    while (!queue_.empty()) {
      const auto s = static_cast<StateId>(~queue_.top() & 0xFFFFFFFFU);
      queue_.pop();
      if (!expanded_[s]) return s;  // states expanded out of turn (walk()) leave stale entries
    }
    return kNone;
  }
  [[nodiscard]] bool is_expanded(StateId s) const { return expanded_[s] != 0; }

  /// The frontier states the controller's strategy in `game` (solved as `sol`, the explored part
  /// with unexplored states winning) reaches from the initial state: at environment states every
  /// move, at controller states the move of least rank towards the current guarantee, ties to the
  /// target with the least distance estimate; states of `closed` (won within the explored part)
  /// end the walk. None: the initial state is won within the explored part or the strategy never
  /// leaves it.
  [[nodiscard]] std::vector<StateId> walk(const Game& game, const Gr1Solution& sol, const StateSet& closed) const {
    return follow(game, sol, closed, [&](StateId s, std::size_t m) {
      const auto& rank = sol.rank[m];
      StateId best = kNone;
      for (const auto& e : game.out(s)) {
        const StateId t = e.target;
        if (rank[t] == Gr1Solution::kInfinite) continue;
        if (best == kNone || rank[t] < rank[best] ||
            (rank[t] == rank[best] && distance_of(h_[t]) < distance_of(h_[best])))
          best = t;
      }
      return best;
    });
  }

  /// The frontier states reached from the initial state by every move at environment states and
  /// the move `choose(state, guarantee)` at controller states (kNone: none), counting guarantees
  /// met as the extracted controller does; states of `closed` end the walk.
  template <class Choose>
  [[nodiscard]] std::vector<StateId> follow(const Game& game, const Gr1Solution& sol, const StateSet& closed,
                                            const Choose& choose) const {
    const std::size_t k = sol.rank.size();
    const std::size_t n = game.num_states();
    const auto& goals = game.guarantees();
    auto next_memory = [&](StateId s, std::size_t m) { return goals.empty() ? m : goals[m].test(s) ? (m + 1) % k : m; };
    std::vector<StateId> reached;
    std::vector<std::uint8_t> seen;
    detail::assign_huge(seen, k * n, std::uint8_t{0});
    std::vector<std::pair<StateId, std::uint32_t>> stack;
    auto visit = [&](StateId s, std::size_t m) {
      std::uint8_t& v = seen[m * n + s];
      if (v) return;
      v = 1;
      if (closed.test(s)) return;  // won within the explored part already
      if (!expanded_[s]) {
        reached.push_back(s);
        return;
      }
      stack.emplace_back(s, static_cast<std::uint32_t>(m));
    };
    const StateId s0 = game.initial();
    visit(s0, next_memory(s0, 0));
    while (!stack.empty()) {
      const auto [s, m] = stack.back();
      stack.pop_back();
      if (game.owner(s) == Owner::environment) {
        for (const auto& e : game.out(s)) visit(e.target, next_memory(e.target, m));
        continue;
      }
      if (const StateId t = choose(s, m); t != kNone) visit(t, next_memory(t, m));
    }
    return reached;
  }

  /// The frontier states a guided search would expand next: like walk(), but at controller states
  /// the move of least value towards the current guarantee, where an unexplored state is worth its
  /// distance estimate, an explored guarantee state nothing, a controller state its cheapest move
  /// and an environment state its dearest (an AND-OR search's best partial solution, greedy: the
  /// length of the way is not counted, so the search goes deep), over the optimistic game's
  /// winning region; ties to the target of least estimate, then to the newest. Moves do not count,
  /// so a walk may loop inside the explored part: it can then return no frontier state (the caller
  /// walks by rank instead).
  [[nodiscard]] std::vector<StateId> guided_walk(const Game& game, const Gr1Solution& sol,
                                                 const StateSet& closed) const {
    const std::size_t k = sol.rank.size();
    const std::size_t n = game.num_states();
    const auto& goals = game.guarantees();
    constexpr std::uint32_t kInf = 0xFFFFFFFFU;
    std::vector<std::vector<std::uint32_t>> value(k);
    for (auto& v : value) detail::assign_huge(v, n, kInf);
    std::vector<std::uint32_t> pending;
    detail::assign_huge(pending, n, std::uint32_t{0});
    std::vector<std::pair<std::uint32_t, StateId>> sources;
    std::vector<StateId> settled;
    for (std::size_t j = 0; j < k; ++j) {
      auto& v = value[j];
      // Knuth's generalisation of Dijkstra to AND-OR graphs: a controller state is settled by its
      // first settled move, an environment state by its last. Moves cost nothing, so a settled
      // state takes its move's value: sources in order of value, each level closed depth first.
      sources.clear();
      for (StateId s = 0; s < n; ++s) {
        pending[s] = 0;
        if (!sol.winning.test(s)) continue;
        if (!expanded_[s]) {
          v[s] = distance_of(h_[s]);
        } else if (goals.empty() || goals[j].test(s)) {
          v[s] = 0;
        } else {
          pending[s] = game.owner(s) == Owner::environment ? static_cast<std::uint32_t>(game.out(s).size()) : 1;
          continue;
        }
        sources.emplace_back(v[s], s);
      }
      std::sort(sources.begin(), sources.end());
      for (const auto& [worth, source] : sources) {
        settled.push_back(source);
        while (!settled.empty()) {
          const StateId t = settled.back();
          settled.pop_back();
          for (StateId p : game.in(t)) {
            if (pending[p] == 0) continue;
            if (--pending[p] == 0 || game.owner(p) == Owner::controller) {
              pending[p] = 0;
              v[p] = worth;
              settled.push_back(p);
            }
          }
        }
      }
    }
    return follow(game, sol, closed, [&](StateId s, std::size_t m) {
      const auto& rank = sol.rank[m];
      const auto& v = value[m];
      StateId best = kNone;
      for (const auto& e : game.out(s)) {
        const StateId t = e.target;
        if (rank[t] == Gr1Solution::kInfinite) continue;
        if (best == kNone || v[t] < v[best] ||
            (v[t] == v[best] &&
             (distance_of(h_[t]) < distance_of(h_[best]) || (distance_of(h_[t]) == distance_of(h_[best]) && t > best))))
          best = t;
      }
      return best;
    });
  }

  /// Expands from `s` along the moves a guided search would take first: at a controller state the
  /// unexplored target of least estimate (its distance, then its summed waits, then the newest),
  /// at an environment state every
  /// unexplored target; depth first, until `goal` states are expanded.
  template <class ExpandOne>
  std::optional<std::string> deepen(StateId s, std::size_t goal, const ExpandOne& expand_one) {
    std::vector<StateId> stack{s};
    while (!stack.empty() && num_expanded_ < goal) {
      const StateId v = stack.back();
      stack.pop_back();
      if (expanded_[v]) continue;
      if (auto e = expand_one(v)) return e;
      const auto begin = edges_.begin() + static_cast<std::ptrdiff_t>(first_[v]);
      const auto end = begin + count_[v];
      if (owner_[v] == static_cast<std::uint8_t>(Owner::environment)) {
        for (auto it = end; it != begin;) {
          --it;
          if (!expanded_[it->target]) stack.push_back(it->target);
        }
      } else {
        StateId best = kNone;
        for (auto it = begin; it != end; ++it)
          if (!expanded_[it->target] && (best == kNone || h_[it->target] <= h_[best])) best = it->target;
        if (best != kNone) stack.push_back(best);
      }
    }
    return std::nullopt;
  }

  /// Generates the moves of frontier state `s`. Fails on a nondeterministic composition.
  std::optional<std::string> expand(StateId s) {
    const bool env = generate(arena_.data() + std::size_t{s} * width_);
    for (std::size_t c = 0; c < cand_.size(); ++c) {
      if (cand_[c].error) continue;
      if (!symmetry_.empty()) symmetry_.canonicalise(cand_tuples_.data() + c * width_);
      index_.prefetch(cand_tuples_.data() + c * width_);
    }
    const std::size_t begin = edges_.size();
    make_room(edges_, cand_.size());
    for (std::size_t c = 0; c < cand_.size(); ++c) {
      if (env && spec_.is_controllable(cand_[c].label)) continue;
      const StateId t = cand_[c].error ? error_state() : intern(cand_tuples_.data() + c * width_);
      edges_.push_back(Edge{cand_[c].label, t});
    }
    std::sort(edges_.begin() + static_cast<std::ptrdiff_t>(begin), edges_.end());
    edges_.erase(std::unique(edges_.begin() + static_cast<std::ptrdiff_t>(begin), edges_.end()), edges_.end());
    for (std::size_t k = begin + 1; k < edges_.size(); ++k)
      if (edges_[k].label == edges_[k - 1].label)
        return "action " + spec_.alphabet.name(edges_[k].label) + " leads to two different states";
    first_[s] = begin;
    count_[s] = static_cast<std::uint32_t>(edges_.size() - begin);
    owner_[s] = static_cast<std::uint8_t>(env ? Owner::environment : Owner::controller);
    expanded_[s] = 1;
    ++num_expanded_;
    if (num_states() >= 0xFFFFFFF0U) return "the game exceeds 2^32 states";
    return std::nullopt;
  }

  /// The moves on `labels` only from tuple `cur` into cand_ and cand_tuples_, as generate() gives
  /// them (all of them where a label is the hidden one, which several parts may take alone).
  void generate_on(const std::uint32_t* cur, const std::vector<LabelId>& labels) {
    if (std::find(labels.begin(), labels.end(), spec_.tau) != labels.end()) {
      (void)generate(cur);
      return;
    }
    cand_.clear();
    cand_tuples_.clear();
    std::copy_n(cur, width_, next_.begin());
    for (LabelId l : labels) {
      if (l >= participants_.size() || participants_[l].empty()) continue;
      bool error = false;
      if (join(cur, l, 0, error)) candidate(cur, l, error);
      for (auto j : participants_[l]) next_[j] = cur[j];
    }
  }

  /// Moves the participants of `l` from the `first`-th on in next_ (the caller restores them);
  /// whether each can, `error` set when one reaches its ERROR.
  bool join(const std::uint32_t* cur, LabelId l, std::size_t first, bool& error) {
    for (std::size_t r = first; r < participants_[l].size(); ++r) {
      const auto j = participants_[l][r];
      const StateId t = step_of(spec_.plant_parts[j], cur[j], l);
      if (t == kNone) return false;
      next_[j] = t;
      error = error || spec_.plant_parts[j].is_error(t);
    }
    return true;
  }

  /// The moves of the composition from tuple `cur` into cand_ and cand_tuples_ (the targets'
  /// tuples as they are, not made canonical); whether the environment has one there (the
  /// controller's moves then do not count).
  bool generate(const std::uint32_t* cur) {
    cand_.clear();
    cand_tuples_.clear();
    std::copy_n(cur, width_, next_.begin());
    for (std::uint32_t i = 0; i < np_; ++i) {
      const Lts& part = spec_.plant_parts[i];
      for (const auto& e : part.out(cur[i])) {
        const LabelId l = e.label;
        bool error = part.is_error(e.target);
        if (l != spec_.tau && participants_[l].size() > 1) {
          if (participants_[l][0] != i) continue;  // the first participant generates the move
          next_[i] = e.target;
          if (join(cur, l, 1, error)) candidate(cur, l, error);
          for (auto j : participants_[l]) next_[j] = cur[j];
          continue;
        }
        next_[i] = e.target;
        candidate(cur, l, error);
        next_[i] = cur[i];
      }
    }
    for (const auto& c : cand_)
      if (!spec_.is_controllable(c.label)) return true;
    return false;
  }

  /// The explored part as a game (without the tuples: see tuples()). Unexplored states are dead
  /// ends of the controller (it loses there) or, when `optimistic`, states where it wins (a
  /// controllable loop meeting every guarantee, on a label of its own after the alphabet's).
  [[nodiscard]] Game game(bool optimistic) const {
    const std::size_t n = num_states();
    Alphabet alphabet = spec_.alphabet;
    std::vector<bool> controllable = spec_.controllable;
    LabelId frontier = 0;
    if (optimistic) frontier = alphabet.intern("<unexplored>");
    controllable.resize(alphabet.size(), false);
    if (optimistic) controllable[frontier] = true;
    std::vector<std::string> a_names, g_names;
    for (const auto& a : spec_.assumptions) a_names.push_back(a.name);
    for (const auto& g : spec_.guarantees) g_names.push_back(g.name);
    std::vector<StateSet> a_sets(spec_.assumptions.size(), StateSet(n)), g_sets(spec_.guarantees.size(), StateSet(n));
    std::vector<std::uint8_t> owner;
    detail::assign_huge(owner, n, static_cast<std::uint8_t>(Owner::controller));
    StateSet error(n);
    std::vector<std::uint32_t> offsets;
    detail::assign_huge(offsets, n + 1, std::uint32_t{0});
    std::vector<Edge> edges;
    detail::reserve_huge(edges, edges_.size() + (optimistic ? n - num_expanded_ : 0));
    std::vector<std::uint64_t> valuation((spec_.fluents.size() + 63) / 64);
    for (StateId s = 0; s < n; ++s) {
      if (s == error_) {
        error.set(s);
      } else {
        const std::uint32_t* f = arena_.data() + std::size_t{s} * width_ + np_ + nm_;
        std::fill(valuation.begin(), valuation.end(), 0);
        for (std::size_t w = 0; w < fw_; ++w) valuation[w / 2] |= static_cast<std::uint64_t>(f[w]) << (32 * (w % 2));
        const bool open = !expanded_[s];
        for (std::size_t i = 0; i < a_sets.size(); ++i)
          if (spec_.assumptions[i].formula.evaluate(valuation)) a_sets[i].set(s);
        for (std::size_t j = 0; j < g_sets.size(); ++j)
          if ((open && optimistic) || spec_.guarantees[j].formula.evaluate(valuation)) g_sets[j].set(s);
        if (expanded_[s]) {
          owner[s] = owner_[s];
          edges.insert(edges.end(), edges_.begin() + static_cast<std::ptrdiff_t>(first_[s]),
                       edges_.begin() + static_cast<std::ptrdiff_t>(first_[s] + count_[s]));
        } else if (optimistic) {
          edges.push_back(Edge{frontier, s});
        }
      }
      offsets[s + 1] = static_cast<std::uint32_t>(edges.size());
    }
    return Game::from_csr(std::move(alphabet), std::move(controllable), 0, std::move(owner), std::move(error),
                          std::move(offsets), std::move(edges), std::move(a_sets), std::move(a_names),
                          std::move(g_sets), std::move(g_names));
  }

  /// The explored game with the tuples of its states (for explanations).
  [[nodiscard]] BuiltGame built(Game game) const {
    BuiltGame b;
    b.game = std::move(game);
    b.tuple_width = width_;
    b.plant_width = np_;
    b.tuples.assign(arena_.begin(), arena_.end());
    b.error_state = error_ == kNone ? static_cast<StateId>(num_states()) : error_;
    return b;
  }

  /// Moves of a play on the parts' own states beside the explored game: at real state x, which
  /// stands for explored state q in `frame` (member k of each class in q's tuple stands for member
  /// frame[k] in x), the explored moves on `labels` from q, taken on x: for each, the real action
  /// (kNone: no counterpart), the explored target, x's real target and its frame.
  struct Move {
    LabelId real = kNone;
    StateId target = kNone;
    std::vector<std::uint32_t> tuple, frame;
  };
  /// (The result is overwritten by the next call.)
  const std::vector<Move>& moves(const std::vector<std::uint32_t>& x, StateId q,
                                 const std::vector<std::uint32_t>& frame, const std::vector<LabelId>& labels) {
    auto& out = moves_;
    out.resize(labels.size());
    for (auto& m : out) {
      m.real = kNone;
      m.target = kNone;
    }
    auto& from = from_;
    from.resize(symmetry_.members());
    generate_on(arena_.data() + std::size_t{q} * width_, labels);
    const auto begin = edges_.begin() + static_cast<std::ptrdiff_t>(first_[q]);
    const auto end = begin + count_[q];
    for (std::size_t n = 0; n < labels.size(); ++n) {
      // A state's moves are sorted by label, one per label.
      const auto e = std::lower_bound(begin, end, labels[n], [](const Edge& a, LabelId l) { return a.label < l; });
      const StateId target = e != end && e->label == labels[n] ? e->target : kNone;
      for (std::size_t i = 0; i < cand_.size() && target != kNone; ++i) {
        if (cand_[i].label != labels[n]) continue;
        if (cand_[i].error != (target == error_)) break;
        out[n].target = target;
        out[n].frame = frame;
        if (cand_[i].error) break;
        // The target's frame: where its canonical form took each member.
        std::uint32_t* t = cand_tuples_.data() + i * width_;
        symmetry_.canonicalise(t, from.data());
        if (!std::equal(t, t + width_, arena_.data() + std::size_t{target} * width_)) {
          out[n].target = kNone;
          break;
        }
        for (std::size_t k = 0; k < from.size(); ++k) out[n].frame[k] = frame[from[k]];
        break;
      }
    }
    auto& real_labels = real_labels_;
    real_labels.clear();
    for (LabelId l : labels) real_labels.push_back(symmetry_.rename(l, frame));
    generate_on(x.data(), real_labels);
    for (std::size_t n = 0; n < labels.size(); ++n) {
      if (out[n].target == kNone) continue;
      const LabelId real = real_labels[n];
      for (std::size_t i = 0; i < cand_.size(); ++i) {
        if (cand_[i].label != real) continue;
        if (cand_[i].error == (out[n].target == error_)) {
          out[n].real = real;
          out[n].tuple.assign(cand_tuples_.data() + i * width_, cand_tuples_.data() + (i + 1) * width_);
        }
        break;
      }
    }
    return out;
  }

  /// The frame of the initial state: its tuple stands for explored state 0.
  [[nodiscard]] std::vector<std::uint32_t> initial_frame() const {
    std::vector<std::uint32_t> t = initial_, from(symmetry_.members());
    symmetry_.canonicalise(t.data(), from.data());
    return from;
  }

  /// The controller of the game explored over one state per class of symmetric states, on the
  /// parts' own states: from the initial state, each state x plays as the explored state q it
  /// stands for (in a frame of its classes' members, kept along each move): every environment
  /// move, or the controller's move of least rank from q, each renamed to x's members, with the
  /// guarantee counter as extract_controller() keeps it. Fails past `limit` states (then
  /// `over_limit`).
  Result<ExtractedController> unfold(const Game& game, const Gr1Solution& sol, const std::string& name,
                                     const std::vector<LabelId>& plant_alphabet, std::size_t limit, bool& over_limit) {
    over_limit = false;
    const std::size_t k = sol.rank.size();
    const auto& goals = game.guarantees();
    auto update = [&](StateId q, std::uint32_t m) -> std::uint32_t {
      if (goals.empty()) return 0;
      return goals[m].test(q) ? static_cast<std::uint32_t>((m + 1) % k) : m;
    };
    auto named = detail::controller_actions(game, plant_alphabet);
    if (!named) return Failure{named.reason()};
    auto& [actions, flags, to_local] = named.value();
    const std::size_t w = width_ + 1;  // the tuple, then the guarantee counter
    const std::size_t members = symmetry_.members();
    detail::MappedArray<std::uint32_t> states, frames;  // by controller state: tuple and counter; frame
    std::vector<StateId> stands_for;                    // by controller state: the explored state
    detail::BasicTupleIndex<detail::MappedArray<std::uint32_t>> index(states, w);
    std::vector<std::uint32_t> key(w);
    std::size_t count = 0;
    auto intern = [&](const std::vector<std::uint32_t>& t, std::uint32_t m, StateId q,
                      const std::vector<std::uint32_t>& frame) {
      std::copy_n(t.begin(), width_, key.begin());
      key[width_] = m;
      auto [id, fresh] = index.insert(key.data(), static_cast<StateId>(count));
      if (fresh) {
        states.append(key.data(), w);
        frames.append(frame.data(), members);
        stands_for.push_back(q);
        ++count;
      }
      return id;
    };
    const StateId q0 = game.initial();
    if (!sol.winning.test(q0)) return Failure{"the game is not realizable: no controller"};
    (void)intern(initial_, update(q0, 0), q0, initial_frame());
    LtsBuilder builder;
    for (LabelId l = 0; l < actions.size(); ++l) builder.add_label(l);
    std::size_t transitions = 0;
    std::vector<std::uint32_t> x(width_), frame(members);
    std::vector<LabelId> labels_out;
    for (std::size_t c = 0; c < count; ++c) {
      if (count > limit) {
        over_limit = true;
        return Failure{"the controller exceeds " + progress::grouped(limit) + " states"};
      }
      std::copy_n(states.data() + c * w, width_, x.begin());
      const std::uint32_t m = states.data()[c * w + width_];
      std::copy_n(frames.data() + c * members, members, frame.begin());
      const StateId q = stands_for[c];
      if (!expanded_[q] || !sol.winning.test(q)) return Failure{"internal: the strategy leaves the winning region"};
      labels_out.clear();
      if (owner_[q] == static_cast<std::uint8_t>(Owner::environment)) {
        for (std::uint64_t e = first_[q]; e < first_[q] + count_[q]; ++e) labels_out.push_back(edges_[e].label);
      } else {
        const auto& rank = sol.rank[m];
        const Edge* best = nullptr;
        for (const auto& e : game.out(q))
          if (rank[e.target] != Gr1Solution::kInfinite && (!best || rank[e.target] < rank[best->target])) best = &e;
        if (!best) return Failure{"internal: no winning move at a controller state"};
        labels_out.push_back(best->label);
      }
      for (const Move& mv : moves(x, q, frame, labels_out)) {
        if (mv.real == kNone || to_local[mv.real] == detail::kNotAnAction)
          return Failure{"internal: a move of the strategy has no counterpart on the parts' own states"};
        if (!sol.winning.test(mv.target)) return Failure{"internal: the strategy leaves the winning region"};
        const StateId t = intern(mv.tuple, update(mv.target, m), mv.target, mv.frame);
        builder.add_transition(static_cast<StateId>(c), to_local[mv.real], t);
        ++transitions;
      }
    }
    builder.ensure_states(count);
    builder.set_initial(0);
    ExtractedController result;
    result.states = count;
    result.transitions = transitions;
    auto made = Controller::make(name, std::move(actions), std::move(flags), std::move(builder).build());
    if (!made) return Failure{made.reason()};
    result.controller = std::move(made).value();
    return result;
  }

  /// Replays a play of the game explored over the classes of symmetric states (`trace`, then
  /// `cycle` forever: action names of the explored moves) on the parts' own states, its actions
  /// renamed to the members they are taken by there: the cycle repeated until the parts' states
  /// repeat (a class's members may come back permuted), at most `max_rounds` times. False when
  /// it does not close within them.
  bool lift(std::vector<std::string>& trace, std::vector<std::string>& cycle, std::size_t max_rounds) {
    std::vector<std::uint32_t> x = initial_, frame = initial_frame();
    StateId q = 0;
    auto move = [&](const std::string& name) -> std::optional<std::string> {
      const auto l = spec_.alphabet.find(name);
      if (!l || q == error_ || !expanded_[q]) return std::nullopt;
      Move mv = moves(x, q, frame, {*l}).front();
      if (mv.real == kNone) return std::nullopt;
      q = mv.target;
      if (q != error_) {
        x = std::move(mv.tuple);
        frame = std::move(mv.frame);
      }
      return spec_.alphabet.name(mv.real);
    };
    std::vector<std::string> lifted_trace, lifted_cycle;
    for (const auto& a : trace) {
      auto r = move(a);
      if (!r) return false;
      lifted_trace.push_back(std::move(*r));
    }
    if (!cycle.empty()) {
      const std::vector<std::uint32_t> start = x;
      bool closed = false;
      for (std::size_t round = 0; round < max_rounds && !closed; ++round) {
        for (const auto& a : cycle) {
          auto r = move(a);
          if (!r) return false;
          lifted_cycle.push_back(std::move(*r));
        }
        closed = x == start;
      }
      if (!closed) return false;
    }
    trace = std::move(lifted_trace);
    cycle = std::move(lifted_cycle);
    return true;
  }

  [[nodiscard]] std::size_t memory_bytes() const {
    return arena_.capacity() * 4 + edges_.capacity() * sizeof(Edge) + first_.capacity() * 8 + count_.capacity() * 4 +
           expanded_.capacity() * 2 + h_.capacity() * 4 + queue_.size() * 8 + distance_bytes_;
  }

 private:
  struct Candidate {
    LabelId label;
    bool error;
  };

  /// Records the move on `l` to next_ (parts set by the caller) with the monitors and fluents.
  void candidate(const std::uint32_t* cur, LabelId l, bool error) {
    for (auto k : monitors_of_[l]) {
      const auto& m = spec_.monitors[k];
      const StateId t = step_of(m.lts, cur[np_ + k], l);
      if (t == kNone) return restore_monitors(cur, l);  // the monitor does not allow it here
      next_[np_ + k] = t;
      if (m.lts.is_error(t)) {
        if (m.kind == Monitor::Kind::constraint) return restore_monitors(cur, l);
        error = true;
      }
    }
    if (effects_.touches[l])
      for (std::size_t w = 0; w < fw_; ++w)
        next_[np_ + nm_ + w] = (cur[np_ + nm_ + w] & ~effects_.clear[l * fw_ + w]) | effects_.set[l * fw_ + w];
    cand_.push_back(Candidate{l, error});
    cand_tuples_.insert(cand_tuples_.end(), next_.begin(), next_.end());
    restore_monitors(cur, l);
  }
  void restore_monitors(const std::uint32_t* cur, LabelId l) {
    for (auto k : monitors_of_[l]) next_[np_ + k] = cur[np_ + k];
    for (std::size_t w = 0; w < fw_; ++w) next_[np_ + nm_ + w] = cur[np_ + nm_ + w];
  }

  StateId add_state() {
    const auto id = static_cast<StateId>(expanded_.size());
    expanded_.push_back(0);
    owner_.push_back(0);
    h_.push_back(0);
    first_.push_back(0);
    count_.push_back(0);
    return id;
  }

  StateId intern(const std::uint32_t* tuple) {
    auto [id, fresh] = index_.insert(tuple, static_cast<StateId>(expanded_.size()));
    if (fresh) {
      arena_.append(tuple, width_);
      (void)add_state();
      const std::uint32_t h = estimate(tuple);
      h_[id] = h;
      queue_.push(~((std::uint64_t{distance_of(h)} << 32) | id));  // pop() takes the largest: least h, then oldest
    }
    return id;
  }

  StateId error_state() {
    if (error_ == kNone) {
      error_ = add_state();
      expanded_[error_] = 1;  // ERROR has no moves to generate
      arena_.append(width_, 0xFFFFFFFFU);
    }
    return error_;
  }

  /// The estimate of a state (0 without goals): its distance to a goal action and the waits of
  /// that action's parts summed (see distance_of()). Frontier states are expanded least distance
  /// first, then oldest first; deepen() also reads the waits.
  [[nodiscard]] std::uint32_t estimate(const std::uint32_t* tuple) const {
    if (goals_.empty()) return 0;
    constexpr std::uint32_t kSumCap = 0xFFFEU;
    std::uint32_t h = (kFar << 16) | kSumCap;
    for (const auto& g : goals_) {
      std::uint32_t d = 0, waits = 0;
      for (std::size_t r = 0; r < g.size() && (d << 16) <= h; ++r) {
        const GoalPart& part = g[r];
        const StateId s = tuple[part.part];
        std::uint32_t local = part.distance[s];
        std::uint32_t wait = 0;
        if (local < kFar && !part.wait_offsets.empty()) {
          for (std::uint32_t w = part.wait_offsets[s]; w < part.wait_offsets[s + 1]; ++w) {
            const Wait& x = waits_[part.waits[w].wait];
            const std::uint32_t ready = x.distance[tuple[x.part]], at = part.waits[w].at;
            if (ready > at) wait = std::max(wait, ready - at);
          }
          local = std::min(kFar, local + wait);
        }
        d = std::max(d, local);
        waits = std::min(kSumCap, waits + wait);
      }
      h = std::min(h, (d << 16) | waits);
    }
    return h;
  }

  /// Part `i`'s fewest moves (alone) from each of its states to a state offering `l` (a move into
  /// the part's ERROR is not an offer); with `next`, the label of each state's first move on such a
  /// way and its target (kNone where there is none).
  /// Predecessors of each part's states (built on first use, while preparing the distances).
  struct Predecessors {
    std::vector<std::vector<StateId>> of;
    std::vector<std::vector<std::uint32_t>> offsets;
  };
  std::vector<std::uint16_t> offer_distance(Predecessors& pred, std::uint32_t i, LabelId l, std::vector<Edge>* next) {
    const Lts& p = spec_.plant_parts[i];
    auto& offsets = pred.offsets[i];
    auto& of = pred.of[i];
    if (offsets.empty()) detail::build_predecessors(p.num_states(), p.offsets(), p.edges(), offsets, of);
    std::vector<std::uint16_t> d(p.num_states(), static_cast<std::uint16_t>(kFar));
    if (next) next->assign(p.num_states(), Edge{kNone, kNone});
    std::vector<StateId> queue;
    for (StateId s = 0; s < p.num_states(); ++s)
      if (const StateId t = step_of(p, s, l); t != kNone && !p.is_error(t)) {
        d[s] = 0;
        queue.push_back(s);
      }
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const StateId v = queue[q];
      for (std::uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) {
        const StateId u = of[k];
        if (d[u] != kFar || std::uint32_t{d[v]} + 1 >= kFar) continue;
        d[u] = static_cast<std::uint16_t>(d[v] + 1);
        queue.push_back(u);
        if (next)
          for (const auto& e : p.out(u))
            if (e.target == v) {
              (*next)[u] = e;
              break;
            }
      }
    }
    distance_bytes_ += d.size() * 2;
    return d;
  }

  /// For each action that can make a liveness goal true: per part that synchronises on it, the
  /// fewest moves of that part (alone) to a state offering it (a move into the part's ERROR is not
  /// an offer), and the waits on that way: the actions of the way that other parts share, each
  /// with those parts' own distances to offering it. A part's distance is its moves plus its
  /// longest wait, read in the current state of the parts it waits for; a state's estimate is, over
  /// the goal actions, the least of the largest of its parts' distances (one level deep: the parts
  /// waited for are read alone; the first kWaitHorizon moves of each way are read).
  void prepare_distances() {
    std::vector<std::uint8_t> polarity;
    for (const auto& g : spec_.guarantees) g.formula.polarities(polarity);
    std::vector<LabelId> actions;
    for (std::size_t i = 0; i < polarity.size(); ++i) {
      if (polarity[i] & 1U)
        actions.insert(actions.end(), spec_.fluents[i].initiating.begin(), spec_.fluents[i].initiating.end());
      if (polarity[i] & 2U)
        actions.insert(actions.end(), spec_.fluents[i].terminating.begin(), spec_.fluents[i].terminating.end());
    }
    std::sort(actions.begin(), actions.end());
    actions.erase(std::unique(actions.begin(), actions.end()), actions.end());
    std::size_t cells = 0;
    for (LabelId l : actions) {
      if (l >= participants_.size()) continue;
      for (auto i : participants_[l]) cells += spec_.plant_parts[i].num_states();
    }
    if (actions.empty() || cells > (std::size_t{1} << 26)) return;  // no goal, or too costly to guide
    Predecessors pred{std::vector<std::vector<StateId>>(np_), std::vector<std::vector<std::uint32_t>>(np_)};
    std::map<std::pair<std::uint32_t, LabelId>, std::uint32_t> wait_of;  // (part, action) -> waits_
    std::size_t wait_cells = 0;
    constexpr std::size_t kWaitBudget = std::size_t{1} << 25;  // distances and waits, in entries
    constexpr std::uint32_t kWaitHorizon = 64;  // the moves of a way read for waits (each state walks its way)
    std::vector<Edge> next;
    for (LabelId l : actions) {
      if (l >= participants_.size() || participants_[l].empty()) continue;  // the plant never takes it
      Goal g;
      for (auto i : participants_[l]) {
        const Lts& p = spec_.plant_parts[i];
        GoalPart part{i, offer_distance(pred, i, l, &next), {0}, {}};
        const auto& d = part.distance;
        bool within = true;
        for (StateId s = 0; s < p.num_states() && within; ++s) {
          const std::size_t first = part.waits.size();
          for (StateId v = s;
               d[v] != 0 && d[v] != kFar && next[v].target != kNone && std::uint32_t{d[s]} - d[v] < kWaitHorizon;) {
            const LabelId a = next[v].label;
            if (a != spec_.tau && participants_[a].size() > 1)
              for (auto j : participants_[a]) {
                if (j == i) continue;
                auto [it, fresh] = wait_of.try_emplace({j, a}, static_cast<std::uint32_t>(waits_.size()));
                if (fresh) {
                  wait_cells += spec_.plant_parts[j].num_states();
                  waits_.push_back(Wait{j, offer_distance(pred, j, a, nullptr)});
                }
                const auto begin = part.waits.begin() + static_cast<std::ptrdiff_t>(first);
                if (std::none_of(begin, part.waits.end(), [&](const WaitRef& r) { return r.wait == it->second; }))
                  part.waits.push_back(WaitRef{it->second, static_cast<std::uint16_t>(d[s] - d[v])});
              }
            v = next[v].target;
          }
          part.wait_offsets.push_back(static_cast<std::uint32_t>(part.waits.size()));
          within = part.waits.size() + wait_cells <= kWaitBudget;
        }
        if (within && !part.waits.empty()) {
          distance_bytes_ += part.wait_offsets.size() * 4 + part.waits.size() * sizeof(WaitRef);
        } else {  // the part's own moves alone
          part.wait_offsets.clear();
          part.waits.clear();
        }
        g.push_back(std::move(part));
      }
      goals_.push_back(std::move(g));
    }
  }
  struct WaitRef {
    std::uint32_t wait;  ///< into waits_
    std::uint16_t at;    ///< the moves of the way before the action waited on
  };
  /// A part that synchronises on a goal action: its distance to offering it, by its state, and
  /// the waits on the way of each state (wait_offsets by state into waits; empty: none read).
  struct GoalPart {
    std::uint32_t part;
    std::vector<std::uint16_t> distance;
    std::vector<std::uint32_t> wait_offsets;
    std::vector<WaitRef> waits;
  };
  using Goal = std::vector<GoalPart>;
  struct Wait {
    std::uint32_t part;
    std::vector<std::uint16_t> distance;  ///< by the part's state, to offering the action waited on
  };

  const GameSpec& spec_;
  std::size_t np_, nm_, fw_, width_;
  detail::Symmetry symmetry_;
  std::vector<std::uint32_t> initial_;  ///< the initial state's tuple (before it is made canonical)
  std::vector<std::vector<std::uint32_t>> participants_, monitors_of_;
  std::vector<Goal> goals_;
  std::vector<Wait> waits_;
  std::size_t distance_bytes_ = 0;

  detail::MappedArray<std::uint32_t> arena_;  ///< the tuples, width_ words per state
  detail::BasicTupleIndex<detail::MappedArray<std::uint32_t>> index_;
  detail::FluentEffects effects_;
  std::vector<std::uint8_t> expanded_, owner_;
  std::vector<std::uint32_t> h_;
  std::vector<std::uint64_t> first_;
  std::vector<std::uint32_t> count_;
  std::vector<Edge> edges_;
  std::priority_queue<std::uint64_t> queue_;
  StateId error_ = kNone;
  std::size_t num_expanded_ = 0;

  std::vector<std::uint32_t> next_ = std::vector<std::uint32_t>(width_);
  std::vector<Candidate> cand_;
  std::vector<std::uint32_t> cand_tuples_;
  std::vector<Move> moves_;  ///< moves()'s result, its buffers kept from call to call
  std::vector<std::uint32_t> from_;
  std::vector<LabelId> real_labels_;
};

}  // namespace

Result<SynthesisOutcome> synthesise_on_the_fly(const GameSpec& spec, const SynthesisOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  if (spec.plant_parts.empty()) return Failure{"synthesis on the fly needs the plant's parts"};
  if (auto e = detail::check_spec(spec)) return Failure{*e};
  for (std::size_t i = 0; i < spec.plant_parts.size(); ++i)
    if (is_nondeterministic(spec.plant_parts[i]))
      return Failure{"plant part " + std::to_string(i + 1) + " is nondeterministic"};
  for (const auto& m : spec.monitors)
    if (is_nondeterministic(m.lts)) return Failure{"monitor " + m.name + " is nondeterministic"};

  SynthesisOutcome out;
  out.strategy = "on-the-fly";
  const auto t0 = Clock::now();
  double solve_seconds = 0;
  Exploration x(spec, options.guided, options.symmetry);
  x.start();
  const std::size_t limit = options.max_states ? options.max_states : std::size_t{0xFFFFFFF0U};
  std::optional<Game> decided;
  std::optional<Gr1Solution> solution;
  progress::Activity activity("exploring the game on the fly");
  auto expand = [&](StateId s) -> std::optional<std::string> {
    if (auto e = x.expand(s)) return "nondeterministic composition: " + *e;
    activity.update(x.num_states());
    if (options.progress && (x.num_expanded() & 0xFFFFF) == 0) options.progress("explore", x.num_expanded());
    if (x.num_states() > limit) return "the game exceeds " + progress::grouped(limit) + " states";
    return std::nullopt;
  };
  std::size_t solved_states = 0;  // summed over the games solved so far
  auto timed_solve = [&](const Game& g) {
    const auto s0 = Clock::now();
    ++out.game_solves;
    solved_states += g.num_states();
    Gr1Solution sol = solve_gr1(g);
    solve_seconds += seconds(s0, Clock::now());
    return sol;
  };
  // Rounds: solve the explored part with unexplored states winning. When the initial state loses
  // there, it loses. Otherwise the strategy of that game either stays in the explored part (then it
  // wins: the explored game with unexplored states losing is solved for the controller) or reaches
  // unexplored states: those are expanded (guided: the best partial solution's, each deepened
  // along the moves a guided search takes first), then more frontier states best first, so that
  // each round grows the explored part by at least an eighth (the rounds' solves then cost a few
  // times the last one).
  while (!decided) {
    if (x.frontier_empty()) {
      Game whole = x.game(false);
      solution = timed_solve(whole);
      decided = std::move(whole);
      break;
    }
    Game pessimistic = x.game(false);
    Gr1Solution won = timed_solve(pessimistic);
    if (won.realizable(pessimistic)) {
      solution = std::move(won);
      decided = std::move(pessimistic);
      break;
    }
    std::vector<StateId> focus;
    {
      Game optimistic = x.game(true);
      Gr1Solution sol = timed_solve(optimistic);
      if (!sol.realizable(optimistic)) {
        solution = std::move(sol);
        decided = std::move(optimistic);
        break;
      }
      if (options.guided) focus = x.guided_walk(optimistic, sol, won.winning);
      if (focus.empty()) focus = x.walk(optimistic, sol, won.winning);
    }
    if (focus.empty()) return Failure{"internal: the explored part is neither won nor lost, with nothing to explore"};
    // With options.focus_work, only the strategy's frontier while the solves so far are cheap.
    const bool grow = options.focus_work == 0 || solved_states > options.focus_work * x.num_states();
    const std::size_t goal = x.num_expanded() + std::max(focus.size(), grow ? x.num_expanded() / 8 : 0);
    if (options.guided) {  // the growth shared among the frontier states reached, each deepened
      const std::size_t share = std::max<std::size_t>(1, (goal - x.num_expanded()) / focus.size());
      for (StateId s : focus)
        if (!x.is_expanded(s))
          if (auto e = x.deepen(s, std::min(goal, x.num_expanded() + share), expand)) return Failure{*e};
    }
    for (StateId s : focus)
      if (!x.is_expanded(s))
        if (auto e = expand(s)) return Failure{*e};
    while (x.num_expanded() < goal) {
      const StateId s = x.pop();
      if (s == kNone) break;
      if (auto e = expand(s)) return Failure{*e};
    }
  }
  const Game& game = *decided;
  out.game_states = x.num_states();
  out.game_transitions = x.num_moves();
  out.states_expanded = x.num_expanded();
  out.game_bytes = x.memory_bytes() + decided->memory_bytes();
  out.solver_rounds = solution->outer_rounds;
  out.solver_iterations = solution->inner_iterations;
  out.realizable = solution->realizable(game);
  out.solve_seconds = solve_seconds;
  out.build_seconds = seconds(t0, Clock::now()) - solve_seconds;
  out.symmetry = x.symmetry().describe();
  const auto t2 = Clock::now();
  if (!out.realizable) {
    Unrealizability u = explain_unrealizable(x.built(std::move(*decided)), *solution, &spec);
    // Over the classes of symmetric states, the play is replayed on the parts' own states; where
    // its cycle does not close there, explored again without symmetry.
    if (!out.symmetry.empty() && !x.lift(u.trace, u.cycle, 1024)) {
      SynthesisOptions plain = options;
      plain.symmetry = false;
      auto again = synthesise_on_the_fly(spec, plain);
      if (!again) return again;
      if (again.value().realizable)
        return Failure{"internal: the classes of symmetric states (" + out.symmetry + ") lose, every state wins"};
      again.value().symmetry = out.symmetry;  // the answer found first over the classes
      return again;
    }
    out.explanation = std::move(u);
    // The requirements to blame, each smaller game on the fly too (within a few times this one).
    if (options.diagnose && out.game_states <= 1'000'000)
      out.explanation->culprits = diagnose_unrealizable(
          spec, 64, std::min<std::size_t>(1'000'000, std::max<std::size_t>(200'000, 4 * out.game_states)));
    return out;
  }
  std::vector<LabelId> plant_alphabet;
  for (const auto& p : spec.plant_parts)
    plant_alphabet.insert(plant_alphabet.end(), p.alphabet().begin(), p.alphabet().end());
  if (!x.symmetry().empty()) {
    bool over_limit = false;
    const std::size_t max_controller = options.max_controller_states ? options.max_controller_states : kUnfoldLimit;
    auto unfolded = x.unfold(game, *solution, spec.name, plant_alphabet, max_controller, over_limit);
    if (!unfolded && !over_limit) return Failure{unfolded.reason()};
    auto reduced = extract_controller(game, *solution, spec.name, plant_alphabet);
    if (!reduced) return Failure{reduced.reason()};
    out.symmetric_controller_states = reduced.value().states;
    if (!unfolded) {
      out.note = "the controller has more than " + progress::grouped(max_controller) +
                 " states (not built); over one state per class of symmetric states (" + out.symmetry + ") it has " +
                 progress::grouped(out.symmetric_controller_states);
    } else {
      out.controller_states = unfolded.value().states;
      out.controller_transitions = unfolded.value().transitions;
      out.controller = std::move(unfolded.value().controller);
      if (options.verify) out.verification = verify(spec, *out.controller);
    }
    out.extract_seconds = seconds(t2, Clock::now());
    return out;
  }
  if (auto e = detail::add_controller(out, game, *solution, spec, plant_alphabet, options.verify)) return Failure{*e};
  out.extract_seconds = seconds(t2, Clock::now());
  return out;
}

}  // namespace ama::synthesis
