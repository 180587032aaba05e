// libFuzzer entry point of one target; AMA_FUZZ_TARGET names it (set by tests/fuzz/CMakeLists.txt).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return ama::fuzz::AMA_FUZZ_TARGET(data, size);
}
