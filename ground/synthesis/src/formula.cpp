#include "ama/synthesis/formula.hpp"

#include <algorithm>

namespace ama::synthesis {

FluentFormula::FluentFormula() : nodes_{Node{Op::kTrue, 0, 0, 0}} {}

FluentFormula FluentFormula::constant(bool value) {
  FluentFormula f;
  f.nodes_[0].op = value ? Op::kTrue : Op::kFalse;
  return f;
}

FluentFormula FluentFormula::fluent(std::uint32_t index) {
  FluentFormula f;
  f.nodes_[0] = Node{Op::kFluent, index, 0, 0};
  return f;
}

FluentFormula FluentFormula::negation(const FluentFormula& a) {
  FluentFormula f = a;
  const auto root = static_cast<std::uint32_t>(f.nodes_.size() - 1);
  f.nodes_.push_back(Node{Op::kNot, 0, root, 0});
  return f;
}

FluentFormula FluentFormula::binary(Op op, const FluentFormula& a, const FluentFormula& b) {
  FluentFormula f = a;
  const auto lhs = static_cast<std::uint32_t>(f.nodes_.size() - 1);
  const auto shift = static_cast<std::uint32_t>(f.nodes_.size());
  for (Node n : b.nodes_) {
    if (n.op == Op::kNot || n.op == Op::kAnd || n.op == Op::kOr || n.op == Op::kImplies || n.op == Op::kIff) {
      n.lhs += shift;
      n.rhs += shift;
    }
    f.nodes_.push_back(n);
  }
  const auto rhs = static_cast<std::uint32_t>(f.nodes_.size() - 1);
  f.nodes_.push_back(Node{op, 0, lhs, rhs});
  return f;
}

FluentFormula FluentFormula::conjunction(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::kAnd, a, b);
}
FluentFormula FluentFormula::disjunction(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::kOr, a, b);
}
FluentFormula FluentFormula::implication(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::kImplies, a, b);
}
FluentFormula FluentFormula::equivalence(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::kIff, a, b);
}

bool FluentFormula::eval_node(std::uint32_t n, std::span<const std::uint64_t> words) const {
  const Node& node = nodes_[n];
  switch (node.op) {
    case Op::kTrue:
      return true;
    case Op::kFalse:
      return false;
    case Op::kFluent:
      return (node.arg >> 6) < words.size() && ((words[node.arg >> 6] >> (node.arg & 63)) & 1U);
    case Op::kNot:
      return !eval_node(node.lhs, words);
    case Op::kAnd:
      return eval_node(node.lhs, words) && eval_node(node.rhs, words);
    case Op::kOr:
      return eval_node(node.lhs, words) || eval_node(node.rhs, words);
    case Op::kImplies:
      return !eval_node(node.lhs, words) || eval_node(node.rhs, words);
    case Op::kIff:
      return eval_node(node.lhs, words) == eval_node(node.rhs, words);
  }
  return false;
}

bool FluentFormula::evaluate(std::span<const std::uint64_t> words) const {
  return eval_node(static_cast<std::uint32_t>(nodes_.size() - 1), words);
}

std::uint32_t FluentFormula::fluent_bound() const {
  std::uint32_t bound = 0;
  for (const auto& n : nodes_)
    if (n.op == Op::kFluent) bound = std::max(bound, n.arg + 1);
  return bound;
}

std::string FluentFormula::node_string(std::uint32_t n, const std::vector<std::string>& names) const {
  const Node& node = nodes_[n];
  std::string out;
  auto bin = [&](const char* op) {
    out.append("(");
    out.append(node_string(node.lhs, names));
    out.append(" ");
    out.append(op);
    out.append(" ");
    out.append(node_string(node.rhs, names));
    out.append(")");
  };
  switch (node.op) {
    case Op::kTrue:
      out.append("true");
      break;
    case Op::kFalse:
      out.append("false");
      break;
    case Op::kFluent:
      if (node.arg < names.size()) {
        out.append(names[node.arg]);
      } else {
        out.append("fluent#");
        out.append(std::to_string(node.arg));
      }
      break;
    case Op::kNot:
      out.append("!");
      out.append(node_string(node.lhs, names));
      break;
    case Op::kAnd:
      bin("&&");
      break;
    case Op::kOr:
      bin("||");
      break;
    case Op::kImplies:
      bin("->");
      break;
    case Op::kIff:
      bin("<->");
      break;
  }
  return out;
}

std::string FluentFormula::to_string(const std::vector<std::string>& names) const {
  return node_string(static_cast<std::uint32_t>(nodes_.size() - 1), names);
}

logic::FormulaPtr FluentFormula::to_formula() const {
  std::vector<logic::FormulaPtr> built(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    switch (n.op) {
      case Op::kTrue:
        built[i] = logic::make_constant(true);
        break;
      case Op::kFalse:
        built[i] = logic::make_constant(false);
        break;
      case Op::kFluent:
        built[i] = logic::make_fluent(n.arg);
        break;
      case Op::kNot:
        built[i] = logic::make_unary(logic::Op::not_, built[n.lhs]);
        break;
      case Op::kAnd:
        built[i] = logic::make_binary(logic::Op::and_, built[n.lhs], built[n.rhs]);
        break;
      case Op::kOr:
        built[i] = logic::make_binary(logic::Op::or_, built[n.lhs], built[n.rhs]);
        break;
      case Op::kImplies:
        built[i] = logic::make_binary(logic::Op::implies, built[n.lhs], built[n.rhs]);
        break;
      case Op::kIff:
        built[i] = logic::make_binary(logic::Op::iff, built[n.lhs], built[n.rhs]);
        break;
    }
  }
  return built.back();
}

}  // namespace ama::synthesis
