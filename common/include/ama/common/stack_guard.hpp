#pragma once
// How much of the calling thread's stack is left. Recursion that a model can make deep (expressions
// through constants, definitions through definitions) stops with an error before the stack runs
// out, whatever the build's frame sizes (sanitizers make frames several times larger).

#include <cstddef>

namespace ama {

/// Bytes between the caller's frame and the end of its thread's stack; SIZE_MAX when unknown.
[[nodiscard]] std::size_t stack_left();

/// Fewer than `reserve` bytes of the calling thread's stack are left.
[[nodiscard]] inline bool stack_nearly_exhausted(std::size_t reserve = std::size_t{256} * 1024) {
  return stack_left() < reserve;
}

}  // namespace ama
