#include "fringe/scene/low_rank.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace fringe {
namespace {

double RelativeError(const Field2D& a, const Field2D& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    num += std::norm(a.values[i] - b.values[i]);
    den += std::norm(b.values[i]);
  }
  return std::sqrt(num / den);
}

Field2D RandomField(int nx, int ny, unsigned seed) {
  Field2D t(Grid2D{Grid1D::Centered(nx, 1e-6), Grid1D::Centered(ny, 1e-6)});
  unsigned s = seed;
  auto next = [&s] {
    s = s * 1664525u + 1013904223u;
    return (s >> 8) / double(1 << 24) - 0.5;
  };
  for (Complex& v : t.values) v = Complex(next(), next());
  return t;
}

TEST(LowRank, SeparableProductIsExactRankOne) {
  const Grid1D gx = Grid1D::Centered(8, 1e-6), gy = Grid1D::Centered(5, 2e-6);
  Field1D a(gx), b(gy);
  for (int i = 0; i < gx.n; ++i) a[i] = Complex(i + 1, -i);
  for (int i = 0; i < gy.n; ++i) b[i] = Complex(0.5, i);
  const LowRankField2D lr = SeparableProduct(a, b);
  ASSERT_EQ(lr.rank(), 1);
  for (int iy = 0; iy < gy.n; ++iy)
    for (int ix = 0; ix < gx.n; ++ix)
      EXPECT_NEAR(std::abs(lr.ToField().at(ix, iy) - a[ix] * b[iy]), 0, 1e-12);
}

TEST(LowRank, SvdRecoversAnExactRankAndMeetsTolerance) {
  const Field2D full = RandomField(20, 16, 7);
  const LowRankField2D exact = LowRankApproximation(full, 1e-14, 100);
  EXPECT_EQ(exact.rank(), 16);
  EXPECT_LT(RelativeError(exact.ToField(), full), 1e-13);

  for (double tol : {0.3, 0.1, 0.01}) {
    const LowRankField2D lr = LowRankApproximation(full, tol, 100);
    const double err = RelativeError(lr.ToField(), full);
    EXPECT_LE(err, tol * (1 + 1e-9));
    EXPECT_NEAR(err, lr.truncation_error, 1e-12);
    // One term fewer would not meet the tolerance.
    if (lr.rank() > 0) {
      EXPECT_GT(LowRankApproximation(full, 1e-14, lr.rank() - 1).truncation_error, tol);
    }
  }
}

TEST(LowRank, MaxRankCapsAndReportsError) {
  const Field2D full = RandomField(10, 10, 3);
  const LowRankField2D lr = LowRankApproximation(full, 0, 2);
  EXPECT_EQ(lr.rank(), 2);
  EXPECT_NEAR(RelativeError(lr.ToField(), full), lr.truncation_error, 1e-12);
  EXPECT_GT(lr.truncation_error, 0.3);
}

// A large field of a few decaying terms takes the randomized sketch: what
// it reports is what it returns (|t - sum| / |t| is its truncation error),
// it meets the tolerance, and one term fewer would not.
TEST(LowRank, ALargeFieldOfFewTermsIsSketchedAndKeepsTheFewestThatMeetTheTolerance) {
  const Grid2D grid{Grid1D::Centered(240, 1e-6), Grid1D::Centered(200, 1e-6)};
  Field2D t(grid);
  for (int r = 0; r < 12; ++r) {
    const Field2D term = RandomField(grid.x.n, 1, 7 + r), other = RandomField(grid.y.n, 1, 70 + r);
    const double weight = std::pow(0.3, r);
    for (int iy = 0; iy < grid.y.n; ++iy)
      for (int ix = 0; ix < grid.x.n; ++ix)
        t.at(ix, iy) += weight * term.values[ix] * other.values[iy];
  }
  for (const double tolerance : {1e-2, 1e-4}) {
    const LowRankField2D lr = LowRankApproximation(t, tolerance, 64);
    const double error = RelativeError(lr.ToField(), t);
    EXPECT_NEAR(error, lr.truncation_error, 1e-9) << tolerance;
    EXPECT_LE(error, tolerance);
    ASSERT_GT(lr.rank(), 1);
    EXPECT_LT(lr.rank(), 12);
    double total = 0;
    for (const Complex& v : t.values) total += std::norm(v);
    const double last = lr.sigma.back();
    EXPECT_GT(std::sqrt(error * error + last * last / total), tolerance) << tolerance;
  }
}

}  // namespace
}  // namespace fringe
