#pragma once
/// Strongly connected components (Tarjan's algorithm, iterative): one helper for the model checker
/// and the verifier.

#include <cstdint>
#include <vector>

namespace ama::logic {

inline constexpr std::uint32_t kNoVertex = 0xFFFFFFFFU;

/// Calls `emit(component)` for each strongly connected component of the graph with vertices
/// 0..n-1 (in reverse topological order), where `degree(v)` is the number of edges out of v and
/// `target(v, k)` the target of the k-th one, or kNoVertex for an edge to leave out. Vertices with
/// `skip(v)` are left out. Stops early when `emit` returns true; returns whether it did.
template <class Degree, class Target, class Skip, class Emit>
bool strongly_connected_components(std::size_t n, Degree&& degree, Target&& target, Skip&& skip, Emit&& emit) {
  std::vector<std::uint32_t> index(n, kNoVertex), low(n, 0);
  std::vector<char> on_stack(n, 0);
  std::vector<std::uint32_t> stack, component;
  struct Frame {
    std::uint32_t v;
    std::size_t edge;
  };
  std::vector<Frame> call;
  std::uint32_t counter = 0;
  for (std::uint32_t root = 0; root < n; ++root) {
    if (index[root] != kNoVertex || skip(root)) continue;
    call.push_back({root, 0});
    index[root] = low[root] = counter++;
    stack.push_back(root);
    on_stack[root] = 1;
    while (!call.empty()) {
      Frame& fr = call.back();
      if (fr.edge < static_cast<std::size_t>(degree(fr.v))) {
        const std::uint32_t w = target(fr.v, fr.edge++);
        if (w == kNoVertex || skip(w)) continue;
        if (index[w] == kNoVertex) {
          index[w] = low[w] = counter++;
          stack.push_back(w);
          on_stack[w] = 1;
          call.push_back({w, 0});
        } else if (on_stack[w] && index[w] < low[fr.v]) {
          low[fr.v] = index[w];
        }
        continue;
      }
      const std::uint32_t v = fr.v;
      call.pop_back();
      if (!call.empty() && low[v] < low[call.back().v]) low[call.back().v] = low[v];
      if (low[v] != index[v]) continue;
      component.clear();
      while (true) {
        const std::uint32_t w = stack.back();
        stack.pop_back();
        on_stack[w] = 0;
        component.push_back(w);
        if (w == v) break;
      }
      if (emit(component)) return true;
    }
  }
  return false;
}

}  // namespace ama::logic
