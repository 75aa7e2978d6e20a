// FRAUNHOFER: the far field, one scaled DFT evaluated on the sensor grid
//   U(x) = exp(ikz) exp(i pi x^2 / (lambda z)) / sqrt(i lambda z) T(x / (lambda z))
// (1D; 2D: / (i lambda z)). Valid while the Fresnel number is << 1; beyond it
// the result carries OUTSIDE_FAR_FIELD.
#pragma once

#include "fringe/wave/propagation.h"

namespace fringe {

StatusOr<Propagated1D> PropagateFraunhofer(const Field1D& input, double distance, double wavelength,
                                           const Grid1D& sensor,
                                           const PropagationOptions& options = {});
StatusOr<Propagated2D> PropagateFraunhofer(const Field2D& input, double distance, double wavelength,
                                           const Grid2D& sensor,
                                           const PropagationOptions& options = {});

}  // namespace fringe
