#include "fringe/scene/colour.h"

#include <cmath>

#include "fringe/scene/cie_tables.h"

namespace fringe {
namespace {

// Linear interpolation in a table starting at first_nm with step_nm.
double Lerp(const double* table, int count, int first_nm, int step_nm, double nm) {
  const double pos = (nm - first_nm) / step_nm;
  if (pos < 0 || pos > count - 1) return 0.0;
  const int i = static_cast<int>(pos);
  if (i >= count - 1) return table[count - 1];
  const double f = pos - i;
  return table[i] * (1 - f) + table[i + 1] * f;
}

double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

}  // namespace

XYZ CmfAt(double wavelength) {
  const double nm = wavelength * 1e9;
  using namespace cie;
  return XYZ{Lerp(kCmfX, kCmfCount, kCmfFirstNm, kCmfStepNm, nm),
             Lerp(kCmfY, kCmfCount, kCmfFirstNm, kCmfStepNm, nm),
             Lerp(kCmfZ, kCmfCount, kCmfFirstNm, kCmfStepNm, nm)};
}

double DaylightPower(double cct, double wavelength) {
  // CIE 15:2004 section 3.1: chromaticity of daylight, then M1, M2.
  const double t = cct;
  const double xd = t <= 7000
                        ? 0.244063 + 0.09911e3 / t + 2.9678e6 / (t * t) - 4.6070e9 / (t * t * t)
                        : 0.237040 + 0.24748e3 / t + 1.9018e6 / (t * t) - 2.0064e9 / (t * t * t);
  const double yd = -3.000 * xd * xd + 2.870 * xd - 0.275;
  const double m = 0.0241 + 0.2562 * xd - 0.7341 * yd;
  const double m1 = Round3((-1.3515 - 1.7703 * xd + 5.9114 * yd) / m);
  const double m2 = Round3((0.0300 - 31.4424 * xd + 30.0717 * yd) / m);
  const double nm = wavelength * 1e9;
  using namespace cie;
  auto at = [&](const double* s) {
    return Lerp(s, kDaylightCount, kDaylightFirstNm, kDaylightStepNm, nm);
  };
  return at(kDaylightS0) + m1 * at(kDaylightS1) + m2 * at(kDaylightS2);
}

double BlackbodyPower(double temperature, double wavelength) {
  constexpr double c2 = 1.438776877e-2;  // hc/k, m K
  auto planck = [&](double l) {
    return 1.0 / (std::pow(l, 5) * std::expm1(c2 / (l * temperature)));
  };
  return 100.0 * planck(wavelength) / planck(560e-9);
}

double IlluminantPower(IlluminantName name, double wavelength) {
  switch (name) {
    case IlluminantName::kD65:
      // D65's nominal 6500 K on the 1968 temperature scale (c2 = 1.4388e-2).
      return DaylightPower(6500.0 * 1.4388 / 1.4380, wavelength);
    case IlluminantName::kA: {
      // CIE 15:2004 eq 3.1 (a Planckian radiator at 2856 K on that scale).
      const double nm = wavelength * 1e9;
      const double c = 1.435e7 / 2848.0;
      return 100.0 * std::pow(560.0 / nm, 5) * std::expm1(c / 560.0) / std::expm1(c / nm);
    }
    case IlluminantName::kE:
      return 100.0;
  }
  return 0.0;
}

Chromaticity ChromaticityOf(const XYZ& c) {
  const double s = c.x + c.y + c.z;
  return s > 0 ? Chromaticity{c.x / s, c.y / s} : Chromaticity{};
}

LinearRGB LinearSrgbFromXyz(const XYZ& c) {
  // IEC 61966-2-1:1999, section 5.2.
  return LinearRGB{3.2406 * c.x - 1.5372 * c.y - 0.4986 * c.z,
                   -0.9689 * c.x + 1.8758 * c.y + 0.0415 * c.z,
                   0.0557 * c.x - 0.2040 * c.y + 1.0570 * c.z};
}

XYZ XyzFromLinearSrgb(const LinearRGB& c) {
  return XYZ{0.4124 * c.r + 0.3576 * c.g + 0.1805 * c.b, 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b,
             0.0193 * c.r + 0.1192 * c.g + 0.9505 * c.b};
}

double SrgbEncode(double v) {
  if (v <= 0.0031308) return 12.92 * v;
  return 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

double SrgbDecode(double v) {
  if (v <= 0.04045) return v / 12.92;
  return std::pow((v + 0.055) / 1.055, 2.4);
}

}  // namespace fringe
