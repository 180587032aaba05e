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

std::size_t Lts::memory_bytes() const {
  return offsets_.capacity() * sizeof(std::uint32_t) + edges_.capacity() * sizeof(Edge) +
         alphabet_.capacity() * sizeof(LabelId);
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
  lts.offsets_ = std::move(offsets);
  lts.edges_ = std::move(edges);
  return lts;
}

void LtsBuilder::add_transition(StateId from, LabelId label, StateId to) { triples_.push_back({from, label, to}); }

Lts LtsBuilder::build() && {
  if (num_states_ == 0) num_states_ = 1;
  if (initial_ >= num_states_) throw std::invalid_argument("LTS initial state out of range");
  if (error_ && *error_ >= num_states_) throw std::invalid_argument("LTS error state out of range");
  Lts lts;
  lts.initial_ = initial_;
  lts.error_ = error_;
  // Counting sort by source, then sort each row.
  lts.offsets_.assign(num_states_ + 1, 0);
  for (const auto& t : triples_) {
    if (t.from >= num_states_ || t.to >= num_states_)
      throw std::invalid_argument("LTS transition endpoint out of range");
    ++lts.offsets_[t.from + 1];
  }
  for (std::size_t s = 0; s < num_states_; ++s) lts.offsets_[s + 1] += lts.offsets_[s];
  std::vector<Edge> edges(triples_.size());
  {
    std::vector<std::uint32_t> fill(lts.offsets_.begin(), lts.offsets_.end() - 1);
    for (const auto& t : triples_) edges[fill[t.from]++] = Edge{t.label, t.to};
  }
  // Sort and dedup rows, compacting in place.
  std::size_t write = 0;
  std::uint32_t row_start = 0;
  for (std::size_t s = 0; s < num_states_; ++s) {
    const std::uint32_t begin = row_start, end = lts.offsets_[s + 1];
    row_start = end;
    std::sort(edges.begin() + begin, edges.begin() + end);
    const std::size_t new_begin = write;
    for (std::uint32_t i = begin; i < end; ++i) {
      if (write > new_begin && edges[write - 1] == edges[i]) continue;
      edges[write++] = edges[i];
    }
    lts.offsets_[s] = static_cast<std::uint32_t>(new_begin);
  }
  lts.offsets_[num_states_] = static_cast<std::uint32_t>(write);
  edges.resize(write);
  edges.shrink_to_fit();
  {
    LabelId max_label = 0;
    for (const auto& e : edges) max_label = std::max(max_label, e.label);
    std::vector<char> seen(edges.empty() ? 0 : max_label + 1, 0);
    for (const auto& e : edges) seen[e.label] = 1;
    for (LabelId l = 0; l < seen.size(); ++l)
      if (seen[l]) alphabet_.push_back(l);
  }
  std::sort(alphabet_.begin(), alphabet_.end());
  alphabet_.erase(std::unique(alphabet_.begin(), alphabet_.end()), alphabet_.end());
  lts.alphabet_ = std::move(alphabet_);
  lts.edges_ = std::move(edges);
  triples_.clear();
  return lts;
}

}  // namespace ama
