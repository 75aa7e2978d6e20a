#include "fringe/planning/paraxial_error.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "fringe/wave/fft.h"
#include "fringe/wave/special_functions.h"

namespace fringe {
namespace {

// z (tan(theta) - sin(theta)) for the ray of lateral offset a.
double Displacement(double a, double z) {
  const double s = a / std::hypot(a, z);
  return z * (s / std::sqrt(std::max(1e-300, 1 - s * s)) - s);
}

constexpr int kPeriodSamples = 128;
constexpr int kMaxOrder = kPeriodSamples / 4;
constexpr double kMaxPatternValues = 2e5;

// |c_m|^2 for m = -kMaxOrder..kMaxOrder from one period's cell averages.
std::vector<double> OrderEfficiencies(const Profile1D& profile, double period, double lambda) {
  Field1D f =
      SampleProfile(profile, Grid1D::Centered(kPeriodSamples, period / kPeriodSamples), lambda);
  FftPlan::Get1D(kPeriodSamples, FftDirection::kForward).Execute(f.values.data());
  std::vector<double> eta(2 * kMaxOrder + 1);
  for (int m = -kMaxOrder; m <= kMaxOrder; ++m) {
    const Complex c = f[(m + kPeriodSamples) % kPeriodSamples] / double(kPeriodSamples);
    eta[static_cast<std::size_t>(m + kMaxOrder)] = std::norm(c);
  }
  return eta;
}

}  // namespace

double PredictedGratingLandingError(const Profile1D& profile, double period, double half,
                                    double tilt, const Spectrum& spectrum, bool sum_is_output,
                                    const Grid1D& sensor, double z) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  if (!(period > 0) || !(half >= period) || spectrum.size() == 0 || sensor.n < 2) return kNone;
  std::vector<double> total(static_cast<std::size_t>(sensor.n), 0.0), plane;
  std::vector<double> eta;
  double worst = 0, values = 0;
  for (int i = 0; i < spectrum.size(); ++i) {
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    if (eta.empty() || profile.DependsOnWavelength()) {
      eta = OrderEfficiencies(profile, period, lambda);
    }
    const double largest = *std::max_element(eta.begin(), eta.end());
    // Each beam: the slit [-half, half]'s Fresnel pattern, out to its ripples
    // (a few sqrt(lambda z)) or its far-field lobe (lambda z / (2 half)).
    const double k = std::sqrt(2 / (lambda * z));
    const double reach = half + 4 * std::max(std::sqrt(lambda * z), lambda * z / (2 * half));
    plane.assign(static_cast<std::size_t>(sensor.n), 0.0);
    // The orders that propagate (|sine| < 1) and land within reach of the
    // sensor, in doubles first: a long period or a short distance can put
    // the range far beyond an int, and beyond the orders computed.
    const double step = lambda / period;
    const double lo = std::max((sensor.first() - reach) / z, -1.0) - tilt,
                 hi = std::min((sensor.last() + reach) / z, 1.0) - tilt;
    if (!(lo <= hi)) continue;  // nothing lands: a dark plane
    if (lo / step < -kMaxOrder - 1 || hi / step > kMaxOrder + 1) return kNone;
    const int m_lo = static_cast<int>(std::ceil(lo / step)),
              m_hi = static_cast<int>(std::floor(hi / step));
    // Pixel indices, clamped in doubles before they become integers.
    auto index = [&](double x) {
      return static_cast<int>(std::clamp(std::round((x - sensor.origin) / sensor.pitch), -1.0,
                                         static_cast<double>(sensor.n)));
    };
    for (int m = std::max(m_lo, -kMaxOrder); m <= std::min(m_hi, kMaxOrder); ++m) {
      const double sine = tilt + m * step;
      if (std::abs(sine) >= 1) continue;
      const double e = eta[static_cast<std::size_t>(m + kMaxOrder)];
      if (e <= 1e-6 * largest) continue;
      const double centre = z * sine;
      const int first = std::max(0, index(centre - reach));
      const int last = std::min(sensor.n - 1, index(centre + reach));
      values += std::max(0, last - first + 1);
      if (values > kMaxPatternValues) return kNone;
      for (int j = first; j <= last; ++j) {
        const double x = sensor.at(j) - centre;
        plane[static_cast<std::size_t>(j)] +=
            e * 0.5 *
            std::norm(FresnelCSTabulated(k * (half - x)) - FresnelCSTabulated(k * (-half - x)));
      }
    }
    if (sum_is_output) {
      const double w = spectrum.weights[static_cast<std::size_t>(i)];
      for (std::size_t j = 0; j < plane.size(); ++j) total[j] += w * plane[j];
    } else {
      worst = std::max(worst, ParaxialLandingError(plane, sensor, half, z));
    }
  }
  return sum_is_output ? ParaxialLandingError(total, sensor, half, z) : worst;
}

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
