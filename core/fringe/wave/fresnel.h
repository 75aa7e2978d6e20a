// FRESNEL: the paraxial (Fresnel) diffraction integral, in the form its
// sampling favours (Voelz & Roggemann 2009). With input pitch dx and a padded
// window of width L, the critical pitch is lambda z / L:
//   dx >= lambda z / L  transfer function: FFT, H(u) = exp(ikz) exp(-i pi lambda z u^2), inverse
//                       evaluated on the sensor grid;
//   dx <  lambda z / L  impulse response: the direct Fresnel sum, evaluated on
//                       the sensor grid by chirp-z (no wrap-around).
#pragma once

#include "fringe/wave/propagation.h"

namespace fringe {

StatusOr<Propagated1D> PropagateFresnel(const Field1D& input, double distance, double wavelength,
                                        const Grid1D& sensor,
                                        const PropagationOptions& options = {});
StatusOr<Propagated2D> PropagateFresnel(const Field2D& input, double distance, double wavelength,
                                        const Grid2D& sensor,
                                        const PropagationOptions& options = {});

// The exact terms FRESNEL's own check of a result sums (PropagateFresnel),
// a dry run's price of it: where the phase bound pi a^4 / (4 lambda z^3)
// passes its limit or the caller's estimate reaches a tenth of the
// tolerance, every pixel (input samples x pixels) where that costs at most
// 1e6 terms; else, past the phase bound's limit, its spot checks; else 0.
// 0 too where the check is not asked for (PropagationOptions::check_paraxial,
// as in a ladder's comparison render).
double FresnelCheckTerms(double phase_error, double paraxial_estimate, double tolerance,
                         double input_samples, double sensor_samples, bool two_dimensional,
                         bool check_paraxial);

// The phase bound over one axis: a the farthest a sensor edge lies from
// the light's far edge (half-width `half`).
double FresnelPhaseBound(double half, const Grid1D& sensor, double distance, double wavelength);

}  // namespace fringe
