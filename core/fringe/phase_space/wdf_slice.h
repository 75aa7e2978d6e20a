// The paraxial projection of a WDF by the projection-slice theorem: one
// table for every wavelength of an achromatic grating.
//
// Paraxially the sensor's intensity is the WDF projected along the shear
// x + lambda z u (wdf_projection.h). The Fourier transform of a projection is
// a slice of the 2D transform of what is projected: with
//   B(xi, s) = integral f(x - s/2) f*(x + s/2) exp(-i 2 pi xi x) dx,
// the 2D transform of W(x, u) (the ambiguity function, s the lag), the
// intensity's spectrum is
//   I^(xi) = B(xi, lambda z xi) exp(-i 2 pi u0 lambda z xi),
// a plane wave's tilt u0 = sin(a) / lambda a phase. An amplitude grating's B
// does not depend on the wavelength: each wavelength is a line through the
// same table, its slope lambda z. The table holds B at the frequencies
// xi_j = j / L (L: a period past the light's landing and the sensor, so
// that no copy of the pattern reaches the sensor) up to where the lag
// lambda z xi leaves the grating (or W's x band 1 / (2 dx)), and at lags
// s_m = m dx (twice the Nyquist rate of W's band 1 / (4 dx)); a line reads
// it through a Kaiser-windowed sinc along the lag, then sums its
// frequencies at the sensor's points by a chirp-z. Per wavelength that is
// rows x taps plus a chirp-z of rows + pixels, against the shear's n x K
// cells; the table costs rows x 2n x n multiply-adds once, its rows about
// L xi_max.
//
// It is the paraxial map only (the exact map x + z tan(asin(lambda u)) is no
// shear, so no slice), and only for a field that does not depend on the
// wavelength (an amplitude grating under plane waves).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fringe/base/grid.h"
#include "fringe/base/status.h"
#include "fringe/wave/czt.h"
#include "fringe/wave/field.h"

namespace fringe {

class AmbiguitySlices {
 public:
  // f: the field leaving the grating, band-limited for its WDF
  // (BandLimitForWdf); the table serves every lambda z in
  // [lambda_z_min, lambda_z_max] with tilts whose z sin(a) lie in
  // [walk_lo, walk_hi] (m), onto `sensor` (its period is chosen for it).
  // Errors: INVALID_ARGUMENT for empty inputs or a non-positive lambda z;
  // RESOURCE_EXHAUSTED when making the table would hold more than
  // max_bytes (PrepareBytes).
  static StatusOr<AmbiguitySlices> Prepare(const Field1D& f, double lambda_z_min,
                                           double lambda_z_max, double walk_lo, double walk_hi,
                                           const Grid1D& sensor, double max_bytes);
  // The bytes making that table holds at its peak: the table, the rows'
  // phases, the lag products and the product's result.
  static double PrepareBytes(const Grid1D& field, double lambda_z_min, double lambda_z_max,
                             double walk_lo, double walk_hi, const Grid1D& sensor);

  // The complex multiply-adds Prepare would spend on its table (a cost
  // model for choosing it): rows x 2n x lags.
  static double PrepareWork(const Grid1D& field, double lambda_z_min, double lambda_z_max,
                            double walk_lo, double walk_hi, const Grid1D& sensor);

  // The intensity at the points of Prepare's sensor for lambda z and a tilt
  // whose walk-off is z sin(a) (m): u0 lambda z.
  std::vector<double> Project(double lambda_z, double walk) const;

  int rows() const { return rows_; }
  int lags() const { return lags_; }
  std::size_t bytes() const { return table_.size() * sizeof(Complex); }

 private:
  double dxi_ = 0, ds_ = 0;              // the table's frequency and lag pitches
  int rows_ = 0, lags_ = 0;              // xi_j = j dxi_ (j < rows_), s_m = m ds_ (m < lags_)
  std::vector<Complex> table_;           // row-major: table_[j * lags_ + m] = B(xi_j, s_m)
  Grid1D sensor_;                        // the sensor Prepare was given, and
  std::shared_ptr<const ChirpZ> chirp_;  // the chirp-z from the rows to its points
};

// The paraxial projections of the (cross-)WDFs of every pair r <= s of
// `factors` (band-limited for the WDF, BandLimitForWdf, all on one grid) at
// lambda z onto `sensor`, a plane wave's walk-off z sin(a) shifting them:
//   P_rs(x) = integral W_rs(x - lambda z u, u) du,
//   W_rs(x, u) = integral f_r(x + s/2) f_s*(x - s/2) exp(-i 2 pi u s) ds,
// what a low-rank 2D transmittance's terms project to (separable_render.h).
// One wavelength's slices on their own line: the frequencies xi_j = j / L
// (L as the table's) put each lag lambda z xi_j on the grid of pitch
// delta = lambda z / L, so the factors, resampled at delta / 2, give every
// B_rs(xi_j, lambda z xi_j) as one sum over the grating, no interpolation;
// all pairs at once as a matrix product per frequency (rows x R^2 x the
// resampled samples). A walk-off is a phase per frequency, so one Prepare
// serves every walk in its range (an extended source's points): each
// Project is a chirp-z per pair.
class PairSlices {
 public:
  // Errors: INVALID_ARGUMENT for no factors, factors on different grids or
  // a bad lambda z; RESOURCE_EXHAUSTED over max_bytes (PairSlicesBytes).
  // The frequencies run on `threads` threads (<= 0: all).
  static StatusOr<PairSlices> Prepare(const std::vector<Field1D>& factors, double lambda_z,
                                      double walk_lo, double walk_hi, const Grid1D& sensor,
                                      double max_bytes, int threads = 1);
  // P_rs for r <= s in the order (0,0), (0,1), ..., (0,R-1), (1,1), ...,
  // at a walk-off within Prepare's range.
  std::vector<Field1D> Project(double walk) const;
  int pairs() const { return pairs_; }
  // Each pair's spectrum, P_rs(x) = sum_j spectrum(c)[j + top] exp(i 2 pi
  // j dxi (x - walk)) for j = -top .. top (c as Project's order): what a 2D
  // sum of pairs takes before any chirp-z (separable_render.cc).
  int top() const { return top_; }
  double dxi() const { return dxi_; }
  const Complex* spectrum(int pair) const {
    return spectra_.data() + static_cast<std::size_t>(pair) * (2 * top_ + 1);
  }
  const Grid1D& sensor() const { return sensor_; }
  // The chirp-z from the 2 top + 1 frequencies (from -top) to the sensor's
  // points, and the phase of its first frequency at each point (applied after).
  const ChirpZ& chirp() const { return *chirp_; }
  const std::vector<Complex>& first_phase() const { return first_phase_; }

  // For the tiers that outlive a process (a low-rank part's, separable_render.cc):
  // the spectra and their sensor; the chirp-z is made again. Deserialize
  // checks every size (DATA_LOSS).
  std::string Serialize() const;
  static StatusOr<PairSlices> Deserialize(std::string_view bytes);

 private:
  void MakeChirp();  // chirp_ and first_phase_ from sensor_, dxi_ and top_
  Grid1D sensor_;
  double dxi_ = 0;
  int top_ = 0, pairs_ = 0;
  std::vector<Complex> spectra_;         // [pair][j + top_]: B_rs(xi_j) dxi, unwalked
  std::shared_ptr<const ChirpZ> chirp_;  // made once: every Project and 2D sum reads it
  std::vector<Complex> first_phase_;     // exp(-i 2 pi top dxi x_q)
};

// One walk: PairSlices::Prepare(..., walk, walk, ...).Project(walk).
StatusOr<std::vector<Field1D>> ProjectPairsBySlices(const std::vector<Field1D>& factors,
                                                    double lambda_z, double walk,
                                                    const Grid1D& sensor, double max_bytes);
// Its complex multiply-adds (the rows xi >= 0 x resampled samples x rank^2):
// near the grating, where lambda z is far below its width squared, the
// samples grow as 1 / z and shearing the pairs is cheaper.
double PairSlicesWork(const Grid1D& grid, int rank, double lambda_z, double walk_lo, double walk_hi,
                      const Grid1D& sensor);
// The bytes Prepare holds at its peak, a Project's output included.
double PairSlicesBytes(const Grid1D& grid, int rank, double lambda_z, double walk_lo,
                       double walk_hi, const Grid1D& sensor);

// (ProjectPairsBySlices' frequencies and resampled grid.)
struct PairSlicesShape {
  double dxi = 0, h = 0, samples = 0;
  int top = 0;
};

}  // namespace fringe
