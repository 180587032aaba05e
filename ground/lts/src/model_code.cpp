// Compiled integer expressions (model_code.hpp).
#include "model_code.hpp"

#include <limits>

#include "ama/common/stack_guard.hpp"

namespace ama::lts {

bool ExprCode::in_scope(const Scope& scope, const std::string& name) {
  for (auto it = scope.rbegin(); it != scope.rend(); ++it)
    if (*it == name) return true;
  return false;
}

bool ExprCode::names_range(const spec::ExprPtr& e, const Scope& scope) const {
  return e && e->kind == spec::Expr::Kind::name && !in_scope(scope, e->text) && !m_.consts.count(e->text) &&
         m_.ranges.count(e->text);
}

bool ExprCode::names_set(const spec::ExprPtr& e, const Scope& scope) const {
  return e && e->kind == spec::Expr::Kind::name && !in_scope(scope, e->text) && !m_.consts.count(e->text) &&
         !m_.ranges.count(e->text) && m_.sets.count(e->text);
}

ExprCode::NodeId ExprCode::add(Node n, const std::vector<NodeId>& kids) {
  n.first = static_cast<std::uint32_t>(kids_.size());
  n.count = static_cast<std::uint32_t>(kids.size());
  kids_.insert(kids_.end(), kids.begin(), kids.end());
  nodes_.push_back(n);
  return static_cast<NodeId>(nodes_.size() - 1);
}

ExprCode::NodeId ExprCode::failure(CompileError error) {
  failures_.push_back(std::move(error));
  Node n;
  n.op = Op::fail;
  n.value = static_cast<std::int64_t>(failures_.size() - 1);
  return add(n, {});
}

ExprCode::NodeId ExprCode::compile_name(const spec::Expr& e, const Scope& scope) {
  for (std::size_t i = scope.size(); i-- > 0;)
    if (scope[i] == e.text) {
      Node n;
      n.op = Op::var;
      n.value = static_cast<std::int64_t>(i);
      n.source = &e;
      return add(n, {});
    }
  Node n;
  n.op = Op::lit;
  n.source = &e;
  if (!m_.consts.count(e.text)) {
    if (e.text == "True" || e.text == "true" || e.text == "TRUE") {
      n.value = 1;
      return add(n, {});
    }
    if (e.text == "False" || e.text == "false" || e.text == "FALSE") {
      n.value = 0;
      return add(n, {});
    }
  }
  try {
    n.value = m_.const_value(e.text, e.location);
  } catch (const CompileError& error) {
    return failure(error);
  }
  return add(n, {});
}

ExprCode::NodeId ExprCode::compile_call(const spec::Expr& e, const Scope& scope) {
  auto f = m_.functions.find(e.text);
  if (f == m_.functions.end()) return failure(CompileError{e.location, "undefined function '" + e.text + "'"});
  const auto& def = *f->second;
  if (def.parameters.size() != e.args.size())
    return failure(CompileError{e.location, "function '" + e.text + "' takes " + std::to_string(def.parameters.size()) +
                                                " arguments, " + std::to_string(e.args.size()) + " given"});
  std::vector<NodeId> args;
  for (const auto& a : e.args) args.push_back(compile(*a, scope));
  auto [it, inserted] = function_index_.try_emplace(e.text, static_cast<std::uint32_t>(functions_.size()));
  if (inserted) {
    functions_.push_back(Function{&def, 0, {}});
    const NodeId body = compile(*def.body, def.parameters);
    functions_[it->second].body = body;
  }
  Node n;
  n.op = Op::call;
  n.value = it->second;
  n.source = &e;
  return add(n, args);
}

ExprCode::NodeId ExprCode::compile(const spec::Expr& e, const Scope& scope) {
  using K = spec::Expr::Kind;
  Node n;
  n.source = &e;
  switch (e.kind) {
    case K::integer:
      n.op = Op::lit;
      n.value = e.value;
      return add(n, {});
    case K::name:
      return compile_name(e, scope);
    case K::call:
      return compile_call(e, scope);
    case K::unary:
      n.op = e.text == "-" ? Op::neg : e.text == "!" ? Op::logical_not : Op::identity;
      return add(n, {compile(*e.args[0], scope)});
    case K::ternary:
      n.op = Op::cond;
      return add(n, {compile(*e.args[0], scope), compile(*e.args[1], scope), compile(*e.args[2], scope)});
    case K::binary: {
      static const std::map<std::string, Op> ops{
          {"+", Op::add}, {"-", Op::sub}, {"*", Op::mul},          {"/", Op::div},        {"\\", Op::div},
          {"%", Op::mod}, {"==", Op::eq}, {"!=", Op::ne},          {"<", Op::lt},         {"<=", Op::le},
          {">", Op::gt},  {">=", Op::ge}, {"&&", Op::logical_and}, {"||", Op::logical_or}};
      auto op = ops.find(e.text);
      std::vector<NodeId> kids;
      for (const auto& a : e.args) kids.push_back(compile(*a, scope));
      if (op == ops.end()) {
        // the interpreter evaluates the operands first, then meets the operator
        n.op = Op::fail;
        failures_.push_back(CompileError{e.location, "unknown operator '" + e.text + "'"});
        n.value = static_cast<std::int64_t>(failures_.size() - 1);
        return add(n, kids);
      }
      n.op = op->second;
      return add(n, kids);
    }
  }
  return failure(CompileError{e.location, "unknown expression"});
}

std::int64_t ExprCode::eval(NodeId id, const std::int64_t* frame) {
  const Node& n = nodes_[id];
  struct Depth {
    int& d;
    ~Depth() { --d; }
  } depth{++depth_};
  if (depth_ > kMaxEvalDepth)
    throw CompileError{n.source ? n.source->location : SourceLocation{},
                       "expression evaluation nests more than " + std::to_string(kMaxEvalDepth) +
                           " levels (constants or functions defined through each other)"};
  if (depth_ % 16 == 0 && stack_nearly_exhausted())
    throw CompileError{n.source ? n.source->location : SourceLocation{},
                       "expression evaluation nests " + std::to_string(depth_) +
                           " levels, more than the stack holds (constants or functions defined through each other)"};
  return eval_node(n, frame);
}

std::int64_t ExprCode::call(const Node& n, const std::int64_t* frame) {
  Function& f = functions_[static_cast<std::size_t>(n.value)];
  ValuesBuffer buffer(n.count);
  std::int64_t* args = buffer.data();
  for (std::uint32_t i = 0; i < n.count; ++i) args[i] = eval(kids_[n.first + i], frame);
  if (const auto* v = f.memo.find(args, n.count)) return *v;
  if (++call_depth_ > 200) {
    call_depth_ = 0;
    throw CompileError{n.source->location, "function calls nest too deeply (recursive definition?)"};
  }
  struct Calls {
    int& d;
    ~Calls() {
      if (d > 0) --d;
    }
  } calls{call_depth_};
  const std::int64_t v = eval(f.body, args);
  f.memo.insert(args, n.count, v);
  return v;
}

std::int64_t ExprCode::eval_node(const Node& n, const std::int64_t* frame) {
  const NodeId* k = kids_.data() + n.first;
  static const SourceLocation nowhere;
  const SourceLocation& at = n.source ? n.source->location : nowhere;
  auto overflow = [&]() -> std::int64_t { throw CompileError{at, "integer overflow"}; };
  switch (n.op) {
    case Op::lit:
      return n.value;
    case Op::var:
      return frame[n.value];
    case Op::fail:
      for (std::uint32_t i = 0; i < n.count; ++i) eval(k[i], frame);
      throw failures_[static_cast<std::size_t>(n.value)];
    case Op::neg: {
      const auto a = eval(k[0], frame);
      if (a == std::numeric_limits<std::int64_t>::min()) return overflow();
      return -a;
    }
    case Op::logical_not:
      return eval(k[0], frame) == 0 ? 1 : 0;
    case Op::identity:
      return eval(k[0], frame);
    case Op::logical_and:
      for (std::uint32_t i = 0; i < n.count; ++i)
        if (eval(k[i], frame) == 0) return 0;
      return 1;
    case Op::logical_or:
      for (std::uint32_t i = 0; i < n.count; ++i)
        if (eval(k[i], frame) != 0) return 1;
      return 0;
    case Op::cond:
      return eval(k[0], frame) != 0 ? eval(k[1], frame) : eval(k[2], frame);
    case Op::call:
      return call(n, frame);
    default:
      break;
  }
  std::int64_t acc = eval(k[0], frame);
  for (std::uint32_t i = 1; i < n.count; ++i) {
    const std::int64_t b = eval(k[i], frame);
    std::int64_t r = 0;
    switch (n.op) {
      case Op::add:
        if (__builtin_add_overflow(acc, b, &r)) return overflow();
        break;
      case Op::sub:
        if (__builtin_sub_overflow(acc, b, &r)) return overflow();
        break;
      case Op::mul:
        if (__builtin_mul_overflow(acc, b, &r)) return overflow();
        break;
      case Op::div:
      case Op::mod:
        if (b == 0) throw CompileError{at, "division by zero"};
        if (acc == std::numeric_limits<std::int64_t>::min() && b == -1) return overflow();
        r = n.op == Op::mod ? acc % b : acc / b;
        break;
      case Op::eq:
        r = acc == b;
        break;
      case Op::ne:
        r = acc != b;
        break;
      case Op::lt:
        r = acc < b;
        break;
      case Op::le:
        r = acc <= b;
        break;
      case Op::gt:
        r = acc > b;
        break;
      case Op::ge:
        r = acc >= b;
        break;
      default:
        break;
    }
    acc = r;
  }
  return acc;
}

}  // namespace ama::lts
