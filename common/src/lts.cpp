#include "ama/common/lts.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ama {

bool Lts::has_label(LabelId l) const { return std::binary_search(alphabet_.begin(), alphabet_.end(), l); }

std::optional<StateId> Lts::successor(StateId s, LabelId label) const {
  auto edges = out(s);
  auto it = std::lower_bound(edges.begin(), edges.end(), Edge{label, 0});
  if (it != edges.end() && it->label == label) return it->target;
  return std::nullopt;
}

const std::vector<std::uint32_t>& Lts::offsets() const {
  static const std::vector<std::uint32_t> none;
  return rows_ ? rows_->offsets : none;
}

const std::vector<Edge>& Lts::edges() const {
  static const std::vector<Edge> none;
  return rows_ ? rows_->edges : none;
}

std::size_t Lts::memory_bytes() const {
  return (rows_ ? rows_->offsets.capacity() * sizeof(std::uint32_t) + rows_->edges.capacity() * sizeof(Edge) : 0) +
         alphabet_.capacity() * sizeof(LabelId);
}

bool operator==(const Lts& a, const Lts& b) {
  return a.initial_ == b.initial_ && a.error_ == b.error_ && a.alphabet_ == b.alphabet_ &&
         (a.rows_ == b.rows_ || (a.offsets() == b.offsets() && a.edges() == b.edges()));
}

void Lts::set_rows(std::vector<std::uint32_t> offsets, std::vector<Edge> edges) {
  auto rows = std::make_shared<Rows>();
  rows->offsets = std::move(offsets);
  rows->edges = std::move(edges);
  offsets_ = rows->offsets.data();
  edges_ = rows->edges.data();
  states_ = rows->offsets.empty() ? 0 : rows->offsets.size() - 1;
  transitions_ = rows->edges.size();
  rows_ = std::move(rows);
}

std::optional<Lts> Lts::from_csr(StateId initial, std::size_t num_labels, std::vector<std::uint32_t> offsets,
                                 std::vector<Edge> edges, std::string& why) {
  if (offsets.size() < 2) {
    why = "no states";
    return std::nullopt;
  }
  const std::size_t n = offsets.size() - 1;
  if (initial >= n) {
    why = "initial state " + std::to_string(initial) + " is not a state (" + std::to_string(n) + " states)";
    return std::nullopt;
  }
  if (offsets[0] != 0 || offsets[n] != edges.size()) {
    why = "row offsets do not span the " + std::to_string(edges.size()) + " transitions";
    return std::nullopt;
  }
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t begin = offsets[s], end = offsets[s + 1];
    if (end < begin || end > edges.size()) {
      why = "row offsets decrease at state " + std::to_string(s);
      return std::nullopt;
    }
    for (std::uint32_t i = begin; i < end; ++i) {
      if (edges[i].target >= n) {
        why = "transition " + std::to_string(i) + " from state " + std::to_string(s) + " goes to " +
              std::to_string(edges[i].target) + ", not a state (" + std::to_string(n) + " states)";
        return std::nullopt;
      }
      if (edges[i].label >= num_labels) {
        why = "transition " + std::to_string(i) + " has action " + std::to_string(edges[i].label) +
              ", not an action (" + std::to_string(num_labels) + " actions)";
        return std::nullopt;
      }
      if (i > begin && !(edges[i - 1] < edges[i])) {
        why = "transitions of state " + std::to_string(s) + " are not sorted by (action, target) without duplicates";
        return std::nullopt;
      }
    }
  }
  Lts lts;
  lts.initial_ = initial;
  lts.alphabet_.resize(num_labels);
  for (std::size_t l = 0; l < num_labels; ++l) lts.alphabet_[l] = static_cast<LabelId>(l);
  lts.set_rows(std::move(offsets), std::move(edges));
  return lts;
}

void LtsBuilder::add_transition(StateId from, LabelId label, StateId to) { triples_.push_back({from, label, to}); }

Lts LtsBuilder::build() && {
  if (num_states_ == 0) num_states_ = 1;
  if (initial_ >= num_states_) throw std::invalid_argument("LTS initial state out of range");
  if (error_ && *error_ >= num_states_) throw std::invalid_argument("LTS error state out of range");
  // Counting sort by source; lts_from_rows sorts each row.
  std::vector<std::uint32_t> offsets(num_states_ + 1, 0);
  for (const auto& t : triples_) {
    if (t.from >= num_states_ || t.to >= num_states_)
      throw std::invalid_argument("LTS transition endpoint out of range");
    ++offsets[t.from + 1];
  }
  for (std::size_t s = 0; s < num_states_; ++s) offsets[s + 1] += offsets[s];
  std::vector<Edge> edges(triples_.size());
  {
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (const auto& t : triples_) edges[fill[t.from]++] = Edge{t.label, t.to};
  }
  triples_.clear();
  triples_.shrink_to_fit();
  return lts_from_rows(std::move(offsets), std::move(edges), initial_, error_, std::move(alphabet_));
}

Lts lts_from_rows(std::vector<std::uint32_t> offsets, std::vector<Edge> edges, StateId initial,
                  std::optional<StateId> error, std::vector<LabelId> labels) {
  if (offsets.empty()) offsets.push_back(0);
  if (offsets.front() != 0 || offsets.back() != edges.size())
    throw std::invalid_argument("LTS rows do not cover the edges");
  const std::size_t num_states = offsets.size() - 1;
  if (num_states == 0) {
    offsets.push_back(0);
    if (!edges.empty()) throw std::invalid_argument("LTS rows do not cover the edges");
  }
  const std::size_t n = offsets.size() - 1;
  if (initial >= n) throw std::invalid_argument("LTS initial state out of range");
  if (error && *error >= n) throw std::invalid_argument("LTS error state out of range");
  Lts lts;
  lts.initial_ = initial;
  lts.error_ = error;
  // Sort and dedup rows, compacting in place.
  std::size_t write = 0;
  std::uint32_t row_start = 0;
  LabelId max_label = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t begin = row_start, end = offsets[s + 1];
    if (end < begin) throw std::invalid_argument("LTS rows do not cover the edges");
    row_start = end;
    if (!std::is_sorted(edges.begin() + begin, edges.begin() + end))
      std::sort(edges.begin() + begin, edges.begin() + end);
    const std::size_t new_begin = write;
    for (std::uint32_t i = begin; i < end; ++i) {
      if (edges[i].target >= n) throw std::invalid_argument("LTS transition endpoint out of range");
      if (write > new_begin && edges[write - 1] == edges[i]) continue;
      max_label = std::max(max_label, edges[i].label);
      edges[write++] = edges[i];
    }
    offsets[s] = static_cast<std::uint32_t>(new_begin);
  }
  offsets[n] = static_cast<std::uint32_t>(write);
  if (write != edges.size()) {
    edges.resize(write);
    edges.shrink_to_fit();
  }
  {
    std::vector<char> seen(edges.empty() ? 0 : max_label + 1, 0);
    for (const auto& e : edges) seen[e.label] = 1;
    for (LabelId l = 0; l < seen.size(); ++l)
      if (seen[l]) labels.push_back(l);
  }
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  lts.alphabet_ = std::move(labels);
  lts.set_rows(std::move(offsets), std::move(edges));
  return lts;
}

}  // namespace ama
