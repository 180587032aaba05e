#include "ama/common/stack_guard.hpp"

#include <pthread.h>

#include <cstdint>

namespace ama {

std::size_t stack_left() {
  // The lowest address of this thread's stack (it grows down), read once per thread.
  thread_local const std::uintptr_t low = [] {
    pthread_attr_t attr;
    if (pthread_getattr_np(pthread_self(), &attr) != 0) return std::uintptr_t{0};
    void* addr = nullptr;
    std::size_t size = 0;
    const bool ok = pthread_attr_getstack(&attr, &addr, &size) == 0;
    pthread_attr_destroy(&attr);
    return ok ? reinterpret_cast<std::uintptr_t>(addr) : std::uintptr_t{0};
  }();
  if (low == 0) return SIZE_MAX;
  const auto here = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0));
  return here > low ? here - low : 0;
}

}  // namespace ama
