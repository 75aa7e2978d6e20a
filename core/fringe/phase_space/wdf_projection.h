// Free-space transport and projection of a WDF onto a sensor (paper Eqs 6
// and 8): every phase-space sample (x, u) is a ray of power W dx du that
// travels straight to the sensor plane z, landing at
//   paraxial: x + lambda z u            (u = theta / lambda, Eq 5)
//   exact:    x + z tan(asin(lambda u))  (u = sin(theta) / lambda)
// and the sensor's intensity is the sum of the rays that land there.
//
// The paraxial map is a linear symplectic shear, so its projection of a
// complete WDF is never negative (paper Section 4.2). The exact map is not
// linear: far off axis it can dip below zero (1.7e-4 of the peak for a
// grating order at 30 degrees), which is reported, never clamped.
//
// The shear is exact, not binned: each u column of W is a band-limited
// function of x, so it is shifted by the Fourier shift theorem. Prepare()
// transforms every column once, in a window of its own support (no sensor,
// no distance: the same prepared WDF serves any sensor at any distance; and
// it does not depend on the wavelength for an amplitude grating, whose (x, u)
// WDF is achromatic). Project() moves each column by its whole samples into
// an accumulator on the WDF's pitch and by the remaining fraction through a
// phase ramp (columns whose whole shifts lie within kRunSpan samples are
// inverted together, each moved from the run's middle), then
// evaluates the accumulated intensity at the sensor's points by one chirp-z.
// Memory is the WDF's cells: x over the field's grid times the u columns.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/phase_space/phase_space.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/wave/propagation.h"
#include "fringe/wave/ray_matrix.h"

namespace fringe {

enum class RayMapping {
  kParaxial,  // x + lambda z u
  kExact,     // x + z tan(asin(lambda u)); lambda |u| >= 1 is evanescent and dropped
};

struct ProjectionOptions {
  RayMapping mapping = RayMapping::kExact;
  int threads = 0;  // <= 0: all cores
};

struct Projection {
  std::vector<double> intensity;   // on the sensor grid
  double evanescent_fraction = 0;  // share of the power in columns with lambda |u| >= 1
  double missed_fraction = 0;      // share of the power whose rays miss the sensor
  double most_negative = 0;        // min(intensity) / max(intensity) if negative, else 0
  double max_direction_sine = 0;   // largest |lambda u| among the rays used
  double mapping_shift = 0;        // largest |exact - paraxial| landing difference (m)
  std::vector<Warning> warnings;   // NEGATIVE_INTENSITY below -1e-6 of the peak, UNDERSAMPLED
};

// One projection of a WDF made a block of rows at a time (ProjectInRowBlocks).
struct ProjectionRequest {
  double z = 0;           // distance (m)
  double wavelength = 0;  // m
  double u_offset = 0;    // 1/m, as Project's
  Grid1D sensor;
  ProjectionOptions options;
};

class ShearableWdf {
 public:
  // Transforms the u columns of w (from Wdf(), WdfBand() or CrossWdf()),
  // each zero-padded by kColumnPad samples a side.
  static constexpr int kColumnPad = 16;
  // Columns whose whole shifts lie within this many samples share one
  // inverse transform in Project() (a phase ramp of up to half of it).
  static constexpr int kRunSpan = 8;
  static ShearableWdf Prepare(const CrossPhaseSpace2D& w, int threads = 0);
  static ShearableWdf Prepare(const PhaseSpace2D& w, int threads = 0);

  // Intensity on `sensor` a distance z downstream at `wavelength`, with the
  // WDF's u axis offset by u_offset (1/m): a plane wave tilted to sin(a) / lambda
  // multiplies the field by exp(i 2 pi u0 x), which shifts W along u by u0.
  // Errors: INVALID_ARGUMENT for a bad distance or wavelength;
  // RESOURCE_EXHAUSTED when the used rays spread over more than 2^28 pitches.
  StatusOr<Projection> Project(double z, double wavelength, double u_offset, const Grid1D& sensor,
                               const ProjectionOptions& options = {}) const;

  // The same projection kept complex, for cross-WDF terms (W_fg is complex;
  // the terms of a low-rank 2D transmittance sum to a real intensity).
  // `intensity` in the result is left empty; negativity is not judged.
  StatusOr<Projection> ProjectComplex(double z, double wavelength, double u_offset,
                                      const Grid1D& sensor, Field1D* values,
                                      const ProjectionOptions& options = {}) const;

  // Intensity after a paraxial first-order system (lenses, GRIN, free space):
  // the ray (x, u) lands at m.a x + m.b lambda u, and the projection along
  // that direction of phase space is never negative for a complete WDF. A
  // turn of less than 45 degrees (|b lambda| U <= |a| X over the WDF's
  // extents) shears the u columns by b / a and magnifies by a; a steeper one
  // (near a focus or a Fourier plane) shears the x rows by a / (b lambda)
  // instead, so neither step outgrows a pitch. Prepares what it needs per call.
  static StatusOr<Projection> ProjectThrough(const PhaseSpace2D& w, const RayMatrix& m,
                                             double wavelength, const Grid1D& sensor,
                                             int threads = 0);
  // The same at the sensor's points moved by each of `shifts` (m), preparing
  // once: projection k is the intensity at sensor.at(j) + shifts[k].
  static StatusOr<std::vector<Projection>> ProjectThrough(const PhaseSpace2D& w, const RayMatrix& m,
                                                          double wavelength, const Grid1D& sensor,
                                                          const std::vector<double>& shifts,
                                                          int threads = 0);

  // The projections of f's WDF band (as WdfBand(f, band, wdf), Prepare, then
  // Project for each request) made without holding it: a block of rows of
  // at most max_bytes (RowBlockBytes) at a time, each block prepared and
  // added to every request's accumulator, then dropped. For a band too large
  // to hold or cache (the Talbot image of a 3 mm grating: 7.8e8 cells, 19 GB
  // held). Neighbouring blocks cross-fade over kRowTaper rows (a raised-cosine
  // partition of unity along x), so that each is smooth where it is cut and
  // the ringing of its shifted columns stays in its window: the sum equals
  // the whole band's projection to ~1e-7 (wdf_projection_test.cc) for a
  // band-limited f (BandLimitForWdf; a raw hard edge rings across blocks).
  // Zero boundary only. Several requests run side by side, one thread each.
  // Errors: as Project; RESOURCE_EXHAUSTED when a block of kMinBlockRows rows
  // does not fit max_bytes; CANCELLED.
  static constexpr int kRowTaper = 32;
  static constexpr int kMinBlockRows = 4 * kRowTaper;
  struct RowBlockOptions {
    double max_bytes = 0;                       // one block's rows and prepared columns
    const std::atomic<bool>* cancel = nullptr;  // checked between blocks
    std::function<void(double)> progress;       // the share of blocks done, after each
  };
  static StatusOr<std::vector<Projection>> ProjectInRowBlocks(
      const Field1D& f, const WdfColumns& band, const WdfOptions& wdf,
      const std::vector<ProjectionRequest>& requests, const RowBlockOptions& blocks);
  // Bytes a block of `rows` rows by `count` columns holds (W's rows and
  // their prepared columns), and the most rows that fit max_bytes.
  static double RowBlockBytes(int rows, int count);
  static int RowsPerBlock(int count, double max_bytes);

  // A self-describing byte string of the prepared columns (for a disk
  // cache), and its inverse. Deserialize checks every size and returns
  // DATA_LOSS for a truncated or inconsistent string.
  std::string Serialize() const;
  static StatusOr<ShearableWdf> Deserialize(std::string_view bytes);

  const Grid1D& window() const { return window_; }
  // Bytes of the transformed columns Project() reads each call.
  std::size_t bytes() const { return columns_.size() * sizeof(Complex); }

 private:
  // ProjectComplex without the distance check: z < 0 shears backwards.
  StatusOr<Projection> Shear(double z, double wavelength, double u_offset, const Grid1D& sensor,
                             Field1D* values, const ProjectionOptions& options) const;
  template <typename W>
  static ShearableWdf PrepareColumns(const W& w, int threads);
  template <typename W>
  static void PrepareColumns(const W& w, int threads, ShearableWdf* into);  // reuses its storage

  // Where each u column's rays land: geometry only, so a WDF made a block
  // of rows at a time plans its landing once for every block.
  enum Fate : unsigned char { kLands, kEvanescent, kMisses };
  struct Landing {
    std::vector<int> used;            // the columns whose rays reach the sensor, in u order
    std::vector<double> shifts;       // their shifts (m)
    std::vector<std::int64_t> whole;  // llround(shift / dx): monotonic in u
    std::vector<std::size_t> runs;    // starts of runs (kRunSpan), then used.size()
    std::vector<std::int64_t> base;   // per run: the whole shift its transform is placed at
    std::vector<Fate> fate;           // per column
    double mapping_shift = 0, max_direction_sine = 0;
  };
  static Landing Land(const Grid1D& u, double dx, double support_lo, double support_hi, double z,
                      double wavelength, double u_offset, const Grid1D& sensor, RayMapping mapping);
  struct Powers {
    double total = 0, evanescent = 0, missed = 0;
  };
  static Powers PowersOf(const Landing& l, const std::vector<double>& column_power);
  // Shifted columns summed on the WDF's pitch, one part per thread (each a
  // contiguous range of runs), merged and inverted by Finish.
  struct Accumulator {
    double dx = 0, origin = 0;  // pitch and position of sample 0 (m)
    std::int64_t lo = 0;        // the smallest whole shift
    std::int64_t spread = 0;    // samples between the lowest and highest window origins
    int window_size = 0, n = 0, chunks = 1, per = 1;
    std::vector<std::int64_t> start;  // part c's first sample
    std::vector<AlignedVector<Complex>> parts;
  };
  static StatusOr<Accumulator> MakeAccumulator(const Landing& l, double dx, double lowest,
                                               double highest, int window_size, int threads);
  void Accumulate(const Landing& l, Accumulator* a) const;
  static Field1D Finish(Accumulator* a, const Grid1D& sensor, int threads);

  Grid1D x_, u_;                      // the WDF's grids
  Grid1D window_;                     // a column's padded x grid (the WDF's pitch)
  int offset_ = 0;                    // index of w.x's sample 0 in the window
  AlignedVector<Complex> columns_;    // u-major: column k holds window_.n FFT bins
  std::vector<double> column_power_;  // |sum_x W| dx du per column
  // Per column, the largest |signed bin| whose value is above 1e-10 of the
  // largest bin anywhere: a band-limited WDF's column at u carries x
  // frequencies up to about 2 (band - |u|), so projections skip the rest.
  std::vector<int> column_extent_;
  void ComputeExtents();
  double support_lo_ = 0, support_hi_ = 0;  // where W is non-zero (m)
};

}  // namespace fringe
