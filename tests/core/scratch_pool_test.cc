// The scratch pool: a buffer given back is taken again (its pages reused),
// the smallest that holds the size first; the idle bytes never pass the
// bound (the least recently returned dropped first; one over it alone is
// freed at once).
#include "fringe/base/scratch_pool.h"

#include <gtest/gtest.h>

#include <vector>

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

// An image's planes and pixels (issue 21): a large buffer given back is
// taken again, within the same bound as the windows; small ones are not kept.
TEST(ScratchPool, ImageBuffersAreReusedWithinTheSameBound) {
  SetScratchPoolBytes(0);
  SetScratchPoolBytes(8 * kMiB);
  const std::size_t doubles = 4 * kMiB / sizeof(double), floats = 2 * kMiB / sizeof(float);
  std::vector<double> plane = TakeDoubles(doubles);
  std::vector<float> pixels = TakeFloats(floats);
  ASSERT_EQ(plane.size(), doubles);
  ASSERT_EQ(pixels.size(), floats);
  const double* plane_at = plane.data();
  const float* pixels_at = pixels.data();
  GiveBack(std::move(plane));
  GiveBack(std::move(pixels));
  EXPECT_EQ(ScratchPoolIdleBytes(), 6 * kMiB);
  {
    ScratchBuffer window(2 * kPerMiB);  // the same bound: 8 MiB
    EXPECT_EQ(ScratchPoolIdleBytes(), 6 * kMiB);
  }  // 8 MiB idle now
  std::vector<double> again = TakeDoubles(doubles - 1);
  EXPECT_EQ(again.data(), plane_at);  // its pages, not new ones
  EXPECT_EQ(again.size(), doubles - 1);
  EXPECT_EQ(TakeFloats(floats).data(), pixels_at);
  EXPECT_EQ(ScratchPoolIdleBytes(), 2 * kMiB);  // the window's
  GiveBack(TakeFloats(1000));  // under 1 MiB: freed, not kept
  EXPECT_EQ(ScratchPoolIdleBytes(), 2 * kMiB);
  GiveBack(std::move(again));
  GiveBack(TakeFloats(4 * kMiB / sizeof(float)));  // 2 + 4 + 4 > 8: the window (oldest) goes
  EXPECT_EQ(ScratchPoolIdleBytes(), 8 * kMiB);
  SetScratchPoolBytes(256 * kMiB);
}

}  // namespace
}  // namespace fringe
