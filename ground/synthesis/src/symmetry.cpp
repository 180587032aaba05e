#include "symmetry.hpp"

#include <algorithm>
#include <map>
#include <optional>

namespace ama::synthesis::detail {
namespace {

constexpr std::uint32_t kUnset = 0xFFFFFFFFU;

/// A part's shape: its size, initial and error states and, by state, its moves' targets (sorted).
/// Copies of one process differ in their labels only, so their shapes are equal.
std::vector<std::uint32_t> shape(const Lts& p) {
  std::vector<std::uint32_t> s{static_cast<std::uint32_t>(p.num_states()), p.initial(),
                               p.error_state().value_or(kUnset), static_cast<std::uint32_t>(p.alphabet().size())};
  std::vector<std::uint32_t> targets;
  for (StateId v = 0; v < p.num_states(); ++v) {
    targets.clear();
    for (const auto& e : p.out(v)) targets.push_back(e.target);
    std::sort(targets.begin(), targets.end());
    s.push_back(static_cast<std::uint32_t>(targets.size()));
    s.insert(s.end(), targets.begin(), targets.end());
  }
  return s;
}

/// A label's name without its numbers ("reset[3]" -> "reset[]"): how copies' own actions between
/// the same two states are told apart.
std::string skeleton(const std::string& name) {
  std::string s;
  for (char ch : name)
    if (ch < '0' || ch > '9') s += ch;
  return s;
}

/// The relabelling that swaps parts `a` and `b` of one shape (state v of one is state v of the
/// other): each label of a's own (not b's) paired with the label of b's own that a move between
/// the same states carries (several such moves: paired by their names without numbers); the
/// labels both have stay. Nothing when the moves do not pair up.
std::optional<std::vector<LabelId>> pairing(const Lts& a, const Lts& b, const Alphabet& names, LabelId tau) {
  const std::size_t labels = names.size();
  std::vector<char> in_a(labels, 0), in_b(labels, 0);
  for (LabelId l : a.alphabet())
    if (l < labels) in_a[l] = 1;
  for (LabelId l : b.alphabet())
    if (l < labels) in_b[l] = 1;
  std::vector<LabelId> sigma(labels);
  for (LabelId l = 0; l < labels; ++l) sigma[l] = l;
  std::vector<LabelId> to(labels, kUnset), from(labels, kUnset);
  auto pair = [&](LabelId x, LabelId y) {
    if (x == tau || y == tau) return false;
    if (to[x] == kUnset && from[y] == kUnset) {
      to[x] = y;
      from[y] = x;
      return true;
    }
    return to[x] == y && from[y] == x;
  };
  std::vector<Edge> shared_a, shared_b, own_a, own_b;
  for (StateId v = 0; v < a.num_states(); ++v) {
    shared_a.clear();
    shared_b.clear();
    own_a.clear();
    own_b.clear();
    for (const auto& e : a.out(v)) (e.label < labels && in_b[e.label] ? shared_a : own_a).push_back(e);
    for (const auto& e : b.out(v)) (e.label < labels && in_a[e.label] ? shared_b : own_b).push_back(e);
    std::sort(shared_a.begin(), shared_a.end());
    std::sort(shared_b.begin(), shared_b.end());
    if (shared_a != shared_b || own_a.size() != own_b.size()) return std::nullopt;
    auto by_target = [](const Edge& x, const Edge& y) { return x.target < y.target; };
    std::sort(own_a.begin(), own_a.end(), by_target);
    std::sort(own_b.begin(), own_b.end(), by_target);
    for (std::size_t i = 0; i < own_a.size();) {
      std::size_t j = i;
      while (j < own_a.size() && own_a[j].target == own_a[i].target) ++j;
      for (std::size_t k = i; k < j; ++k)
        if (own_b[k].target != own_a[i].target) return std::nullopt;
      if (j - i == 1) {
        if (!pair(own_a[i].label, own_b[i].label)) return std::nullopt;
      } else {
        // Several own moves to one state: each of a's with the one of b's of the same skeleton.
        for (std::size_t k = i; k < j; ++k) {
          const std::string sk = skeleton(names.name(own_a[k].label));
          std::optional<LabelId> match;
          for (std::size_t m = i; m < j; ++m) {
            if (skeleton(names.name(own_b[m].label)) != sk) continue;
            if (match) return std::nullopt;  // two of the same skeleton: not told apart
            match = own_b[m].label;
          }
          if (!match || !pair(own_a[k].label, *match)) return std::nullopt;
        }
      }
      i = j;
    }
  }
  for (LabelId l = 0; l < labels; ++l) {
    if (in_a[l] && !in_b[l] && to[l] == kUnset) return std::nullopt;  // an own label on no move
    if (in_b[l] && !in_a[l] && from[l] == kUnset) return std::nullopt;
    if (to[l] != kUnset) {
      sigma[l] = to[l];
      sigma[to[l]] = l;
    }
  }
  return sigma;
}

/// How component `c` renames its states under the relabelling `sigma` (walking its moves and
/// theirs in step from the initial state): nothing when it has no such renaming (it is not
/// symmetric), an empty list when it keeps every state.
std::optional<std::vector<std::uint32_t>> renaming(const Lts& c, const std::vector<LabelId>& sigma) {
  const std::size_t labels = sigma.size();
  auto image = [&](LabelId l) { return l < labels ? sigma[l] : l; };
  for (LabelId l : c.alphabet())
    if (!c.has_label(image(l))) return std::nullopt;
  std::vector<std::uint32_t> to(c.num_states(), kUnset), back(c.num_states(), kUnset);
  std::vector<StateId> queue{c.initial()};
  to[c.initial()] = c.initial();
  back[c.initial()] = c.initial();
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const StateId v = queue[q];
    const StateId w = to[v];
    if (c.out(v).size() != c.out(w).size() || c.is_error(v) != c.is_error(w)) return std::nullopt;
    for (const auto& e : c.out(v)) {
      const auto t = c.successor(w, image(e.label));
      if (!t) return std::nullopt;
      if (to[e.target] == kUnset) {
        if (back[*t] != kUnset) return std::nullopt;
        to[e.target] = *t;
        back[*t] = e.target;
        queue.push_back(e.target);
      } else if (to[e.target] != *t) {
        return std::nullopt;
      }
    }
  }
  bool identity = true;
  for (StateId v = 0; v < c.num_states(); ++v) {
    if (to[v] == kUnset) to[v] = v;  // never reached: never in a tuple
    identity = identity && to[v] == v;
  }
  if (identity) to.clear();
  return to;
}

/// Whether the fluents and the controllable actions are the same after the relabelling.
bool keeps_goals(const GameSpec& spec, const std::vector<LabelId>& sigma) {
  for (LabelId l = 0; l < sigma.size(); ++l)
    if (spec.is_controllable(l) != spec.is_controllable(sigma[l])) return false;
  auto closed = [&](const std::vector<LabelId>& set) {
    std::vector<LabelId> sorted(set);
    std::sort(sorted.begin(), sorted.end());
    return std::all_of(set.begin(), set.end(), [&](LabelId l) {
      return l >= sigma.size() || std::binary_search(sorted.begin(), sorted.end(), sigma[l]);
    });
  };
  return std::all_of(spec.fluents.begin(), spec.fluents.end(),
                     [&](const logic::Fluent& f) { return closed(f.initiating) && closed(f.terminating); });
}

}  // namespace

Symmetry Symmetry::of(const GameSpec& spec) {
  Symmetry sym;
  const std::size_t np = spec.plant_parts.size();
  const std::size_t labels = spec.alphabet.size();
  std::size_t size = 0;  // the work of one swap's check: every component walked once
  for (const auto& p : spec.plant_parts) size += p.num_states() + p.num_transitions();
  for (const auto& m : spec.monitors) size += m.lts.num_states() + m.lts.num_transitions();
  std::map<std::vector<std::uint32_t>, std::vector<std::uint32_t>> groups;
  for (std::uint32_t i = 0; i < np; ++i) groups[shape(spec.plant_parts[i])].push_back(i);
  std::size_t budget = std::size_t{1} << 27;  // component states and moves walked, over all swaps
  for (const auto& [ignored, members] : groups) {
    std::vector<std::uint32_t> run;
    std::vector<Swap> swaps;
    auto close_run = [&] {
      if (run.size() >= 2) {
        // An action of the first and of the last part that the next (previous) one lacks.
        auto own = [&](std::uint32_t part, std::uint32_t other) {
          for (LabelId l : spec.plant_parts[part].alphabet())
            if (!spec.plant_parts[other].has_label(l) && l < labels) return spec.alphabet.name(l);
          return std::string("?");
        };
        sym.description_ += (sym.description_.empty() ? "" : ", ") + std::to_string(run.size()) +
                            " interchangeable parts (" + own(run.front(), run[1]) + " ... " +
                            own(run.back(), run[run.size() - 2]) + ")";
        sym.classes_.push_back(run);
        sym.swaps_.push_back(swaps);
      }
      run.clear();
      swaps.clear();
    };
    for (std::size_t r = 0; r < members.size(); ++r) {
      if (run.empty()) {
        run.push_back(members[r]);
        continue;
      }
      const std::uint32_t a = run.back(), b = members[r];
      std::optional<Swap> swap;
      if (budget >= size) {
        budget -= size;
        if (auto sigma = pairing(spec.plant_parts[a], spec.plant_parts[b], spec.alphabet, spec.tau);
            sigma && keeps_goals(spec, *sigma)) {
          swap = Swap{a, b, {}, *sigma};
          for (std::uint32_t c = 0; c < np + spec.monitors.size() && swap; ++c) {
            if (c == a || c == b) continue;
            auto to = renaming(c < np ? spec.plant_parts[c] : spec.monitors[c - np].lts, *sigma);
            if (!to) {
              swap.reset();
            } else if (!to->empty()) {
              swap->renamed.push_back(Renaming{c, std::move(*to)});
            }
          }
        }
      }
      if (swap) {
        run.push_back(b);
        swaps.push_back(std::move(*swap));
      } else {
        close_run();
        run.push_back(b);
      }
    }
    close_run();
  }
  // A swap that renamed the states of a class's member would move that member's state when it
  // is applied for another class, and its own actions would not follow: such compositions are
  // explored over every state.
  std::vector<char> member(np, 0);
  for (const auto& c : sym.classes_)
    for (auto m : c) member[m] = 1;
  for (const auto& swaps : sym.swaps_)
    for (const auto& sw : swaps)
      for (const auto& r : sw.renamed)
        if (r.component < np && member[r.component]) return Symmetry{};
  if (!sym.name_roles(spec)) return Symmetry{};
  return sym;
}

bool Symmetry::name_roles(const GameSpec& spec) {
  const std::size_t labels = spec.alphabet.size();
  role_.assign(labels, Role{});
  for (std::size_t c = 0; c < classes_.size(); ++c) {
    const auto& m = classes_[c];
    const auto entry = static_cast<std::uint32_t>(members_);
    members_ += m.size();
    // The first member's own actions: those of its alphabet its swap with the second moves.
    std::vector<LabelId> roles;
    for (LabelId l : spec.plant_parts[m[0]].alphabet())
      if (l < labels && swaps_[c][0].sigma[l] != l) roles.push_back(l);
    own_.push_back(roles);
    for (std::size_t r = 0; r + 1 < m.size(); ++r) {
      const auto& sigma = swaps_[c][r].sigma;
      std::vector<LabelId> next;
      for (LabelId l : own_.back()) next.push_back(sigma[l]);
      // The member's own actions are exactly those its swap moves.
      std::size_t moved = 0;
      for (LabelId l : spec.plant_parts[m[r]].alphabet())
        if (l < labels && sigma[l] != l) ++moved;
      if (moved != own_.back().size()) return false;
      own_.push_back(std::move(next));
    }
    for (std::size_t k = 0; k < m.size(); ++k)
      for (std::size_t r = 0; r < roles.size(); ++r) {
        Role& x = role_[own_[entry + k][r]];
        if (x.entry != 0xFFFFFFFFU) return false;  // one action, two members' own
        x = Role{static_cast<std::uint32_t>(entry + k), static_cast<std::uint32_t>(r)};
      }
    offsets_.push_back(entry);
  }
  return true;
}

LabelId Symmetry::rename(LabelId label, const std::vector<std::uint32_t>& to) const {
  if (label >= role_.size() || role_[label].entry == 0xFFFFFFFFU) return label;
  const Role& x = role_[label];
  return own_[to[x.entry]][x.role];
}

void Symmetry::apply(const Swap& s, std::uint32_t* tuple) const {
  std::swap(tuple[s.a], tuple[s.b]);
  for (const auto& r : s.renamed) tuple[r.component] = r.to[tuple[r.component]];
}

void Symmetry::canonicalise(std::uint32_t* tuple, std::uint32_t* from) const {
  if (from)
    for (std::uint32_t e = 0; e < members_; ++e) from[e] = e;
  for (std::size_t c = 0; c < classes_.size(); ++c) {
    const auto& m = classes_[c];
    for (std::size_t i = 1; i < m.size(); ++i)
      for (std::size_t j = i; j > 0 && tuple[m[j - 1]] > tuple[m[j]]; --j) {
        apply(swaps_[c][j - 1], tuple);
        if (from) std::swap(from[offsets_[c] + j - 1], from[offsets_[c] + j]);
      }
  }
}

}  // namespace ama::synthesis::detail
