#pragma once
// Textbook GR(1) fixpoint (Piterman, Pnueli, Sa'ar), with full sweeps over explicit sets.
// Slow on purpose: the reference the fast solver is checked against.

#include <vector>

#include "ama/synthesis/game.hpp"

namespace ama::synthesis::test {

using Set = std::vector<char>;

inline Set cpre(const Game& g, const Set& s) {
  Set out(g.num_states(), 0);
  for (StateId v = 0; v < g.num_states(); ++v) {
    const auto moves = g.out(v);
    if (moves.empty()) continue;
    bool any = false, all = true;
    for (const auto& e : moves) {
      any = any || s[e.target];
      all = all && s[e.target];
    }
    out[v] = g.owner(v) == Owner::controller ? any : all;
  }
  return out;
}

/// Z = nu Z. /\_j mu Y. \/_i nu X. (G_j & CPre(Z)) | CPre(Y) | (!A_i & CPre(X)).
inline Set reference_winning(const Game& g) {
  const std::size_t n = g.num_states();
  const std::size_t ng = std::max<std::size_t>(1, g.guarantees().size());
  const std::size_t na = std::max<std::size_t>(1, g.assumptions().size());
  auto in_g = [&](std::size_t j, StateId v) { return g.guarantees().empty() || g.guarantees()[j].test(v); };
  // No assumptions: a single "true" assumption, whose negation is empty.
  auto not_a = [&](std::size_t i, StateId v) { return !g.assumptions().empty() && !g.assumptions()[i].test(v); };
  Set z(n, 1);
  while (true) {
    Set next_z(n, 1);
    const Set cz = cpre(g, z);
    for (std::size_t j = 0; j < ng; ++j) {
      Set y(n, 0);
      while (true) {
        const Set cy = cpre(g, y);
        Set next_y(n, 0);
        for (std::size_t i = 0; i < na; ++i) {
          Set x(n, 1);
          while (true) {
            const Set cx = cpre(g, x);
            Set next_x(n, 0);
            for (StateId v = 0; v < n; ++v) next_x[v] = (in_g(j, v) && cz[v]) || cy[v] || (not_a(i, v) && cx[v]);
            if (next_x == x) break;
            x = next_x;
          }
          for (StateId v = 0; v < n; ++v) next_y[v] = next_y[v] || x[v];
        }
        if (next_y == y) break;
        y = next_y;
      }
      for (StateId v = 0; v < n; ++v) next_z[v] = next_z[v] && y[v];
    }
    if (next_z == z) break;
    z = next_z;
  }
  return z;
}

}  // namespace ama::synthesis::test
