#include "ama/common/lts.hpp"

#include <gtest/gtest.h>

namespace ama {
namespace {

TEST(Alphabet, InternsOnce) {
  Alphabet a;
  EXPECT_EQ(a.intern("go[1]"), 0u);
  EXPECT_EQ(a.intern("arrived[1]"), 1u);
  EXPECT_EQ(a.intern("go[1]"), 0u);
  EXPECT_EQ(a.size(), 2u);
  EXPECT_EQ(a.name(1), "arrived[1]");
  EXPECT_FALSE(a.find("land").has_value());
}

TEST(Alphabet, FromNamesIndexesEveryNameAsInterningDoes) {
  for (const std::size_t n : {0u, 1u, 7u, 3000u, 70000u}) {
    std::vector<std::string> names;
    Alphabet one_by_one;
    for (std::size_t i = 0; i < n; ++i) {
      names.push_back((i % 2 ? "arrived[" : "go[") + std::to_string(i) + "]");
      one_by_one.intern(names.back());
    }
    std::size_t twice = 0;
    auto a = Alphabet::from_names(names, twice);
    ASSERT_TRUE(a.has_value()) << n;
    EXPECT_EQ(*a, one_by_one);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(a->find(names[i]), static_cast<LabelId>(i)) << names[i];
    EXPECT_FALSE(a->find("go[" + std::to_string(n + 1) + "]").has_value());
    EXPECT_FALSE(a->find("").has_value());
    // Interning goes on from there.
    EXPECT_EQ(a->intern("land"), static_cast<LabelId>(n));
    EXPECT_EQ(a->intern(n > 0 ? names[0] : "land"), 0u);
  }
}

TEST(Alphabet, FromNamesRefusesANameListedTwice) {
  std::vector<std::string> names;
  for (int i = 0; i < 5000; ++i) names.push_back("a" + std::to_string(i));
  names.push_back("a1234");
  names.push_back("b");
  std::size_t twice = 0;
  EXPECT_FALSE(Alphabet::from_names(names, twice).has_value());
  EXPECT_EQ(twice, 5000u);
}

TEST(LtsBuilder, SortsDeduplicatesAndBuildsCsr) {
  LtsBuilder b(3);
  b.add_transition(2, 1, 0);
  b.add_transition(0, 5, 1);
  b.add_transition(0, 2, 2);
  b.add_transition(0, 2, 2);
  b.add_label(7);
  Lts lts = std::move(b).build();
  EXPECT_EQ(lts.num_states(), 3u);
  EXPECT_EQ(lts.num_transitions(), 3u);
  ASSERT_EQ(lts.out(0).size(), 2u);
  EXPECT_EQ(lts.out(0)[0], (Edge{2, 2}));
  EXPECT_EQ(lts.out(0)[1], (Edge{5, 1}));
  EXPECT_TRUE(lts.out(1).empty());
  EXPECT_EQ(lts.out(2)[0], (Edge{1, 0}));
  EXPECT_EQ(lts.alphabet(), (std::vector<LabelId>{1, 2, 5, 7}));
  EXPECT_EQ(lts.successor(0, 5), std::optional<StateId>(1));
  EXPECT_FALSE(lts.successor(1, 5).has_value());
}

TEST(LtsBuilder, RejectsOutOfRange) {
  LtsBuilder b(2);
  b.add_transition(0, 0, 2);
  EXPECT_THROW((void)std::move(b).build(), std::invalid_argument);
  LtsBuilder c(2);
  c.set_initial(5);
  EXPECT_THROW((void)std::move(c).build(), std::invalid_argument);
}

TEST(LtsBuilder, ErrorState) {
  LtsBuilder b(2);
  b.set_error_state(1);
  b.add_transition(0, 0, 1);
  Lts lts = std::move(b).build();
  EXPECT_TRUE(lts.is_error(1));
  EXPECT_FALSE(lts.is_error(0));
}

}  // namespace
}  // namespace ama
