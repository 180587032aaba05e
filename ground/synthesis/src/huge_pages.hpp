#pragma once
// Large arrays of the game and the solver: ask the kernel for transparent huge pages before
// the memory is first touched (fewer page faults on games of millions of states).

#include <sys/mman.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <vector>

namespace ama::synthesis::detail {

inline void advise_huge_pages(const void* data, std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

/// reserve(n), then advise huge pages for the untouched capacity.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

/// assign(n, value) on fresh memory that was advised first.
template <class T, class A>
void assign_huge(std::vector<T, A>& v, std::size_t n, const T& value) {
  if (n > v.capacity()) {
    std::vector<T, A>().swap(v);
    reserve_huge(v, n);
  }
  v.assign(n, value);
}

/// A growable array of trivially copyable elements in its own mapping, grown by mremap: the
/// kernel moves the pages instead of copying them, and the old and new arrays never both hold
/// memory (a std::vector's doubling copies every element and needs both for a moment).
template <class T>
class MappedArray {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  MappedArray() = default;
  MappedArray(const MappedArray&) = delete;
  MappedArray& operator=(const MappedArray&) = delete;
  ~MappedArray() {
    if (data_) (void)munmap(data_, bytes_);
  }

  [[nodiscard]] const T* data() const { return data_; }
  [[nodiscard]] T* data() { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t capacity() const { return bytes_ / sizeof(T); }
  [[nodiscard]] const T* begin() const { return data_; }
  [[nodiscard]] const T* end() const { return data_ + size_; }

  /// Appends `n` elements copied from `from` (not inside this array).
  void append(const T* from, std::size_t n) {
    reserve(size_ + n);
    std::memcpy(static_cast<void*>(data_ + size_), from, n * sizeof(T));
    size_ += n;
  }
  /// Appends `n` copies of `value`.
  void append(std::size_t n, const T& value) {
    reserve(size_ + n);
    for (std::size_t i = 0; i < n; ++i) data_[size_ + i] = value;
    size_ += n;
  }

 private:
  void reserve(std::size_t n) {
    if (n * sizeof(T) <= bytes_) return;
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    std::size_t bytes = std::max<std::size_t>(2 * bytes_, kHuge);
    while (bytes < n * sizeof(T)) bytes *= 2;
    void* p = data_ ? mremap(data_, bytes_, bytes, MREMAP_MAYMOVE)
                    : mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<T*>(p);
    bytes_ = bytes;
    advise_huge_pages(data_, bytes_);
  }
  T* data_ = nullptr;
  std::size_t bytes_ = 0;
  std::size_t size_ = 0;
};

}  // namespace ama::synthesis::detail
