#include "fringe/separable_render.h"

#include <algorithm>
#include <cmath>

#include "fringe/format.h"
#include "fringe/illumination.h"
#include "fringe/low_rank.h"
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

// One coherent source's render (RenderSeparable's loop body).
StatusOr<SeparableRender> RenderCoherent(const Transmittance& t, const SourceDesc& source,
                                         double lambda, double z, const Grid2D& sensor,
                                         const SeparableRenderOptions& options) {
  // A plane wave's tilt walks the projections off (a phase per frequency):
  // the factors stay the grating's. Any other source's field is part of
  // what leaves the grating, factored with it.
  const auto* plane = std::get_if<PlaneWave>(&source);
  const double sx = plane != nullptr ? std::sin(plane->angle_x) : 0,
               sy = plane != nullptr ? std::sin(plane->angle_y) : 0;
  // The grids resolve the source's directions as well as the grating's.
  const double spread =
      plane != nullptr
          ? 0
          : IncidentDirectionSine(source, lambda, std::hypot(t.HalfWidthX(), t.HalfWidthY()));
  // A non-separable kind's smallest feature sets a floor on both axes, as
  // for the 2D wave solvers (render.cc): a sensor that sees only small
  // angles had left two 20 um pinholes 24 samples, 1.1 % off ANGULAR_SPECTRUM
  // with an estimate of 0.05 %.
  const double floor = t.IsSeparable() ? 0 : 2.0 / t.SmallestFeature();
  FRINGE_ASSIGN_OR_RETURN(
      const Grid1D gx,
      ChooseRenderGrid(t.HalfWidthX(), sensor.x, z, plane != nullptr ? sx : spread, lambda, lambda,
                       floor, false, options.max_samples, options.sampling_factor));
  FRINGE_ASSIGN_OR_RETURN(
      const Grid1D gy,
      ChooseRenderGrid(t.HalfWidthY(), sensor.y, z, plane != nullptr ? sy : spread, lambda, lambda,
                       floor, false, options.max_samples, options.sampling_factor));
  SeparableRender out;
  out.grating_grid = Grid2D{gx, gy};
  LowRankField2D lr;
  if (plane != nullptr) {
    lr = t.SampleLowRank(out.grating_grid, lambda, options.tolerance, options.max_rank);
  } else {
    // The field t u_source, factored by its SVD: a Gaussian beam is rank 1
    // (its rank is the grating's), a rotating beam's LG(0,2) part adds two
    // terms per term, a point source's sphere is smooth (a few terms).
    Field2D f = t.Sample(out.grating_grid, lambda);
    const Field2D u = IncidentField(source, lambda, out.grating_grid);
    for (std::size_t i = 0; i < f.values.size(); ++i) f.values[i] *= u.values[i];
    lr = LowRankApproximation(f, options.tolerance, options.max_rank);
  }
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
  return out;
}

}  // namespace

StatusOr<SeparableRender> RenderSeparable(const Transmittance& t, const SourceDesc& source,
                                          double lambda, double z, const Grid2D& sensor,
                                          const SeparableRenderOptions& options) {
  if (!std::isfinite(z) || z <= 0)
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(z));
  if (!std::isfinite(lambda) || lambda <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(lambda));
  }
  // An extended source: its coherent parts (SampleSource's rule over the
  // grating's lags), each rendered, their intensities weighed.
  FRINGE_ASSIGN_OR_RETURN(
      const SampledSource sampled,
      SampleSource(source, {.dimensions = 2,
                            .wavelength = lambda,
                            .max_lag = 2 * std::hypot(t.HalfWidthX(), t.HalfWidthY()),
                            .tolerance = kSourceShare * options.source_tolerance,
                            .max_points = options.max_source_points}));
  SeparableRender out;
  out.by_slices = true;
  out.source_error = sampled.error;
  out.source_parts = static_cast<int>(sampled.parts.size());
  for (const CoherentSource& part : sampled.parts) {
    if (options.cancel != nullptr && options.cancel->load()) {
      return CancelledError("the render was cancelled");
    }
    FRINGE_ASSIGN_OR_RETURN(SeparableRender r,
                            RenderCoherent(t, part.source, lambda, z, sensor, options));
    if (out.intensity.empty()) out.intensity.assign(r.intensity.size(), 0.0);
    for (std::size_t i = 0; i < out.intensity.size(); ++i)
      out.intensity[i] += part.weight * r.intensity[i];
    out.grating_grid = r.grating_grid;
    out.rank = std::max(out.rank, r.rank);
    out.terms += r.terms;
    out.truncation_error = std::max(out.truncation_error, r.truncation_error);
    out.by_slices = out.by_slices && r.by_slices;
    MergeWarnings(std::move(r.warnings), &out.warnings);
  }
  out.most_negative = MostNegative(out.intensity);
  WarnIfNegative(out.most_negative,
                 "the low-rank or sampled WDF is incomplete; tighten the tolerance", &out.warnings);
  return out;
}

}  // namespace fringe
