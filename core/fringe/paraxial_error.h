// How far a paraxial (FRESNEL) result is from exact scalar theory, judged
// from the result itself. A ray leaving the grating at sin(theta) = s lands
// z tan(theta) away in exact theory but z s under the Fresnel kernel: the
// pattern is displaced by delta = z (tan(theta) - sin(theta)) ~ z s^3 / 2.
// Displacing an intensity I by delta changes it by about delta dI/dx, so the
// relative L2 error is about || delta dI/dx || / || I ||, with s taken from
// the grating's far edge to each pixel (the steepest ray that reaches it).
// fringe-bench-accuracy's 15 1D scenes: 0.8-13x the measured error (slits
// N = 0.1-50, gratings to 33 degrees, Talbot, point and extended sources,
// 30 wavelengths); the one below 1x (0.83x) is an extended source at 8e-5.
// A tilted beam's Fresnel error is mostly defocus (its edge fringes see the
// wrong curvature), which this does not model; taking the far edge's angle
// keeps it above the measured error there too (a slit's beam at 3 and 6
// degrees: 2.0x and 1.6x).
#pragma once

#include <vector>

#include "fringe/grid.h"

namespace fringe {

// `intensity` on the sensor grid x (by y; index iy * x.n + ix; y.n = 1 for a
// line), a distance z from a grating of half-widths half_x, half_y.
double ParaxialLandingError(const std::vector<double>& intensity, const Grid1D& x, const Grid1D& y,
                            double half_x, double half_y, double z);
// A line: intensity on x only.
double ParaxialLandingError(const std::vector<double>& intensity, const Grid1D& x, double half,
                            double z);

}  // namespace fringe
