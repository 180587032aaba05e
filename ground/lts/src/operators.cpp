#include "ama/lts/operators.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>

#include "ama/common/progress.hpp"

namespace ama::lts {

namespace {

struct VecHash {
  std::size_t operator()(const std::vector<std::uint32_t>& v) const {
    std::size_t h = 1469598103934665603ull;
    for (auto x : v) h = (h ^ x) * 1099511628211ull;
    return h;
  }
};

std::vector<LabelId> sorted_unique(std::vector<LabelId> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

bool contains(const std::vector<LabelId>& sorted, LabelId l) {
  return std::binary_search(sorted.begin(), sorted.end(), l);
}

// Rebuilds `lts` with each edge passed through `f(edge) -> optional label`, alphabet through `g`.
template <class EdgeMap, class LabelMap>
Lts map_labels(const Lts& lts, EdgeMap f, LabelMap g) {
  LtsBuilder b(lts.num_states());
  b.set_initial(lts.initial());
  if (lts.error_state()) b.set_error_state(*lts.error_state());
  for (StateId s = 0; s < lts.num_states(); ++s)
    for (const auto& e : lts.out(s))
      for (auto l : f(e.label)) b.add_transition(s, l, e.target);
  for (auto l : lts.alphabet())
    for (auto m : g(l)) b.add_label(m);
  return std::move(b).build();
}

}  // namespace

Result<Lts> compose(const std::vector<const Lts*>& parts, LabelId tau, std::size_t max_states,
                    const std::string& what) {
  if (parts.empty()) {
    LtsBuilder b(1);
    return std::move(b).build();
  }
  if (parts.size() == 1) return *parts[0];
  const std::size_t n = parts.size();
  LabelId max_label = tau;
  for (const auto* p : parts)
    for (auto l : p->alphabet()) max_label = std::max(max_label, l);
  // participants[l]: the components whose alphabet holds l (tau: none, it interleaves).
  std::vector<std::vector<std::uint32_t>> participants(static_cast<std::size_t>(max_label) + 1);
  for (std::uint32_t i = 0; i < n; ++i)
    for (auto l : parts[i]->alphabet())
      if (l != tau) participants[l].push_back(i);

  // Product states are bit-packed tuples of component states.
  std::vector<unsigned> word_of(n), shift_of(n);
  std::vector<std::uint64_t> mask_of(n);
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t states = std::max<std::size_t>(parts[i]->num_states(), 2);
    unsigned bits = 0;
    while ((std::size_t{1} << bits) < states) ++bits;
    if (pos % 64 + bits > 64) pos = (pos / 64 + 1) * 64;
    word_of[i] = static_cast<unsigned>(pos / 64);
    shift_of[i] = static_cast<unsigned>(pos % 64);
    mask_of[i] = bits == 64 ? ~0ull : ((1ull << bits) - 1);
    pos += bits;
  }
  const std::size_t words = (pos + 63) / 64;
  auto get_comp = [&](const std::uint64_t* w, std::size_t i) {
    return static_cast<std::uint32_t>((w[word_of[i]] >> shift_of[i]) & mask_of[i]);
  };
  auto set_comp = [&](std::uint64_t* w, std::size_t i, std::uint32_t v) {
    w[word_of[i]] = (w[word_of[i]] & ~(mask_of[i] << shift_of[i])) | (static_cast<std::uint64_t>(v) << shift_of[i]);
  };

  std::vector<std::uint64_t> packed;  // `words` entries per state
  std::vector<std::uint32_t> table(1024, ~0u);
  std::size_t count = 0;
  auto hash_of = [&](const std::uint64_t* t) {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (std::size_t i = 0; i < words; ++i) {
      h ^= t[i] + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdull;
    }
    return static_cast<std::size_t>(h ^ (h >> 32));
  };
  auto grow = [&]() {
    std::vector<std::uint32_t> nt(table.size() * 2, ~0u);
    const std::size_t mask = nt.size() - 1;
    for (std::uint32_t id = 0; id < count; ++id) {
      std::size_t h = hash_of(&packed[static_cast<std::size_t>(id) * words]) & mask;
      while (nt[h] != ~0u) h = (h + 1) & mask;
      nt[h] = id;
    }
    table.swap(nt);
  };
  bool overflow = false;
  LtsBuilder b;
  constexpr std::uint32_t kNone = ~0u;
  std::uint32_t error_id = kNone;
  // Returns the builder state of packed tuple t, adding it when new.
  auto lookup = [&](const std::uint64_t* t) -> std::uint32_t {
    if ((count + 1) * 2 > table.size()) grow();
    const std::size_t mask = table.size() - 1;
    std::size_t h = hash_of(t) & mask;
    while (table[h] != ~0u) {
      const std::uint32_t id = table[h];
      if (std::equal(t, t + words, &packed[static_cast<std::size_t>(id) * words])) return id;
      h = (h + 1) & mask;
    }
    if (count >= max_states) {
      overflow = true;
      return 0;
    }
    packed.insert(packed.end(), t, t + words);
    table[h] = static_cast<std::uint32_t>(count);
    return static_cast<std::uint32_t>(count++);
  };
  // Builder states: tuple ids in order; the single error state is allocated apart.
  std::vector<std::uint32_t> state_of;
  auto target_state = [&](const std::uint64_t* t, bool error) -> std::uint32_t {
    if (error) {
      if (error_id == kNone) error_id = b.add_state();
      return error_id;
    }
    const std::size_t before = count;
    const std::uint32_t id = lookup(t);
    if (overflow) return 0;
    if (count > before) state_of.push_back(b.add_state());
    return state_of[id];
  };
  std::vector<std::uint64_t> cur(words, 0), next(words, 0);
  bool init_error = false;
  for (std::size_t i = 0; i < n; ++i) {
    set_comp(cur.data(), i, parts[i]->initial());
    init_error = init_error || parts[i]->is_error(parts[i]->initial());
  }
  b.set_initial(target_state(cur.data(), init_error));
  std::vector<std::uint32_t> local(n);
  std::vector<std::pair<std::uint32_t, std::span<const Edge>>> choices;
  std::vector<std::size_t> pick;
  progress::Activity activity(what);
  for (std::uint32_t id = 0; id < count; ++id) {
    activity.update(count);
    std::copy_n(&packed[static_cast<std::size_t>(id) * words], words, cur.begin());
    for (std::size_t i = 0; i < n; ++i) local[i] = get_comp(cur.data(), i);
    const std::uint32_t from = state_of[id];
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto edges = parts[i]->out(local[i]);
      std::size_t k = 0;
      while (k < edges.size()) {
        const LabelId l = edges[k].label;
        std::size_t k_end = k;
        while (k_end < edges.size() && edges[k_end].label == l) ++k_end;
        const auto own = edges.subspan(k, k_end - k);
        k = k_end;
        if (l == tau || participants[l].size() <= 1) {
          for (const auto& e : own) {
            next = cur;
            set_comp(next.data(), i, e.target);
            const auto t = target_state(next.data(), parts[i]->is_error(e.target));
            if (overflow) return Failure{"composition exceeds " + progress::grouped(max_states) + " states"};
            b.add_transition(from, l, t);
          }
          continue;
        }
        if (participants[l][0] != i) continue;  // the first participant generates the move
        choices.clear();
        bool enabled = true;
        for (auto j : participants[l]) {
          if (j == i) {
            choices.emplace_back(j, own);
            continue;
          }
          const auto ej = parts[j]->out(local[j]);
          auto lo = std::lower_bound(ej.begin(), ej.end(), Edge{l, 0});
          auto hi = lo;
          while (hi != ej.end() && hi->label == l) ++hi;
          if (lo == hi) {
            enabled = false;
            break;
          }
          choices.emplace_back(
              j, ej.subspan(static_cast<std::size_t>(lo - ej.begin()), static_cast<std::size_t>(hi - lo)));
        }
        if (!enabled) continue;
        // Cartesian product of the participants' targets.
        pick.assign(choices.size(), 0);
        for (;;) {
          next = cur;
          bool error = false;
          for (std::size_t c = 0; c < choices.size(); ++c) {
            const auto target = choices[c].second[pick[c]].target;
            set_comp(next.data(), choices[c].first, target);
            error = error || parts[choices[c].first]->is_error(target);
          }
          const auto t = target_state(next.data(), error);
          if (overflow) return Failure{"composition exceeds " + progress::grouped(max_states) + " states"};
          b.add_transition(from, l, t);
          std::size_t c = 0;
          while (c < choices.size() && ++pick[c] == choices[c].second.size()) pick[c++] = 0;
          if (c == choices.size()) break;
        }
      }
    }
  }
  if (error_id != kNone) b.set_error_state(error_id);
  for (const auto* p : parts)
    for (auto l : p->alphabet()) b.add_label(l);
  return std::move(b).build();
}

Lts hide(const Lts& lts, const std::vector<LabelId>& labels, LabelId tau) {
  const auto h = sorted_unique(labels);
  return map_labels(
      lts, [&](LabelId l) { return std::vector<LabelId>{contains(h, l) ? tau : l}; },
      [&](LabelId l) { return contains(h, l) ? std::vector<LabelId>{} : std::vector<LabelId>{l}; });
}

Lts restrict_to(const Lts& lts, const std::vector<LabelId>& labels, LabelId tau) {
  const auto keep = sorted_unique(labels);
  return map_labels(
      lts, [&](LabelId l) { return std::vector<LabelId>{contains(keep, l) || l == tau ? l : tau}; },
      [&](LabelId l) { return contains(keep, l) || l == tau ? std::vector<LabelId>{l} : std::vector<LabelId>{}; });
}

Lts relabel(const Lts& lts, const std::vector<std::pair<LabelId, LabelId>>& mapping) {
  std::map<LabelId, std::vector<LabelId>> m;
  for (const auto& [from, to] : mapping) m[from].push_back(to);
  auto f = [&](LabelId l) {
    auto it = m.find(l);
    return it == m.end() ? std::vector<LabelId>{l} : it->second;
  };
  return map_labels(lts, f, f);
}

Lts extend_alphabet(const Lts& lts, const std::vector<LabelId>& labels) {
  LtsBuilder b(lts.num_states());
  b.set_initial(lts.initial());
  if (lts.error_state()) b.set_error_state(*lts.error_state());
  for (StateId s = 0; s < lts.num_states(); ++s)
    for (const auto& e : lts.out(s)) b.add_transition(s, e.label, e.target);
  for (auto l : lts.alphabet()) b.add_label(l);
  for (auto l : labels) b.add_label(l);
  return std::move(b).build();
}

Lts reachable_part(const Lts& lts) {
  if (lts.num_states() == 0) return lts;
  // Breadth first from the initial state; states are numbered as they are met, and each row is
  // written once its state is taken from the queue (in that same order).
  constexpr StateId kUnseen = ~StateId{0};
  std::vector<StateId> id(lts.num_states(), kUnseen);
  std::vector<StateId> order;
  order.reserve(lts.num_states());
  auto get = [&](StateId s) {
    if (id[s] == kUnseen) {
      id[s] = static_cast<StateId>(order.size());
      order.push_back(s);
    }
    return id[s];
  };
  get(lts.initial());
  std::vector<std::uint32_t> offsets{0};
  std::vector<Edge> edges;
  edges.reserve(lts.num_transitions());
  std::optional<StateId> error;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const StateId s = order[k];
    if (lts.is_error(s)) error = static_cast<StateId>(k);
    for (const auto& e : lts.out(s)) edges.push_back(Edge{e.label, get(e.target)});
    offsets.push_back(static_cast<std::uint32_t>(edges.size()));
  }
  if (edges.size() < lts.num_transitions()) edges.shrink_to_fit();
  return lts_from_rows(std::move(offsets), std::move(edges), 0, error, lts.alphabet());
}

bool error_reachable(const Lts& lts) {
  if (!lts.error_state() || lts.num_states() == 0) return false;
  std::vector<char> seen(lts.num_states(), 0);
  std::vector<StateId> stack{lts.initial()};
  seen[lts.initial()] = 1;
  while (!stack.empty()) {
    const StateId s = stack.back();
    stack.pop_back();
    if (lts.is_error(s)) return true;
    for (const auto& e : lts.out(s))
      if (!seen[e.target]) {
        seen[e.target] = 1;
        stack.push_back(e.target);
      }
  }
  return false;
}

Lts prioritise(const Lts& lts, const std::vector<LabelId>& labels, bool high) {
  const auto s_labels = sorted_unique(labels);
  LtsBuilder b(lts.num_states());
  b.set_initial(lts.initial());
  if (lts.error_state()) b.set_error_state(*lts.error_state());
  for (StateId s = 0; s < lts.num_states(); ++s) {
    const auto edges = lts.out(s);
    bool has_in = false, has_out = false;
    for (const auto& e : edges) (contains(s_labels, e.label) ? has_in : has_out) = true;
    for (const auto& e : edges) {
      const bool in = contains(s_labels, e.label);
      if (high && has_in && !in) continue;
      if (!high && has_out && in) continue;
      b.add_transition(s, e.label, e.target);
    }
  }
  for (auto l : lts.alphabet()) b.add_label(l);
  return reachable_part(std::move(b).build());
}

namespace {
std::vector<StateId> tau_closure(const Lts& lts, std::vector<StateId> set, LabelId tau) {
  std::vector<char> in(lts.num_states(), 0);
  for (auto s : set) in[s] = 1;
  for (std::size_t i = 0; i < set.size(); ++i)
    for (const auto& e : lts.out(set[i]))
      if (e.label == tau && !in[e.target]) {
        in[e.target] = 1;
        set.push_back(e.target);
      }
  std::sort(set.begin(), set.end());
  return set;
}
}  // namespace

Lts determinise(const Lts& lts, LabelId tau, bool use_tau_closure) {
  if (lts.num_states() == 0) return lts;
  std::unordered_map<std::vector<std::uint32_t>, StateId, VecHash> ids;
  std::vector<std::vector<StateId>> subsets;
  LtsBuilder b;
  std::optional<StateId> error;
  auto get = [&](std::vector<StateId> set) -> StateId {
    if (use_tau_closure)
      set = tau_closure(lts, std::move(set), tau);
    else {
      std::sort(set.begin(), set.end());
      set.erase(std::unique(set.begin(), set.end()), set.end());
    }
    for (auto s : set)
      if (lts.is_error(s)) {
        if (!error) {
          error = b.add_state();
          subsets.push_back({});
          b.set_error_state(*error);
        }
        return *error;
      }
    auto it = ids.find(set);
    if (it != ids.end()) return it->second;
    const StateId id = b.add_state();
    ids.emplace(set, id);
    subsets.push_back(std::move(set));
    return id;
  };
  b.set_initial(get({lts.initial()}));
  for (StateId id = 0; id < subsets.size(); ++id) {
    if (error && id == *error) continue;
    std::map<LabelId, std::vector<StateId>> by_label;
    for (auto s : subsets[id])
      for (const auto& e : lts.out(s)) {
        if (use_tau_closure && e.label == tau) continue;
        by_label[e.label].push_back(e.target);
      }
    for (auto& [l, targets] : by_label) b.add_transition(id, l, get(std::move(targets)));
  }
  for (auto l : lts.alphabet())
    if (!(use_tau_closure && l == tau)) b.add_label(l);
  return std::move(b).build();
}

Lts minimise(const Lts& input, LabelId tau) {
  const Lts lts = reachable_part(input);
  const std::size_t n = lts.num_states();
  bool has_tau = false;
  for (const auto& e : lts.edges()) has_tau = has_tau || e.label == tau;
  // Observable transitions: s =a=> t (tau* a tau*) and s =tau=> t (tau*, including s itself).
  std::vector<std::vector<Edge>> sat(n);
  if (has_tau) {
    std::vector<std::vector<StateId>> closure(n);
    for (StateId s = 0; s < n; ++s) closure[s] = tau_closure(lts, {s}, tau);
    for (StateId s = 0; s < n; ++s) {
      auto& out = sat[s];
      for (auto c : closure[s]) {
        out.push_back(Edge{tau, c});
        for (const auto& e : lts.out(c))
          if (e.label != tau)
            for (auto d : closure[e.target]) out.push_back(Edge{e.label, d});
      }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    }
  } else {
    for (StateId s = 0; s < n; ++s) sat[s].assign(lts.out(s).begin(), lts.out(s).end());
  }
  std::vector<std::uint32_t> cls(n, 0);
  for (StateId s = 0; s < n; ++s) cls[s] = lts.is_error(s) ? 1 : 0;
  std::size_t classes = 0;
  for (;;) {
    std::unordered_map<std::vector<std::uint32_t>, std::uint32_t, VecHash> sig_ids;
    std::vector<std::uint32_t> next(n);
    std::vector<std::uint32_t> sig;
    for (StateId s = 0; s < n; ++s) {
      std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
      pairs.reserve(sat[s].size());
      for (const auto& e : sat[s]) pairs.emplace_back(e.label, cls[e.target]);
      std::sort(pairs.begin(), pairs.end());
      pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
      sig.assign(1, cls[s]);
      for (const auto& [l, c] : pairs) {
        sig.push_back(l);
        sig.push_back(c);
      }
      auto [it, inserted] = sig_ids.emplace(sig, static_cast<std::uint32_t>(sig_ids.size()));
      next[s] = it->second;
    }
    const std::size_t k = sig_ids.size();
    cls.swap(next);
    if (k == classes) break;
    classes = k;
  }
  // Quotient over the original transitions; tau steps inside a class vanish.
  LtsBuilder b(classes);
  b.set_initial(cls[lts.initial()]);
  for (StateId s = 0; s < n; ++s) {
    if (lts.is_error(s)) b.set_error_state(cls[s]);
    for (const auto& e : lts.out(s)) {
      if (e.label == tau && cls[s] == cls[e.target]) continue;
      b.add_transition(cls[s], e.label, cls[e.target]);
    }
  }
  for (auto l : lts.alphabet()) b.add_label(l);
  return reachable_part(std::move(b).build());
}

Lts make_property(const Lts& lts, LabelId tau) {
  const Lts det = determinise(lts, tau, true);
  LtsBuilder b(det.num_states());
  b.set_initial(det.initial());
  std::optional<StateId> error = det.error_state();
  if (!error) error = b.add_state();
  b.set_error_state(*error);
  std::vector<LabelId> alpha;
  for (auto l : det.alphabet())
    if (l != tau) alpha.push_back(l);
  for (StateId s = 0; s < det.num_states(); ++s) {
    if (det.is_error(s)) continue;
    for (const auto& e : det.out(s)) b.add_transition(s, e.label, e.target);
    for (auto l : alpha)
      if (!det.successor(s, l)) b.add_transition(s, l, *error);
  }
  for (auto l : alpha) b.add_label(l);
  return reachable_part(std::move(b).build());
}

}  // namespace ama::lts
