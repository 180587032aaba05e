// Every input kept for a fuzz target (a crash once found, in regressions/<target>/, and the seeds
// of our own in seeds/<target>/) replayed through the same function the fuzzer calls: it returns,
// without a sanitizer report in the asan preset and without breaking the target's invariants.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "harnesses.hpp"

namespace {

namespace fs = std::filesystem;

struct Named {
  const char* name;
  ama::fuzz::Target fn;
};
const std::vector<Named> kTargets = {
    {"fsp", ama::fuzz::fsp},
    {"mission", ama::fuzz::mission},
    {"modules", ama::fuzz::modules},
    {"world", ama::fuzz::world},
    {"controller_file", ama::fuzz::controller_file},
    {"wire_controller", ama::fuzz::wire_controller},
    {"wire_update", ama::fuzz::wire_update},
    {"wire_module", ama::fuzz::wire_module},
    {"wire_command", ama::fuzz::wire_command},
};

std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> out;
  for (const char* kind : {"regressions", "seeds"}) {
    const fs::path dir = fs::path(AMA_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class Replay : public testing::TestWithParam<Named> {};

TEST_P(Replay, KeptInputsPass) {
  const auto files = inputs(GetParam().name);
  ASSERT_FALSE(files.empty()) << "no kept inputs for fuzz target " << GetParam().name;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(GetParam().fn(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0) << f;
  }
}

TEST(Replay, EmptyAndTinyInputs) {
  for (const auto& t : kTargets)
    for (const std::string s : {"", "\x00", "\xff\xff\xff\xff", "[", "{\"", "P = (a -> P)."})
      EXPECT_EQ(t.fn(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0) << t.name;
}

INSTANTIATE_TEST_SUITE_P(Targets, Replay, testing::ValuesIn(kTargets),
                         [](const testing::TestParamInfo<Named>& i) { return std::string(i.param.name); });

}  // namespace
