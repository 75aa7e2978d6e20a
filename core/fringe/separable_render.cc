#include "fringe/separable_render.h"

#include <algorithm>
#include <cmath>

#include "fringe/format.h"
#include "fringe/propagation_internal.h"
#include "fringe/sampling.h"
#include "fringe/wdf.h"
#include "fringe/wdf_projection.h"

namespace fringe {
namespace {

// The complex projection of the cross-WDF of f and g (f == g: the auto-WDF)
// on the band of columns that reaches the sensor.
StatusOr<Field1D> ProjectPair(const Field1D& f, const Field1D& g, bool same, double z,
                              double lambda, double sine, const Grid1D& sensor, int threads,
                              std::vector<Warning>* warnings) {
  const internal::Span target = internal::SpanOf(sensor);
  const WdfColumns band =
      ChooseWdfColumns(f.grid, z, target.lo, target.hi, lambda, lambda, sine, sine, false);
  Field1D out;
  StatusOr<Projection> p = InternalError("unset");
  if (same) {
    FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D w, WdfBand(f, band, {.threads = threads}));
    p = ShearableWdf::Prepare(w, threads)
            .ProjectComplex(z, lambda, sine / lambda, sensor, &out, {RayMapping::kParaxial, threads});
  } else {
    FRINGE_ASSIGN_OR_RETURN(const CrossPhaseSpace2D w,
                            CrossWdfBand(f, g, band, {.threads = threads}));
    p = ShearableWdf::Prepare(w, threads)
            .ProjectComplex(z, lambda, sine / lambda, sensor, &out, {RayMapping::kParaxial, threads});
  }
  if (!p.ok()) return p.status();
  MergeWarnings(std::move(p->warnings), warnings);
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
  FRINGE_ASSIGN_OR_RETURN(const Grid1D gx,
                          ChooseRenderGrid(t.HalfWidthX(), sensor.x, z, sx, lambda, lambda, 0, false,
                                           options.max_samples, options.sampling_factor));
  FRINGE_ASSIGN_OR_RETURN(const Grid1D gy,
                          ChooseRenderGrid(t.HalfWidthY(), sensor.y, z, sy, lambda, lambda, 0, false,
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
  out.intensity.assign(static_cast<std::size_t>(sensor.size()), 0.0);
  for (int r = 0; r < lr.rank(); ++r) {
    for (int s = r; s < lr.rank(); ++s) {
      const auto ur = static_cast<std::size_t>(r), us = static_cast<std::size_t>(s);
      const double c = lr.sigma[ur] * lr.sigma[us] * (r == s ? 1.0 : 2.0);
      FRINGE_ASSIGN_OR_RETURN(const Field1D px,
                              ProjectPair(a[ur], a[us], r == s, z, lambda, sx, sensor.x,
                                          options.threads, &out.warnings));
      FRINGE_ASSIGN_OR_RETURN(const Field1D py,
                              ProjectPair(b[ur], b[us], r == s, z, lambda, sy, sensor.y,
                                          options.threads, &out.warnings));
      for (int iy = 0; iy < sensor.y.n; ++iy) {
        for (int ix = 0; ix < sensor.x.n; ++ix) {
          out.intensity[static_cast<std::size_t>(iy) * sensor.x.n + ix] +=
              c * (px[ix] * py[iy]).real();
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
