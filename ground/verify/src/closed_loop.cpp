#include "ama/verify/closed_loop.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <span>
#include <unordered_map>

#include "ama/common/progress.hpp"
#include "ama/logic/scc.hpp"

namespace ama::verify {

const char* to_string(Check c) {
  switch (c) {
    case Check::none:
      return "ok";
    case Check::alphabet:
      return "alphabet";
    case Check::error_reachable:
      return "error-reachable";
    case Check::deadlock:
      return "deadlock";
    case Check::uncontrollable_blocked:
      return "uncontrollable-blocked";
    case Check::fair_cycle:
      return "fair-cycle";
  }
  return "?";
}

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFU;

std::uint64_t hash_words(const std::uint32_t* w, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= w[i];
    h *= 1099511628211ULL;
  }
  return h;
}

/// An environment as the explorer reads it: states with their moves, ERROR, and the loop labels it
/// synchronises on (a label outside them happens without it, one inside only as it offers it).
class EnvGraph {
 public:
  EnvGraph() = default;
  EnvGraph(const EnvGraph&) = delete;
  EnvGraph& operator=(const EnvGraph&) = delete;
  virtual ~EnvGraph() = default;
  [[nodiscard]] virtual StateId initial() const = 0;
  /// The moves of `s`, sorted by (label, target); the span stays valid while the graph lives.
  [[nodiscard]] virtual std::span<const Edge> out(StateId s) = 0;
  [[nodiscard]] virtual bool is_error(StateId s) const = 0;
  /// By loop label: 1 when the environment synchronises on it.
  [[nodiscard]] const std::vector<char>& alphabet() const { return alphabet_; }

 protected:
  /// Adds the labels of `lts` (its alphabet and those of its transitions) below the loop's labels.
  void add_labels(const Lts& lts) {
    for (LabelId l : lts.alphabet())
      if (l < alphabet_.size()) alphabet_[l] = 1;
    for (const auto& e : lts.edges())
      if (e.label < alphabet_.size()) alphabet_[e.label] = 1;
  }
  std::vector<char> alphabet_;
};

/// An environment given whole.
class LtsEnv final : public EnvGraph {
 public:
  LtsEnv(const Lts& lts, std::size_t labels) : lts_(lts) {
    alphabet_.assign(labels, 0);
    add_labels(lts);
  }
  [[nodiscard]] StateId initial() const override { return lts_.initial(); }
  [[nodiscard]] std::span<const Edge> out(StateId s) override { return lts_.out(s); }
  [[nodiscard]] bool is_error(StateId s) const override { return lts_.is_error(s); }

 private:
  const Lts& lts_;
};

/// The parallel composition of parts, built only where it is asked: a product state is a tuple of
/// part states, numbered when first met; its row is computed when first read and kept. A label
/// shared by several parts' alphabets moves them together (every combination of their targets),
/// any other label and tau moves its part alone; a target with some part at its ERROR is the one
/// ERROR state of the product, which has no moves.
class ProductEnv final : public EnvGraph {
 public:
  ProductEnv(const std::vector<Lts>& parts, LabelId tau, std::size_t labels) : parts_(parts), tau_(tau) {
    alphabet_.assign(labels, 0);
    LabelId top = 0;
    for (const auto& p : parts_) {
      add_labels(p);
      for (LabelId l : p.alphabet()) top = std::max(top, l);
    }
    participants_.assign(std::size_t{top} + 1, {});
    for (std::uint32_t i = 0; i < parts_.size(); ++i)
      for (LabelId l : parts_[i].alphabet())
        if (l != tau_) participants_[l].push_back(i);
    std::vector<StateId> t(parts_.size());
    bool error = false;
    for (std::size_t i = 0; i < parts_.size(); ++i) {
      t[i] = parts_[i].initial();
      error = error || parts_[i].is_error(t[i]);
    }
    initial_ = state_of(t, error);
  }
  [[nodiscard]] StateId initial() const override { return initial_; }
  [[nodiscard]] std::span<const Edge> out(StateId s) override {
    if (row_of_[s] == kNone) build_row(s);
    return rows_[row_of_[s]];
  }
  [[nodiscard]] bool is_error(StateId s) const override { return s == error_; }

 private:
  /// The product state of tuple `t`, or the ERROR state; numbered when new.
  StateId state_of(const std::vector<StateId>& t, bool error) {
    if (error) {
      if (error_ == kNone) {
        error_ = fresh_id();
        words_.insert(words_.end(), t.size(), kNone);  // matches no tuple
        row_of_.back() = static_cast<std::uint32_t>(rows_.size());
        rows_.emplace_back();
      }
      return error_;
    }
    const std::size_t n = parts_.size();
    const auto h = hash_words(t.data(), n);
    auto [lo, hi] = index_.equal_range(h);
    for (auto it = lo; it != hi; ++it)
      if (std::equal(t.begin(), t.end(), words_.begin() + static_cast<std::ptrdiff_t>(std::size_t{it->second} * n)))
        return it->second;
    const StateId id = fresh_id();
    index_.emplace(h, id);
    words_.insert(words_.end(), t.begin(), t.end());
    return id;
  }
  StateId fresh_id() {
    row_of_.push_back(kNone);
    return static_cast<StateId>(row_of_.size() - 1);
  }

  void build_row(StateId s) {
    const std::size_t n = parts_.size();
    const auto first = words_.begin() + static_cast<std::ptrdiff_t>(std::size_t{s} * n);
    const std::vector<StateId> cur(first, first + static_cast<std::ptrdiff_t>(n));
    std::vector<StateId> next;
    std::vector<Edge> row;
    std::vector<std::pair<std::uint32_t, std::span<const Edge>>> movers;
    std::vector<std::size_t> pick;
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto edges = parts_[i].out(cur[i]);
      for (std::size_t k = 0; k < edges.size();) {
        const LabelId l = edges[k].label;
        std::size_t end = k;
        while (end < edges.size() && edges[end].label == l) ++end;
        const auto own = edges.subspan(k, end - k);
        k = end;
        if (l == tau_ || participants_[l].size() <= 1) {
          for (const auto& e : own) {
            next = cur;
            next[i] = e.target;
            row.push_back({l, state_of(next, parts_[i].is_error(e.target))});
          }
          continue;
        }
        if (participants_[l].front() != i) continue;  // the move is made once, from its first part
        movers.clear();
        bool offered = true;
        for (std::uint32_t j : participants_[l]) {
          if (j == i) {
            movers.emplace_back(j, own);
            continue;
          }
          const auto ej = parts_[j].out(cur[j]);
          const auto lo = std::lower_bound(ej.begin(), ej.end(), Edge{l, 0});
          auto hi = lo;
          while (hi != ej.end() && hi->label == l) ++hi;
          if (lo == hi) {
            offered = false;  // a part that synchronises on l blocks it here
            break;
          }
          movers.emplace_back(j,
                              ej.subspan(static_cast<std::size_t>(lo - ej.begin()), static_cast<std::size_t>(hi - lo)));
        }
        if (!offered) continue;
        pick.assign(movers.size(), 0);
        while (true) {
          next = cur;
          bool error = false;
          for (std::size_t m = 0; m < movers.size(); ++m) {
            const StateId t = movers[m].second[pick[m]].target;
            next[movers[m].first] = t;
            error = error || parts_[movers[m].first].is_error(t);
          }
          row.push_back({l, state_of(next, error)});
          std::size_t m = 0;
          for (; m < movers.size(); ++m) {
            if (++pick[m] < movers[m].second.size()) break;
            pick[m] = 0;
          }
          if (m == movers.size()) break;
        }
      }
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    row_of_[s] = static_cast<std::uint32_t>(rows_.size());
    rows_.push_back(std::move(row));
  }

  const std::vector<Lts>& parts_;
  LabelId tau_;
  std::vector<std::vector<std::uint32_t>> participants_;  ///< by label: the parts whose alphabet holds it
  StateId initial_ = 0, error_ = kNone;
  std::vector<StateId> words_;  ///< the tuple of product state s at s * parts
  std::unordered_multimap<std::uint64_t, StateId> index_;
  std::vector<std::uint32_t> row_of_;  ///< by product state: its row in rows_, kNone until read
  std::deque<std::vector<Edge>> rows_;
};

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
  explicit Explorer(const ClosedLoop& loop)
      : loop_(loop), eval_(loop), np_(loop.properties.size()), stages_(loop.earlier.size() + 1), nenv_(stages_ + 1) {
    base_ = 3 + nenv_;
    width_ = base_ + np_ + eval_.slots();
    names_ = loop.alphabet.names();
    for (const char* n : {"beginUpdate", "stopOldSpec", "reconfigure", "startNewSpec"})
      if (const auto id = loop.alphabet.find(n)) dcu_.push_back(*id);
    // The earlier updates' own actions, under names of their own.
    renamed_.assign(stages_, {});
    for (std::size_t s = 1; s < stages_; ++s)
      for (LabelId l : dcu_) {
        renamed_[s].emplace(l, static_cast<LabelId>(names_.size()));
        names_.push_back(loop.alphabet.name(l) + "#" + std::to_string(s));
      }
  }

  Report run() {
    Report report;
    if (!map_controllers(report)) return report;
    for (const auto* list : {&loop_.assumptions, &loop_.guarantees})
      for (const auto& c : *list)
        if (!ConditionEval::propositional(*c.formula)) {
          report.failed = Check::alphabet;
          report.message = c.name + " is not a state predicate (it uses temporal operators)";
          return report;
        }
    explore(report);
    report.product_states = parent_.size();
    report.product_transitions = edges_;
    report.environment_states = environment_states();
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
        report.failed = Check::alphabet;
        report.message = "controller " + c.id().value + ": action " + name + " is not an action of the model";
        return false;
      }
      if (check_flags && c.controllable(l) != is_controllable(*id)) {
        report.failed = Check::alphabet;
        report.message = "controller " + c.id().value + ": action " + name + " is " +
                         (c.controllable(l) ? "controllable" : "uncontrollable") +
                         " in the controller but not in the model";
        return false;
      }
      m.to_loop[l] = *id;
      m.named[*id] = 1;
    }
    return true;
  }

  /// The updates in order: the earlier ones, then the one checked.
  [[nodiscard]] const UpdatePhase& phase_of(std::size_t i) const {
    return i < loop_.earlier.size() ? loop_.earlier[i] : *loop_.update;
  }

  bool map_controllers(Report& report) {
    if (!loop_.earlier.empty() && !loop_.update) {
      report.failed = Check::alphabet;
      report.message = "earlier updates without an update to check";
      return false;
    }
    if (!map_controller(loop_.controller, old_, !loop_.update, report)) return false;
    for (std::size_t i = 0; i < loop_.environment_parts.size(); ++i)
      if (loop_.environment_parts[i].num_states() == 0) {
        report.failed = Check::alphabet;
        report.message = "environment part " + std::to_string(i) + " has no states";
        return false;
      }
    const std::size_t labels = loop_.alphabet.size();
    auto own = [&](std::unique_ptr<EnvGraph> g) {
      graphs_.push_back(std::move(g));
      return graphs_.back().get();
    };
    ctl_.assign(stages_ + 1, {});
    env_.assign(nenv_, nullptr);
    ctl_[0] = old_;
    env_[0] = loop_.environment_parts.empty()
                  ? own(std::make_unique<LtsEnv>(loop_.environment, labels))
                  : own(std::make_unique<ProductEnv>(loop_.environment_parts, loop_.environment_tau, labels));
    if (loop_.update) {
      const Controller* before = &loop_.controller;
      for (std::size_t i = 0; i < stages_; ++i) {
        const auto& u = phase_of(i);
        if (!map_controller(u.next, ctl_[i + 1], i + 1 == stages_, report)) return false;
        if (u.state_map.size() != before->lts().num_states()) {
          report.failed = Check::alphabet;
          report.message = "the state map has " + std::to_string(u.state_map.size()) + " entries for " +
                           std::to_string(before->lts().num_states()) + " states of the old controller";
          return false;
        }
        for (StateId t : u.state_map)
          if (t >= u.next.lts().num_states()) {
            report.failed = Check::alphabet;
            report.message = "the state map names state " + std::to_string(t) + " of an update controller with " +
                             std::to_string(u.next.lts().num_states()) + " states";
            return false;
          }
        for (std::size_t k = 0; k < u.mapping_parts.size(); ++k)
          if (u.mapping_parts[k].num_states() == 0) {
            report.failed = Check::alphabet;
            report.message = "mapping environment part " + std::to_string(k) + " has no states";
            return false;
          }
        env_[i + 1] = u.mapping_parts.empty()
                          ? own(std::make_unique<LtsEnv>(u.mapping, labels))
                          : own(std::make_unique<ProductEnv>(u.mapping_parts, u.mapping_tau, labels));
        before = &u.next;
      }
    } else {
      env_[1] = env_[0];  // unused: no mapping environment
    }
    return true;
  }

  [[nodiscard]] bool is_dcu(LabelId l) const { return std::find(dcu_.begin(), dcu_.end(), l) != dcu_.end(); }
  /// The label a move of `stage` is observed and traced under (an earlier update's own actions renamed).
  [[nodiscard]] LabelId observed(std::size_t stage, LabelId l) const {
    if (stage == 0 || stage >= stages_) return l;
    const auto it = renamed_[stage].find(l);
    return it == renamed_[stage].end() ? l : it->second;
  }

  [[nodiscard]] const std::uint32_t* at(std::uint32_t s) const { return words_.data() + std::size_t{s} * width_; }

  std::uint32_t intern(const std::vector<std::uint32_t>& key, std::uint32_t parent, LabelId label, bool& fresh) {
    const auto h = hash_words(key.data(), key.size());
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
      out.push_back(names_[parent_label_[s]]);
      s = parent_[s];
    }
    std::reverse(out.begin(), out.end());
    return out;
  }

  void fail(Report& report, Check check, std::uint32_t s, std::string message, std::optional<LabelId> last = {}) {
    report.failed = check;
    report.trace = path_to(s);
    if (last) report.trace.push_back(names_[*last]);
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
  static void env_targets(EnvGraph& e, StateId s, LabelId l, std::vector<StateId>& out) {
    out.clear();
    const auto& alpha = e.alphabet();
    if (l >= alpha.size() || !alpha[l]) {
      out.push_back(s);
      return;
    }
    for (const auto& edge : e.out(s))
      if (edge.label == l) out.push_back(edge.target);
  }

  void explore(Report& report) {
    const ClosedLoop& L = loop_;
    const bool has_update = L.update.has_value();
    // Key: stage (0 the first controller, n after the n-th hot swap), controller state, completion
    // flags of the stage's update, the state of every environment, monitor states, condition slots.
    std::vector<std::uint32_t> key(width_, 0), next(width_);
    key[0] = 0;
    key[1] = L.controller.lts().initial();
    for (std::size_t j = 0; j < nenv_; ++j) key[3 + j] = (j == 0 || has_update) ? env_[j]->initial() : 0;
    for (std::size_t k = 0; k < np_; ++k) key[base_ + k] = L.properties[k].monitor.initial();
    const auto v0 = eval_.initial();
    for (std::size_t i = 0; i < v0.size(); ++i) key[base_ + np_ + i] = v0[i];
    bool fresh = false;
    intern(key, kNone, 0, fresh);
    if (env_[0]->is_error(env_[0]->initial())) {
      fail(report, Check::error_reachable, 0, "the initial state of the environment is ERROR");
      return;
    }
    auto flag_of = [&](LabelId l) -> std::uint32_t {
      for (std::size_t i = 1; i < dcu_.size(); ++i)
        if (dcu_[i] == l) return 1U << (i - 1);
      return 0;
    };
    std::vector<LabelId> labels;
    std::vector<StateId> cs, es, envs(nenv_);
    std::vector<std::vector<StateId>> options(np_), follow(nenv_);
    std::vector<char> values(eval_.slots());
    progress::Activity activity("verifying: exploring the closed loop");
    for (std::uint32_t s = 0; s < parent_.size() && parent_.size() <= L.max_states; ++s) {
      activity.update(parent_.size());
      moves_.emplace_back();
      const std::vector<std::uint32_t> cur(at(s), at(s) + width_);
      const std::size_t stage = cur[0];
      const bool old_stage = has_update && stage < stages_;
      const Mapped& ctl = ctl_[stage];
      EnvGraph& env = *env_[stage];
      const std::size_t last_follower = old_stage ? nenv_ - 1 : stage;
      const bool check_blocking = !old_stage;
      labels.clear();
      for (const auto& e : ctl.lts->out(cur[1])) labels.push_back(ctl.to_loop[e.label]);
      for (const auto& e : env.out(cur[3 + stage])) labels.push_back(e.label);
      std::sort(labels.begin(), labels.end());
      labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
      auto step = [&](LabelId l, std::uint32_t to_stage, StateId c2, std::uint32_t flags) -> bool {
        // Properties observe every move; a constraint removes what it does not allow.
        bool error = false, removed = false;
        std::string violated;
        for (std::size_t k = 0; k < np_; ++k) {
          options[k].clear();
          const Lts& mon = L.properties[k].monitor;
          if (!mon.has_label(l)) {
            options[k].push_back(cur[base_ + k]);
            continue;
          }
          for (const auto& me : mon.out(cur[base_ + k]))
            if (me.label == l) options[k].push_back(me.target);
          if (options[k].empty()) removed = true;
        }
        if (removed) return true;
        std::vector<std::size_t> pick(np_, 0);
        while (true) {
          next = cur;
          next[0] = to_stage;
          next[1] = c2;
          next[2] = flags;
          for (std::size_t j = 0; j < nenv_; ++j) next[3 + j] = envs[j];
          bool gone = false;
          for (std::size_t k = 0; k < np_; ++k) {
            const StateId t = options[k][pick[k]];
            next[base_ + k] = t;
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
              fail(report, Check::error_reachable, s, "ERROR is reachable (property " + violated + " violated)", l);
              return false;
            }
            for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<char>(cur[base_ + np_ + i]);
            eval_.step(values, l);
            for (std::size_t i = 0; i < values.size(); ++i)
              next[base_ + np_ + i] = static_cast<std::uint32_t>(values[i]);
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
          for (const auto& me : mon.out(cur[base_ + k]))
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
        env_targets(env, cur[3 + stage], l, es);
        if (es.empty()) continue;  // the environment does not offer it
        const LabelId seen = observed(stage, l);
        if (!allowed(seen)) continue;
        if (cs.empty()) {
          if (check_blocking && !is_controllable(l) && ctl.named[l]) {
            fail(report, Check::uncontrollable_blocked, s,
                 "the controller blocks the uncontrollable action " + L.alphabet.name(l) + " after the trace");
            return;
          }
          continue;
        }
        // The later environments follow the old run (not an earlier update's own actions).
        bool follower_error = false;
        for (std::size_t j = stage + 1; j <= last_follower; ++j) {
          if (is_dcu(l)) {
            follow[j] = {cur[3 + j]};
            continue;
          }
          env_targets(*env_[j], cur[3 + j], l, follow[j]);
          if (follow[j].empty()) {
            fail(report, Check::alphabet, s,
                 "the mapping environment cannot follow the old system: it does not offer " + L.alphabet.name(l) +
                     " after the trace");
            return;
          }
          for (StateId m : follow[j]) follower_error = follower_error || env_[j]->is_error(m);
        }
        std::uint32_t flags = cur[2];
        if (old_stage && stage > 0) flags |= flag_of(l);
        for (StateId e2 : es) {
          if (env.is_error(e2) || follower_error) {
            fail(report, Check::error_reachable, s, "ERROR is reachable (the environment)", seen);
            return;
          }
          for (StateId c2 : cs) {
            // Every combination of the followers' targets.
            std::vector<std::size_t> pick(nenv_, 0);
            while (true) {
              for (std::size_t j = 0; j < nenv_; ++j)
                envs[j] = j == stage ? e2 : (j > stage && j <= last_follower) ? follow[j][pick[j]] : cur[3 + j];
              if (!step(seen, static_cast<std::uint32_t>(stage), c2, flags)) return;
              std::size_t j = stage + 1;
              for (; j <= last_follower; ++j) {
                if (++pick[j] < follow[j].size()) break;
                pick[j] = 0;
              }
              if (j > last_follower) break;
            }
          }
        }
      }
      // The next hot swap: the first update at any state, a later one once the one before completed.
      if (old_stage && (stage == 0 || cur[2] == 7U)) {
        const auto& u = phase_of(stage);
        for (std::size_t j = 0; j < nenv_; ++j) envs[j] = cur[3 + j];
        if (!step(observed(stage + 1, u.begin), static_cast<std::uint32_t>(stage + 1), u.state_map[cur[1]], 0)) return;
      }
      if (moves_[s].empty()) {
        fail(report, Check::deadlock, s, "the closed loop deadlocks after the trace");
        return;
      }
    }
    if (parent_.size() > L.max_states) {
      report.failed = Check::alphabet;
      report.message = "the closed loop exceeds " + std::to_string(L.max_states) + " states";
    }
  }

  /// Distinct states of the first environment in the explored states (later stages keep its last one).
  [[nodiscard]] std::size_t environment_states() const {
    std::vector<char> seen;
    std::size_t count = 0;
    for (std::uint32_t s = 0; s < parent_.size(); ++s) {
      const std::uint32_t e = at(s)[3];
      if (e >= seen.size()) seen.resize(std::size_t{e} + 1, 0);
      if (!seen[e]) {
        seen[e] = 1;
        ++count;
      }
    }
    return count;
  }

  void describe(Report& report) const {
    auto& c = report.checked;
    c.push_back("no ERROR of the environment" + std::string(loop_.update ? " or the mapping environment" : ""));
    for (const auto& p : loop_.properties)
      c.push_back((p.constraint ? "constraint " : "safety ") + p.name + (p.constraint ? " (assumed)" : ""));
    c.push_back("no deadlock");
    c.push_back(loop_.update ? "no uncontrollable action blocked after the hot swap"
                             : "no uncontrollable action blocked");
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
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<char>(at(s)[base_ + np_ + i]);
      out[s] = eval_.holds(*cond.formula, v) ? 1 : 0;
    }
    return out;
  }

  /// Shortest path inside `member` from `from` to a state with `goal`; appends labels, returns the end.
  std::uint32_t walk(std::uint32_t from, const std::vector<char>& member, const std::vector<char>& goal,
                     bool allow_empty, std::vector<std::string>& labels) const {
    if (allow_empty && goal[from]) return from;
    std::unordered_map<std::uint32_t, std::pair<std::uint32_t, LabelId>> back;
    std::vector<std::uint32_t> queue{from};
    back[from] = {kNone, 0};
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const auto v = queue[q];
      for (const auto& m : moves_[v]) {
        if (!member[m.target]) continue;
        if (goal[m.target]) {
          std::vector<std::string> rev{names_[m.label]};
          for (auto u = v; u != from; u = back.at(u).first) rev.push_back(names_[back.at(u).second]);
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
          n, [&](std::uint32_t v) { return moves_[v].size(); },
          [&](std::uint32_t v, std::size_t k) { return moves_[v][k].target; },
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
      report.failed = Check::fair_cycle;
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
  std::size_t np_, stages_, nenv_, base_ = 0, width_ = 0;
  Mapped old_;
  std::vector<Mapped> ctl_;  ///< by stage: the first controller, then each update's C'
  std::vector<std::unique_ptr<EnvGraph>> graphs_;
  std::vector<EnvGraph*> env_;                       ///< by stage: E, then each update's mapping environment
  std::vector<LabelId> dcu_;                         ///< beginUpdate, stopOldSpec, reconfigure, startNewSpec
  std::vector<std::map<LabelId, LabelId>> renamed_;  ///< by stage: an earlier update's own actions
  std::vector<std::string> names_;                   ///< label names, renamed ones included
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
