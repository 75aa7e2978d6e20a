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

}  // namespace fringe
