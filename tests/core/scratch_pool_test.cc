// The scratch pool: a buffer given back is taken again (its pages reused),
// the smallest that holds the size first; the idle bytes never pass the
// bound (the least recently returned dropped first; one over it alone is
// freed at once).
#include "fringe/base/scratch_pool.h"

#include <gtest/gtest.h>

namespace fringe {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;
constexpr std::size_t kPerMiB = kMiB / sizeof(Complex);

TEST(ScratchPool, ReusesWhatWasGivenBackWithinItsBound) {
  SetScratchPoolBytes(0);  // empty, from whatever other tests left
  SetScratchPoolBytes(8 * kMiB);
  Complex* big = nullptr;
  Complex* small = nullptr;
  {
    ScratchBuffer a(4 * kPerMiB), b(kPerMiB);
    big = a.data();
    small = b.data();
    EXPECT_EQ(a.size(), 4 * kPerMiB);
  }
  EXPECT_EQ(ScratchPoolIdleBytes(), 5 * kMiB);
  {
    ScratchBuffer c(kPerMiB / 2);  // the smallest that holds it
    EXPECT_EQ(c.data(), small);
    EXPECT_EQ(c.size(), kPerMiB / 2);
    ScratchBuffer d(3 * kPerMiB);
    EXPECT_EQ(d.data(), big);
    EXPECT_EQ(ScratchPoolIdleBytes(), 0u);
  }
  // Over the bound: the least recently returned goes first.
  {
    ScratchBuffer e(4 * kPerMiB);  // big again
    ScratchBuffer f(4 * kPerMiB);  // new
    ScratchBuffer g(kPerMiB);      // small again
  }  // returned g, then f, then e: 9 MiB > 8, so g (the oldest) is dropped
  EXPECT_EQ(ScratchPoolIdleBytes(), 8 * kMiB);
  // One over the whole bound is not kept at all.
  { ScratchBuffer h(9 * kPerMiB); }
  EXPECT_EQ(ScratchPoolIdleBytes(), 8 * kMiB);
  // A small request does not take a window over twice its size: it gets
  // its own, and (returned) the oldest 4 MiB one goes for it.
  {
    ScratchBuffer tiny(kPerMiB / 8);
    EXPECT_EQ(ScratchPoolIdleBytes(), 8 * kMiB);  // both 4 MiB windows still idle
  }
  EXPECT_EQ(ScratchPoolIdleBytes(), 4 * kMiB + kMiB / 8);
  SetScratchPoolBytes(4 * kMiB);  // a lower bound trims at once
  EXPECT_LE(ScratchPoolIdleBytes(), 4 * kMiB);
  SetScratchPoolBytes(0);
  EXPECT_EQ(ScratchPoolIdleBytes(), 0u);
  SetScratchPoolBytes(256 * kMiB);  // the default, for the tests after
}

}  // namespace
}  // namespace fringe
