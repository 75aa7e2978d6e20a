#include "fringe/separable_render.h"

#include <algorithm>
#include <cmath>

#include "fringe/format.h"
#include "fringe/sampling.h"
#include "fringe/wdf.h"
#include "fringe/wdf_slice.h"

namespace fringe {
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
  FRINGE_ASSIGN_OR_RETURN(const std::vector<Field1D> px,
                          ProjectPairsBySlices(a, lambda * z, z * sx, sensor.x, options.max_bytes));
  FRINGE_ASSIGN_OR_RETURN(const std::vector<Field1D> py,
                          ProjectPairsBySlices(b, lambda * z, z * sy, sensor.y, options.max_bytes));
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
