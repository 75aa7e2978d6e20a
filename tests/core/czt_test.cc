#include "fringe/wave/czt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fringe {
namespace {

TEST(ChirpZ, EqualsTheDirectSumForAnyStartAndStep) {
  const int n = 37, m = 53;
  AlignedVector<Complex> x(n);
  for (int k = 0; k < n; ++k) x[k] = Complex(std::sin(0.7 * k), std::cos(1.3 * k + 0.2));
  for (auto [alpha, beta, sign] :
       {std::tuple{0.123, 0.0171, -1}, std::tuple{-3.7, 0.9, +1}, std::tuple{250.5, 1e-4, -1}}) {
    const ChirpZ czt(n, m, alpha, beta, sign);
    AlignedVector<Complex> y(m);
    czt.Apply(x.data(), y.data());
    for (int j = 0; j < m; ++j) {
      Complex direct = 0;
      for (int k = 0; k < n; ++k)
        direct += x[k] * std::polar(1.0, sign * 2 * std::numbers::pi * (alpha + beta * j) * k);
      EXPECT_NEAR(std::abs(y[j] - direct), 0.0, 1e-10) << alpha << " j=" << j;
    }
  }
}

TEST(ChirpZ, ApplyManyHandlesStridesAndThreads) {
  const int n = 8, m = 5, count = 6;
  AlignedVector<Complex> in(n * count), out(m * count), one(m);
  for (int i = 0; i < n * count; ++i) in[i] = Complex(i % 7, i % 3);
  const ChirpZ czt(n, m, 0.1, 0.05, -1);
  // Columns of an n x count row-major array (stride count, distance 1).
  czt.ApplyMany(in.data(), count, 1, out.data(), count, 1, count, 2);
  for (int c = 0; c < count; ++c) {
    AlignedVector<Complex> col(n);
    for (int k = 0; k < n; ++k) col[k] = in[k * count + c];
    czt.Apply(col.data(), one.data());
    for (int j = 0; j < m; ++j) EXPECT_NEAR(std::abs(out[j * count + c] - one[j]), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace fringe
