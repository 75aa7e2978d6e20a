#include "fringe/line_render.h"

#include <algorithm>
#include <cmath>

#include "fringe/format.h"
#include "fringe/illumination.h"
#include "fringe/propagation_internal.h"
#include "fringe/sampling.h"
#include "fringe/transmittance.h"
#include "fringe/wdf.h"

namespace fringe {
namespace {

// The grating grid: a pitch that carries every direction from the grating to
// the sensor (with margin, in the WDF's half band), long enough to cover the
// grating and, for the WDF, to keep the shear step within a pitch.
StatusOr<Grid1D> ChooseGrid(const LineScene& s, const Transmittance& t, double lambda_min,
                            double lambda_max, const LineRenderOptions& options) {
  double half = t.HalfWidthX();
  if (!std::isfinite(half)) {
    return InvalidArgumentError(
        "grating must have a finite width along x for a line render (set width)");
  }
  const internal::Span sensor = internal::SpanOf(s.sensor);
  const double a = std::max(std::abs(sensor.hi + half), std::abs(sensor.lo - half));
  const double incident = IncidentDirectionSine(s.source, lambda_max, half);
  const double sine = std::min(1.0, a / std::hypot(a, s.distance) + incident);
  const double u_band = 1.5 * sine / lambda_min;
  const double pitch = 1 / (4 * u_band);
  const int shear =
      s.method == Method::kWdf ? WdfSamplesForShear(pitch, lambda_max, s.distance) : 0;
  return ChooseWdfGrid(half, u_band, options.max_samples, 8, shear);
}

bool IsPlaneWave(const SourceDesc& s) { return std::holds_alternative<PlaneWave>(s); }

}  // namespace

StatusOr<LineRender> RenderLine(const LineScene& scene, const LineRenderOptions& options) {
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(scene.grating));
  if (!t->IsSeparable()) {
    return InvalidArgumentError("grating." + t->KindName() +
                                " is not separable: a line render needs t(x) b(y)");
  }
  if (std::holds_alternative<ExtendedSource>(scene.source)) {
    return InvalidArgumentError("source.extendedSource is not supported by the line renderer yet");
  }
  FRINGE_RETURN_IF_ERROR(CoherentComponents(scene.source, 1.0, 1).status());
  if (!std::isfinite(scene.distance) || scene.distance <= 0) {
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(scene.distance));
  }
  if (scene.spectrum.size() == 0) return InvalidArgumentError("spectrum must hold a wavelength");
  const double lambda_min = scene.spectrum.wavelengths.front(),
               lambda_max = scene.spectrum.wavelengths.back();
  FRINGE_ASSIGN_OR_RETURN(const Grid1D grid,
                          ChooseGrid(scene, *t, lambda_min, lambda_max, options));

  LineRender out;
  out.grating_grid = grid;
  const internal::Span sensor = internal::SpanOf(scene.sensor);
  const double reach = t->HalfWidthX() + 2 * grid.pitch;
  // An achromatic WDF: the grating's own, when t does not depend on the
  // wavelength and a plane wave (a shift along u) lights it.
  out.achromatic_wdf =
      scene.method == Method::kWdf && !t->DependsOnWavelength() && IsPlaneWave(scene.source);
  std::optional<ShearableWdf> shared;
  if (out.achromatic_wdf) {
    shared = ShearableWdf::Prepare(Wdf(BandLimitForWdf(SampleX(*t, grid, lambda_min))),
                                   sensor.lo - reach, sensor.hi + reach, options.threads);
  }
  out.intensity.assign(static_cast<std::size_t>(scene.sensor.n), 0.0);
  for (int i = 0; i < scene.spectrum.size(); ++i) {
    const double lambda = scene.spectrum.wavelengths[static_cast<std::size_t>(i)];
    std::vector<double> values;
    if (scene.method == Method::kWdf) {
      StatusOr<Projection> p = InternalError("unset");
      if (shared) {
        const double u0 = std::sin(std::get<PlaneWave>(scene.source).angle_x) / lambda;
        p = shared->Project(scene.distance, lambda, u0, scene.sensor,
                            {scene.mapping, options.threads});
      } else {
        Field1D f = SampleX(*t, grid, lambda);
        const Field1D incident = IncidentField(scene.source, lambda, grid);
        for (int k = 0; k < grid.n; ++k) f[k] *= incident[k];
        const ShearableWdf w = ShearableWdf::Prepare(Wdf(BandLimitForWdf(f)), sensor.lo - reach,
                                                     sensor.hi + reach, options.threads);
        p = w.Project(scene.distance, lambda, 0, scene.sensor, {scene.mapping, options.threads});
      }
      if (!p.ok()) return p.status();
      out.most_negative = std::min(out.most_negative, p->most_negative);
      MergeWarnings(std::move(p->warnings), &out.warnings);
      values = std::move(p->intensity);
    } else {
      Field1D f = SampleX(*t, grid, lambda);
      const Field1D incident = IncidentField(scene.source, lambda, grid);
      for (int k = 0; k < grid.n; ++k) f[k] *= incident[k];
      FRINGE_ASSIGN_OR_RETURN(Propagated1D r,
                              Propagate(scene.method, f, scene.distance, lambda, scene.sensor,
                                        {.threads = options.threads}));
      MergeWarnings(std::move(r.warnings), &out.warnings);
      for (const Complex& v : r.field.values) values.push_back(std::norm(v));
    }
    const double weight = scene.spectrum.weights[static_cast<std::size_t>(i)];
    for (std::size_t j = 0; j < values.size(); ++j) out.intensity[j] += weight * values[j];
    out.spectral.push_back(std::move(values));
  }
  if (auto colour = ColourWeights(scene.spectrum); colour.ok()) {
    out.rgb.resize(static_cast<std::size_t>(scene.sensor.n));
    for (std::size_t j = 0; j < out.rgb.size(); ++j) {
      XYZ c;
      for (std::size_t i = 0; i < out.spectral.size(); ++i) {
        // ColourWeights already carry the spectrum's weights.
        c.x += (*colour)[i].x * out.spectral[i][j];
        c.y += (*colour)[i].y * out.spectral[i][j];
        c.z += (*colour)[i].z * out.spectral[i][j];
      }
      out.rgb[j] = LinearSrgbFromXyz(c);
    }
  }
  return out;
}

}  // namespace fringe
