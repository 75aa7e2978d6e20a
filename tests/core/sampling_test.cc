#include "fringe/sampling.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/wdf.h"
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
