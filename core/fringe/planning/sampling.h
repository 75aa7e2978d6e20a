// Choosing a WDF grid: the lag of the discrete WDF steps by two samples, so
// its frequency axis reaches only 1/(4 pitch). To represent spatial
// frequencies up to u_band (1/m; u = sin(theta) / lambda) the grid pitch must
// be at most 1 / (4 u_band): twice as fine as Nyquist for that band.
#pragma once

#include <vector>

#include "fringe/base/grid.h"
#include "fringe/base/status.h"
#include "fringe/phase_space/wdf.h"

namespace fringe {

struct RayMatrix;

// Smallest n' >= n of the form 2^a 3^b 5^c 7^d (sizes FFTW handles fastest).
int NextFftSize(int n);

// A centred grid with pitch <= 1/(4 u_band) covering [-half_width, half_width]
// plus `guard` samples each side (zero padding, so the lag window of edge
// samples sees zeros, not a wrap), and at least min_samples long.
// Errors: INVALID_ARGUMENT for non-positive or non-finite inputs;
// RESOURCE_EXHAUSTED if it needs more than max_samples.
StatusOr<Grid1D> ChooseWdfGrid(double half_width, double u_band, int max_samples, int guard = 8,
                               int min_samples = 0);

// The grating grid for a render onto `sensor` (x positions) a distance z
// away: a pitch that carries, with a 1.5x margin and in the WDF's half band,
// every direction from a grating of half-width `half` to the sensor's edge
// plus `extra_sine` (a source's tilt, a lens), and at least u_floor (1/m; a
// grating's first order); for the WDF (for_wdf) also long enough for the
// shear rule at lambda_max. `sampling_factor` scales the band the pitch
// carries (2: twice as fine; the scene's samplingFactor, for convergence
// studies). Errors: INVALID_ARGUMENT for an unbounded grating,
// RESOURCE_EXHAUSTED beyond max_samples.
StatusOr<Grid1D> ChooseRenderGrid(double half, const Grid1D& sensor, double distance,
                                  double extra_sine, double lambda_min, double lambda_max,
                                  double u_floor, bool for_wdf, int max_samples,
                                  double sampling_factor = 1.0);

// The grating grid for a render through a paraxial system `m` (ray matrix
// from the grating to the sensor): the directions that land on the sensor,
// |u| <= (|x_s| + |a| half) / (|b| lambda), or (near an image plane) those the
// sensor's pitch resolves, |c x / lambda + d u| <= 1 / (2 pitch), with a 1.5x
// margin, plus
// `extra_sine` and at least u_floor. `for_collins` also resolves the Collins
// integral's input chirp a x^2 / (lambda b). No shear rule: the system
// projection turns by at most 45 degrees per step.
StatusOr<Grid1D> ChooseSystemGrid(double half, const Grid1D& sensor, const RayMatrix& m,
                                  double extra_sine, double lambda_min, double u_floor,
                                  bool for_collins, int max_samples, double sampling_factor = 1.0);

// Samples a WDF grid of this pitch needs so that free space over `distance`
// can be projected from it: its u step 1 / (2 n pitch) shears by
// lambda z du, kept within one pitch (measured on a slit at N = 2: a shear
// step of 3.9 pitches gave 4 % error and negative intensity, 1.8 gave 5e-5,
// 1.3 gave 3e-9).
int WdfSamplesForShear(double pitch, double wavelength, double distance);

// The compact band of a WDF for a free-space render (phase space where the
// light is): x stays the field's `grid`; the lag sum is padded to lag_size =
// max(n, WdfSamplesForShear) bins so that the u step shears by at most a
// pitch at lambda_max over `distance`; and only the columns whose rays, at
// some wavelength in [lambda_min, lambda_max] and some source tilt in
// [sine_lo, sine_hi] (u offset sine / lambda), land on [target_lo,
// target_hi] (m) are kept, under the exact or the paraxial ray map. Cells:
// n x count, never the square of the shear rule.
WdfColumns ChooseWdfColumns(const Grid1D& grid, double distance, double target_lo,
                            double target_hi, double lambda_min, double lambda_max, double sine_lo,
                            double sine_hi, bool exact_map);
// The bands a shared cache keys a WDF by, so that nearby distances and
// sensors hit one entry (a ladder): the lags rounded up to a rung of 2^j or
// 3 2^(j-1) (each at most 1.5x the last: distances within that share them)
// and the columns to the centred range +-K, K a rung, that holds the needed
// ones. Each band serves the need; the first is what a render computes, the
// others (one or two rungs more directions; one rung more lags, with them)
// are supersets it also accepts from a cache. The first costs at most 1.5x
// the lags and about 2.3x the columns of a centred `need`.
std::vector<WdfColumns> LadderWdfColumns(const WdfColumns& need);

// Bytes a band of `count` columns of an n-sample field takes prepared (the
// transient real WDF and the transformed columns).
double WdfBandBytes(int n, int count);

// For an unbounded periodic profile: a grid spanning exactly `periods` periods
// (so a periodic WDF boundary is exact) with pitch <= 1/(4 u_band).
StatusOr<Grid1D> ChoosePeriodicWdfGrid(double period, int periods, double u_band, int max_samples);

}  // namespace fringe
