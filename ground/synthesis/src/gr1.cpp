#include "ama/synthesis/gr1.hpp"

#include <algorithm>

#include "ama/common/progress.hpp"
#include "huge_pages.hpp"

namespace ama::synthesis {

std::size_t Gr1Solution::memory_bytes() const {
  std::size_t b = winning.memory_bytes() + safe.memory_bytes() + loss.capacity() + failed_guarantee.capacity() * 4;
  for (const auto& r : rank) b += r.capacity() * 4;
  for (const auto& bl : blocks) b += bl.capacity() * 8;
  return b;
}

namespace {

constexpr std::uint32_t kInf = Gr1Solution::kInfinite;

/// Working state of one solve: membership arrays as bytes for fast random access.
class Solver {
 public:
  explicit Solver(const Game& g) : g_(g), n_(g.num_states()) {}

  Gr1Solution run(const ProgressFn& progress) {
    Gr1Solution sol;
    sol.loss.assign(n_, LossKind::none);
    sol.failed_guarantee.assign(n_, kInf);
    detail::assign_huge(in_z_, n_, std::uint8_t{0});
    safe_region(sol);
    const std::size_t k = std::max<std::size_t>(1, g_.guarantees().size());
    sol.rank.resize(k);
    for (auto& r : sol.rank) detail::assign_huge(r, n_, kInf);
    sol.blocks.assign(k, {});
    detail::assign_huge(in_y_, n_, std::uint8_t{0});
    detail::assign_huge(counter_, n_, std::uint32_t{0});
    detail::assign_huge(counter2_, n_, std::uint32_t{0});
    detail::assign_huge(bad_, n_, std::uint8_t{0});
    while (true) {
      ++sol.outer_rounds;
      bool changed = false;
      for (std::size_t j = 0; j < k; ++j) {
        if (progress) progress("solve", sol.outer_rounds * k + j);
        const StateSet* goal = g_.guarantees().empty() ? nullptr : &g_.guarantees()[j];
        sol.inner_iterations += compute_y(goal, sol.rank[j], sol.blocks[j]);
        for (std::size_t s = 0; s < n_; ++s) {
          if (in_z_[s] && !in_y_[s]) {
            in_z_[s] = 0;
            sol.loss[s] = LossKind::liveness;
            sol.failed_guarantee[s] = static_cast<std::uint32_t>(j);
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
    sol.winning = StateSet(n_);
    for (std::size_t s = 0; s < n_; ++s)
      if (in_z_[s]) sol.winning.set(s);
    return sol;
  }

 private:
  /// The complement of the environment's attractor to ERROR and dead ends.
  void safe_region(Gr1Solution& sol) {
    std::vector<std::uint32_t> remaining(n_);
    std::vector<StateId> queue;
    std::vector<std::uint8_t> bad(n_, 0);
    for (StateId s = 0; s < n_; ++s) {
      remaining[s] = static_cast<std::uint32_t>(g_.out(s).size());
      if (g_.is_error(s) || g_.is_dead_end(s)) {
        bad[s] = 1;
        queue.push_back(s);
      }
    }
    for (std::size_t q = 0; q < queue.size(); ++q) {
      for (StateId p : g_.in(queue[q])) {
        if (bad[p]) continue;
        if (g_.owner(p) == Owner::environment || --remaining[p] == 0) {
          bad[p] = 1;
          queue.push_back(p);
        }
      }
    }
    sol.safe = StateSet(n_);
    for (StateId s = 0; s < n_; ++s) {
      in_z_[s] = !bad[s];
      if (bad[s])
        sol.loss[s] = LossKind::safety;
      else
        sol.safe.set(s);
    }
  }

  /// Adds `s` to Y with rank `r` and queues it for the attractor.
  void add(StateId s, std::uint32_t r, std::vector<std::uint32_t>& rank) {
    in_y_[s] = 1;
    rank[s] = r;
    work_.push_back(s);
  }

  /// Controller attractor (inside Z) of everything queued in work_, giving fresh ranks.
  void attract(std::vector<std::uint32_t>& rank) {
    for (std::size_t q = 0; q < work_.size(); ++q) {
      for (StateId p : g_.in(work_[q])) {
        if (!in_z_[p] || in_y_[p]) continue;
        if (g_.owner(p) == Owner::controller || --counter_[p] == 0) add(p, next_rank_++, rank);
      }
    }
    work_.clear();
  }

  /// mu Y. \/_i nu X. (G & CPre(Z)) | CPre(Y) | (!A_i & CPre(X)), inside Z. Returns the number
  /// of inner iterations; leaves membership in in_y_.
  std::size_t compute_y(const StateSet* goal, std::vector<std::uint32_t>& rank,
                        std::vector<std::pair<std::uint32_t, std::uint32_t>>& blocks) {
    std::fill(in_y_.begin(), in_y_.end(), 0);
    std::fill(rank.begin(), rank.end(), kInf);
    blocks.clear();
    work_.clear();
    next_rank_ = 1;
    for (StateId s = 0; s < n_; ++s) {
      if (!in_z_[s]) continue;
      const auto out = g_.out(s);
      counter_[s] = static_cast<std::uint32_t>(out.size());
      if (goal && !goal->test(s)) continue;
      // CPre(Z): some successor in Z (controller), all successors in Z (environment).
      bool cpre;
      if (g_.owner(s) == Owner::controller) {
        cpre = std::any_of(out.begin(), out.end(), [&](const Edge& e) { return in_z_[e.target] != 0; });
      } else {
        cpre = std::all_of(out.begin(), out.end(), [&](const Edge& e) { return in_z_[e.target] != 0; });
      }
      if (cpre) add(s, 0, rank);
    }
    attract(rank);
    const auto& assumptions = g_.assumptions();
    if (assumptions.empty()) return 1;
    std::size_t iterations = 0;
    bool grew = true;
    while (grew) {
      grew = false;
      ++iterations;
      for (std::size_t i = 0; i < assumptions.size(); ++i) {
        if (avoid_block(assumptions[i], static_cast<std::uint32_t>(i), rank, blocks)) grew = true;
      }
    }
    return iterations;
  }

  /// nu X. Y | (!A & CPre(X)) restricted to Z \ Y: the states from which the controller keeps
  /// out of A until it reaches Y. Adds them (one block) and their attractor. True when any.
  bool avoid_block(const StateSet& a, std::uint32_t index, std::vector<std::uint32_t>& rank,
                   std::vector<std::pair<std::uint32_t, std::uint32_t>>& blocks) {
    q_.clear();
    for (StateId s = 0; s < n_; ++s)
      if (in_z_[s] && !in_y_[s]) q_.push_back(s);
    if (q_.empty()) return false;
    bad_queue_.clear();
    for (StateId s : q_) {
      bool is_bad = a.test(s);
      if (!is_bad) {
        const auto out = g_.out(s);
        if (g_.owner(s) == Owner::environment) {
          is_bad = std::any_of(out.begin(), out.end(), [&](const Edge& e) { return !in_z_[e.target]; });
        } else {
          std::uint32_t c = 0;
          for (const auto& e : out) c += (in_z_[e.target] && !in_y_[e.target]) ? 1U : 0U;
          counter2_[s] = c;
          is_bad = (c == 0);
        }
      }
      if (is_bad) {
        bad_[s] = 1;
        bad_queue_.push_back(s);
      }
    }
    for (std::size_t q = 0; q < bad_queue_.size(); ++q) {
      for (StateId p : g_.in(bad_queue_[q])) {
        if (!in_z_[p] || in_y_[p] || bad_[p]) continue;
        if (g_.owner(p) == Owner::environment || --counter2_[p] == 0) {
          bad_[p] = 1;
          bad_queue_.push_back(p);
        }
      }
    }
    const std::uint32_t block_rank = next_rank_;
    bool any = false;
    for (StateId s : q_) {
      if (bad_[s]) {
        bad_[s] = 0;
        continue;
      }
      if (!any) {
        any = true;
        ++next_rank_;
        blocks.emplace_back(block_rank, index);
      }
      add(s, block_rank, rank);
    }
    if (!any) return false;
    attract(rank);
    return true;
  }

  const Game& g_;
  std::size_t n_;
  std::vector<std::uint8_t> in_z_, in_y_, bad_;
  std::vector<std::uint32_t> counter_, counter2_;
  std::vector<StateId> work_, q_, bad_queue_;
  std::uint32_t next_rank_ = 1;
};

}  // namespace

Gr1Solution solve_gr1(const Game& game, const ProgressFn& progress) {
  progress::Activity activity("solving the GR(1) game of " + progress::grouped(game.num_states()) + " states",
                              "rounds");
  return Solver(game).run(progress);
}

}  // namespace ama::synthesis
