// Colorimetry: CIE 1931 2-degree observer, CIE illuminants, Planck's law, and
// XYZ -> linear sRGB -> encoded sRGB (IEC 61966-2-1). Wavelengths in metres.
#pragma once

#include "fringe/scene/scene.h"

namespace fringe {

struct XYZ {
  double x = 0, y = 0, z = 0;
};

struct LinearRGB {  // linear sRGB primaries, D65 white
  double r = 0, g = 0, b = 0;
};

struct Chromaticity {
  double x = 0, y = 0;
};

// The colour-matching functions at lambda, linearly interpolated in the 1 nm
// CIE table; zero outside 360..830 nm.
XYZ CmfAt(double wavelength);

// Relative spectral power, normalised to 100 at 560 nm (A, blackbody) or as
// the CIE tabulates it (D65: about 100 at 560 nm; E: 100 everywhere).
double IlluminantPower(IlluminantName name, double wavelength);
// CIE daylight of correlated colour temperature cct (K), 4000..25000 K, by the
// CIE method from S0, S1, S2 with M1, M2 rounded to three decimals.
double DaylightPower(double cct, double wavelength);
// Planck's law at temperature (K), normalised to 100 at 560 nm.
double BlackbodyPower(double temperature, double wavelength);

// Tristimulus values of power spectrum s(lambda) on [360, 830] nm, by the
// trapezoid rule in 1 nm steps, scaled so that Y = 1.
template <typename Power>
XYZ XyzOfPower(const Power& s) {
  XYZ acc;
  for (int nm = 360; nm <= 830; ++nm) {
    const double lambda = nm * 1e-9, w = (nm == 360 || nm == 830) ? 0.5 : 1.0;
    const XYZ c = CmfAt(lambda);
    const double p = s(lambda) * w;
    acc.x += p * c.x;
    acc.y += p * c.y;
    acc.z += p * c.z;
  }
  if (acc.y > 0) acc = XYZ{acc.x / acc.y, 1.0, acc.z / acc.y};
  return acc;
}

Chromaticity ChromaticityOf(const XYZ& c);
LinearRGB LinearSrgbFromXyz(const XYZ& c);
XYZ XyzFromLinearSrgb(const LinearRGB& c);
// The sRGB transfer curve (linear [0, 1] -> encoded [0, 1]) and its inverse.
double SrgbEncode(double linear);
double SrgbDecode(double encoded);

}  // namespace fringe
