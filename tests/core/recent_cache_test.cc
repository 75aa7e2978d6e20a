#include "fringe/base/recent_cache.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace fringe {
namespace {

TEST(RecentCache, MakesOnlyOnAMissAndDropsTheLeastRecentlyUsed) {
  RecentCache<int, std::string> cache(2);
  int made = 0;
  auto make = [&](int k) {
    return [&made, k] {
      ++made;
      return std::to_string(k);
    };
  };
  EXPECT_EQ(cache.GetOr(1, make(1)), "1");
  EXPECT_EQ(cache.GetOr(2, make(2)), "2");
  EXPECT_EQ(cache.GetOr(1, make(1)), "1");  // a hit: 1 is now the most recent
  EXPECT_EQ(made, 2);
  EXPECT_EQ(cache.GetOr(3, make(3)), "3");  // drops 2, not 1
  EXPECT_EQ(made, 3);
  EXPECT_TRUE(cache.Find(1).has_value());
  EXPECT_FALSE(cache.Find(2).has_value());
  EXPECT_EQ(cache.Find(3).value_or(""), "3");
}

TEST(RecentCache, ThreadsShareItsValues) {
  RecentCache<int, int> cache(5);
  std::vector<std::thread> threads;
  std::vector<int> got(8);
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&, i] { got[i] = cache.GetOr(i % 4, [i] { return 10 * (i % 4); }); });
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(got[i], 10 * (i % 4));
  for (int k = 0; k < 4; ++k) EXPECT_EQ(cache.Find(k).value_or(-1), 10 * k);
  cache.GetOr(4, [] { return 40; });  // 5 slots: no key was kept twice, so all 5 remain
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(cache.Find(k).has_value());
}

}  // namespace
}  // namespace fringe
