#include "fringe/wave/special_functions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fringe {
namespace {

// Composite Gauss-Legendre reference for integral_0^s exp(i pi t^2 / 2) dt.
Complex Quadrature(double s) {
  static const double x[5] = {0.0, 0.5384693101056831, 0.9061798459386640, -0.5384693101056831,
                              -0.9061798459386640};
  static const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.2369268850561891,
                              0.4786286704993665, 0.2369268850561891};
  const int panels = 4000;
  const double h = s / panels;
  Complex sum = 0;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * h;
    for (int g = 0; g < 5; ++g) {
      const double t = mid + 0.5 * h * x[g];
      sum += w[g] * std::polar(1.0, 0.5 * std::numbers::pi * t * t);
    }
  }
  return sum * 0.5 * h;
}

TEST(FresnelCS, KnownValuesAndLimits) {
  // Abramowitz & Stegun Table 7.7.
  EXPECT_NEAR(FresnelCS(1.0).real(), 0.7798934004, 1e-10);
  EXPECT_NEAR(FresnelCS(1.0).imag(), 0.4382591474, 1e-10);
  EXPECT_NEAR(FresnelCS(2.0).real(), 0.4882534061, 1e-10);
  EXPECT_NEAR(FresnelCS(2.0).imag(), 0.3434156784, 1e-10);
  EXPECT_NEAR(FresnelCS(1e4).real(), 0.5, 1e-4);
  EXPECT_NEAR(FresnelCS(1e4).imag(), 0.5, 1e-4);
  EXPECT_EQ(FresnelCS(0.0), Complex(0));
  EXPECT_EQ(FresnelCS(-1.5), -FresnelCS(1.5));  // odd
}

TEST(FresnelCS, MatchesQuadratureAcrossTheSeriesBoundary) {
  for (double s : {0.3, 1.7, 1.79, 1.81, 1.9, 3.3, 7.1, 15.0}) {
    EXPECT_NEAR(std::abs(FresnelCS(s) - Quadrature(s)), 0.0, 1e-12) << s;
  }
}

TEST(FresnelCSTabulated, WithinTwoMillionthsOfTheSeriesEverywhere) {
  // Across the table (steps of 1/128 to 16, off its nodes), the switch to the
  // asymptotic series at 16, and far beyond; odd like the integrals.
  double worst = 0;
  for (double s = -40; s <= 40; s += 0.001237) {
    worst = std::max(worst, std::abs(FresnelCSTabulated(s) - FresnelCS(s)));
  }
  EXPECT_LT(worst, 2e-6);
  EXPECT_EQ(FresnelCSTabulated(0.0), Complex(0));
  EXPECT_EQ(FresnelCSTabulated(-3.3), -FresnelCSTabulated(3.3));
  EXPECT_NEAR(std::abs(FresnelCSTabulated(1e6) - Complex(0.5, 0.5)), 0.0, 1e-6);
}

TEST(HankelH1Order1, MatchesBesselFunctionsAtTheAsymptoticBoundary) {
  for (double x : {30.0, 31.7, 45.0, 120.0}) {
    const Complex exact(std::cyl_bessel_j(1.0, x), std::cyl_neumann(1.0, x));
    EXPECT_NEAR(std::abs(HankelH1Order1(x) - exact), 0.0, 1e-13) << x;
  }
  EXPECT_NEAR(HankelH1Order1(1.0).real(), 0.4400505857, 1e-10);
  EXPECT_NEAR(HankelH1Order1(1.0).imag(), -0.7812128213, 1e-10);
}

}  // namespace
}  // namespace fringe
