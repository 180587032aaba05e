#pragma once
/// Labelled transition systems in compressed sparse row form.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ama/common/alphabet.hpp"

namespace ama {

using StateId = std::uint32_t;

struct Edge {
  LabelId label;
  StateId target;
  friend bool operator==(const Edge&, const Edge&) = default;
  friend auto operator<=>(const Edge&, const Edge&) = default;
};

/// An immutable LTS: states 0..num_states()-1, outgoing edges of each state sorted by
/// (label, target) without duplicates. Labels are ids into an Alphabet kept elsewhere.
/// The alphabet() of the LTS is its set of labels (sorted), which may contain labels
/// that label no transition. An optional error state stands for FSP's ERROR.
class Lts {
 public:
  Lts() = default;
  Lts(const Lts&) = default;
  Lts& operator=(const Lts&) = default;
  Lts(Lts&& o) noexcept { *this = std::move(o); }
  Lts& operator=(Lts&& o) noexcept {
    if (this != &o) {
      initial_ = std::exchange(o.initial_, 0);
      error_ = std::exchange(o.error_, std::nullopt);
      rows_ = std::move(o.rows_);
      offsets_ = std::exchange(o.offsets_, nullptr);
      edges_ = std::exchange(o.edges_, nullptr);
      states_ = std::exchange(o.states_, 0);
      transitions_ = std::exchange(o.transitions_, 0);
      alphabet_ = std::move(o.alphabet_);
      o.alphabet_.clear();
    }
    return *this;
  }

  [[nodiscard]] std::size_t num_states() const { return states_; }
  [[nodiscard]] std::size_t num_transitions() const { return transitions_; }
  [[nodiscard]] StateId initial() const { return initial_; }
  [[nodiscard]] std::span<const Edge> out(StateId s) const { return {edges_ + offsets_[s], edges_ + offsets_[s + 1]}; }
  [[nodiscard]] const std::vector<LabelId>& alphabet() const { return alphabet_; }
  [[nodiscard]] bool has_label(LabelId l) const;
  [[nodiscard]] std::optional<StateId> error_state() const { return error_; }
  [[nodiscard]] bool is_error(StateId s) const { return error_ && *error_ == s; }
  /// The target of `label` from `s` when there is exactly one or more (first one), else nothing.
  [[nodiscard]] std::optional<StateId> successor(StateId s, LabelId label) const;

  /// Raw CSR arrays: edges of state s are edges()[offsets()[s] .. offsets()[s+1]).
  [[nodiscard]] const std::vector<std::uint32_t>& offsets() const;
  [[nodiscard]] const std::vector<Edge>& edges() const;
  /// An Lts from CSR arrays already in the canonical form build() produces: offsets[0] == 0,
  /// non-decreasing, offsets.back() == edges.size(), every row sorted by (label, target) without
  /// duplicates, every target a state, every label below `num_labels`, `initial` a state. Checked
  /// in one pass; nothing (and `why` set) when some part is not so. The alphabet is the labels
  /// 0 .. num_labels-1 (as LtsBuilder with each of them added); no error state.
  [[nodiscard]] static std::optional<Lts> from_csr(StateId initial, std::size_t num_labels,
                                                   std::vector<std::uint32_t> offsets, std::vector<Edge> edges,
                                                   std::string& why);
  /// Bytes held by the arrays (shared by copies: a copy of an Lts shares its transitions).
  [[nodiscard]] std::size_t memory_bytes() const;

  friend bool operator==(const Lts& a, const Lts& b);

 private:
  friend class LtsBuilder;
  friend Lts lts_from_rows(std::vector<std::uint32_t>, std::vector<Edge>, StateId, std::optional<StateId>,
                           std::vector<LabelId>);
  struct Rows {
    std::vector<std::uint32_t> offsets;
    std::vector<Edge> edges;
  };
  void set_rows(std::vector<std::uint32_t> offsets, std::vector<Edge> edges);
  StateId initial_ = 0;
  std::optional<StateId> error_;
  std::shared_ptr<const Rows> rows_;  // immutable, so copies share it
  const std::uint32_t* offsets_ = nullptr;
  const Edge* edges_ = nullptr;
  std::size_t states_ = 0, transitions_ = 0;
  std::vector<LabelId> alphabet_;
};

/// Collects states and transitions in any order and builds an Lts.
class LtsBuilder {
 public:
  explicit LtsBuilder(std::size_t num_states = 0) : num_states_(num_states) {}

  StateId add_state() { return static_cast<StateId>(num_states_++); }
  void ensure_states(std::size_t n) {
    if (n > num_states_) num_states_ = n;
  }
  void add_transition(StateId from, LabelId label, StateId to);
  void add_label(LabelId label) { alphabet_.push_back(label); }
  void set_initial(StateId s) { initial_ = s; }
  void set_error_state(StateId s) { error_ = s; }
  [[nodiscard]] std::size_t num_states() const { return num_states_; }

  /// Sorts and deduplicates; every transition label also joins the alphabet.
  /// Throws std::invalid_argument when a transition or the initial state is out of range.
  [[nodiscard]] Lts build() &&;

 private:
  struct Triple {
    StateId from;
    LabelId label;
    StateId to;
  };
  std::size_t num_states_;
  StateId initial_ = 0;
  std::optional<StateId> error_;
  std::vector<Triple> triples_;
  std::vector<LabelId> alphabet_;
};

/// An Lts from its rows in compressed sparse row form: the edges of state s are
/// edges[offsets[s] .. offsets[s+1]) in any order (each row is sorted and deduplicated here);
/// `labels` join the alphabet beside those of the edges. Builds without a second copy of the
/// edges. Throws std::invalid_argument when the offsets, a target, the initial or the error state
/// are out of range.
[[nodiscard]] Lts lts_from_rows(std::vector<std::uint32_t> offsets, std::vector<Edge> edges, StateId initial,
                                std::optional<StateId> error, std::vector<LabelId> labels = {});

}  // namespace ama
