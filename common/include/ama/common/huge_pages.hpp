#pragma once
/// Large arrays on transparent huge pages: where the kernel offers them on request (madvise), a
/// fresh array of tens of MB is then faulted in 2 MB at a time instead of 4 KB at a time (a
/// controller of 10^6 states loads several times faster in a fresh process).

#include <cstddef>
#include <vector>

namespace ama {

/// Asks for huge pages over the 2 MB-aligned part of [p, p + bytes) not yet touched; a no-op for
/// small ranges and where the system has no such thing.
void advise_huge_pages(const void* p, std::size_t bytes);

/// v.reserve(n), the new storage advised onto huge pages before anything is written to it.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace ama
