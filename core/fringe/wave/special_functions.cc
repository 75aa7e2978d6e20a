#include "fringe/wave/special_functions.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

Complex FresnelSeries(double s) {
  // C = sum (-1)^n (pi/2)^(2n) s^(4n+1) / ((2n)! (4n+1)),
  // S = sum (-1)^n (pi/2)^(2n+1) s^(4n+3) / ((2n+1)! (4n+3)):
  // one series in t = (pi/2) s^2 with alternating cos/sin terms.
  const double t = 0.5 * kPi * s * s;
  double c = 0, sn = 0, term = s;  // term = s t^k / k!
  for (int k = 0; k < 200; ++k) {
    const double v = term / (2 * k + 1);
    switch (k % 4) {
      case 0:
        c += v;
        break;
      case 1:
        sn += v;
        break;
      case 2:
        c -= v;
        break;
      case 3:
        sn -= v;
        break;
    }
    term *= t / (k + 1);
    if (std::abs(term) < 1e-17 * (std::abs(c) + std::abs(sn))) break;
  }
  return {c, sn};
}

// erfc(z) for complex z in the right half plane by Lentz's continued fraction
// erfc(z) = exp(-z^2)/sqrt(pi) * 1/(z + 1/2/(z + 1/(z + 3/2/(z + ...)))).
Complex ErfcContinuedFraction(Complex z) {
  const double tiny = 1e-300;
  Complex f = z, c = z, d = 0;
  for (int n = 1; n < 5000; ++n) {
    const double a = 0.5 * n;
    d = z + a * d;
    if (std::abs(d) < tiny) d = tiny;
    c = z + a / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const Complex delta = c * d;
    f *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(-z * z) / (std::sqrt(kPi) * f);
}

}  // namespace

Complex FresnelCS(double s) {
  const double a = std::abs(s);
  Complex r;
  if (a < 1.8) {
    r = FresnelSeries(a);
  } else {
    // C + iS = (1+i)/2 * erf(sqrt(pi)/2 (1-i) s) = (1+i)/2 (1 - erfc(...)).
    const Complex z = 0.5 * std::sqrt(kPi) * Complex(1, -1) * a;
    r = Complex(0.5, 0.5) * (1.0 - ErfcContinuedFraction(z));
  }
  return s < 0 ? -r : r;
}

Complex FresnelCSTabulated(double s) {
  constexpr int kPerUnit = 128;
  constexpr double kEnd = 16.0;
  constexpr int kSteps = static_cast<int>(kEnd * kPerUnit);
  struct Table {
    Complex value[kSteps + 1], slope[kSteps + 1];
  };
  static const Table* table = [] {
    auto* t = new Table;
    for (int k = 0; k <= kSteps; ++k) {
      const double x = static_cast<double>(k) / kPerUnit;
      t->value[k] = FresnelCS(x);
      t->slope[k] = std::polar(1.0, 0.5 * kPi * x * x);
    }
    return t;
  }();
  const double a = std::abs(s);
  Complex r;
  if (a >= kEnd) {
    // C + iS = (1+i)/2 - exp(i pi s^2 / 2) (i / (pi s) + 1 / (pi^2 s^3)) + O(s^-5).
    r = Complex(0.5, 0.5) -
        std::polar(1.0, 0.5 * kPi * a * a) * Complex(1 / (kPi * kPi * a * a * a), 1 / (kPi * a));
  } else {
    const double u = a * kPerUnit;
    const int k = std::min(static_cast<int>(u), kSteps - 1);
    const double f = u - k, h = 1.0 / kPerUnit;
    const double h00 = (1 + 2 * f) * (1 - f) * (1 - f), h10 = f * (1 - f) * (1 - f);
    const double h01 = f * f * (3 - 2 * f), h11 = f * f * (f - 1);
    r = h00 * table->value[k] + h10 * h * table->slope[k] + h01 * table->value[k + 1] +
        h11 * h * table->slope[k + 1];
  }
  return s < 0 ? -r : r;
}

Complex HankelH1Order1(double x) {
  if (x < 30) return {std::cyl_bessel_j(1.0, x), std::cyl_neumann(1.0, x)};
  // H1(x) = sqrt(2/(pi x)) exp(i (x - 3 pi / 4)) sum_k i^k a_k(1) / x^k,
  // a_k(nu) = prod_{j=1..k} (4 nu^2 - (2j-1)^2) / (k! 8^k).
  Complex sum = 1, term = 1;
  for (int k = 1; k < 40; ++k) {
    const double num = 4.0 - (2.0 * k - 1) * (2.0 * k - 1);
    term *= Complex(0, 1) * num / (k * 8.0 * x);
    sum += term;
    if (std::abs(term) < 1e-17) break;
  }
  const double phase = x - 0.75 * kPi;
  return std::sqrt(2 / (kPi * x)) * std::polar(1.0, phase) * sum;
}

QuadratureRule GaussLegendre01(int n) {
  QuadratureRule r;
  r.nodes.resize(static_cast<std::size_t>(n));
  r.weights.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;  // P_0, P_1, recurring up to P_n
      for (int k = 2; k <= n; ++k) {
        const double pk = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = pk;
      }
      if (n == 1) p0 = 1;
      dp = n * (x * p1 - p0) / (x * x - 1);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    // Map [-1, 1] to [0, 1]: nodes (1 -+ x) / 2, weights w / 2.
    const double w = 1.0 / ((1 - x * x) * dp * dp);
    r.nodes[static_cast<std::size_t>(i)] = 0.5 * (1 - x);
    r.nodes[static_cast<std::size_t>(n - 1 - i)] = 0.5 * (1 + x);
    r.weights[static_cast<std::size_t>(i)] = w;
    r.weights[static_cast<std::size_t>(n - 1 - i)] = w;
  }
  return r;
}

}  // namespace fringe
