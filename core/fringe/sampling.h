// Choosing a WDF grid: the lag of the discrete WDF steps by two samples, so
// its frequency axis reaches only 1/(4 pitch). To represent spatial
// frequencies up to u_band (1/m; u = sin(theta) / lambda) the grid pitch must
// be at most 1 / (4 u_band): twice as fine as Nyquist for that band.
#pragma once

#include "fringe/grid.h"
#include "fringe/status.h"

namespace fringe {

// Smallest n' >= n of the form 2^a 3^b 5^c 7^d (sizes FFTW handles fastest).
int NextFftSize(int n);

// A centred grid with pitch <= 1/(4 u_band) covering [-half_width, half_width]
// plus `guard` samples each side (zero padding, so the lag window of edge
// samples sees zeros, not a wrap).
// Errors: INVALID_ARGUMENT for non-positive or non-finite inputs;
// RESOURCE_EXHAUSTED if it needs more than max_samples.
StatusOr<Grid1D> ChooseWdfGrid(double half_width, double u_band, int max_samples, int guard = 8);

// For an unbounded periodic profile: a grid spanning exactly `periods` periods
// (so a periodic WDF boundary is exact) with pitch <= 1/(4 u_band).
StatusOr<Grid1D> ChoosePeriodicWdfGrid(double period, int periods, double u_band, int max_samples);

}  // namespace fringe
