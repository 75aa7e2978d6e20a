#include "fringe/scene_wdf.h"

#include <cmath>
#include <numbers>

#include "fringe/format.h"
#include "fringe/illumination.h"
#include "fringe/line_render.h"
#include "fringe/profile.h"
#include "fringe/sampling.h"
#include "fringe/spectrum.h"
#include "fringe/transmittance.h"
#include "fringe/wdf.h"

namespace fringe {
namespace {

Spectrum SpectrumOf(const SceneDesc& s) {
  return s.spectrum ? *MakeSpectrum(*s.spectrum) : DefaultSpectrum();
}

// The sensor's positions along one axis (point samples).
Grid1D Axis(int pixels, double extent) {
  return Grid1D::Symmetric(pixels, (extent > 0 ? extent : 1e-6) / pixels);
}

// The x-factor field after the grating on the render's grid: fine enough
// for the directions that reach the sensor (the shear's u pitch comes from
// the lags of RayWdf, not from a longer x grid).
StatusOr<Field1D> FieldAlongX(const Transmittance& t, const SourceDesc& source, double half,
                              const Grid1D& sensor, double distance, double lambda, int samples,
                              double sampling_factor, const RenderLimits& limits) {
  const double period = t.PeriodX();
  Grid1D grid;
  if (samples > 0) {
    if (samples > limits.max_grating_samples) {
      return ResourceExhaustedError(
          "samples must be <= " + std::to_string(limits.max_grating_samples) + ", got " +
          std::to_string(samples));
    }
    grid = Grid1D::Symmetric(samples, 2 * half / samples);
  } else {
    FRINGE_ASSIGN_OR_RETURN(
        grid, ChooseRenderGrid(half, sensor, distance, IncidentDirectionSine(source, lambda, half),
                               lambda, lambda,
                               period > 0 ? 1.2 / period : 2.0 / t.SmallestFeature(), false,
                               limits.max_grating_samples, sampling_factor));
  }
  if (WdfRenderBytes(grid.n) > static_cast<double>(limits.max_wdf_bytes)) {
    return ResourceExhaustedError("the WDF of " + std::to_string(grid.n) + " samples needs " +
                                  FormatNumber(WdfRenderBytes(grid.n)) +
                                  " bytes, over the limit of " +
                                  std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
  }
  Field1D f(grid);
  if (t.IsSeparable()) {
    f = SampleX(t, grid, lambda);
  } else {
    // The y = 0 cut of t: one row of a 2D sampling.
    const Field2D row = t.Sample(Grid2D{grid, Grid1D{1, grid.pitch, 0.0}}, lambda);
    for (int k = 0; k < grid.n; ++k) f[k] = row.values[static_cast<std::size_t>(k)];
  }
  const Field1D incident = IncidentField(source, lambda, grid);
  for (int k = 0; k < grid.n; ++k) f[k] *= incident[k];
  return BandLimitForWdf(f);
}

// The WDF rays are drawn from: the field's grid by the directions whose
// straight rays reach the sensor, at the u pitch the shear to it needs.
StatusOr<PhaseSpace2D> RayWdf(const Field1D& f, const Grid1D& sensor, double distance,
                              double lambda, const RenderLimits& limits) {
  const WdfColumns band = ChooseWdfColumns(f.grid, distance, sensor.first() - 0.5 * sensor.pitch,
                                           sensor.last() + 0.5 * sensor.pitch, lambda, lambda, 0,
                                           0, true);
  const double bytes = WdfBandBytes(f.grid.n, band.count);
  if (bytes > static_cast<double>(limits.max_wdf_bytes)) {
    return ResourceExhaustedError("the WDF of " + std::to_string(f.grid.n) + " samples by " +
                                  std::to_string(band.count) + " directions needs " +
                                  FormatNumber(bytes) + " bytes, over the limit of " +
                                  std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
  }
  return WdfBand(f, band);
}

Status CheckRaySource(const SceneDesc& s) {
  if (!s.elements.empty()) {
    return UnimplementedError(
        "rays: scenes with elements are not sampled yet (rays leave the "
        "grating plane; trace them through your own optics)");
  }
  if (std::holds_alternative<ExtendedSource>(s.source) ||
      std::holds_alternative<RotatingBeam>(s.source)) {
    return UnimplementedError(
        "rays: source." +
        std::string(std::holds_alternative<ExtendedSource>(s.source) ? "extendedSource"
                                                                     : "rotatingBeam") +
        " is not sampled yet: use a plane wave, point source or Gaussian beam");
  }
  return OkStatus();
}

}  // namespace

StatusOr<SceneWdf> ComputeSceneWdf(const SceneDesc& s, int samples, const RenderLimits& limits) {
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, limits));
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(s.grating));
  const double half = t->HalfWidthX();
  if (!std::isfinite(half)) {
    return InvalidArgumentError("grating." + t->KindName() +
                                " must have a finite width along x for its WDF (set width)");
  }
  SceneWdf out;
  out.wavelength = SpectrumOf(s).wavelengths.front();
  out.x_factor = t->IsSeparable();
  SourceDesc source = s.source;
  if (std::holds_alternative<ExtendedSource>(source)) {
    // The WDF of the coherent field of the source's centre point.
    source = PointSource{0, 0, std::get<ExtendedSource>(source).distance};
  }
  FRINGE_ASSIGN_OR_RETURN(
      const Field1D f,
      FieldAlongX(*t, source, half, Axis(s.sensor.pixels_x, s.sensor.width), s.distance,
                  out.wavelength, samples, s.sampling_factor, limits));
  out.wdf = Wdf(f);
  return out;
}

StatusOr<RayBatch> SceneRays(const SceneDesc& s, const RaySamplingOptions& options,
                             long long max_rays, const RenderLimits& limits, double tolerance) {
  if (!std::isfinite(tolerance) || tolerance < 0 || tolerance >= 1) {
    return InvalidArgumentError("tolerance must be in [0, 1), got " + FormatNumber(tolerance));
  }
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, limits));
  FRINGE_RETURN_IF_ERROR(CheckRaySource(s));
  if (options.count < 0 || options.count > max_rays) {
    return options.count < 0
               ? InvalidArgumentError("count must be >= 0, got " + std::to_string(options.count))
               : ResourceExhaustedError("count " + std::to_string(options.count) +
                                        " is over the server's limit of " +
                                        std::to_string(max_rays) + " rays (max-rays)");
  }
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(s.grating));
  const Spectrum spectrum = SpectrumOf(s);
  const bool one_d = t->IsOneDimensional();
  if (!one_d && !(t->IsSeparable() && std::holds_alternative<PlaneWave>(s.source))) {
    return UnimplementedError("rays: grating." + t->KindName() +
                              " needs a 4D WDF; rays are sampled for 1D scenes and separable "
                              "ones under a plane wave");
  }
  if (!one_d && options.count == 0 && !(tolerance > 0)) {
    return InvalidArgumentError(
        "count or tolerance must be > 0 for a 2D scene (every (x, y, u, v) sample would be a 4D "
        "array)");
  }
  const Grid1D sx = Axis(s.sensor.pixels_x, s.sensor.width);
  const Grid1D sy = Axis(s.sensor.pixels_y, s.sensor.pixels_y > 1 ? s.sensor.height : 1e-6);
  // The y factor b(y) of a separable scene, lit by the plane wave's y tilt.
  auto y_field = [&](double lambda) -> StatusOr<Field1D> {
    const auto& pw = std::get<PlaneWave>(s.source);
    FRINGE_ASSIGN_OR_RETURN(
        const Grid1D gy,
        ChooseRenderGrid(t->HalfWidthY(), sy, s.distance, std::abs(std::sin(pw.angle_y)), lambda,
                         lambda, 2.0 / t->SmallestFeature(), false, limits.max_grating_samples,
                         s.sampling_factor));
    Field1D fy = SampleProfile(t->YProfile(), gy, lambda);
    for (int k = 0; k < gy.n; ++k)
      fy[k] *= std::polar(1.0, 2 * std::numbers::pi * gy.at(k) * std::sin(pw.angle_y) / lambda);
    return BandLimitForWdf(fy);
  };
  RaySamplingOptions opts = options;
  if (tolerance > 0 && options.count == 0) {
    // Density by tolerance: binned on the scene's P pixels, N rays drawn by
    // |W| miss by about kappa sqrt(P / N), kappa = sum |W| / |sum W| (the
    // cost of W's negative parts), so N = P kappa^2 / tolerance^2.
    const double lambda = spectrum.wavelengths.front();
    auto kappa = [](const PhaseSpace2D& w) {
      double a = 0, b = 0;
      for (double v : w.values) a += std::abs(v), b += v;
      return b != 0 ? a / std::abs(b) : 1.0;
    };
    FRINGE_ASSIGN_OR_RETURN(const Field1D fx,
                            FieldAlongX(*t, s.source, t->HalfWidthX(), sx, s.distance, lambda, 0,
                                        s.sampling_factor, limits));
    FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D wx, RayWdf(fx, sx, s.distance, lambda, limits));
    double k = kappa(wx);
    if (!one_d) {
      FRINGE_ASSIGN_OR_RETURN(const Field1D fy, y_field(lambda));
      FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D wy, RayWdf(fy, sy, s.distance, lambda, limits));
      k *= kappa(wy);
    }
    const double pixels = static_cast<double>(s.sensor.pixels_x) * s.sensor.pixels_y;
    const double need = std::ceil(pixels * k * k / (tolerance * tolerance));
    if (need > static_cast<double>(max_rays)) {
      return ResourceExhaustedError("tolerance " + FormatNumber(tolerance) + " needs " +
                                    FormatNumber(need) + " rays, over the server's limit of " +
                                    std::to_string(max_rays) + " (max-rays)");
    }
    opts.count = static_cast<std::int64_t>(need);
  }
  RayBatch all;
  for (int i = 0; i < spectrum.size(); ++i) {
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    const double weight = spectrum.weights[static_cast<std::size_t>(i)];
    RaySamplingOptions o = opts;
    o.seed = opts.seed + static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL;
    if (opts.count > 0) {
      o.count = std::max<std::int64_t>(1, std::llround(opts.count * weight));
    }
    FRINGE_ASSIGN_OR_RETURN(const Field1D fx,
                            FieldAlongX(*t, s.source, t->HalfWidthX(), sx, s.distance, lambda, 0,
                                        s.sampling_factor, limits));
    FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D wx, RayWdf(fx, sx, s.distance, lambda, limits));
    FRINGE_ASSIGN_OR_RETURN(RayBatch rx, SampleRays(wx, lambda, 0, o));
    if (!one_d) {
      FRINGE_ASSIGN_OR_RETURN(const Field1D fy, y_field(lambda));
      FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D wy, RayWdf(fy, sy, s.distance, lambda, limits));
      RaySamplingOptions oy = o;
      oy.seed = o.seed ^ 0x5bd1e995ULL;
      FRINGE_ASSIGN_OR_RETURN(RayBatch ry, SampleRays(wy, lambda, 0, oy));
      const std::size_t n = std::min(rx.size(), ry.size());
      RayBatch paired;
      paired.Reserve(n);
      for (std::size_t k = 0; k < n; ++k) {
        paired.x.push_back(rx.x[k]);
        paired.dir_x.push_back(rx.dir_x[k]);
        paired.y.push_back(ry.x[k]);
        paired.dir_y.push_back(ry.dir_x[k]);
        paired.wavelength.push_back(lambda);
        // Each draw carries its factor's power / n: the pair carries
        // (Px / n)(Py / n) n = Px Py / n, so the n pairs sum to Px Py.
        paired.weight.push_back(rx.weight[k] * ry.weight[k] * static_cast<double>(n));
      }
      rx = std::move(paired);
    }
    for (double& w : rx.weight) w *= weight;
    all.Append(rx);
    if (static_cast<long long>(all.size()) > max_rays) {
      return ResourceExhaustedError("the scene has more than " + std::to_string(max_rays) +
                                    " phase-space samples (max-rays): ask for a count");
    }
  }
  return all;
}

}  // namespace fringe
