// Rendering a 2D scene without a 4D array: a transmittance of rank r,
// t = sum_r sigma_r a_r(x) b_r(y) (exactly rank 1 for separable kinds), lit
// by a plane wave, gives on the sensor
//   I(x, y) = sum_{r <= s} c_rs Re( P[W_{a_r a_s}](x) P[W_{b_r b_s}](y) ),
// where P projects a 1D (cross-)WDF through free space (paraxial shear, so
// the two axes stay independent) and c_rs = sigma_r sigma_s, doubled off the
// diagonal. A separable scene is one term: two 1D projections. Each axis's
// projections are made all at once by their slices (wdf_slice.h,
// ProjectPairsBySlices: per frequency one matrix product over the pairs):
// a 0.3 mm disk at 2 cm on a 3 mm, 128 x 128 sensor (rank 64, 2080 pairs)
// took 41 s by shearing each pair's cross-WDF, 0.44 s so.
#pragma once

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/scene/scene.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/propagation.h"

namespace fringe {

struct SeparableRenderOptions {
  double tolerance = 1e-3;  // relative L2 error allowed in the low-rank t
  int max_rank = 64;
  int max_samples = 1 << 14;  // per axis
  int threads = 0;
  double sampling_factor = 1.0;  // the grating grids relative to the rule (sampling.h)
  double max_bytes =
      1 << 30;         // held at once: the field, both axes' slices, the sum (max-wdf-bytes)
  bool slices = true;  // false: shear every pair (the slices' check)
  // Behind elements, their free-space equivalent (ray_matrix.h's
  // EquivalentFreeSpace; RenderSeparable's distance then its |b|): the
  // field leaving the grating times a thin lens exp(-i pi chirp r^2 /
  // lambda) (1/m), conjugated where b < 0 (the walks of tilts reversed with
  // it). The factors' grids also carry the lens's directions.
  double chirp = 0;
  bool conjugate = false;
  // An extended source's coherent parts (SampleSource): their coherence
  // within kSourceShare x this of the disk's, at most this many.
  double source_tolerance = 1e-2;
  int max_source_points = 4000;
  const std::atomic<bool>* cancel = nullptr;  // checked between the source's parts
  // Where a part's factors and slices are kept between renders (the
  // server's cache, memory tier), under keys that begin with `store_key`
  // (the grating's canonical text; empty: nothing kept).
  PreparedWdfStore* store = nullptr;
  std::string store_key;
};

struct SeparableRender {
  std::vector<double> intensity;      // on the sensor grid (index iy * nx + ix)
  Grid2D grating_grid;                // the sampling used
  int rank = 0;                       // terms of t
  int terms = 0;                      // projected (cross-)WDF pairs: rank (rank + 1) / 2
  double truncation_error = 0;        // of the low-rank t
  double most_negative = 0;           // min / max of the image if negative
  bool by_slices = false;             // both axes' pairs projected by their slices (every part's)
  double bytes = 0;                   // the most held at once (the field while factored, then the
                                      // slices and the sum's temporaries)
  int source_parts = 1;               // coherent parts of the source rendered
  double source_error = 0;            // their coherence's error (SampledSource::error)
  double shared_tilt_error = 0;       // its points as tilts of one factoring (intensity bound)
  std::vector<Warning> warnings;      // each code once
  std::vector<StoreTier> store_uses;  // each part's factoring: computed, or found
};

// Under any source: a plane wave's tilt shifts the projections (the factors
// stay the grating's); a point source's, a Gaussian or rotating beam's field
// is factored with the grating's (t u, by SVD: the rank may grow, a rotating
// beam's up to 3x); an extended source is the weighed sum of its coherent
// parts (SampleSource), each rendered so.
// Errors: INVALID_ARGUMENT for an unbounded grating, bad geometry or a bad
// source; RESOURCE_EXHAUSTED beyond max_samples, max_bytes or the source's
// points; CANCELLED.
StatusOr<SeparableRender> RenderSeparable(const Transmittance& t, const SourceDesc& source,
                                          double wavelength, double distance, const Grid2D& sensor,
                                          const SeparableRenderOptions& options = {});

// What RenderSeparable would still cost once its parts are prepared (AUTO's
// rank-aware choice): each part found in options.store, or with `prepare`
// made and kept there now (the render then finds it). `prepared` false
// where there is no store, a part is not held and `prepare` is false (or
// its making alone is priced over max_prepare_work flops: then nothing is
// made), or a part's pairs are sheared (their sum is not priced).
// CANCELLED between parts. `peek` (a dry run): nothing is loaded or made;
// every part held makes `prepared` true with its sums unpriced (0).
struct SeparableForecast {
  int parts = 0;            // factorings
  int points = 0;           // the source's coherent points (what FRESNEL sums)
  int rank = 0;             // the largest part's
  double sum_work = 0;      // flops of the sums left
  double prepare_work = 0;  // flops of making the parts: the sketch, and as much again for slices
  bool prepared = false;    // every part found or made in the store
  std::vector<StoreTier> store_uses;  // each part's: found, or made now
};
// What RenderSeparable would factor, without factoring (a dry run): the
// first part's grid, the source's coherent points and their rule's error,
// the bytes and the flops of making every part. Errors: those
// RenderSeparable returns before any work (RESOURCE_EXHAUSTED over
// max_bytes, naming it).
struct SeparablePlan {
  Grid2D grid;
  int parts = 0;
  int points = 0;
  double source_error = 0;
  double shared_tilt_error = 0;  // its points as tilts of one factoring
  double bytes = 0;              // the factoring's (checked against max_bytes)
  double making_work = 0;
};
StatusOr<SeparablePlan> PlanSeparable(const Transmittance& t, const SourceDesc& source,
                                      double lambda, double z, const Grid2D& sensor,
                                      const SeparableRenderOptions& options = {});

StatusOr<SeparableForecast> ForecastSeparable(const Transmittance& t, const SourceDesc& source,
                                              double lambda, double z, const Grid2D& sensor,
                                              bool prepare,
                                              const SeparableRenderOptions& options = {},
                                              double max_prepare_work = HUGE_VAL,
                                              bool peek = false);

}  // namespace fringe
