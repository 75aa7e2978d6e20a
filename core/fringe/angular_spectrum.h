// ANGULAR_SPECTRUM: exact scalar propagation, no paraxial approximation:
//   H(u, v) = exp(i 2 pi z sqrt(1/lambda^2 - u^2 - v^2))
// on a padded window, band-limited (Matsushima & Shimobaba 2009: components
// beyond 1 / (lambda sqrt((2 du z)^2 + 1)) would wrap around the window and
// are dropped) and with evanescent components (|u| > 1/lambda) dropped; both
// losses are reported.
#pragma once

#include "fringe/propagation.h"

namespace fringe {

StatusOr<Propagated1D> PropagateAngularSpectrum(const Field1D& input, double distance,
                                                double wavelength, const Grid1D& sensor,
                                                const PropagationOptions& options = {});
StatusOr<Propagated2D> PropagateAngularSpectrum(const Field2D& input, double distance,
                                                double wavelength, const Grid2D& sensor,
                                                const PropagationOptions& options = {});

}  // namespace fringe
