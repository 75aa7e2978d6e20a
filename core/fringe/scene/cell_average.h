// Samples of a transmittance start as cell averages (exact for hard edges: a
// slit's edge cell holds its open fraction). That multiplies the sampled
// spectrum by sinc(pi u pitch) - at the grid rule's sensor edge (u = 1 /
// (6 pitch)) 0.955 in amplitude, 9 % in intensity - and folds t's spectrum
// beyond Nyquist back into the band (a point source's double slit, 3 samples
// per slit, rendered 2.5 % off exact theory). These turn cell averages into
// samples of t band-limited to the grid's Nyquist: the spectrum divided by
// that sinc and, from averages over q-times finer cells, cut at the coarse
// Nyquist before decimating, so what folds back is q times weaker.
#pragma once

#include "fringe/phase_space/phase_space.h"
#include "fringe/wave/field.h"

namespace fringe {

// `fine` holds averages over cells q times finer than `coarse`'s, q per
// coarse cell (fine.grid.n == q * coarse.n, aligned to coarse's cells).
// Returns samples on `coarse` of t band-limited to 1 / (2 coarse.pitch).
Field1D BandLimitedFromCellAverages(const Field1D& fine, int q, const Grid1D& coarse);

// In place, along x and y (q = 1): the spectrum divided by sinc(pi u pitch).
void UndoCellAverage(Field2D* f);

// The same along x for each u column of a WDF: rays spread uniformly over
// their x cell then lay down W's band-limited interpolant's spectrum, not
// its piecewise-constant one (which droops by (pi f dx)^2 / 6).
void UndoCellAverageAlongX(PhaseSpace2D* w);

}  // namespace fringe
