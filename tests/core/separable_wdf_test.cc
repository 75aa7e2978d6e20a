// The separable and low-rank paths must equal the full 4D WDF, while holding
// far less than a 4D array.
#include "fringe/phase_space/separable_wdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fringe/scene/transmittance.h"
#include "test_util.h"

namespace fringe {
namespace {

using testing::MaxAbs;
using testing::SampleAt;

Field1D Bump(const Grid1D& g, double s, double x0, double u0) {
  return SampleAt(g, [&](double x) {
    return std::exp(-(x - x0) * (x - x0) / (2 * s * s)) *
           std::polar(1.0, 2 * std::numbers::pi * u0 * x);
  });
}

void ExpectEqual4D(const SeparableWdf& sep, const PhaseSpace4D& full, double rel) {
  const double peak = MaxAbs(full.values);
  double err = 0;
  for (int iy = 0; iy < full.xy.y.n; ++iy)
    for (int ix = 0; ix < full.xy.x.n; ++ix)
      for (int kv = 0; kv < full.uv.y.n; ++kv)
        for (int ku = 0; ku < full.uv.x.n; ++ku)
          err = std::max(err, std::abs(sep.At(ix, iy, ku, kv) - full.at(ix, iy, ku, kv)));
  EXPECT_LT(err, rel * peak);
}

TEST(SeparableWdf, RankOneEqualsFull4D) {
  const Grid1D gx = Grid1D::Centered(12, 1e-6), gy = Grid1D::Centered(10, 1.5e-6);
  const Field1D a = Bump(gx, 2e-6, 1e-6, 3e4), b = Bump(gy, 3e-6, -1e-6, -2e4);
  const LowRankField2D t = SeparableProduct(a, b);
  ASSERT_EQ(t.rank(), 1);
  const SeparableWdf sep = WdfOfLowRank(t);
  ASSERT_EQ(sep.terms.size(), 1u);
  auto full = Wdf4D(t.ToField(), 64 << 20);
  ASSERT_TRUE(full.ok());
  ExpectEqual4D(sep, *full, 1.2e-7);  // the 4D array is single precision
}

TEST(SeparableWdf, RankTwoWithCrossTermsEqualsFull4D) {
  const Grid1D gx = Grid1D::Centered(10, 1e-6), gy = Grid1D::Centered(11, 1e-6);
  const LowRankField2D one = SeparableProduct(Bump(gx, 2e-6, 1e-6, 3e4), Bump(gy, 2e-6, 0, 0));
  const LowRankField2D two =
      SeparableProduct(Bump(gx, 1.5e-6, -2e-6, -4e4), Bump(gy, 3e-6, 1e-6, 5e4));
  Field2D t = one.ToField();
  const Field2D t2 = two.ToField();
  for (std::size_t i = 0; i < t.values.size(); ++i) t.values[i] += Complex(0.5, 0.3) * t2.values[i];
  const LowRankField2D lr = LowRankApproximation(t, 1e-14, 8);
  ASSERT_EQ(lr.rank(), 2);
  const SeparableWdf sep = WdfOfLowRank(lr);
  EXPECT_EQ(sep.terms.size(), 3u);  // (0,0), (0,1)+(1,0), (1,1)
  auto full = Wdf4D(t, 64 << 20);
  ASSERT_TRUE(full.ok());
  ExpectEqual4D(sep, *full, 1.2e-7);
}

TEST(SeparableWdf, RectApertureNeverNeedsA4DArray) {
  auto rect = MakeTransmittance(RectAperture{100e-6, 60e-6});
  ASSERT_TRUE(rect.ok());
  const Grid1D g = Grid1D::Centered(256, 0.5e-6);
  const SeparableWdf w = WdfOfLowRank((*rect)->SampleLowRank({g, g}, 550e-9, 0, 1));
  EXPECT_EQ(w.terms.size(), 1u);
  const Grid2D grid{g, g};
  // 2 x 256^2 complex vs 256^4 floats: 1 MiB against 16 GiB.
  EXPECT_LT(w.Bytes() * 1000, PhaseSpace4D::BytesFor(grid, w.uv));
  EXPECT_STATUS_CODE(w.Materialize(1 << 30).status(), StatusCode::kResourceExhausted);
}

TEST(SeparableWdf, MaterializeMatchesAt) {
  const Grid1D g = Grid1D::Centered(6, 1e-6);
  const SeparableWdf w = WdfOfLowRank(SeparableProduct(Bump(g, 1e-6, 0, 0), Bump(g, 1e-6, 0, 1e5)));
  auto full = w.Materialize(1 << 20);
  ASSERT_TRUE(full.ok());
  EXPECT_FLOAT_EQ(static_cast<float>(full->at(2, 3, 1, 4)), static_cast<float>(w.At(2, 3, 1, 4)));
}

}  // namespace
}  // namespace fringe
