#include <algorithm>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>

#include "ama/logic/automata.hpp"
#include "nnf.hpp"

namespace ama::logic {
namespace {

using detail::Table;
using detail::VecHash;
constexpr StateId kNoState = 0xFFFFFFFFU;

Lts minimise_deterministic(const Lts& a) {
  const std::size_t n = a.num_states();
  std::vector<std::uint32_t> cls(n, 0);
  for (std::size_t s = 0; s < n; ++s) cls[s] = a.is_error(static_cast<StateId>(s)) ? 1 : 0;
  std::size_t classes = 0;
  for (;;) {
    std::map<std::vector<std::uint32_t>, std::uint32_t> sig_ids;
    std::vector<std::uint32_t> next(n);
    for (std::size_t s = 0; s < n; ++s) {
      std::vector<std::uint32_t> sig{cls[s]};
      for (const auto& e : a.out(static_cast<StateId>(s))) {
        sig.push_back(e.label);
        sig.push_back(cls[e.target]);
      }
      auto [it, inserted] = sig_ids.emplace(std::move(sig), static_cast<std::uint32_t>(sig_ids.size()));
      next[s] = it->second;
    }
    const std::size_t k = sig_ids.size();
    cls = std::move(next);
    if (k == classes) break;
    classes = k;
  }
  // Renumber from the initial state in BFS order.
  std::vector<std::int64_t> id_of(classes, -1);
  std::vector<StateId> rep(classes);
  for (std::size_t s = 0; s < n; ++s) rep[cls[s]] = static_cast<StateId>(s);
  LtsBuilder b;
  std::deque<std::uint32_t> queue;
  auto get = [&](std::uint32_t c) {
    if (id_of[c] < 0) {
      id_of[c] = static_cast<std::int64_t>(b.add_state());
      queue.push_back(c);
    }
    return static_cast<StateId>(id_of[c]);
  };
  b.set_initial(get(cls[a.initial()]));
  while (!queue.empty()) {
    const auto c = queue.front();
    queue.pop_front();
    const StateId from = static_cast<StateId>(id_of[c]);
    if (a.is_error(rep[c])) b.set_error_state(from);
    for (const auto& e : a.out(rep[c])) b.add_transition(from, e.label, get(cls[e.target]));
  }
  for (auto l : a.alphabet()) b.add_label(l);
  return std::move(b).build();
}

FormulaPtr strip_leading_always(const FormulaPtr& f) {
  if (f->op == Op::always) return f->lhs;
  if (f->op == Op::and_) {
    auto l = strip_leading_always(f->lhs), r = strip_leading_always(f->rhs);
    if (l == f->lhs && r == f->rhs) return f;
    return make_binary(Op::and_, std::move(l), std::move(r));
  }
  return f;
}

}  // namespace

FormulaPtr invariant_body(const FormulaPtr& f) { return strip_leading_always(f); }

Result<Lts> build_safety_monitor(const Formula& f, const std::vector<Fluent>& fluents, const MonitorOptions& options) {
  detail::Translation tr;
  tr.collect(f);
  tr.root = tr.nnf(f, false);
  const std::vector<LabelId> labels = options.labels.empty() ? detail::formula_labels(fluents, tr) : options.labels;
  const std::size_t nf = tr.fluent_slots.size(), slots = tr.slots();
  auto meaning = [&](LabelId l) { return l < options.meaning.size() ? options.meaning[l] : l; };
  auto contains = [](const std::vector<LabelId>& v, LabelId l) { return std::find(v.begin(), v.end(), l) != v.end(); };

  // Labels grouped into letters by what they do to the slots: +1 sets, -1 clears, 0 leaves. Every
  // label the monitor reads ends an action atom (true just after one of its actions).
  std::map<std::vector<std::int8_t>, std::uint32_t> letter_of;
  std::vector<std::vector<std::int8_t>> letters;
  std::vector<std::vector<LabelId>> letter_labels;
  for (LabelId l : labels) {
    const LabelId m = meaning(l);
    std::vector<std::int8_t> effect(slots, 0);
    for (std::size_t s = 0; s < nf; ++s) {
      const Fluent& fl = fluents.at(tr.fluent_slots[s]);
      if (contains(fl.initiating, m))
        effect[s] = 1;  // initiating wins over terminating
      else if (contains(fl.terminating, m))
        effect[s] = -1;
    }
    for (std::size_t k = 0; k < tr.action_sets.size(); ++k)
      effect[nf + k] = std::binary_search(tr.action_sets[k].begin(), tr.action_sets[k].end(), m) ? 1 : -1;
    auto [it, fresh] = letter_of.emplace(effect, static_cast<std::uint32_t>(letters.size()));
    if (fresh) {
      letters.push_back(std::move(effect));
      letter_labels.emplace_back();
    }
    letter_labels[it->second].push_back(l);
  }

  // States: the residual obligation and the slot values it still depends on; BFS over letters.
  std::vector<bool> initial(slots, false);
  for (std::size_t s = 0; s < nf; ++s) initial[s] = fluents.at(tr.fluent_slots[s]).initially;
  std::unordered_map<std::vector<std::uint32_t>, StateId, VecHash> ids;
  std::vector<std::pair<std::uint32_t, std::vector<bool>>> states;
  LtsBuilder b;  // over letter ids; labels are put back after minimisation
  std::optional<StateId> error, accept_all;
  std::deque<StateId> queue;
  auto project = [&](std::uint32_t residual, std::vector<bool> v) {
    std::vector<bool> used(slots, false);
    std::vector<char> seen;
    detail::atoms_of(tr.table, residual, used, seen);
    for (std::size_t i = 0; i < slots; ++i)
      if (!used[i]) v[i] = false;
    return v;
  };
  auto get = [&](std::uint32_t residual, const std::vector<bool>& v) -> std::optional<StateId> {
    if (residual == Table::kTrue) {
      if (!accept_all) {
        accept_all = b.add_state();
        states.emplace_back(residual, std::vector<bool>(slots, false));
        queue.push_back(*accept_all);
      }
      return accept_all;
    }
    auto pv = project(residual, v);
    std::vector<std::uint32_t> key{residual};
    for (std::size_t i = 0; i < slots; ++i) key.push_back(pv[i] ? 1u : 0u);
    if (auto it = ids.find(key); it != ids.end()) return it->second;
    if (states.size() >= options.max_states) return std::nullopt;
    const StateId s = b.add_state();
    ids.emplace(std::move(key), s);
    states.emplace_back(residual, std::move(pv));
    queue.push_back(s);
    return s;
  };
  const std::string too_large = "safety monitor exceeds " + std::to_string(options.max_states) + " states";
  if (!get(tr.root, initial)) return Failure{too_large};
  b.set_initial(0);
  while (!queue.empty()) {
    const StateId s = queue.front();
    queue.pop_front();
    const auto residual = states[s].first;
    const auto values = states[s].second;
    for (LabelId letter = 0; letter < letters.size(); ++letter) {
      if (residual == Table::kTrue) {
        b.add_transition(s, letter, s);
        continue;
      }
      std::vector<bool> v = values;
      for (std::size_t i = 0; i < slots; ++i)
        if (letters[letter][i] != 0) v[i] = letters[letter][i] > 0;
      std::unordered_map<std::uint32_t, std::uint32_t> memo;
      const auto r = detail::progress(tr.table, residual, v, memo);
      if (r == Table::kFalse) {
        if (options.constraint) continue;
        if (!error) {
          error = b.add_state();
          states.emplace_back(Table::kFalse, std::vector<bool>(slots, false));
          b.set_error_state(*error);
        }
        b.add_transition(s, letter, *error);
        continue;
      }
      auto t = get(r, v);
      if (!t) return Failure{too_large};
      b.add_transition(s, letter, *t);
    }
  }
  for (LabelId letter = 0; letter < letters.size(); ++letter) b.add_label(letter);
  Lts raw = std::move(b).build();
  const Lts small = options.minimise ? minimise_deterministic(raw) : std::move(raw);
  // Letters back to labels, states numbered breadth-first over the labels in order.
  std::vector<std::vector<std::pair<LabelId, StateId>>> moves(small.num_states());
  for (StateId s = 0; s < small.num_states(); ++s) {
    for (const auto& e : small.out(s))
      for (LabelId l : letter_labels[e.label]) moves[s].emplace_back(l, e.target);
    std::sort(moves[s].begin(), moves[s].end());
  }
  std::vector<StateId> number(small.num_states(), kNoState);
  std::vector<StateId> order{small.initial()};
  number[small.initial()] = 0;
  for (std::size_t i = 0; i < order.size(); ++i)
    for (const auto& [l, t] : moves[order[i]])
      if (number[t] == kNoState) {
        number[t] = static_cast<StateId>(order.size());
        order.push_back(t);
      }
  LtsBuilder out(order.size());
  out.set_initial(0);
  if (small.error_state() && number[*small.error_state()] != kNoState)
    out.set_error_state(number[*small.error_state()]);
  for (LabelId l : labels) out.add_label(l);
  for (StateId s : order)
    for (const auto& [l, t] : moves[s]) out.add_transition(number[s], l, number[t]);
  return std::move(out).build();
}

Result<Lts> build_safety_monitor(const Formula& f, const std::vector<Fluent>& fluents, bool constraint,
                                 std::size_t max_states) {
  MonitorOptions options;
  options.constraint = constraint;
  options.max_states = max_states;
  return build_safety_monitor(f, fluents, options);
}

}  // namespace ama::logic
