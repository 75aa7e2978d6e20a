#include "fringe/planning/sampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fringe/phase_space/wdf.h"
#include "test_util.h"

namespace fringe {
namespace {

TEST(Sampling, NextFftSizeIsSevenSmooth) {
  EXPECT_EQ(NextFftSize(1021), 1024);
  EXPECT_EQ(NextFftSize(1025), 1029);  // 3 * 7^3
  EXPECT_EQ(NextFftSize(11), 12);
  EXPECT_EQ(NextFftSize(0), 1);
}

TEST(Sampling, WdfGridResolvesTheBandWithoutAlias) {
  const double u_band = 1e5;  // 1/m
  auto g = ChooseWdfGrid(50e-6, u_band, 1 << 16);
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_LE(g->pitch, 1 / (4 * u_band));
  EXPECT_LE(g->first(), -50e-6 - 8 * g->pitch + 1e-12);
  EXPECT_GE(g->last(), 50e-6 + 8 * g->pitch - 1e-12);
  // A Gaussian whose spectrum ends well inside the band shows no alias.
  const double s = 8 / (2 * 3.14159 * u_band);
  const Field1D f = testing::SampleAt(*g, [&](double x) { return std::exp(-x * x / (2 * s * s)); });
  EXPECT_LT(HalfBandEnergyOutside(f), 1e-12);
}

TEST(Sampling, PeriodicGridSpansWholePeriods) {
  auto g = ChoosePeriodicWdfGrid(3e-6, 7, 2e5, 1 << 16);
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR(g->extent(), 21e-6, 1e-18);
  EXPECT_LE(g->pitch, 1 / (4 * 2e5));
}

TEST(Sampling, LimitsAndBadInput) {
  EXPECT_STATUS_CODE(ChooseWdfGrid(1.0, 1e7, 1 << 16).status(), StatusCode::kResourceExhausted);
  EXPECT_STATUS_CODE(ChooseWdfGrid(-1, 1e5, 1 << 16).status(), StatusCode::kInvalidArgument);
  EXPECT_STATUS_CODE(ChooseWdfGrid(1e-5, std::nan(""), 1 << 16).status(),
                     StatusCode::kInvalidArgument);
  EXPECT_STATUS_CODE(ChoosePeriodicWdfGrid(1e-6, 0, 1e5, 1 << 16).status(),
                     StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// The ladder a cache keys WDF bands on: every rung holds the needed columns
// (the same u values, on at least the needed lags; up to the band's edge,
// where the rung's last column may sit one of its pitches short), costs at
// most 1.5x the lags and about 2.3x the columns it computes, and needs at
// nearby distances share one: computed at 6 or 7 cm, accepted at 5-8 cm.
TEST(Sampling, LadderRungsHoldTheNeededBandAndNearbyNeedsShareOne) {
  const double dx = 4e-6;
  const Grid1D grid = Grid1D::Centered(61, dx);
  auto u_of = [&](const WdfColumns& c, int k) {
    return (k - c.lag_size / 2) / (2.0 * c.lag_size * dx);
  };
  auto need_at = [&](double z) {
    return ChooseWdfColumns(grid, z, -1e-3, 1e-3, 5e-7, 6e-7, 0, 0, true);
  };
  for (double z : {0.01, 0.07, 0.3}) {
    const WdfColumns need = need_at(z);
    const std::vector<WdfColumns> rungs = LadderWdfColumns(need);
    ASSERT_GE(rungs.size(), 2u);
    for (const WdfColumns& r : rungs) {
      const double du = 1.0 / (2.0 * r.lag_size * dx);
      EXPECT_GE(r.lag_size, need.lag_size);
      EXPECT_LE(u_of(r, r.first), u_of(need, need.first) + du) << z;
      EXPECT_GE(u_of(r, r.first + r.count - 1), u_of(need, need.first + need.count - 1) - du) << z;
      EXPECT_GE(r.first, 0);
      EXPECT_LE(r.first + r.count, r.lag_size);
    }
    EXPECT_LE(rungs[0].lag_size, 1.5 * need.lag_size);
    EXPECT_LE(rungs[0].count, 2.3 * need.count + 20) << z;
  }
  auto same = [](const WdfColumns& a, const WdfColumns& b) {
    return a.lag_size == b.lag_size && a.first == b.first && a.count == b.count;
  };
  const WdfColumns held = LadderWdfColumns(need_at(0.07))[0];
  EXPECT_TRUE(same(LadderWdfColumns(need_at(0.06))[0], held));
  for (double z : {0.05, 0.08}) {
    const std::vector<WdfColumns> accepted = LadderWdfColumns(need_at(z));
    EXPECT_FALSE(same(accepted[0], held)) << z;  // not what it computes,
    EXPECT_TRUE(std::any_of(accepted.begin(), accepted.end(), [&](const WdfColumns& c) {
      return same(c, held);
    })) << z;  // but what it accepts
  }
  // 12 cm needs twice the lags: another entry.
  const std::vector<WdfColumns> far = LadderWdfColumns(need_at(0.12));
  EXPECT_FALSE(
      std::any_of(far.begin(), far.end(), [&](const WdfColumns& c) { return same(c, held); }));
}

}  // namespace
}  // namespace fringe
