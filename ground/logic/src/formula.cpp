#include "ama/logic/formula.hpp"

#include <algorithm>
#include <set>

namespace ama::logic {

FormulaPtr make_constant(bool value) {
  auto f = std::make_shared<Formula>();
  f->op = value ? Op::true_ : Op::false_;
  return f;
}
FormulaPtr make_fluent(std::uint32_t index) {
  auto f = std::make_shared<Formula>();
  f->op = Op::fluent;
  f->fluent_index = index;
  return f;
}
FormulaPtr make_action(std::vector<LabelId> labels) {
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  auto f = std::make_shared<Formula>();
  f->op = Op::action;
  f->labels = std::move(labels);
  return f;
}
FormulaPtr make_unary(Op op, FormulaPtr a) {
  auto f = std::make_shared<Formula>();
  f->op = op;
  f->height = a ? a->height + 1 : 1;
  f->lhs = std::move(a);
  return f;
}
FormulaPtr make_binary(Op op, FormulaPtr a, FormulaPtr b) {
  auto f = std::make_shared<Formula>();
  f->op = op;
  f->height = std::max(a ? a->height : 0u, b ? b->height : 0u) + 1;
  f->lhs = std::move(a);
  f->rhs = std::move(b);
  return f;
}

std::string to_string(const Formula& f, const std::vector<Fluent>& fluents, const Alphabet& alphabet) {
  auto sub = [&](const FormulaPtr& p) { return p ? to_string(*p, fluents, alphabet) : std::string("?"); };
  switch (f.op) {
    case Op::true_:
      return "true";
    case Op::false_:
      return "false";
    case Op::fluent:
      return f.fluent_index < fluents.size() ? fluents[f.fluent_index].name : "?";
    case Op::action: {
      if (f.labels.size() == 1) return alphabet.name(f.labels[0]);
      std::string s = "{";
      for (std::size_t i = 0; i < f.labels.size(); ++i) s += (i ? ", " : "") + alphabet.name(f.labels[i]);
      return s + "}";
    }
    case Op::not_:
      return "!" + sub(f.lhs);
    case Op::next:
      return "X " + sub(f.lhs);
    case Op::always:
      return "[]" + sub(f.lhs);
    case Op::eventually:
      return "<>" + sub(f.lhs);
    case Op::and_:
      return "(" + sub(f.lhs) + " && " + sub(f.rhs) + ")";
    case Op::or_:
      return "(" + sub(f.lhs) + " || " + sub(f.rhs) + ")";
    case Op::implies:
      return "(" + sub(f.lhs) + " -> " + sub(f.rhs) + ")";
    case Op::iff:
      return "(" + sub(f.lhs) + " <-> " + sub(f.rhs) + ")";
    case Op::until:
      return "(" + sub(f.lhs) + " U " + sub(f.rhs) + ")";
    case Op::weak_until:
      return "(" + sub(f.lhs) + " W " + sub(f.rhs) + ")";
    case Op::release:
      return "(" + sub(f.lhs) + " R " + sub(f.rhs) + ")";
  }
  return "?";
}

namespace {
bool fluent_only(const Formula& f, std::set<const Formula*>& seen) {
  if (!seen.insert(&f).second) return true;
  if (f.op == Op::action) return false;
  if (f.lhs && !fluent_only(*f.lhs, seen)) return false;
  if (f.rhs && !fluent_only(*f.rhs, seen)) return false;
  return true;
}
}  // namespace

bool is_fluent_only(const Formula& f) {
  std::set<const Formula*> seen;
  return fluent_only(f, seen);
}

namespace {
void collect(const Formula& f, const std::vector<Fluent>& fluents, std::set<LabelId>& out,
             std::set<const Formula*>& seen) {
  if (!seen.insert(&f).second) return;
  if (f.op == Op::action) out.insert(f.labels.begin(), f.labels.end());
  if (f.op == Op::fluent && f.fluent_index < fluents.size()) {
    const auto& fl = fluents[f.fluent_index];
    out.insert(fl.initiating.begin(), fl.initiating.end());
    out.insert(fl.terminating.begin(), fl.terminating.end());
  }
  if (f.lhs) collect(*f.lhs, fluents, out, seen);
  if (f.rhs) collect(*f.rhs, fluents, out, seen);
}
}  // namespace

std::vector<LabelId> formula_alphabet(const Formula& f, const std::vector<Fluent>& fluents) {
  std::set<LabelId> s;
  std::set<const Formula*> seen;
  collect(f, fluents, s, seen);
  return {s.begin(), s.end()};
}

}  // namespace ama::logic
