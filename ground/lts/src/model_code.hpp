// Integer expressions compiled once: names resolved to frame slots or folded constants,
// operators to opcodes, `def` functions memoised per argument. Evaluating a compiled expression
// gives what CompiledModel::Impl::eval gives for the same expression in the same environment,
// with the same errors at the same locations (an error the interpreter meets only when it
// evaluates a name, e.g. an undefined name in a branch never taken, is raised only when the
// compiled node is evaluated). Private to ama_lts.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <unordered_map>
#include <vector>

#include "model_impl.hpp"

namespace ama::lts {

/// Hash of a short sequence of integers (process indices, label indices, function arguments).
struct ValuesHash {
  std::size_t operator()(const std::vector<std::int64_t>& v) const noexcept {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ v.size();
    for (auto x : v) {
      h ^= static_cast<std::uint64_t>(x) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 33));
  }
};

/// Room for `n` integers (process indices, label indices, function arguments): on the stack
/// for a few, on the heap for more.
class ValuesBuffer {
 public:
  explicit ValuesBuffer(std::size_t n) {
    if (n > kSmall) large_.resize(n);
  }
  std::int64_t* data() { return large_.empty() ? small_ : large_.data(); }

 private:
  static constexpr std::size_t kSmall = 8;
  std::int64_t small_[kSmall];
  std::vector<std::int64_t> large_;
};

/// Maps short integer sequences to values: a dense table for one small non-negative value,
/// a hash table otherwise.
template <class V>
class ValuesMap {
 public:
  const V* find(const std::int64_t* values, std::size_t n) {
    if (n == 1 && values[0] >= 0 && values[0] < kDense) {
      const auto i = static_cast<std::size_t>(values[0]);
      return i < known_.size() && known_[i] ? &dense_[i] : nullptr;
    }
    key_.assign(values, values + n);
    auto it = other_.find(key_);
    return it == other_.end() ? nullptr : &it->second;
  }
  void insert(const std::int64_t* values, std::size_t n, V v) {
    if (n == 1 && values[0] >= 0 && values[0] < kDense) {
      const auto i = static_cast<std::size_t>(values[0]);
      if (i >= known_.size()) {
        known_.resize(i + 1, 0);
        dense_.resize(i + 1);
      }
      known_[i] = 1;
      dense_[i] = v;
      return;
    }
    other_.emplace(std::vector<std::int64_t>(values, values + n), v);
  }

 private:
  static constexpr std::int64_t kDense = 1 << 20;
  std::vector<char> known_;
  std::vector<V> dense_;
  std::unordered_map<std::vector<std::int64_t>, V, ValuesHash> other_;
  std::vector<std::int64_t> key_;
};

class ExprCode {
 public:
  using NodeId = std::uint32_t;
  /// Variables visible to an expression, outermost first (parameters, then bound indices).
  using Scope = std::vector<std::string>;

  explicit ExprCode(CompiledModel::Impl& model) : m_(model) {}

  /// Compiles `e` for environments whose variables are `scope` (slot i of a frame is scope[i]).
  NodeId compile(const spec::Expr& e, const Scope& scope);
  /// A node that raises `error` when evaluated.
  NodeId failure(CompileError error);
  /// The value of node `n` with the variables' values in `frame`.
  std::int64_t eval(NodeId n, const std::int64_t* frame);
  /// Whether `e` names a range / a set rather than a variable or constant (as Impl::names_range
  /// and Impl::names_set with an environment whose variables are `scope`).
  bool names_range(const spec::ExprPtr& e, const Scope& scope) const;
  bool names_set(const spec::ExprPtr& e, const Scope& scope) const;
  static bool in_scope(const Scope& scope, const std::string& name);

 private:
  enum class Op : std::uint8_t {
    lit,
    var,
    fail,
    neg,
    logical_not,
    identity,
    add,
    sub,
    mul,
    div,
    mod,
    eq,
    ne,
    lt,
    le,
    gt,
    ge,
    logical_and,
    logical_or,
    cond,
    call,
  };
  struct Node {
    Op op = Op::lit;
    std::uint32_t first = 0, count = 0;  // children in kids_
    std::int64_t value = 0;              // lit value, var slot, failure or function index
    const spec::Expr* source = nullptr;
  };
  struct Function {
    const spec::FunctionDef* def = nullptr;
    NodeId body = 0;
    ValuesMap<std::int64_t> memo;
  };
  NodeId add(Node n, const std::vector<NodeId>& kids);
  NodeId compile_name(const spec::Expr& e, const Scope& scope);
  NodeId compile_call(const spec::Expr& e, const Scope& scope);
  std::int64_t eval_node(const Node& n, const std::int64_t* frame);
  std::int64_t call(const Node& n, const std::int64_t* frame);

  CompiledModel::Impl& m_;
  std::vector<Node> nodes_;
  std::vector<NodeId> kids_;
  std::vector<CompileError> failures_;
  std::deque<Function> functions_;  // stable: a body compiles while its callers are
  std::map<std::string, std::uint32_t> function_index_;
  int depth_ = 0;
  int call_depth_ = 0;
};

}  // namespace ama::lts
