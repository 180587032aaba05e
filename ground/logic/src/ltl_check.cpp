// LTL model checking of a composed system: the negated formula as an on-the-fly transition-based
// generalised Büchi tableau (tableau), its product with the system and the fluent values (product),
// an accepting strongly connected part that is fair (fair cycles), and a counterexample (lasso).
#include <algorithm>
#include <array>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "ama/logic/automata.hpp"
#include "ama/logic/scc.hpp"
#include "nnf.hpp"

namespace ama::logic {
namespace {

using detail::K;
using detail::Node;
using detail::VecHash;

constexpr LabelId kNoLabel = ~LabelId{0};

/// The tableau of a formula's negation: obligation sets, expanded lazily under a valuation into
/// covers (next obligation set, pending until-subformulas).
class Tableau {
 public:
  struct Cover {
    std::uint32_t next;
    std::uint64_t pending;
  };

  static Result<Tableau> of(const Formula& f) {
    Tableau t;
    t.tr_.collect(f);
    t.tr_.root = t.tr_.nnf(f, true);  // search for a run of the negation
    std::vector<std::uint32_t> stack{t.tr_.root};
    std::vector<char> seen;
    while (!stack.empty()) {
      auto id = stack.back();
      stack.pop_back();
      if (id < seen.size() && seen[id]) continue;
      if (id >= seen.size()) seen.resize(id + 1, 0);
      seen[id] = 1;
      const Node& n = t.tr_.table.at(id);
      if (n.k == K::u && !t.until_bit_.count(id)) {
        if (t.until_bit_.size() >= 64) return Failure{"formula has more than 64 until-subformulas"};
        t.until_bit_.emplace(id, static_cast<unsigned>(t.until_bit_.size()));
      }
      for (auto c : n.kids) stack.push_back(c);
    }
    t.full_ = t.until_bit_.size() == 64 ? ~0ull : ((1ull << t.until_bit_.size()) - 1);
    return t;
  }

  [[nodiscard]] const detail::Translation& translation() const { return tr_; }
  [[nodiscard]] std::uint64_t full() const { return full_; }
  [[nodiscard]] unsigned untils() const { return static_cast<unsigned>(until_bit_.size()); }
  [[nodiscard]] bool overflow() const { return overflow_; }
  [[nodiscard]] std::uint32_t root_set() { return intern_set({tr_.root}); }
  std::uint32_t intern_val(const std::vector<bool>& v) {
    std::vector<std::uint32_t> key(v.begin(), v.end());
    auto it = val_ids_.find(key);
    if (it != val_ids_.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(vals_.size());
    vals_.push_back(v);
    val_ids_.emplace(std::move(key), id);
    return id;
  }
  [[nodiscard]] const std::vector<bool>& val(std::uint32_t id) const { return vals_[id]; }

  /// The covers of obligation set `set_id` at a position with valuation `val_id`.
  const std::vector<Cover>& expand(std::uint32_t set_id, std::uint32_t val_id) {
    auto key = std::make_pair(set_id, val_id);
    if (auto it = memo_.find(key); it != memo_.end()) return it->second;
    const auto& v = vals_[val_id];
    struct Branch {
      std::vector<std::uint32_t> todo, next;
      std::uint64_t pending = 0;
    };
    std::vector<Branch> stack;
    stack.push_back(Branch{sets_[set_id], {}, 0});
    std::vector<Cover> out;
    std::set<std::pair<std::uint32_t, std::uint64_t>> seen;
    std::size_t steps = 0;
    while (!stack.empty()) {
      Branch b = std::move(stack.back());
      stack.pop_back();
      if (++steps > 1'000'000) {
        overflow_ = true;
        break;
      }
      if (b.todo.empty()) {
        const auto nid = intern_set(b.next);
        if (seen.emplace(nid, b.pending).second) out.push_back(Cover{nid, b.pending});
        continue;
      }
      const auto id = b.todo.back();
      b.todo.pop_back();
      const Node& n = tr_.table.at(id);
      switch (n.k) {
        case K::t:
          stack.push_back(std::move(b));
          break;
        case K::f:
          break;
        case K::lit:
          if (v[n.atom] == n.pos) stack.push_back(std::move(b));
          break;
        case K::and_:
          b.todo.insert(b.todo.end(), n.kids.begin(), n.kids.end());
          stack.push_back(std::move(b));
          break;
        case K::or_:
          for (auto c : n.kids) {
            Branch c2 = b;
            c2.todo.push_back(c);
            stack.push_back(std::move(c2));
          }
          break;
        case K::x:
          b.next.push_back(n.kids[0]);
          stack.push_back(std::move(b));
          break;
        case K::u:
        case K::w: {
          Branch now = b;
          now.todo.push_back(n.kids[1]);
          stack.push_back(std::move(now));
          b.todo.push_back(n.kids[0]);
          b.next.push_back(id);
          if (n.k == K::u) b.pending |= 1ull << until_bit_.at(id);
          stack.push_back(std::move(b));
          break;
        }
      }
    }
    return memo_.emplace(key, std::move(out)).first->second;
  }

 private:
  std::uint32_t intern_set(std::vector<std::uint32_t> s) {
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end()), s.end());
    auto it = set_ids_.find(s);
    if (it != set_ids_.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(sets_.size());
    sets_.push_back(s);
    set_ids_.emplace(std::move(s), id);
    return id;
  }

  detail::Translation tr_;
  std::unordered_map<std::uint32_t, unsigned> until_bit_;
  std::uint64_t full_ = 0;
  std::unordered_map<std::vector<std::uint32_t>, std::uint32_t, VecHash> set_ids_, val_ids_;
  std::vector<std::vector<std::uint32_t>> sets_;
  std::vector<std::vector<bool>> vals_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<Cover>> memo_;
  bool overflow_ = false;
};

/// The product of the system, the tableau and the fluent values, explored from the initial state.
/// Maximal finite runs (deadlocks, ERROR) stutter in their last state.
struct Product {
  struct Edge {
    std::uint32_t target;
    LabelId label;  ///< kNoLabel for stuttering
    std::uint64_t pending;
  };
  std::vector<std::array<std::uint32_t, 3>> states;  ///< system state, obligation set, valuation
  std::vector<std::vector<Edge>> adj;
  std::uint32_t initial = 0;
};

Result<Product> explore_product(const Lts& system, Tableau& tableau, const FluentTracker& tracker, LabelId tau,
                                std::size_t max_states) {
  Product p;
  std::unordered_map<std::vector<std::uint32_t>, std::uint32_t, VecHash> ids;
  auto get = [&](std::uint32_t s, std::uint32_t o, std::uint32_t v) -> std::optional<std::uint32_t> {
    std::vector<std::uint32_t> key{s, o, v};
    if (auto it = ids.find(key); it != ids.end()) return it->second;
    if (p.states.size() >= max_states) return std::nullopt;
    const auto id = static_cast<std::uint32_t>(p.states.size());
    ids.emplace(std::move(key), id);
    p.states.push_back({s, o, v});
    p.adj.emplace_back();
    return id;
  };
  // The initial product state has not read any action: its obligation set {root} is for the first
  // position, entered by the first action.
  p.initial = *get(system.initial(), tableau.root_set(), tableau.intern_val(tracker.initial()));
  const Failure too_large{"product exceeds " + std::to_string(max_states) + " states"};
  for (std::uint32_t q = 0; q < p.states.size(); ++q) {
    const std::uint32_t s = p.states[q][0], o = p.states[q][1], vid = p.states[q][2];
    const auto edges = system.out(s);
    auto add_moves = [&](LabelId label, StateId target, const std::vector<bool>& v_after) -> bool {
      const auto nv = tableau.intern_val(v_after);
      const auto covers = tableau.expand(o, nv);  // copy: expand may rehash the memo
      for (const auto& c : covers) {
        auto t = get(target, c.next, nv);
        if (!t) return false;
        p.adj[q].push_back(Product::Edge{*t, label, c.pending});
      }
      return true;
    };
    if (edges.empty() || system.is_error(s)) {
      std::vector<bool> v = tableau.val(vid);
      tracker.stutter(v);
      if (!add_moves(kNoLabel, s, v)) return too_large;
      continue;
    }
    for (const auto& e : edges) {
      std::vector<bool> v = tableau.val(vid);
      if (e.label != tau) tracker.step(v, e.label);
      if (!add_moves(e.label, e.target, v)) return too_large;
    }
  }
  if (tableau.overflow()) return Failure{"formula too large to expand (more than a million tableau steps)"};
  return p;
}

/// The moves of system state `s` as the product sees them (stuttering for deadlocks and ERROR).
std::vector<std::pair<LabelId, std::uint32_t>> system_moves(const Lts& system, std::uint32_t s) {
  std::vector<std::pair<LabelId, std::uint32_t>> r;
  const auto edges = system.out(s);
  if (edges.empty() || system.is_error(s)) {
    r.emplace_back(kNoLabel, s);
  } else {
    for (const auto& e : edges) r.emplace_back(e.label, e.target);
  }
  std::sort(r.begin(), r.end());
  r.erase(std::unique(r.begin(), r.end()), r.end());
  return r;
}

/// Whether the edges inside `members` (product states) cover every acceptance bit.
bool accepting(const Product& p, const std::vector<std::uint32_t>& members, const std::vector<std::uint32_t>& comp,
               std::uint32_t c, std::uint64_t full) {
  bool internal = false;
  std::uint64_t covered = 0;
  for (auto m : members)
    for (const auto& e : p.adj[m])
      if (comp[e.target] == c) {
        internal = true;
        covered |= ~e.pending & full;
      }
  return internal && covered == full;
}

/// The largest fair, accepting strongly connected part of `set` (product states), or nothing. A part is
/// fair when, for each system state in it, every transition of that state is taken by some edge inside
/// (LTSA's fair choice: a run that visits a state infinitely often takes each of its transitions
/// infinitely often).
std::vector<std::uint32_t> fair_part(const Product& p, const Lts& system, const std::vector<std::uint32_t>& set,
                                     std::uint64_t full) {
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  for (std::uint32_t i = 0; i < set.size(); ++i) local.emplace(set[i], i);
  const std::size_t m = set.size();
  std::vector<std::uint32_t> cid(m, kNoVertex);
  std::vector<std::vector<std::uint32_t>> parts;
  strongly_connected_components(
      m, [&](std::uint32_t v) { return p.adj[set[v]].size(); },
      [&](std::uint32_t v, std::size_t k) {
        auto it = local.find(p.adj[set[v]][k].target);
        return it == local.end() ? kNoVertex : it->second;
      },
      [](std::uint32_t) { return false; },
      [&](const std::vector<std::uint32_t>& comp) {
        for (auto w : comp) cid[w] = static_cast<std::uint32_t>(parts.size());
        parts.push_back(comp);
        return false;
      });
  for (auto& part : parts) {
    std::sort(part.begin(), part.end());
    std::uint64_t cov = 0;
    bool inner = false;
    std::map<std::uint32_t, std::vector<std::pair<LabelId, std::uint32_t>>> taken;
    for (auto i : part)
      for (const auto& e : p.adj[set[i]]) {
        auto it = local.find(e.target);
        if (it == local.end() || cid[it->second] != cid[i]) continue;
        inner = true;
        cov |= ~e.pending & full;
        taken[p.states[set[i]][0]].emplace_back(e.label, p.states[e.target][0]);
      }
    if (!inner || cov != full) continue;
    std::vector<std::uint32_t> unfair;
    for (auto& [sys, moves] : taken) {
      std::sort(moves.begin(), moves.end());
      moves.erase(std::unique(moves.begin(), moves.end()), moves.end());
      if (moves != system_moves(system, sys)) unfair.push_back(sys);
    }
    std::vector<std::uint32_t> members_now;
    for (auto i : part) members_now.push_back(set[i]);
    if (unfair.empty()) return members_now;
    std::vector<std::uint32_t> rest;
    for (auto x : members_now)
      if (!std::binary_search(unfair.begin(), unfair.end(), p.states[x][0])) rest.push_back(x);
    if (!rest.empty()) {
      auto r = fair_part(p, system, rest, full);
      if (!r.empty()) return r;
    }
  }
  return {};
}

/// A reachable accepting (and, with fair_choice, fair) component: comp[] holds component ids, and the
/// returned id names the accepting one.
std::optional<std::uint32_t> accepting_component(const Product& p, const Lts& system, std::uint64_t full,
                                                 bool fair_choice, std::vector<std::uint32_t>& comp) {
  const std::size_t n = p.states.size();
  comp.assign(n, kNoVertex);
  std::uint32_t count = 0;
  std::optional<std::uint32_t> found;
  strongly_connected_components(
      n, [&](std::uint32_t v) { return p.adj[v].size(); },
      [&](std::uint32_t v, std::size_t k) { return p.adj[v][k].target; }, [](std::uint32_t) { return false; },
      [&](const std::vector<std::uint32_t>& members) {
        const std::uint32_t c = count++;
        for (auto w : members) comp[w] = c;
        if (!accepting(p, members, comp, c, full)) return false;
        auto fair = fair_choice ? fair_part(p, system, members, full) : members;
        if (fair.empty()) return false;
        const std::uint32_t fc = count++;
        for (auto w : fair) comp[w] = fc;
        found = fc;
        return true;
      });
  return found;
}

/// Counterexample: a shortest prefix to component `c`, then a cycle inside it covering every bit.
void lasso(const Product& p, const std::vector<std::uint32_t>& comp, std::uint32_t c, unsigned untils,
           std::uint64_t full, LtlCheck& result) {
  const std::size_t n = p.states.size();
  auto bfs = [&](std::uint32_t from, auto&& goal, bool inside) -> std::vector<Product::Edge> {
    std::vector<std::int64_t> parent(n, -2);
    std::vector<Product::Edge> via(n);
    std::deque<std::uint32_t> q{from};
    parent[from] = -1;
    while (!q.empty()) {
      const auto u = q.front();
      q.pop_front();
      for (const auto& e : p.adj[u]) {
        if (inside && comp[e.target] != c) continue;
        if (goal(e)) {
          std::vector<Product::Edge> path{e};
          for (auto x = u; parent[x] >= 0; x = static_cast<std::uint32_t>(parent[x])) path.push_back(via[x]);
          std::reverse(path.begin(), path.end());
          return path;
        }
        if (parent[e.target] == -2) {
          parent[e.target] = u;
          via[e.target] = e;
          q.push_back(e.target);
        }
      }
    }
    return {};
  };
  std::vector<Product::Edge> prefix;
  std::uint32_t entry = p.initial;
  if (comp[p.initial] != c) {
    prefix = bfs(
        p.initial, [&](const Product::Edge& e) { return comp[e.target] == c; }, false);
    entry = prefix.back().target;
  }
  std::vector<Product::Edge> cycle;
  std::uint32_t cur = entry;
  std::uint64_t covered = 0;
  for (unsigned bit = 0; bit < untils; ++bit) {
    if (covered >> bit & 1u) continue;
    auto path = bfs(
        cur, [&](const Product::Edge& e) { return comp[e.target] == c && !(e.pending >> bit & 1u); }, true);
    for (const auto& e : path) covered |= ~e.pending & full;
    cycle.insert(cycle.end(), path.begin(), path.end());
    if (!path.empty()) cur = path.back().target;
  }
  if (cycle.empty() || cur != entry) {
    auto back = bfs(
        cur, [&](const Product::Edge& e) { return e.target == entry; }, true);
    cycle.insert(cycle.end(), back.begin(), back.end());
  }
  for (const auto& e : prefix)
    if (e.label != kNoLabel) result.trace.push_back(e.label);
  result.loop_start = result.trace.size();
  for (const auto& e : cycle)
    if (e.label != kNoLabel) result.trace.push_back(e.label);
}

}  // namespace

Result<LtlCheck> check_ltl(const Lts& system, const Formula& f, const std::vector<Fluent>& fluents, LabelId tau,
                           std::size_t max_states, bool fair_choice) {
  auto tableau = Tableau::of(f);
  if (!tableau) return Failure{tableau.reason()};
  Tableau& t = tableau.value();
  std::vector<LabelId> universe;
  {
    LabelId max_label = 0;
    for (auto l : system.alphabet()) max_label = std::max(max_label, l);
    for (const auto& e : system.edges()) max_label = std::max(max_label, e.label);
    for (LabelId l = 0; l <= max_label; ++l)
      if (l != tau) universe.push_back(l);
  }
  const auto& tr = t.translation();
  const FluentTracker tracker(fluents, tr.fluent_slots, tr.action_sets, universe);
  auto product = explore_product(system, t, tracker, tau, max_states);
  if (!product) return Failure{product.reason()};
  LtlCheck result;
  result.product_states = product.value().states.size();
  std::vector<std::uint32_t> comp;
  const auto c = accepting_component(product.value(), system, t.full(), fair_choice, comp);
  if (!c) {
    result.holds = true;
    return result;
  }
  lasso(product.value(), comp, *c, t.untils(), t.full(), result);
  result.holds = false;
  return result;
}

}  // namespace ama::logic
