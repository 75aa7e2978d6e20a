#include "fringe/paraxial_error.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace fringe {
namespace {

// z (tan(theta) - sin(theta)) for the ray of lateral offset a.
double Displacement(double a, double z) {
  const double s = a / std::hypot(a, z);
  return z * (s / std::sqrt(std::max(1e-300, 1 - s * s)) - s);
}

}  // namespace

double ParaxialLandingError(const std::vector<double>& intensity, const Grid1D& x, const Grid1D& y,
                            double half_x, double half_y, double z) {
  const int nx = x.n, ny = y.n;
  auto at = [&](int ix, int iy) {
    return intensity[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) +
                     static_cast<std::size_t>(ix)];
  };
  double num = 0, den = 0;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double v = at(ix, iy);
      den += v * v;
      // Central differences inside, one-sided at the edges; none along a
      // single-sample axis.
      double gx = 0, gy = 0;
      if (nx > 1) {
        const int l = ix > 0 ? ix - 1 : ix, r = ix + 1 < nx ? ix + 1 : ix;
        gx = (at(r, iy) - at(l, iy)) / ((r - l) * x.pitch);
      }
      if (ny > 1) {
        const int l = iy > 0 ? iy - 1 : iy, r = iy + 1 < ny ? iy + 1 : iy;
        gy = (at(ix, r) - at(ix, l)) / ((r - l) * y.pitch);
      }
      const double ax = std::abs(x.at(ix)) + half_x;
      const double ay = ny > 1 ? std::abs(y.at(iy)) + half_y : 0.0;
      const double a = std::hypot(ax, ay);
      if (a <= 0) continue;
      // The displacement is radial from the grating: its component along
      // each axis times that axis's slope, added in magnitude.
      const double d = Displacement(a, z) / a;
      const double e = d * (ax * std::abs(gx) + ay * std::abs(gy));
      num += e * e;
    }
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double ParaxialLandingError(const std::vector<double>& intensity, const Grid1D& x, double half,
                            double z) {
  return ParaxialLandingError(intensity, x, Grid1D{1, 1.0, 0.0}, half, 0.0, z);
}

}  // namespace fringe
