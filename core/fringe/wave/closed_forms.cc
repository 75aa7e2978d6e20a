#include "fringe/wave/closed_forms.h"

#include <cmath>
#include <numbers>

#include "fringe/wave/special_functions.h"

namespace fringe {

double SlitFresnelIntensity(double lo, double hi, double wavelength, double z, double x) {
  const double scale = std::sqrt(2.0 / (wavelength * z));
  return 0.5 * std::norm(FresnelCS(scale * (hi - x)) - FresnelCS(scale * (lo - x)));
}

double RectFresnelIntensity(double width, double height, double wavelength, double z, double x,
                            double y) {
  return SlitFresnelIntensity(-0.5 * width, 0.5 * width, wavelength, z, x) *
         SlitFresnelIntensity(-0.5 * height, 0.5 * height, wavelength, z, y);
}

double CircularOnAxisFresnel(double radius, double wavelength, double z) {
  const double s = std::sin(0.5 * std::numbers::pi * radius * radius / (wavelength * z));
  return 4 * s * s;
}

double CircularOnAxisExact(double radius, double wavelength, double z) {
  const double r = std::hypot(z, radius), k = 2 * std::numbers::pi / wavelength;
  return std::norm(1.0 - (z / r) * std::polar(1.0, k * (r - z)));
}

double TalbotDistanceParaxial(double period, double wavelength) {
  return 2 * period * period / wavelength;
}

double TalbotDistanceExact(double period, double wavelength) {
  const double q = wavelength / period;
  // 1 - sqrt(1 - q^2) without cancellation.
  return wavelength / (q * q / (1 + std::sqrt(1 - q * q)));
}

double AiryFirstZero(double diameter, double wavelength, double z) {
  return 3.8317059702075123 / std::numbers::pi * wavelength * z / diameter;
}

}  // namespace fringe
