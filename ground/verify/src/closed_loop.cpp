#include "ama/verify/closed_loop.hpp"

#include <algorithm>
#include <map>
#include <unordered_map>

#include "ama/logic/scc.hpp"

namespace ama::verify {

const char* to_string(Check c) {
  switch (c) {
    case Check::kNone:
      return "ok";
    case Check::kAlphabet:
      return "alphabet";
    case Check::kErrorReachable:
      return "error-reachable";
    case Check::kDeadlock:
      return "deadlock";
    case Check::kUncontrollableBlocked:
      return "uncontrollable-blocked";
    case Check::kFairCycle:
      return "fair-cycle";
  }
  return "?";
}

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFU;

/// A controller's LTS over the loop's labels.
struct Mapped {
  const Lts* lts = nullptr;
  std::vector<LabelId> to_loop;  ///< controller label -> loop label
  std::vector<char> named;       ///< loop label -> named by the controller
};

/// Values of a condition formula: fluents and action atoms are slots, read off the product state.
class ConditionEval {
 public:
  ConditionEval(const ClosedLoop& loop) : loop_(loop) {
    for (const auto* list : {&loop.assumptions, &loop.guarantees})
      for (const auto& c : *list) collect(*c.formula);
  }
  [[nodiscard]] std::size_t slots() const { return fluent_of_slot_.size() + atom_of_slot_.size(); }
  /// Slot values after `label`, given the values before it.
  void step(std::vector<char>& v, LabelId label) const {
    for (std::size_t s = 0; s < fluent_of_slot_.size(); ++s) {
      const auto& f = loop_.fluents[fluent_of_slot_[s]];
      if (std::find(f.initiating.begin(), f.initiating.end(), label) != f.initiating.end())
        v[s] = 1;
      else if (std::find(f.terminating.begin(), f.terminating.end(), label) != f.terminating.end())
        v[s] = 0;
    }
    for (std::size_t a = 0; a < atom_of_slot_.size(); ++a) {
      const auto& set = atom_of_slot_[a];
      v[fluent_of_slot_.size() + a] = std::binary_search(set.begin(), set.end(), label) ? 1 : 0;
    }
  }
  [[nodiscard]] std::vector<char> initial() const {
    std::vector<char> v(slots(), 0);
    for (std::size_t s = 0; s < fluent_of_slot_.size(); ++s) v[s] = loop_.fluents[fluent_of_slot_[s]].initially ? 1 : 0;
    return v;
  }
  [[nodiscard]] bool holds(const logic::Formula& f, const std::vector<char>& v) const {
    using logic::Op;
    switch (f.op) {
      case Op::true_:
        return true;
      case Op::false_:
        return false;
      case Op::fluent:
        return v[fluent_slot_.at(f.fluent_index)] != 0;
      case Op::action:
        return v[fluent_of_slot_.size() + atom_slot_.at(f.labels)] != 0;
      case Op::not_:
        return !holds(*f.lhs, v);
      case Op::and_:
        return holds(*f.lhs, v) && holds(*f.rhs, v);
      case Op::or_:
        return holds(*f.lhs, v) || holds(*f.rhs, v);
      case Op::implies:
        return !holds(*f.lhs, v) || holds(*f.rhs, v);
      case Op::iff:
        return holds(*f.lhs, v) == holds(*f.rhs, v);
      default:
        return false;  // temporal operators are refused when the loop is checked
    }
  }
  [[nodiscard]] static bool propositional(const logic::Formula& f) {
    using logic::Op;
    switch (f.op) {
      case Op::next:
      case Op::always:
      case Op::eventually:
      case Op::until:
      case Op::weak_until:
      case Op::release:
        return false;
      default:
        return (!f.lhs || propositional(*f.lhs)) && (!f.rhs || propositional(*f.rhs));
    }
  }

 private:
  void collect(const logic::Formula& f) {
    if (f.op == logic::Op::fluent && !fluent_slot_.count(f.fluent_index)) {
      fluent_slot_.emplace(f.fluent_index, static_cast<std::uint32_t>(fluent_of_slot_.size()));
      fluent_of_slot_.push_back(f.fluent_index);
    }
    if (f.op == logic::Op::action && !atom_slot_.count(f.labels)) {
      atom_slot_.emplace(f.labels, static_cast<std::uint32_t>(atom_of_slot_.size()));
      atom_of_slot_.push_back(f.labels);
    }
    if (f.lhs) collect(*f.lhs);
    if (f.rhs) collect(*f.rhs);
  }
  const ClosedLoop& loop_;
  std::map<std::uint32_t, std::uint32_t> fluent_slot_;
  std::vector<std::uint32_t> fluent_of_slot_;
  std::map<std::vector<LabelId>, std::uint32_t> atom_slot_;
  std::vector<std::vector<LabelId>> atom_of_slot_;
};

class Explorer {
 public:
  explicit Explorer(const ClosedLoop& loop) : loop_(loop), eval_(loop), np_(loop.properties.size()) {
    width_ = 4 + np_ + eval_.slots();
  }

  Report run() {
    Report report;
    if (!map_controllers(report)) return report;
    for (const auto* list : {&loop_.assumptions, &loop_.guarantees})
      for (const auto& c : *list)
        if (!ConditionEval::propositional(*c.formula)) {
          report.failed = Check::kAlphabet;
          report.message = c.name + " is not a state predicate (it uses temporal operators)";
          return report;
        }
    explore(report);
    report.product_states = parent_.size();
    report.product_transitions = edges_;
    describe(report);
    if (!report.ok()) return report;
    fair_cycles(report);
    return report;
  }

 private:
  struct Move {
    LabelId label;
    std::uint32_t target;
  };

  bool is_controllable(LabelId l) const { return l < loop_.controllable.size() && loop_.controllable[l]; }

  bool map_controller(const Controller& c, Mapped& m, bool check_flags, Report& report) {
    m.lts = &c.lts();
    m.to_loop.assign(c.alphabet().size(), kNone);
    m.named.assign(loop_.alphabet.size(), 0);
    for (LabelId l = 0; l < c.alphabet().size(); ++l) {
      const auto& name = c.alphabet().name(l);
      const auto id = loop_.alphabet.find(name);
      if (!id) {
        report.failed = Check::kAlphabet;
        report.message = "controller " + c.id().value + ": action " + name + " is not an action of the model";
        return false;
      }
      if (check_flags && c.controllable(l) != is_controllable(*id)) {
        report.failed = Check::kAlphabet;
        report.message = "controller " + c.id().value + ": action " + name + " is " +
                         (c.controllable(l) ? "controllable" : "uncontrollable") + " in the controller but not in the model";
        return false;
      }
      m.to_loop[l] = *id;
      m.named[*id] = 1;
    }
    return true;
  }

  bool map_controllers(Report& report) {
    if (!map_controller(loop_.controller, old_, !loop_.update, report)) return false;
    if (loop_.update) {
      const auto& u = *loop_.update;
      if (!map_controller(u.next, next_, true, report)) return false;
      if (u.state_map.size() != loop_.controller.lts().num_states()) {
        report.failed = Check::kAlphabet;
        report.message = "the state map has " + std::to_string(u.state_map.size()) + " entries for " +
                         std::to_string(loop_.controller.lts().num_states()) + " states of the old controller";
        return false;
      }
      for (StateId t : u.state_map)
        if (t >= u.next.lts().num_states()) {
          report.failed = Check::kAlphabet;
          report.message = "the state map names state " + std::to_string(t) + " of an update controller with " +
                           std::to_string(u.next.lts().num_states()) + " states";
          return false;
        }
      auto in_alphabet = [&](const Lts& lts) {
        std::vector<char> v(loop_.alphabet.size(), 0);
        for (LabelId l : lts.alphabet())
          if (l < v.size()) v[l] = 1;
        for (const auto& e : lts.edges())
          if (e.label < v.size()) v[e.label] = 1;
        return v;
      };
      mapping_alpha_ = in_alphabet(u.mapping);
    }
    env_alpha_.assign(loop_.alphabet.size(), 0);
    for (LabelId l : loop_.environment.alphabet())
      if (l < env_alpha_.size()) env_alpha_[l] = 1;
    for (const auto& e : loop_.environment.edges())
      if (e.label < env_alpha_.size()) env_alpha_[e.label] = 1;
    return true;
  }

  [[nodiscard]] const std::uint32_t* at(std::uint32_t s) const { return words_.data() + std::size_t{s} * width_; }

  static std::uint64_t hash(const std::vector<std::uint32_t>& key) {
    std::uint64_t h = 1469598103934665603ULL;
    for (auto v : key) {
      h ^= v;
      h *= 1099511628211ULL;
    }
    return h;
  }

  std::uint32_t intern(const std::vector<std::uint32_t>& key, std::uint32_t parent, LabelId label, bool& fresh) {
    const auto h = hash(key);
    auto [lo, hi] = index_.equal_range(h);
    for (auto it = lo; it != hi; ++it)
      if (std::equal(key.begin(), key.end(), at(it->second))) {
        fresh = false;
        return it->second;
      }
    fresh = true;
    const auto id = static_cast<std::uint32_t>(parent_.size());
    index_.emplace(h, id);
    words_.insert(words_.end(), key.begin(), key.end());
    parent_.push_back(parent);
    parent_label_.push_back(label);
    return id;
  }

  std::vector<std::string> path_to(std::uint32_t s) const {
    std::vector<std::string> out;
    while (parent_[s] != kNone) {
      out.push_back(loop_.alphabet.name(parent_label_[s]));
      s = parent_[s];
    }
    std::reverse(out.begin(), out.end());
    return out;
  }

  void fail(Report& report, Check check, std::uint32_t s, std::string message, std::optional<LabelId> last = {}) {
    report.failed = check;
    report.trace = path_to(s);
    if (last) report.trace.push_back(loop_.alphabet.name(*last));
    report.message = std::move(message);
  }

  /// Targets of controller `m` from state `s` on loop label `l`. A label it does not name happens
  /// freely when uncontrollable, never when controllable (only the controller issues those).
  void targets(const Mapped& m, StateId s, LabelId l, std::vector<StateId>& out) const {
    out.clear();
    if (!m.named[l]) {
      if (!is_controllable(l)) out.push_back(s);
      return;
    }
    for (const auto& e : m.lts->out(s))
      if (m.to_loop[e.label] == l) out.push_back(e.target);
  }
  static void env_targets(const Lts& e, const std::vector<char>& alpha, StateId s, LabelId l, std::vector<StateId>& out) {
    out.clear();
    if (l >= alpha.size() || !alpha[l]) {
      out.push_back(s);
      return;
    }
    for (const auto& edge : e.out(s))
      if (edge.label == l) out.push_back(edge.target);
  }

  void explore(Report& report) {
    const ClosedLoop& L = loop_;
    std::vector<std::uint32_t> key(width_, 0), next(width_);
    key[0] = 1;
    key[1] = L.controller.lts().initial();
    key[2] = L.environment.initial();
    key[3] = L.update ? L.update->mapping.initial() : 0;
    for (std::size_t k = 0; k < np_; ++k) key[4 + k] = L.properties[k].monitor.initial();
    const auto v0 = eval_.initial();
    for (std::size_t i = 0; i < v0.size(); ++i) key[4 + np_ + i] = v0[i];
    bool fresh = false;
    intern(key, kNone, 0, fresh);
    if (L.environment.is_error(L.environment.initial())) {
      fail(report, Check::kErrorReachable, 0, "the initial state of the environment is ERROR");
      return;
    }
    std::vector<LabelId> labels;
    std::vector<StateId> cs, es, ms;
    std::vector<std::vector<StateId>> options(np_);
    std::vector<char> values(eval_.slots());
    for (std::uint32_t s = 0; s < parent_.size() && parent_.size() <= L.max_states; ++s) {
      moves_.emplace_back();
      const std::vector<std::uint32_t> cur(at(s), at(s) + width_);
      const bool phase1 = cur[0] == 1;
      const Mapped& ctl = phase1 ? old_ : next_;
      const Lts& env = phase1 ? L.environment : L.update->mapping;
      const std::vector<char>& env_alpha = phase1 ? env_alpha_ : mapping_alpha_;
      const bool check_blocking = !phase1 || !L.update;
      labels.clear();
      for (const auto& e : ctl.lts->out(cur[1])) labels.push_back(ctl.to_loop[e.label]);
      for (const auto& e : env.out(cur[2])) labels.push_back(e.label);
      std::sort(labels.begin(), labels.end());
      labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
      auto step = [&](LabelId l, std::uint32_t phase, StateId c2, StateId e2, StateId m2) -> bool {
        // Properties observe every move; a constraint removes what it does not allow.
        bool error = false, removed = false;
        std::string violated;
        for (std::size_t k = 0; k < np_; ++k) {
          options[k].clear();
          const Lts& mon = L.properties[k].monitor;
          if (!mon.has_label(l)) {
            options[k].push_back(cur[4 + k]);
            continue;
          }
          for (const auto& me : mon.out(cur[4 + k]))
            if (me.label == l) options[k].push_back(me.target);
          if (options[k].empty()) removed = true;
        }
        if (removed) return true;
        std::vector<std::size_t> pick(np_, 0);
        while (true) {
          next = cur;
          next[0] = phase;
          next[1] = c2;
          next[2] = e2;
          next[3] = m2;
          bool gone = false;
          for (std::size_t k = 0; k < np_; ++k) {
            const StateId t = options[k][pick[k]];
            next[4 + k] = t;
            if (L.properties[k].monitor.is_error(t)) {
              if (L.properties[k].constraint) {
                gone = true;
              } else {
                error = true;
                violated = L.properties[k].name;
              }
            }
          }
          if (!gone) {
            if (error) {
              fail(report, Check::kErrorReachable, s, "ERROR is reachable (property " + violated + " violated)", l);
              return false;
            }
            for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<char>(cur[4 + np_ + i]);
            eval_.step(values, l);
            for (std::size_t i = 0; i < values.size(); ++i) next[4 + np_ + i] = static_cast<std::uint32_t>(values[i]);
            const auto t = intern(next, s, l, fresh);
            moves_[s].push_back({l, t});
            ++edges_;
          }
          std::size_t k = 0;
          for (; k < pick.size(); ++k) {
            if (++pick[k] < options[k].size()) break;
            pick[k] = 0;
          }
          if (k == pick.size()) break;
        }
        return true;
      };
      // Whether the properties let label l happen: a monitor that reads l must move on it, and a
      // constraint leaves out what it forbids.
      auto allowed = [&](LabelId l) {
        for (std::size_t k = 0; k < np_; ++k) {
          const Lts& mon = L.properties[k].monitor;
          if (!mon.has_label(l)) continue;
          bool any = false, all_forbidden = true;
          for (const auto& me : mon.out(cur[4 + k]))
            if (me.label == l) {
              any = true;
              all_forbidden = all_forbidden && L.properties[k].constraint && mon.is_error(me.target);
            }
          if (!any || all_forbidden) return false;
        }
        return true;
      };
      for (const LabelId l : labels) {
        targets(ctl, cur[1], l, cs);
        env_targets(env, env_alpha, cur[2], l, es);
        if (es.empty()) continue;  // the environment does not offer it
        if (!allowed(l)) continue;
        if (cs.empty()) {
          if (check_blocking && !is_controllable(l) && ctl.named[l]) {
            fail(report, Check::kUncontrollableBlocked, s,
                 "the controller blocks the uncontrollable action " + L.alphabet.name(l) + " after the trace");
            return;
          }
          continue;
        }
        ms.clear();
        if (phase1 && L.update) {
          env_targets(L.update->mapping, mapping_alpha_, cur[3], l, ms);
          if (ms.empty()) {
            fail(report, Check::kAlphabet, s,
                 "the mapping environment cannot follow the old system: it does not offer " + L.alphabet.name(l) +
                     " after the trace");
            return;
          }
        } else {
          ms.push_back(0);
        }
        for (StateId e2 : es) {
          if (env.is_error(e2) || (phase1 && L.update && std::any_of(ms.begin(), ms.end(), [&](StateId m) {
                                                   return L.update->mapping.is_error(m);
                                                 }))) {
            fail(report, Check::kErrorReachable, s, "ERROR is reachable (the environment)", l);
            return;
          }
          for (StateId c2 : cs)
            for (StateId m2 : ms)
              if (!step(l, cur[0], c2, e2, m2)) return;
        }
      }
      if (phase1 && L.update) {
        const StateId c2 = L.update->state_map[cur[1]];
        if (!step(L.update->begin, 2, c2, cur[3], 0)) return;
      }
      if (moves_[s].empty()) {
        fail(report, Check::kDeadlock, s, "the closed loop deadlocks after the trace");
        return;
      }
    }
    if (parent_.size() > L.max_states) {
      report.failed = Check::kAlphabet;
      report.message = "the closed loop exceeds " + std::to_string(L.max_states) + " states";
    }
  }

  void describe(Report& report) const {
    auto& c = report.checked;
    c.push_back("no ERROR of the environment" + std::string(loop_.update ? " or the mapping environment" : ""));
    for (const auto& p : loop_.properties)
      c.push_back((p.constraint ? "constraint " : "safety ") + p.name + (p.constraint ? " (assumed)" : ""));
    c.push_back("no deadlock");
    c.push_back(loop_.update ? "no uncontrollable action blocked after the hot swap" : "no uncontrollable action blocked");
    std::string a;
    for (const auto& x : loop_.assumptions) a += (a.empty() ? "" : ", ") + x.name;
    for (const auto& g : loop_.guarantees)
      c.push_back("liveness []<> " + g.name + (a.empty() ? "" : " under []<> " + a));
  }

  std::vector<char> holding(const Condition& cond) const {
    const std::size_t n = parent_.size();
    std::vector<char> out(n, 0);
    std::vector<char> v(eval_.slots());
    for (std::uint32_t s = 0; s < n; ++s) {
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<char>(at(s)[4 + np_ + i]);
      out[s] = eval_.holds(*cond.formula, v) ? 1 : 0;
    }
    return out;
  }

  /// Shortest path inside `member` from `from` to a state with `goal`; appends labels, returns the end.
  std::uint32_t walk(std::uint32_t from, const std::vector<char>& member, const std::vector<char>& goal, bool allow_empty,
                     std::vector<std::string>& labels) const {
    if (allow_empty && goal[from]) return from;
    std::unordered_map<std::uint32_t, std::pair<std::uint32_t, LabelId>> back;
    std::vector<std::uint32_t> queue{from};
    back[from] = {kNone, 0};
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const auto v = queue[q];
      for (const auto& m : moves_[v]) {
        if (!member[m.target]) continue;
        if (goal[m.target]) {
          std::vector<std::string> rev{loop_.alphabet.name(m.label)};
          for (auto u = v; u != from; u = back.at(u).first) rev.push_back(loop_.alphabet.name(back.at(u).second));
          labels.insert(labels.end(), rev.rbegin(), rev.rend());
          return m.target;
        }
        if (back.count(m.target)) continue;
        back[m.target] = {v, m.label};
        queue.push_back(m.target);
      }
    }
    return kNone;
  }

  void fair_cycles(Report& report) {
    const std::size_t n = parent_.size();
    std::vector<std::vector<char>> in_a;
    for (const auto& a : loop_.assumptions) in_a.push_back(holding(a));
    for (const auto& g : loop_.guarantees) {
      const auto in_g = holding(g);
      std::vector<std::uint32_t> found;
      logic::strongly_connected_components(
          n, [&](std::uint32_t v) { return moves_[v].size(); }, [&](std::uint32_t v, std::size_t k) { return moves_[v][k].target; },
          [&](std::uint32_t v) { return in_g[v] != 0; },
          [&](const std::vector<std::uint32_t>& comp) {
            bool cyclic = comp.size() > 1;
            if (!cyclic)
              for (const auto& m : moves_[comp[0]]) cyclic = cyclic || m.target == comp[0];
            if (!cyclic) return false;
            for (const auto& a : in_a)
              if (std::none_of(comp.begin(), comp.end(), [&](std::uint32_t s) { return a[s] != 0; })) return false;
            found = comp;
            return true;
          });
      if (found.empty()) continue;
      // Counterexample: a path to the component, then a cycle through every assumption.
      std::vector<char> member(n, 0);
      for (auto s : found) member[s] = 1;
      const auto start = *std::min_element(found.begin(), found.end());
      report.failed = Check::kFairCycle;
      report.trace = path_to(start);
      auto here = start;
      for (const auto& a : in_a) here = walk(here, member, a, true, report.cycle);
      std::vector<char> home(n, 0);
      home[start] = 1;
      walk(here, member, home, false, report.cycle);
      report.message = "a cycle satisfies every assumption but never reaches guarantee " + g.name;
      return;
    }
  }

  const ClosedLoop& loop_;
  ConditionEval eval_;
  std::size_t np_, width_ = 0;
  Mapped old_, next_;
  std::vector<char> env_alpha_, mapping_alpha_;
  std::vector<std::uint32_t> words_;
  std::vector<std::uint32_t> parent_;
  std::vector<LabelId> parent_label_;
  std::unordered_multimap<std::uint64_t, std::uint32_t> index_;
  std::vector<std::vector<Move>> moves_;
  std::size_t edges_ = 0;
};

}  // namespace

Report verify(const ClosedLoop& loop) { return Explorer(loop).run(); }

}  // namespace ama::verify
