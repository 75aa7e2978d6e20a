// Special functions the wave solvers and their closed-form tests need.
#pragma once

#include <vector>

#include "fringe/base/aligned.h"

namespace fringe {

// Fresnel integrals C(s) + i S(s) = integral_0^s exp(i pi t^2 / 2) dt, to
// about 1e-14 (power series for |s| < 1.8, a continued fraction for the
// complementary error function beyond). C(inf) = S(inf) = 1/2.
Complex FresnelCS(double s);

// The same from a table built once (FresnelCS and its derivative
// exp(i pi s^2 / 2) at steps of 1/128 up to |s| = 16, cubic Hermite between)
// and two terms of the asymptotic series beyond: within 2e-6, about 50x
// faster. For estimates that evaluate many (paraxial_error.h).
Complex FresnelCSTabulated(double s);

// Hankel function of the first kind, order 1: J1(x) + i Y1(x), x > 0.
// Uses the standard library's Bessel functions for x < 30 and Hankel's
// asymptotic expansion beyond (about 1e-15 there).
Complex HankelH1Order1(double x);

// The n-point Gauss-Legendre rule on [0, 1]: nodes ascending, weights summing
// to 1; exact for polynomials of degree 2n - 1. Newton on P_n from
// Chebyshev guesses, nodes to about 1e-15. REQUIRES: n >= 1.
struct QuadratureRule {
  std::vector<double> nodes, weights;
};
QuadratureRule GaussLegendre01(int n);

}  // namespace fringe
