// The discrete Wigner Distribution Function (paper Eq 1) and cross-WDF.
//
//   W_fg(x, u) = integral f(x + s/2) g*(x - s/2) exp(-i 2 pi s u) ds
//
// discretised with lag s = 2 m dx:
//
//   W[n, k] = 2 dx sum_m f[n+m] g*[n-m] exp(-i 2 pi m (k - N/2) / N)
//
// The lag steps by two samples, so the frequency axis covers only
// u in [-1/(4 dx), 1/(4 dx)) with step 1/(2 N dx): half the Nyquist band of f.
// The marginals hold to round-off exactly when f is band-limited to that half
// band (sampled twice as finely as its band needs); otherwise the frequency
// marginal is the folded spectrum |T(u)|^2 + |T(u + 1/(2 dx))|^2.
// HalfBandEnergyOutside() measures how far a field is from that condition.
#pragma once

#include <cstdint>
#include <span>

#include "fringe/base/status.h"
#include "fringe/phase_space/phase_space.h"
#include "fringe/wave/field.h"

namespace fringe {

enum class WdfBoundary {
  kZero,      // the field is zero outside its grid (apertures)
  kPeriodic,  // the field repeats with the grid's extent (unbounded gratings)
};

struct WdfOptions {
  WdfBoundary boundary = WdfBoundary::kZero;  // what lies beyond the grid
  int threads = 1;  // worker threads over rows; <= 0: all hardware threads
  // Partial coherence (paper Eq 13): lag m (s = 2 m dx) weighed by
  // lag_weights[m], a real even degree of coherence mu(s) (1 at m = 0; lags
  // past the end weigh 0). The WDF of the mutual intensity f(x1) f*(x2)
  // mu(x1 - x2): the coherent WDF convolved along u by the source's angular
  // spectrum. Empty: fully coherent. Zero boundary only.
  std::span<const double> lag_weights;
};

// The WDF's frequency grid for a signal on x: x.n samples of pitch
// 1 / (2 x.n x.pitch), centred (sample n/2 at u = 0).
Grid1D WdfFrequencyGrid(const Grid1D& x);

// The auto-WDF of f on (f.grid, WdfFrequencyGrid(f.grid)). Real by
// construction: two rows share each complex FFT.
PhaseSpace2D Wdf(const Field1D& f, const WdfOptions& options = {});
// The same, written into *out, reusing its storage when it already has the
// right size (for repeated transforms: no allocation, no page faults).
void Wdf(const Field1D& f, PhaseSpace2D* out, const WdfOptions& options = {});

// Which columns of the auto-WDF to compute, on a finer u axis than the
// grid's own: the lag sum is zero-padded to lag_size >= f.grid.n bins, so
// the u pitch is 1 / (2 lag_size pitch) and the values are exact samples of
// the discrete WDF's transform over its lags (not an interpolation). Column
// k of that centred axis is at u = (k - lag_size/2) du; [first, first +
// count) are kept. Phase space where the light is: x over the field's own
// grid, u over the band that reaches a sensor, at the pitch a shear needs.
struct WdfColumns {
  int lag_size = 0;
  int first = 0;
  int count = 0;
};
// W on (f.grid, those columns); padded lags need the zero boundary.
// Errors: INVALID_ARGUMENT for columns outside [0, lag_size), lag_size <
// f.grid.n, or a periodic boundary with padded lags.
StatusOr<PhaseSpace2D> WdfBand(const Field1D& f, const WdfColumns& columns,
                               const WdfOptions& options = {});

// Rows [first_row, first_row + rows) of WdfBand(f, columns) (its x axis
// those rows of f's grid), written into *out, reusing its storage: a band
// too large to hold is made and projected a block of rows at a time.
Status WdfBandRows(const Field1D& f, const WdfColumns& columns, int first_row, int rows,
                   PhaseSpace2D* out, const WdfOptions& options = {});

// The cross-WDF W_fg. W_gf = conj(W_fg) and W_ff = Wdf(f).
// Error: INVALID_ARGUMENT if the grids differ.
StatusOr<CrossPhaseSpace2D> CrossWdf(const Field1D& f, const Field1D& g,
                                     const WdfOptions& options = {});
// The cross-WDF on a band of columns (as WdfBand).
StatusOr<CrossPhaseSpace2D> CrossWdfBand(const Field1D& f, const Field1D& g,
                                         const WdfColumns& columns, const WdfOptions& options = {});

// The 4D WDF of a 2D transmittance on (t.grid, frequency grids of each axis).
// Error: RESOURCE_EXHAUSTED if it needs more than max_bytes.
StatusOr<PhaseSpace4D> Wdf4D(const Field2D& t, std::int64_t max_bytes,
                             const WdfOptions& options = {});

// Fraction of the field's spectral energy at |u| >= 1/(4 pitch), the part the
// WDF's frequency axis folds back (0 = alias-free, to round-off).
double HalfBandEnergyOutside(const Field1D& f);

// The field low-passed to the WDF's band: its spectrum is kept below
// taper_start / (4 pitch), rolled off by a raised cosine to 0 at 1 / (4 pitch),
// and zero beyond, so its WDF has nothing to fold. Hard edges need this: their
// spectrum beyond the band otherwise folds back onto propagating directions
// (evanescent components included) and the projected intensity goes negative.
// Filtered on a 4x zero-padded window and cropped to the field's grid (the
// roll-off keeps the ringing short).
Field1D BandLimitForWdf(const Field1D& f, double taper_start = 0.75);

// A 2D field low-passed so along each axis (rows, then columns): what a
// low-rank factoring should see, so that its truncation counts only light
// the WDF carries.
void BandLimitForWdf2D(Field2D* f, int threads = 0);

}  // namespace fringe
