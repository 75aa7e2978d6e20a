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
//
// Before any render, for a periodic grating, the same estimate is predicted
// from the grating's orders, so that AUTO need not try a FRESNEL render its
// own check would flag (the bench's pi phase grating: predicted 4.5 %, the
// check on the render 4.8 %, measured 2.8 %; white light on an amplitude
// grating, summed: 0.32 %, 0.39 %, 0.23 %).
#pragma once

#include <vector>

#include "fringe/base/grid.h"
#include "fringe/scene/profile.h"
#include "fringe/scene/spectrum.h"

namespace fringe {

// `intensity` on the sensor grid x (by y; index iy * x.n + ix; y.n = 1 for a
// line), a distance z from a grating of half-widths half_x, half_y.
double ParaxialLandingError(const std::vector<double>& intensity, const Grid1D& x, const Grid1D& y,
                            double half_x, double half_y, double z);
// A line: intensity on x only.
double ParaxialLandingError(const std::vector<double>& intensity, const Grid1D& x, double half,
                            double z);

// FRESNEL's landing error predicted before rendering, for a grating of
// `profile` periodic along x (period d, at least two periods within its
// half-width `half`) under a plane wave of direction sine `tilt` along x. Its
// orders m (efficiencies |c_m|^2 from one period's samples) leave as beams as
// wide as the grating at sines tilt + m lambda / d and land z times that
// off the axis, each the slit's Fresnel pattern (FresnelCSTabulated); their
// intensities add. ParaxialLandingError of that sum over the spectrum, or
// where sum_is_output is false the largest of each wavelength's own. Where
// beams overlap their interference is left out, which lowers the
// prediction: it only ever spares a FRESNEL attempt, whose own check still
// judges every FRESNEL result. NaN where no prediction is made: too few
// periods, orders beyond the 32nd on the sensor, or over 2e5 pattern values
// to evaluate (about 2 ms).
double PredictedGratingLandingError(const Profile1D& profile, double period, double half,
                                    double tilt, const Spectrum& spectrum, bool sum_is_output,
                                    const Grid1D& sensor, double z);

}  // namespace fringe
