// RAYLEIGH_SOMMERFELD: the first Rayleigh-Sommerfeld integral by direct
// summation over the input samples with exact path lengths (the paper's
// "phase tracking"). O(inputs x outputs), multithreaded: the off-axis ground
// truth for small scenes.
//   2D: U(x, y) = sum U0 (z / r^2) (1 / (2 pi r) - i / lambda) exp(i k r) dA
//   1D: U(x)    = (i k z / 2) sum U0 H1(k rho) / rho dxi   (cylindrical waves)
#pragma once

#include "fringe/wave/propagation.h"

namespace fringe {

StatusOr<Propagated1D> PropagateRayleighSommerfeld(const Field1D& input, double distance,
                                                   double wavelength, const Grid1D& sensor,
                                                   const PropagationOptions& options = {});
StatusOr<Propagated2D> PropagateRayleighSommerfeld(const Field2D& input, double distance,
                                                   double wavelength, const Grid2D& sensor,
                                                   const PropagationOptions& options = {});

// RESOURCE_EXHAUSTED where a direct sum of `terms` (nonzero input samples x
// output points) is over options.max_direct_terms: the solver's own check,
// and a dry run's (render.cc).
Status CheckDirectTerms(long long terms, const PropagationOptions& options = {});

}  // namespace fringe
