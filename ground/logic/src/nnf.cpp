#include "nnf.hpp"

#include <algorithm>

namespace ama::logic::detail {

Table::Table() {
  mk(K::t, true, 0, {});
  mk(K::f, true, 0, {});
}

std::uint32_t Table::lit(std::uint32_t atom, bool pos) { return mk(K::lit, pos, atom, {}); }

std::uint32_t Table::next(std::uint32_t a) {
  if (a == kTrue || a == kFalse) return a;
  return mk(K::x, true, 0, {a});
}

std::uint32_t Table::until(std::uint32_t a, std::uint32_t b) {
  if (b == kTrue || b == kFalse) return b;
  if (a == kFalse) return b;
  return mk(K::u, true, 0, {a, b});
}

std::uint32_t Table::weak(std::uint32_t a, std::uint32_t b) {
  if (b == kTrue || a == kTrue) return kTrue;
  if (a == kFalse) return b;
  return mk(K::w, true, 0, {a, b});
}

std::uint32_t Table::conj(std::vector<std::uint32_t> ks) { return nary(K::and_, std::move(ks)); }
std::uint32_t Table::disj(std::vector<std::uint32_t> ks) { return nary(K::or_, std::move(ks)); }

std::uint32_t Table::nary(K k, std::vector<std::uint32_t> ks) {
  const std::uint32_t unit = k == K::and_ ? kTrue : kFalse, zero = k == K::and_ ? kFalse : kTrue;
  std::vector<std::uint32_t> flat;
  for (auto c : ks) {
    if (c == unit) continue;
    if (c == zero) return zero;
    if (nodes_[c].k == k)
      flat.insert(flat.end(), nodes_[c].kids.begin(), nodes_[c].kids.end());
    else
      flat.push_back(c);
  }
  std::sort(flat.begin(), flat.end());
  flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
  // complementary literals
  for (std::size_t i = 0; i + 1 < flat.size(); ++i) {
    const Node& a = nodes_[flat[i]];
    if (a.k != K::lit) continue;
    for (std::size_t j = i + 1; j < flat.size(); ++j) {
      const Node& b = nodes_[flat[j]];
      if (b.k == K::lit && b.atom == a.atom && b.pos != a.pos) return zero;
    }
  }
  if (flat.empty()) return unit;
  if (flat.size() == 1) return flat[0];
  return mk(k, true, 0, std::move(flat));
}

std::uint32_t Table::mk(K k, bool pos, std::uint32_t atom, std::vector<std::uint32_t> kids) {
  std::vector<std::uint32_t> key;
  key.reserve(kids.size() + 3);
  key.push_back(static_cast<std::uint32_t>(k));
  key.push_back(pos ? 1u : 0u);
  key.push_back(atom);
  key.insert(key.end(), kids.begin(), kids.end());
  auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{k, pos, atom, std::move(kids)});
  index_.emplace(std::move(key), id);
  return id;
}

void Translation::collect(const Formula& formula) {
  // Fluents get the first slots, action atoms the next ones (two passes).
  std::vector<const Formula*> stack{&formula};
  std::vector<const Formula*> order;
  seen_.clear();
  while (!stack.empty()) {
    const Formula* f = stack.back();
    stack.pop_back();
    if (!seen_.insert(f).second) continue;
    order.push_back(f);
    if (f->rhs) stack.push_back(f->rhs.get());
    if (f->lhs) stack.push_back(f->lhs.get());
  }
  for (const Formula* f : order)
    if (f->op == Op::fluent && !fluent_slot.count(f->fluent_index)) {
      fluent_slot[f->fluent_index] = static_cast<std::uint32_t>(fluent_slots.size());
      fluent_slots.push_back(f->fluent_index);
    }
  for (const Formula* f : order)
    if (f->op == Op::action && !action_slot.count(f->labels)) {
      action_slot[f->labels] = static_cast<std::uint32_t>(fluent_slots.size() + action_sets.size());
      action_sets.push_back(f->labels);
    }
}

std::uint32_t Translation::nnf(const Formula& f, bool neg) {
  const auto key = std::make_pair(&f, neg);
  if (auto it = nnf_memo_.find(key); it != nnf_memo_.end()) return it->second;
  const std::uint32_t r = nnf_uncached(f, neg);
  nnf_memo_.emplace(key, r);
  return r;
}

std::uint32_t Translation::nnf_uncached(const Formula& f, bool neg) {
  Table& t = table;
  switch (f.op) {
    case Op::true_:
      return neg ? Table::kFalse : Table::kTrue;
    case Op::false_:
      return neg ? Table::kTrue : Table::kFalse;
    case Op::fluent:
      return t.lit(fluent_slot.at(f.fluent_index), !neg);
    case Op::action:
      return t.lit(action_slot.at(f.labels), !neg);
    case Op::not_:
      return nnf(*f.lhs, !neg);
    case Op::and_:
      return neg ? t.disj2(nnf(*f.lhs, true), nnf(*f.rhs, true)) : t.conj2(nnf(*f.lhs, false), nnf(*f.rhs, false));
    case Op::or_:
      return neg ? t.conj2(nnf(*f.lhs, true), nnf(*f.rhs, true)) : t.disj2(nnf(*f.lhs, false), nnf(*f.rhs, false));
    case Op::implies:
      return neg ? t.conj2(nnf(*f.lhs, false), nnf(*f.rhs, true)) : t.disj2(nnf(*f.lhs, true), nnf(*f.rhs, false));
    case Op::iff: {
      const auto a = nnf(*f.lhs, false), na = nnf(*f.lhs, true), b = nnf(*f.rhs, false), nb = nnf(*f.rhs, true);
      return neg ? t.disj2(t.conj2(a, nb), t.conj2(na, b)) : t.disj2(t.conj2(a, b), t.conj2(na, nb));
    }
    case Op::next:
      return t.next(nnf(*f.lhs, neg));
    case Op::always:  // []a = a W false ; ![]a = true U !a
      return neg ? t.until(Table::kTrue, nnf(*f.lhs, true)) : t.weak(nnf(*f.lhs, false), Table::kFalse);
    case Op::eventually:
      return neg ? t.weak(nnf(*f.lhs, true), Table::kFalse) : t.until(Table::kTrue, nnf(*f.lhs, false));
    case Op::until: {  // !(a U b) = !b W (!a && !b)
      if (!neg) return t.until(nnf(*f.lhs, false), nnf(*f.rhs, false));
      const auto nb = nnf(*f.rhs, true);
      return t.weak(nb, t.conj2(nnf(*f.lhs, true), nb));
    }
    case Op::weak_until: {  // !(a W b) = !b U (!a && !b)
      if (!neg) return t.weak(nnf(*f.lhs, false), nnf(*f.rhs, false));
      const auto nb = nnf(*f.rhs, true);
      return t.until(nb, t.conj2(nnf(*f.lhs, true), nb));
    }
    case Op::release: {  // a R b = b W (a && b) ; !(a R b) = !a U !b
      if (neg) return t.until(nnf(*f.lhs, true), nnf(*f.rhs, true));
      const auto b = nnf(*f.rhs, false);
      return t.weak(b, t.conj2(nnf(*f.lhs, false), b));
    }
  }
  return Table::kTrue;
}

std::uint32_t progress(Table& t, std::uint32_t id, const std::vector<bool>& v,
                       std::unordered_map<std::uint32_t, std::uint32_t>& memo) {
  auto it = memo.find(id);
  if (it != memo.end()) return it->second;
  const Node n = t.at(id);
  std::uint32_t r = id;
  switch (n.k) {
    case K::t:
    case K::f:
      r = id;
      break;
    case K::lit:
      r = v[n.atom] == n.pos ? Table::kTrue : Table::kFalse;
      break;
    case K::and_:
    case K::or_: {
      std::vector<std::uint32_t> ks;
      ks.reserve(n.kids.size());
      for (auto c : n.kids) ks.push_back(progress(t, c, v, memo));
      r = n.k == K::and_ ? t.conj(std::move(ks)) : t.disj(std::move(ks));
      break;
    }
    case K::x:
      r = n.kids[0];
      break;
    case K::u:
    case K::w: {
      const auto pa = progress(t, n.kids[0], v, memo), pb = progress(t, n.kids[1], v, memo);
      r = t.disj2(pb, t.conj2(pa, id));
      break;
    }
  }
  memo.emplace(id, r);
  return r;
}

void atoms_of(const Table& t, std::uint32_t id, std::vector<bool>& used, std::vector<char>& seen) {
  if (id < seen.size() && seen[id]) return;
  if (id >= seen.size()) seen.resize(id + 1, 0);
  seen[id] = 1;
  const Node& n = t.at(id);
  if (n.k == K::lit) used[n.atom] = true;
  for (auto c : n.kids) atoms_of(t, c, used, seen);
}

std::vector<LabelId> formula_labels(const std::vector<Fluent>& fluents, const Translation& tr) {
  std::vector<LabelId> u;
  for (auto fi : tr.fluent_slots) {
    u.insert(u.end(), fluents[fi].initiating.begin(), fluents[fi].initiating.end());
    u.insert(u.end(), fluents[fi].terminating.begin(), fluents[fi].terminating.end());
  }
  for (const auto& s : tr.action_sets) u.insert(u.end(), s.begin(), s.end());
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  return u;
}

}  // namespace ama::logic::detail
