#include "fringe/separable_render.h"

#include <algorithm>
#include <cmath>

#include "fringe/format.h"
#include "fringe/propagation_internal.h"
#include "fringe/sampling.h"
#include "fringe/wdf.h"
#include "fringe/wdf_projection.h"
#include "fringe/wdf_slice.h"

namespace fringe {
namespace {

// The complex projection of the cross-WDF of f and g (f == g: the auto-WDF)
// on the band of columns that reaches the sensor, sheared: where the slices
// would cost more (near the grating, ProjectPairsBySlices' samples grow as
// 1 / z).
StatusOr<Field1D> ShearPair(const Field1D& f, const Field1D& g, bool same, double z, double lambda,
                            double sine, const Grid1D& sensor, int threads,
                            std::vector<Warning>* warnings) {
  const internal::Span target = internal::SpanOf(sensor);
  const WdfColumns band =
      ChooseWdfColumns(f.grid, z, target.lo, target.hi, lambda, lambda, sine, sine, false);
  Field1D out;
  StatusOr<Projection> p = InternalError("unset");
  if (same) {
    FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D w, WdfBand(f, band, {.threads = threads}));
    p = ShearableWdf::Prepare(w, threads)
            .ProjectComplex(z, lambda, sine / lambda, sensor, &out,
                            {RayMapping::kParaxial, threads});
  } else {
    FRINGE_ASSIGN_OR_RETURN(const CrossPhaseSpace2D w,
                            CrossWdfBand(f, g, band, {.threads = threads}));
    p = ShearableWdf::Prepare(w, threads)
            .ProjectComplex(z, lambda, sine / lambda, sensor, &out,
                            {RayMapping::kParaxial, threads});
  }
  if (!p.ok()) return p.status();
  MergeWarnings(std::move(p->warnings), warnings);
  return out;
}

// Every pair's projection along one axis (r <= s, ProjectPairsBySlices'
// order): by their slices, all at once, where that is predicted no more
// work than shearing each pair's band (a transform of its window per
// column); else sheared pair by pair.
StatusOr<std::vector<Field1D>> ProjectPairs(const std::vector<Field1D>& factors, double z,
                                            double lambda, double sine, const Grid1D& sensor,
                                            const SeparableRenderOptions& options, double max_bytes,
                                            bool* by_slices, std::vector<Warning>* warnings) {
  const int rank = static_cast<int>(factors.size());
  const Grid1D& grid = factors.front().grid;
  const internal::Span target = internal::SpanOf(sensor);
  const WdfColumns band =
      ChooseWdfColumns(grid, z, target.lo, target.hi, lambda, lambda, sine, sine, false);
  const double window = NextFftSize(grid.n + 2 * ShearableWdf::kColumnPad);
  const double shear = 0.5 * rank * (rank + 1) * band.count * window * std::log2(window);
  *by_slices = options.slices && PairSlicesWork(grid, rank, lambda * z, z * sine, sensor) <= shear;
  if (*by_slices) return ProjectPairsBySlices(factors, lambda * z, z * sine, sensor, max_bytes);
  std::vector<Field1D> out;
  for (int r = 0; r < rank; ++r) {
    for (int s = r; s < rank; ++s) {
      FRINGE_ASSIGN_OR_RETURN(
          Field1D p,
          ShearPair(factors[static_cast<std::size_t>(r)], factors[static_cast<std::size_t>(s)],
                    r == s, z, lambda, sine, sensor, options.threads, warnings));
      out.push_back(std::move(p));
    }
  }
  return out;
}

}  // namespace

StatusOr<SeparableRender> RenderSeparable(const Transmittance& t, const PlaneWave& source,
                                          double lambda, double z, const Grid2D& sensor,
                                          const SeparableRenderOptions& options) {
  if (!std::isfinite(z) || z <= 0)
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(z));
  if (!std::isfinite(lambda) || lambda <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(lambda));
  }
  const double sx = std::sin(source.angle_x), sy = std::sin(source.angle_y);
  FRINGE_ASSIGN_OR_RETURN(
      const Grid1D gx, ChooseRenderGrid(t.HalfWidthX(), sensor.x, z, sx, lambda, lambda, 0, false,
                                        options.max_samples, options.sampling_factor));
  FRINGE_ASSIGN_OR_RETURN(
      const Grid1D gy, ChooseRenderGrid(t.HalfWidthY(), sensor.y, z, sy, lambda, lambda, 0, false,
                                        options.max_samples, options.sampling_factor));
  SeparableRender out;
  out.grating_grid = Grid2D{gx, gy};
  const LowRankField2D lr =
      t.SampleLowRank(out.grating_grid, lambda, options.tolerance, options.max_rank);
  out.rank = lr.rank();
  out.truncation_error = lr.truncation_error;
  std::vector<Field1D> a, b;  // band-limited, scaled factors
  for (int r = 0; r < lr.rank(); ++r) {
    a.push_back(BandLimitForWdf(lr.a[static_cast<std::size_t>(r)]));
    b.push_back(BandLimitForWdf(lr.b[static_cast<std::size_t>(r)]));
  }
  // Every pair's projection along each axis by its slices (wdf_slice.h).
  // (Both axes are held at once: the second gets what the first left.)
  bool x_slices = false, y_slices = false;
  FRINGE_ASSIGN_OR_RETURN(const std::vector<Field1D> px,
                          ProjectPairs(a, z, lambda, sx, sensor.x, options, options.max_bytes,
                                       &x_slices, &out.warnings));
  const double held = sizeof(Complex) * static_cast<double>(px.size()) * sensor.x.n;
  FRINGE_ASSIGN_OR_RETURN(const std::vector<Field1D> py,
                          ProjectPairs(b, z, lambda, sy, sensor.y, options,
                                       options.max_bytes - held, &y_slices, &out.warnings));
  out.by_slices = x_slices && y_slices;
  out.intensity.assign(static_cast<std::size_t>(sensor.size()), 0.0);
  std::size_t pair = 0;
  for (int r = 0; r < lr.rank(); ++r) {
    for (int s = r; s < lr.rank(); ++s, ++pair) {
      const auto ur = static_cast<std::size_t>(r), us = static_cast<std::size_t>(s);
      const double c = lr.sigma[ur] * lr.sigma[us] * (r == s ? 1.0 : 2.0);
      const Field1D& fx = px[pair];
      const Field1D& fy = py[pair];
      for (int iy = 0; iy < sensor.y.n; ++iy) {
        for (int ix = 0; ix < sensor.x.n; ++ix) {
          out.intensity[static_cast<std::size_t>(iy) * sensor.x.n + ix] +=
              c * (fx[ix] * fy[iy]).real();
        }
      }
      ++out.terms;
    }
  }
  out.most_negative = MostNegative(out.intensity);
  WarnIfNegative(out.most_negative,
                 "the low-rank or sampled WDF is incomplete; tighten the tolerance", &out.warnings);
  return out;
}

}  // namespace fringe
