#include "ama/synthesis/formula.hpp"

#include <algorithm>

namespace ama::synthesis {

FluentFormula::FluentFormula() : nodes_{Node{Op::true_, 0, 0, 0}} {}

FluentFormula FluentFormula::constant(bool value) {
  FluentFormula f;
  f.nodes_[0].op = value ? Op::true_ : Op::false_;
  return f;
}

FluentFormula FluentFormula::fluent(std::uint32_t index) {
  FluentFormula f;
  f.nodes_[0] = Node{Op::fluent, index, 0, 0};
  return f;
}

FluentFormula FluentFormula::negation(const FluentFormula& a) {
  FluentFormula f = a;
  const auto root = static_cast<std::uint32_t>(f.nodes_.size() - 1);
  f.nodes_.push_back(Node{Op::not_, 0, root, 0});
  return f;
}

FluentFormula FluentFormula::binary(Op op, const FluentFormula& a, const FluentFormula& b) {
  FluentFormula f = a;
  const auto lhs = static_cast<std::uint32_t>(f.nodes_.size() - 1);
  const auto shift = static_cast<std::uint32_t>(f.nodes_.size());
  for (Node n : b.nodes_) {
    if (n.op == Op::not_ || n.op == Op::and_ || n.op == Op::or_ || n.op == Op::implies || n.op == Op::iff) {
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
  return binary(Op::and_, a, b);
}
FluentFormula FluentFormula::disjunction(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::or_, a, b);
}
FluentFormula FluentFormula::implication(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::implies, a, b);
}
FluentFormula FluentFormula::equivalence(const FluentFormula& a, const FluentFormula& b) {
  return binary(Op::iff, a, b);
}

void FluentFormula::polarities(std::vector<std::uint8_t>& polarity) const {
  if (polarity.size() < fluent_bound()) polarity.resize(fluent_bound(), 0);
  node_polarity(static_cast<std::uint32_t>(nodes_.size() - 1), 1, polarity);
}

void FluentFormula::node_polarity(std::uint32_t n, std::uint8_t sign, std::vector<std::uint8_t>& polarity) const {
  const Node& node = nodes_[n];
  const auto flip = static_cast<std::uint8_t>(sign ^ 3U);
  switch (node.op) {
    case Op::true_:
    case Op::false_:
      return;
    case Op::fluent:
      polarity[node.arg] |= sign;
      return;
    case Op::not_:
      node_polarity(node.lhs, flip, polarity);
      return;
    case Op::and_:
    case Op::or_:
      node_polarity(node.lhs, sign, polarity);
      node_polarity(node.rhs, sign, polarity);
      return;
    case Op::implies:
      node_polarity(node.lhs, flip, polarity);
      node_polarity(node.rhs, sign, polarity);
      return;
    case Op::iff:
      node_polarity(node.lhs, 3, polarity);
      node_polarity(node.rhs, 3, polarity);
      return;
  }
}

bool FluentFormula::eval_node(std::uint32_t n, std::span<const std::uint64_t> words) const {
  const Node& node = nodes_[n];
  switch (node.op) {
    case Op::true_:
      return true;
    case Op::false_:
      return false;
    case Op::fluent:
      return (node.arg >> 6) < words.size() && ((words[node.arg >> 6] >> (node.arg & 63)) & 1U);
    case Op::not_:
      return !eval_node(node.lhs, words);
    case Op::and_:
      return eval_node(node.lhs, words) && eval_node(node.rhs, words);
    case Op::or_:
      return eval_node(node.lhs, words) || eval_node(node.rhs, words);
    case Op::implies:
      return !eval_node(node.lhs, words) || eval_node(node.rhs, words);
    case Op::iff:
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
    if (n.op == Op::fluent) bound = std::max(bound, n.arg + 1);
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
    case Op::true_:
      out.append("true");
      break;
    case Op::false_:
      out.append("false");
      break;
    case Op::fluent:
      if (node.arg < names.size()) {
        out.append(names[node.arg]);
      } else {
        out.append("fluent#");
        out.append(std::to_string(node.arg));
      }
      break;
    case Op::not_:
      out.append("!");
      out.append(node_string(node.lhs, names));
      break;
    case Op::and_:
      bin("&&");
      break;
    case Op::or_:
      bin("||");
      break;
    case Op::implies:
      bin("->");
      break;
    case Op::iff:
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
      case Op::true_:
        built[i] = logic::make_constant(true);
        break;
      case Op::false_:
        built[i] = logic::make_constant(false);
        break;
      case Op::fluent:
        built[i] = logic::make_fluent(n.arg);
        break;
      case Op::not_:
        built[i] = logic::make_unary(logic::Op::not_, built[n.lhs]);
        break;
      case Op::and_:
        built[i] = logic::make_binary(logic::Op::and_, built[n.lhs], built[n.rhs]);
        break;
      case Op::or_:
        built[i] = logic::make_binary(logic::Op::or_, built[n.lhs], built[n.rhs]);
        break;
      case Op::implies:
        built[i] = logic::make_binary(logic::Op::implies, built[n.lhs], built[n.rhs]);
        break;
      case Op::iff:
        built[i] = logic::make_binary(logic::Op::iff, built[n.lhs], built[n.rhs]);
        break;
    }
  }
  return built.back();
}

}  // namespace ama::synthesis
