#include "ama/synthesis/game.hpp"

#include <algorithm>
#include <stdexcept>

#include "ama/common/progress.hpp"
#include "game_detail.hpp"
#include "huge_pages.hpp"

namespace ama::synthesis {
namespace {

void sort_row(std::vector<Edge>& edges, std::size_t begin) {
  std::sort(edges.begin() + static_cast<std::ptrdiff_t>(begin), edges.end());
  edges.erase(std::unique(edges.begin() + static_cast<std::ptrdiff_t>(begin), edges.end()), edges.end());
}

}  // namespace

void detail::build_predecessors(std::size_t n, const std::vector<std::uint32_t>& offsets,
                                const std::vector<Edge>& edges, std::vector<std::uint32_t>& pred_offsets,
                                std::vector<StateId>& pred) {
  detail::assign_huge(pred_offsets, n + 1, std::uint32_t{0});
  for (const auto& e : edges) ++pred_offsets[e.target + 1];
  for (std::size_t s = 0; s < n; ++s) pred_offsets[s + 1] += pred_offsets[s];
  detail::reserve_huge(pred, edges.size());
  pred.resize(edges.size());
  std::vector<std::uint32_t> fill(pred_offsets.begin(), pred_offsets.end() - 1);
  for (std::size_t s = 0; s < n; ++s)
    for (std::uint32_t k = offsets[s]; k < offsets[s + 1]; ++k) pred[fill[edges[k].target]++] = static_cast<StateId>(s);
}

std::size_t Game::memory_bytes() const {
  std::size_t b = owner_.capacity() + error_.memory_bytes() + offsets_.capacity() * 4 +
                  edges_.capacity() * sizeof(Edge) + pred_offsets_.capacity() * 4 + pred_.capacity() * sizeof(StateId);
  for (const auto& s : assumptions_) b += s.memory_bytes();
  for (const auto& s : guarantees_) b += s.memory_bytes();
  return b;
}

Game Game::from_csr(Alphabet alphabet, std::vector<bool> controllable, StateId initial, std::vector<std::uint8_t> owner,
                    StateSet error, std::vector<std::uint32_t> offsets, std::vector<Edge> edges,
                    std::vector<StateSet> assumptions, std::vector<std::string> assumption_names,
                    std::vector<StateSet> guarantees, std::vector<std::string> guarantee_names) {
  const std::size_t n = owner.size();
  if (n == 0) throw std::invalid_argument("game has no states");
  if (initial >= n) throw std::invalid_argument("game initial state out of range");
  if (offsets.size() != n + 1 || offsets[0] != 0 || offsets[n] != edges.size() || error.size() != n)
    throw std::invalid_argument("game arrays of inconsistent sizes");
  if (assumptions.size() != assumption_names.size() || guarantees.size() != guarantee_names.size())
    throw std::invalid_argument("game state sets and names differ in number");
  for (const auto* sets : {&assumptions, &guarantees})
    for (const auto& set : *sets)
      if (set.size() != n) throw std::invalid_argument("game state set of the wrong size");
  for (std::size_t s = 0; s < n; ++s) {
    if (offsets[s] > offsets[s + 1]) throw std::invalid_argument("game offsets decrease");
    if (error.test(s) && offsets[s] != offsets[s + 1]) throw std::invalid_argument("ERROR state has moves");
    for (std::uint32_t k = offsets[s]; k < offsets[s + 1]; ++k) {
      if (edges[k].target >= n) throw std::invalid_argument("game move endpoint out of range");
      if (k > offsets[s] && !(edges[k - 1] < edges[k])) throw std::invalid_argument("game row not sorted");
    }
  }
  Game g;
  g.initial_ = initial;
  g.owner_ = std::move(owner);
  g.error_ = std::move(error);
  g.offsets_ = std::move(offsets);
  g.edges_ = std::move(edges);
  detail::build_predecessors(n, g.offsets_, g.edges_, g.pred_offsets_, g.pred_);
  g.assumptions_ = std::move(assumptions);
  g.assumption_names_ = std::move(assumption_names);
  g.guarantees_ = std::move(guarantees);
  g.guarantee_names_ = std::move(guarantee_names);
  g.alphabet_ = std::move(alphabet);
  g.controllable_ = std::move(controllable);
  g.controllable_.resize(g.alphabet_.size(), false);
  return g;
}

GameBuilder::GameBuilder(Alphabet alphabet, std::vector<bool> controllable, std::vector<std::string> assumption_names,
                         std::vector<std::string> guarantee_names)
    : alphabet_(std::move(alphabet)),
      controllable_(std::move(controllable)),
      assumption_names_(std::move(assumption_names)),
      guarantee_names_(std::move(guarantee_names)),
      assumption_marks_(assumption_names_.size()),
      guarantee_marks_(guarantee_names_.size()) {}

StateId GameBuilder::add_state(Owner owner, bool error) {
  const auto s = static_cast<StateId>(owner_.size());
  owner_.push_back(static_cast<std::uint8_t>(owner));
  if (error) errors_.push_back(s);
  return s;
}

void GameBuilder::add_move(StateId from, LabelId label, StateId to) { moves_.push_back({from, label, to}); }

void GameBuilder::mark_assumption(std::size_t i, StateId s) { assumption_marks_.at(i).push_back(s); }
void GameBuilder::mark_guarantee(std::size_t j, StateId s) { guarantee_marks_.at(j).push_back(s); }

Game GameBuilder::build() && {
  const std::size_t n = owner_.size();
  if (n == 0) throw std::invalid_argument("game has no states");
  if (initial_ >= n) throw std::invalid_argument("game initial state out of range");
  Game g;
  g.initial_ = initial_;
  g.owner_ = std::move(owner_);
  g.error_ = StateSet(n);
  for (auto s : errors_) g.error_.set(s);
  g.offsets_.assign(n + 1, 0);
  for (const auto& m : moves_) {
    if (m.from >= n || m.to >= n) throw std::invalid_argument("game move endpoint out of range");
    if (g.error_.test(m.from)) throw std::invalid_argument("ERROR state has moves");
    ++g.offsets_[m.from + 1];
  }
  for (std::size_t s = 0; s < n; ++s) g.offsets_[s + 1] += g.offsets_[s];
  std::vector<Edge> edges(moves_.size());
  {
    std::vector<std::uint32_t> fill(g.offsets_.begin(), g.offsets_.end() - 1);
    for (const auto& m : moves_) edges[fill[m.from]++] = Edge{m.label, m.to};
  }
  std::vector<std::uint32_t> offsets(n + 1, 0);
  g.edges_.reserve(edges.size());
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t begin = g.edges_.size();
    g.edges_.insert(g.edges_.end(), edges.begin() + g.offsets_[s], edges.begin() + g.offsets_[s + 1]);
    sort_row(g.edges_, begin);
    offsets[s + 1] = static_cast<std::uint32_t>(g.edges_.size());
  }
  g.offsets_ = std::move(offsets);
  detail::build_predecessors(n, g.offsets_, g.edges_, g.pred_offsets_, g.pred_);
  for (auto& marks : assumption_marks_) {
    StateSet set(n);
    for (auto s : marks) set.set(s);
    g.assumptions_.push_back(std::move(set));
  }
  for (auto& marks : guarantee_marks_) {
    StateSet set(n);
    for (auto s : marks) set.set(s);
    g.guarantees_.push_back(std::move(set));
  }
  g.assumption_names_ = std::move(assumption_names_);
  g.guarantee_names_ = std::move(guarantee_names_);
  g.alphabet_ = std::move(alphabet_);
  g.controllable_ = std::move(controllable_);
  return g;
}

GameStateInfo BuiltGame::info(const GameSpec& spec, StateId s) const {
  GameStateInfo info;
  if (s == error_state || tuple_width == 0) return info;
  const std::uint32_t* t = tuples.data() + static_cast<std::size_t>(s) * tuple_width;
  info.plant = t[0];
  if (!spec.plant_parts.empty()) info.parts.assign(t, t + plant_width);
  for (std::size_t k = 0; k < spec.monitors.size(); ++k) info.monitors.push_back(t[plant_width + k]);
  const std::uint32_t* f = t + plant_width + spec.monitors.size();
  for (std::size_t i = 0; i < spec.fluents.size(); ++i) info.fluents.push_back((f[i / 32] >> (i % 32)) & 1U);
  return info;
}

std::size_t BuiltGame::memory_bytes() const { return game.memory_bytes() + tuples.capacity() * 4; }

std::optional<std::string> detail::check_spec(const GameSpec& spec) {
  const std::size_t labels = spec.alphabet.size();
  auto check_lts = [&](const Lts& lts, const std::string& what) -> std::optional<std::string> {
    if (lts.num_states() == 0) return what + " has no states";
    for (const auto& e : lts.edges())
      if (e.label >= labels) return what + " uses label id " + std::to_string(e.label) + " outside the alphabet";
    for (auto l : lts.alphabet())
      if (l >= labels) return what + " uses label id " + std::to_string(l) + " outside the alphabet";
    return std::nullopt;
  };
  if (spec.plant_parts.empty()) {
    if (auto e = check_lts(spec.plant, "plant")) return e;
  }
  for (std::size_t i = 0; i < spec.plant_parts.size(); ++i)
    if (auto e = check_lts(spec.plant_parts[i], "plant part " + std::to_string(i + 1))) return e;
  for (const auto& m : spec.monitors)
    if (auto e = check_lts(m.lts, "monitor " + m.name)) return e;
  for (const auto& f : spec.fluents) {
    std::vector<char> init(labels, 0);
    for (auto l : f.initiating) {
      if (l >= labels) return "fluent " + f.name + " uses a label outside the alphabet";
      init[l] = 1;
    }
    for (auto l : f.terminating) {
      if (l >= labels) return "fluent " + f.name + " uses a label outside the alphabet";
      if (init[l])
        return "fluent " + f.name + ": action " + spec.alphabet.name(l) + " both initiates and terminates it";
    }
  }
  for (const auto* list : {&spec.assumptions, &spec.guarantees})
    for (const auto& a : *list)
      if (a.formula.fluent_bound() > spec.fluents.size()) return "formula " + a.name + " names an unknown fluent";
  return std::nullopt;
}

Result<BuiltGame> build_game(const GameSpec& spec, const ProgressFn& progress) {
  if (auto e = detail::check_spec(spec)) return Failure{*e};
  if (!spec.plant_parts.empty()) return Failure{"the plant is given as parts: synthesise it on the fly"};
  const std::size_t labels = spec.alphabet.size();
  const std::size_t nm = spec.monitors.size();
  const std::size_t fluent_words32 = (spec.fluents.size() + 31) / 32;
  const std::size_t width = 1 + nm + fluent_words32;
  const std::size_t fluent_words64 = (spec.fluents.size() + 63) / 64;

  const detail::FluentEffects effects(spec);
  // Which monitors synchronise on each label.
  std::vector<std::vector<std::uint32_t>> monitors_of(labels);
  for (std::size_t k = 0; k < nm; ++k)
    for (auto l : spec.monitors[k].lts.alphabet()) monitors_of[l].push_back(static_cast<std::uint32_t>(k));

  BuiltGame built;
  built.tuple_width = width;
  auto& arena = built.tuples;
  detail::TupleIndex index(arena, width);
  constexpr StateId kNoError = 0xFFFFFFFFU;
  StateId error_id = kNoError;
  std::size_t num_states = 0;

  // Initial tuple.
  {
    arena.resize(width, 0);
    arena[0] = spec.plant.initial();
    for (std::size_t k = 0; k < nm; ++k) arena[1 + k] = spec.monitors[k].lts.initial();
    for (std::size_t i = 0; i < spec.fluents.size(); ++i)
      if (spec.fluents[i].initially) arena[1 + nm + i / 32] |= std::uint32_t{1} << (i % 32);
    std::vector<std::uint32_t> first(arena.begin(), arena.end());
    (void)index.insert(first.data(), 0);
    num_states = 1;
    bool initial_error = spec.plant.is_error(spec.plant.initial());
    for (std::size_t k = 0; k < nm; ++k)
      if (spec.monitors[k].kind == Monitor::Kind::safety && spec.monitors[k].lts.is_error(arena[1 + k]))
        initial_error = true;
    if (initial_error) error_id = 0;
  }

  Game& g = built.game;
  // The plant's size is a fair first guess of the game's: it saves most regrowth copies.
  {
    const std::size_t guess_states = std::min<std::size_t>(spec.plant.num_states(), std::size_t{1} << 26);
    const std::size_t guess_moves = std::min<std::size_t>(spec.plant.num_transitions(), std::size_t{1} << 28);
    detail::reserve_huge(arena, guess_states * width);
    detail::reserve_huge(g.owner_, guess_states);
    detail::reserve_huge(g.offsets_, guess_states + 1);
    detail::reserve_huge(g.edges_, guess_moves);
  }
  g.offsets_.push_back(0);
  const std::size_t na = spec.assumptions.size(), ng = spec.guarantees.size();
  std::vector<std::vector<StateId>> a_marks(na), g_marks(ng);
  std::vector<Edge> row;
  std::vector<std::uint32_t> scratch(width);
  std::vector<std::uint64_t> valuation(fluent_words64);
  std::vector<std::uint32_t> monitor_pos(nm);
  std::vector<std::uint32_t> next(width);
  std::vector<std::pair<const Edge*, const Edge*>> ranges;
  ranges.reserve(nm);
  std::vector<LabelId> cand_labels;
  std::vector<std::uint8_t> cand_error;
  std::vector<std::uint32_t> cand_tuples;

  auto add_target = [&](const std::uint32_t* tuple) -> StateId {
    auto [id, fresh] = index.insert(tuple, static_cast<StateId>(num_states));
    if (fresh) {
      for (std::size_t k = 0; k < width; ++k) arena.push_back(tuple[k]);
      ++num_states;
    }
    return id;
  };
  auto error_target = [&]() -> StateId {
    if (error_id == kNoError) {
      error_id = static_cast<StateId>(num_states++);
      arena.insert(arena.end(), width, 0xFFFFFFFFU);  // placeholder tuple, never looked up
    }
    return error_id;
  };

  progress::Activity activity("building the game (plant x safety monitors x fluents)");
  for (std::size_t s = 0; s < num_states; ++s) {
    activity.update(num_states);
    if (progress && (s & 0xFFFFF) == 0 && s) progress("explore", s);
    row.clear();
    const bool is_err = (s == error_id);
    if (!is_err) {
      const std::uint32_t* cur = arena.data() + s * width;
      for (std::size_t k = 0; k < width; ++k) scratch[k] = next[k] = cur[k];
      // Predicates on the fluent valuation.
      if (na + ng) {
        std::fill(valuation.begin(), valuation.end(), 0);
        for (std::size_t w = 0; w < fluent_words32; ++w)
          valuation[w / 2] |= static_cast<std::uint64_t>(scratch[1 + nm + w]) << (32 * (w % 2));
        for (std::size_t i = 0; i < na; ++i)
          if (spec.assumptions[i].formula.evaluate(valuation)) a_marks[i].push_back(static_cast<StateId>(s));
        for (std::size_t j = 0; j < ng; ++j)
          if (spec.guarantees[j].formula.evaluate(valuation)) g_marks[j].push_back(static_cast<StateId>(s));
      }
      const StateId p = scratch[0];
      for (const auto& e : spec.plant.out(p)) {
        const LabelId l = e.label;
        // next equals scratch here; the parts changed below are restored after each move.
        next[0] = e.target;
        if (effects.touches[l])
          for (std::size_t w = 0; w < fluent_words32; ++w)
            next[1 + nm + w] =
                (next[1 + nm + w] & ~effects.clear[l * fluent_words32 + w]) | effects.set[l * fluent_words32 + w];
        bool plant_error = spec.plant.is_error(e.target);
        const auto& mons = monitors_of[l];
        // Enumerate monitor successor combinations (deterministic monitors give one).
        ranges.clear();
        bool blocked = false;
        for (auto k : mons) {
          auto out = spec.monitors[k].lts.out(scratch[1 + k]);
          auto lo = std::lower_bound(out.begin(), out.end(), Edge{l, 0});
          auto hi = lo;
          while (hi != out.end() && hi->label == l) ++hi;
          if (lo == hi) {
            blocked = true;
            break;
          }
          ranges.emplace_back(&*lo, &*lo + (hi - lo));
        }
        if (blocked) {
          for (std::size_t w = 0; w < fluent_words32; ++w) next[1 + nm + w] = scratch[1 + nm + w];
          continue;
        }
        for (std::size_t r = 0; r < mons.size(); ++r) monitor_pos[r] = 0;
        while (true) {
          bool to_error = plant_error, removed = false;
          for (std::size_t r = 0; r < mons.size(); ++r) {
            const auto k = mons[r];
            const StateId mt = ranges[r].first[monitor_pos[r]].target;
            next[1 + k] = mt;
            if (spec.monitors[k].lts.is_error(mt)) {
              if (spec.monitors[k].kind == Monitor::Kind::constraint)
                removed = true;
              else
                to_error = true;
            }
          }
          if (!removed) {
            cand_labels.push_back(l);
            cand_error.push_back(to_error ? 1 : 0);
            for (std::size_t k = 0; k < width; ++k) cand_tuples.push_back(next[k]);
          }
          // Next combination.
          std::size_t r = 0;
          for (; r < mons.size(); ++r) {
            if (ranges[r].first + ++monitor_pos[r] < ranges[r].second) break;
            monitor_pos[r] = 0;
          }
          if (r == mons.size()) break;
        }
        for (auto k : mons) next[1 + k] = scratch[1 + k];
        for (std::size_t w = 0; w < fluent_words32; ++w) next[1 + nm + w] = scratch[1 + nm + w];
      }
    }
    // Owner: environment when an uncontrollable move exists; only those moves are kept (and
    // only their targets are explored).
    bool env = false;
    for (const auto l : cand_labels)
      if (!spec.is_controllable(l)) env = true;
    for (std::size_t c = 0; c < cand_labels.size(); ++c)
      if (!cand_error[c]) index.prefetch(cand_tuples.data() + c * width);
    for (std::size_t c = 0; c < cand_labels.size(); ++c) {
      if (env && spec.is_controllable(cand_labels[c])) continue;
      row.push_back(Edge{cand_labels[c], cand_error[c] ? error_target() : add_target(cand_tuples.data() + c * width)});
    }
    cand_labels.clear();
    cand_error.clear();
    cand_tuples.clear();
    g.owner_.push_back(static_cast<std::uint8_t>(env ? Owner::environment : Owner::controller));
    const std::size_t begin = g.edges_.size();
    g.edges_.insert(g.edges_.end(), row.begin(), row.end());
    sort_row(g.edges_, begin);
    for (std::size_t k = begin + 1; k < g.edges_.size(); ++k)
      if (g.edges_[k].label == g.edges_[k - 1].label)
        return Failure{"nondeterministic plant: action " + spec.alphabet.name(g.edges_[k].label) +
                       " leads to two different states; determinise the environment first"};
    g.offsets_.push_back(static_cast<std::uint32_t>(g.edges_.size()));
    if (num_states >= 0xFFFFFFF0U) return Failure{"game exceeds 2^32 states"};
  }
  const std::size_t n = num_states;
  g.initial_ = 0;
  g.error_ = StateSet(n);
  if (error_id != kNoError) g.error_.set(error_id);
  built.error_state = error_id == kNoError ? static_cast<StateId>(n) : error_id;
  detail::build_predecessors(n, g.offsets_, g.edges_, g.pred_offsets_, g.pred_);
  for (std::size_t i = 0; i < na; ++i) {
    StateSet set(n);
    for (auto s : a_marks[i]) set.set(s);
    g.assumptions_.push_back(std::move(set));
    g.assumption_names_.push_back(spec.assumptions[i].name);
  }
  for (std::size_t j = 0; j < ng; ++j) {
    StateSet set(n);
    for (auto s : g_marks[j]) set.set(s);
    g.guarantees_.push_back(std::move(set));
    g.guarantee_names_.push_back(spec.guarantees[j].name);
  }
  g.alphabet_ = spec.alphabet;
  g.controllable_ = spec.controllable;
  g.controllable_.resize(labels, false);
  g.edges_.shrink_to_fit();
  arena.shrink_to_fit();
  if (progress) progress("explored", n);
  return built;
}

}  // namespace ama::synthesis
