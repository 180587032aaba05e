// Small instances of the benchmark grids: both realizable, controllers verified, deterministic.
#include <gtest/gtest.h>

#include "ama/synthesis/synthesise.hpp"
#include "spec_helpers.hpp"

namespace ama::synthesis {
namespace {

TEST(Grid, PatrolGridIsRealizableAndVerified) {
  for (int cells : {12, 48, 163}) {
    const test::GridLayout grid(cells);
    auto out = synthesise(test::patrol_grid(grid));
    ASSERT_TRUE(out.ok()) << out.reason();
    EXPECT_TRUE(out.value().realizable) << cells;
    ASSERT_TRUE(out.value().verification);
    EXPECT_TRUE(ama::synthesis::verified(out.value().verification))
        << ama::synthesis::describe(out.value().verification);
    // The game is the plant with patrol fluents: about two states per cell.
    EXPECT_GE(out.value().game_states, static_cast<std::size_t>(grid.free_cells()));
  }
}

TEST(Grid, PatrolGridWithAllPathsBlockedIsUnrealizable) {
  test::GridLayout grid(25);
  // Wall off the second patrol cell.
  for (int c : grid.neighbours(grid.patrol_b)) grid.no_fly[static_cast<std::size_t>(c)] = 1;
  auto out = synthesise(test::patrol_grid(grid));
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out.value().realizable);
  ASSERT_TRUE(out.value().explanation);
  EXPECT_EQ(out.value().explanation->failed_part, "PatrolB");
}

TEST(Grid, ObstacleGridIsRealizableAndVerified) {
  for (int cells : {16, 48}) {
    auto out = synthesise(test::obstacle_grid(test::GridLayout(cells)));
    ASSERT_TRUE(out.ok()) << out.reason();
    EXPECT_TRUE(out.value().realizable) << cells << ": " << out.value().reason();
    ASSERT_TRUE(out.value().verification);
    EXPECT_TRUE(ama::synthesis::verified(out.value().verification))
        << ama::synthesis::describe(out.value().verification);
  }
}

TEST(Grid, ObstacleWithoutTheAssumptionCanBlockForever) {
  // Dropping the assumption lets the obstacle park on a patrol cell's only approach in a corridor.
  test::GridLayout grid(9);  // 3x3
  auto spec = test::obstacle_grid(grid);
  const auto with = synthesise(spec);
  spec.assumptions.clear();
  const auto without = synthesise(spec);
  ASSERT_TRUE(with.ok() && without.ok());
  // The assumption can only help.
  EXPECT_TRUE(!without.value().realizable || with.value().realizable);
  EXPECT_FALSE(without.value().realizable);
  if (with.value().realizable) {
    ASSERT_TRUE(with.value().verification);
    EXPECT_TRUE(ama::synthesis::verified(with.value().verification))
        << ama::synthesis::describe(with.value().verification);
  }
}

}  // namespace
}  // namespace ama::synthesis
