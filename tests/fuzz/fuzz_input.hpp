#pragma once
// Builds wire messages (the C structs Cyclone DDS hands to the vehicle) from fuzz bytes: every
// string and sequence is consistent as DDS delivers it, except that a sequence may claim elements
// with no buffer (the decoders refuse that) and a string may be null.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace ama::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}

  std::uint8_t byte() {
    if (n_ == 0) return 0;
    --n_;
    return *p_++;
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
    return v;
  }
  std::uint64_t u64() { return (static_cast<std::uint64_t>(u32()) << 32) | u32(); }
  bool boolean() { return (byte() & 1) != 0; }
  /// A count in [0, max], small more often than large.
  std::uint32_t count(std::uint32_t max) {
    const std::uint8_t b = byte();
    const std::uint32_t v = b < 200 ? b % 8 : u32();
    return std::min(v, max);
  }
  /// A NUL-terminated string owned by this input (null once in 32).
  char* str(std::size_t max = 64) {
    const std::uint8_t b = byte();
    if (b == 0xff) return nullptr;
    const std::size_t len = std::min<std::size_t>({static_cast<std::size_t>(b % 64 == 63 ? u32() : b % 64), max, n_});
    strings_.emplace_back(reinterpret_cast<const char*>(p_), len);
    p_ += len;
    n_ -= len;
    for (auto& c : strings_.back())
      if (c == '\0') c = ' ';
    return strings_.back().data();
  }
  /// Fills a DDS sequence of `T` with up to `max` elements made by `make`.
  template <class T, class Seq, class Make>
  void seq(Seq& s, std::uint32_t max, Make make) {
    const std::uint32_t len = count(max);
    if (len > 0 && byte() == 0xfe) {  // a length without a buffer
      s = {len, len, nullptr, false};
      return;
    }
    auto buf = std::make_shared<std::vector<T>>(len);
    for (auto& x : *buf) x = make();
    s = {len, len, buf->empty() ? nullptr : buf->data(), false};
    keep_.push_back(std::move(buf));
  }
  std::size_t left() const { return n_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::deque<std::string> strings_;
  std::vector<std::shared_ptr<void>> keep_;
};

}  // namespace ama::fuzz
