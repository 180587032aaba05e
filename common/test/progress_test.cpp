// Progress lines, the memory budget and the out-of-memory report of long work (ama/common/progress.hpp).
#include "ama/common/progress.hpp"

#include <gtest/gtest.h>

#include <new>
#include <sstream>

namespace {

using namespace ama::progress;

struct Restore {
  Settings saved = settings();
  ~Restore() { configure(saved); }
};

TEST(Progress, NumbersAreGroupedByThousands) {
  EXPECT_EQ(grouped(0), "0");
  EXPECT_EQ(grouped(999), "999");
  EXPECT_EQ(grouped(1000), "1,000");
  EXPECT_EQ(grouped(1234567), "1,234,567");
  EXPECT_EQ(grouped(20'000'000), "20,000,000");
}

TEST(Progress, LongWorkPrintsWhatItBuildsHowFarAndHowFast) {
  Restore r;
  std::ostringstream out;
  Settings s;
  s.out = &out;
  s.first_report = std::chrono::milliseconds(0);
  s.every = std::chrono::milliseconds(0);
  configure(s);
  {
    Activity a("building process 'P' (m.lts:2:1)");
    for (std::uint64_t i = 1; i <= 3 * 4096; ++i) a.update(i);
  }
  const std::string text = out.str();
  EXPECT_NE(text.find("building process 'P' (m.lts:2:1): 4,096 states, "), std::string::npos) << text;
  EXPECT_NE(text.find("12,288 states"), std::string::npos) << text;
  EXPECT_NE(text.find("/s, "), std::string::npos) << text;
  EXPECT_NE(text.find(" MB, "), std::string::npos) << text;
}

TEST(Progress, NothingIsPrintedBeforeTheFirstReportIsDue) {
  Restore r;
  std::ostringstream out;
  Settings s;
  s.out = &out;
  s.first_report = std::chrono::hours(1);
  configure(s);
  {
    Activity a("composing 'SYS'");
    for (std::uint64_t i = 1; i <= 5 * 4096; ++i) a.update(i);
  }
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, TheMemoryBudgetStopsTheWorkNamingItAndTheOption) {
  Restore r;
  Settings s;
  s.max_memory_bytes = 1;  // any process is over a budget of one byte
  s.memory_option = "--max-memory";
  configure(s);
  try {
    Activity a("composing 'SYS' (m.lts:3:1)");
    for (std::uint64_t i = 1; i <= 4096; ++i) a.update(i);
    FAIL() << "no BudgetExceeded";
  } catch (const BudgetExceeded& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("memory budget of 0 MB exceeded while composing 'SYS' (m.lts:3:1) (4,096 states"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("raise it with --max-memory MB"), std::string::npos) << m;
  }
}

TEST(Progress, OutOfMemoryNamesTheInnermostWorkThatWasGoingOn) {
  Restore r;
  configure(Settings{});
  try {
    Activity outer("building the game");
    outer.update(10);
    Activity inner("composing 'SYS' (m.lts:3:1)");
    inner.update(42);
    throw std::bad_alloc();
  } catch (const std::bad_alloc&) {
    EXPECT_EQ(failed_activity(), "composing 'SYS' (m.lts:3:1) (42 states so far)");
  }
  // New work forgets an earlier failure that was handled.
  Activity next("solving the GR(1) game", "rounds");
  next.update(3);
  EXPECT_EQ(failed_activity(), "solving the GR(1) game (3 rounds so far)");
}

TEST(Progress, ResidentAndAvailableMemoryAreKnownOnLinux) {
  EXPECT_GT(resident_bytes(), 0u);
  EXPECT_GT(available_memory_bytes(), resident_bytes());
  EXPECT_EQ(default_memory_budget(), available_memory_bytes() / 4 * 3);
}

}  // namespace
