#include "fringe/planning/regime.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fringe {
namespace {

// The steepest slope (tan) of light along one axis, and that axis's N.
struct AxisRegime {
  double slope = 0;
  double fresnel_number = 0;  // 0: not defined along this axis
};

double SlopeOfSine(double sine) {
  const double s = std::min(std::abs(sine), 1 - 1e-12);
  return s / std::sqrt(1 - s * s);
}

// The steepest propagating order sin = tilt + k lambda / period, |sin| <= 1,
// at either end of the spectrum.
double SteepestOrderSine(double period, double tilt, double lambda_min, double lambda_max) {
  double steepest = std::abs(tilt);
  for (const double lambda : {lambda_min, lambda_max}) {
    const double step = lambda / period;
    // (Strictly inside |sin| < 1: an order at sin = 1 grazes, not propagates.)
    const double k_hi = std::floor((1 - tilt) / step - 1e-9),
                 k_lo = std::ceil((-1 - tilt) / step + 1e-9);
    steepest = std::max({steepest, std::abs(tilt + k_hi * step), std::abs(tilt + k_lo * step)});
  }
  return std::min(1.0, steepest);
}

AxisRegime AlongAxis(const AxisLight& l, double lambda_min, double lambda_max, const RayMatrix& m) {
  // |a| D^2 / (4 lambda |b|) of a width D (infinite at an image, b = 0).
  auto fresnel_number = [&](double width) {
    return std::abs(m.b) > 0 ? std::abs(m.a) * width * width / (4 * lambda_min * std::abs(m.b))
                             : std::numeric_limits<double>::infinity();
  };
  AxisRegime r;
  if (!std::isfinite(l.half_width)) {
    if (l.period > 0) {
      r.slope = SlopeOfSine(SteepestOrderSine(l.period, l.tilt_sine, lambda_min, lambda_max));
      r.fresnel_number = fresnel_number(l.period);
    } else {
      r.slope = SlopeOfSine(l.tilt_sine);  // uniform: the incident wave's own direction
    }
    return r;
  }
  const double h = l.half_width;
  r.fresnel_number = fresnel_number(2 * h);
  if (std::abs(m.b) > 0) {
    // Every straight ray from the light [-h, h] to the sensor [lo, hi]:
    // u0 = (x' - a x0) / b leaving, c x0 + d u0 arriving; extreme at corners.
    for (const double x0 : {-h, h}) {
      for (const double xs : {l.sensor_lo, l.sensor_hi}) {
        const double u0 = (xs - m.a * x0) / m.b;
        r.slope = std::max({r.slope, std::abs(u0), std::abs(m.c * x0 + m.d * u0)});
      }
    }
  } else {
    // An image: the directions the grating sends, through the system.
    const double u0 = SlopeOfSine(std::min(1.0, std::abs(l.tilt_sine) + l.spread_sine));
    r.slope = std::max(u0, std::abs(m.c) * h + std::abs(m.d) * u0);
  }
  return r;
}

}  // namespace

Regime RegimeOf(const AxisLight& x, const AxisLight& y, double lambda_min, double lambda_max,
                const RayMatrix& system) {
  const AxisRegime rx = AlongAxis(x, lambda_min, lambda_max, system);
  const AxisRegime ry = AlongAxis(y, lambda_min, lambda_max, system);
  Regime r;
  r.fresnel_number = std::max(rx.fresnel_number, ry.fresnel_number);
  // The direction of slopes (tx, ty): sin(theta) = |t| / sqrt(1 + |t|^2).
  const double t2 = rx.slope * rx.slope + ry.slope * ry.slope;
  r.max_angle = std::asin(std::min(1.0, std::sqrt(t2 / (1 + t2))));
  return r;
}

}  // namespace fringe
