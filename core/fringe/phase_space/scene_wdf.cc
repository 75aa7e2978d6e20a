#include "fringe/phase_space/scene_wdf.h"

#include <cmath>
#include <numbers>
#include <tuple>

#include "fringe/base/bytes.h"
#include "fringe/base/format.h"
#include "fringe/phase_space/rays_4d.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/phase_space/wdf_transport.h"
#include "fringe/planning/light_band.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/line_render.h"
#include "fringe/scene/cell_average.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/profile.h"
#include "fringe/scene/spectrum.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/propagation.h"
#include "fringe/wave/ray_matrix.h"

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
                              double sampling_factor, const RenderLimits& limits,
                              const RayMatrix* system = nullptr) {
  Grid1D grid;
  if (system != nullptr && samples <= 0) {
    // Behind elements: what their Collins integral needs (as a line render's).
    FRINGE_ASSIGN_OR_RETURN(
        grid, ChooseSystemGrid(half, sensor, *system, IncidentDirectionSine(source, lambda, half),
                               lambda, std::max(LineBandFloor(t), 4 / t.SmallestFeature()), true,
                               limits.max_grating_samples, sampling_factor));
  } else if (samples > 0) {
    if (samples > limits.max_grating_samples) {
      return ResourceExhaustedError(
          "samples must be <= " + std::to_string(limits.max_grating_samples) + ", got " +
          std::to_string(samples));
    }
    grid = Grid1D::Symmetric(samples, 2 * half / samples);
  } else {
    FRINGE_ASSIGN_OR_RETURN(
        grid, ChooseRenderGrid(half, sensor, distance, IncidentDirectionSine(source, lambda, half),
                               lambda, lambda, LineBandFloor(t), false, limits.max_grating_samples,
                               sampling_factor));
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
  const WdfColumns band =
      ChooseWdfColumns(f.grid, distance, sensor.first() - 0.5 * sensor.pitch,
                       sensor.last() + 0.5 * sensor.pitch, lambda, lambda, 0, 0, true);
  const double bytes = WdfBandBytes(f.grid.n, band.count);
  if (bytes > static_cast<double>(limits.max_wdf_bytes)) {
    return ResourceExhaustedError("the WDF of " + std::to_string(f.grid.n) + " samples by " +
                                  std::to_string(band.count) + " directions needs " +
                                  FormatNumber(bytes) + " bytes, over the limit of " +
                                  std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
  }
  return WdfBand(f, band);
}

Status CheckRaySource(const SceneDesc& s, bool one_d) {
  if (!s.elements.empty()) {
    return UnimplementedError(
        "rays: scenes with elements are not sampled yet (rays leave the "
        "grating plane; trace them through your own optics)");
  }
  if (one_d && std::holds_alternative<RotatingBeam>(s.source)) {
    return UnimplementedError(
        "rays: source.rotatingBeam is not sampled for a 1D scene (it has no y = 0 cut of its "
        "own): give the grating a height, or use a plane wave, point source, Gaussian beam or "
        "extended source");
  }
  return OkStatus();
}

// Splits n over weights systematically (floors of a running sum): the
// counts sum to n and each is within one of n w_k / sum w.
std::vector<std::int64_t> Allocate(std::int64_t n, const std::vector<double>& weights) {
  double total = 0;
  for (double w : weights) total += w;
  std::vector<std::int64_t> out(weights.size(), 0);
  if (!(total > 0)) return out;
  double running = 0.5;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const double before = std::floor(running);
    running += static_cast<double>(n) * weights[k] / total;
    out[k] = static_cast<std::int64_t>(std::floor(running) - before);
  }
  return out;
}

// The rays' band narrowed to where the light lands, as a WDF render's is
// under a plane wave (light_band.h): the narrowest rung whose left-out light
// on the sensor stays within `budget`. f: the field after the grating (its
// tilt in it), sampled for every direction that reaches the sensor. Rays
// land by their exact directions. Returns the band's share of f's (1: all).
LightBand RayLightBand(const Field1D& f, double half, const Grid1D& sensor, double distance,
                       double lambda, double floor, double budget) {
  const double reach = 1 / (4 * f.grid.pitch);
  LightBand light =
      ChooseLightBand({LandingLight(f, half, distance, lambda, 0.0, sensor, RayMapping::kExact)},
                      reach, floor, budget);
  light.band /= reach;
  return light;
}

// Of the rays' tolerance, the share each axis's light band may leave out.
constexpr double kRayLightShare = 0.25;
constexpr double kRayCellsPerPixel = 4, kMaxRayRefinement = 4;
constexpr double kMaxStreamedTables = 4;  // 4D rays: all streams' tables, in max-wdf-bytes
constexpr std::uint64_t kStreamSeedStep = 0x9e3779b97f4a7c15ULL;

// The field just after the grating on `grid`: t times a coherent source's.
Field2D FieldLeaving(const Transmittance& t, const SourceDesc& source, double lambda,
                     const Grid2D& grid) {
  Field2D f = t.Sample(grid, lambda);
  const Field2D u = IncidentField(source, lambda, grid);
  for (std::size_t i = 0; i < f.values.size(); ++i) f.values[i] *= u.values[i];
  return f;
}

// The field a coherent source leaves at the sensor, averaged over `cells`
// (the sensor's): t u on the 2D solvers' grid (the grating's features and
// the directions reaching the sensor), propagated by ANGULAR_SPECTRUM (exact
// scalar theory: the WDF of the propagated field is phase space after free
// space, exactly), or behind elements by their Collins integral (paraxial,
// as the ray matrix's transport of the WDF is), to 4 x 4 points per cell,
// their mean. (Point samples at
// the cells would fold fringes finer than a cell into the WDF's band.)
StatusOr<Field2D> FieldAtSensorCells(const Transmittance& t, const SourceDesc& source,
                                     const SceneDesc& s, double lambda, const Grid2D& cells,
                                     const RenderLimits& limits) {
  constexpr int kPerCell = 4;
  const Grid2D fine{Grid1D::Symmetric(kPerCell * cells.x.n, cells.x.pitch / kPerCell),
                    Grid1D::Symmetric(kPerCell * cells.y.n, cells.y.pitch / kPerCell)};
  // The render's own grid for these points (a grating samples as a 2D wave
  // render of the scene would), the source's tilt included.
  SceneDesc lit = s;
  lit.source = source;
  FRINGE_ASSIGN_OR_RETURN(const Grid2D grid, WaveGrid2D(lit, t, lambda, lambda, fine, limits));
  const Field2D leaving = FieldLeaving(t, source, lambda, grid);
  const PropagationOptions options{.max_window_samples = limits.max_window_samples,
                                   .tolerance = s.tolerance};
  StatusOr<Propagated2D> p = InternalError("unset");
  if (s.elements.empty()) {
    p = Propagate(Method::kAngularSpectrum, leaving, s.distance, lambda, fine, options);
  } else {
    // Behind elements, the system's Collins integral (paraxial, as the
    // ray-matrix transport of the WDF is).
    FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(s.elements, s.distance));
    p = PropagateCollins(leaving, m, lambda, fine, options);
  }
  FRINGE_RETURN_IF_ERROR(p.status());
  Field2D out(cells);
  for (int iy = 0; iy < fine.y.n; ++iy) {
    for (int ix = 0; ix < fine.x.n; ++ix)
      out.at(ix / kPerCell, iy / kPerCell) += p->field.at(ix, iy) / double(kPerCell * kPerCell);
  }
  return out;
}

// Cells of `axis` over the sensor must carry the directions that reach
// them (from any point of the grating, tilted by the source): else they
// fold, silently. From grating point x to sensor point x' a ray leaves the
// system (its matrix m; free space: b = z, d = 1) at theta' = (d x' - x) / b;
// near an image (b -> 0), at the grating's main lobe turned by the system
// (c x + d theta). `name` is the field that sets the cells, `what` what to
// ask for, up to `most`.
Status CheckCellsCarryTheLight(const SceneDesc& s, const Transmittance& t, double lambda,
                               double half, const Grid1D& axis, const std::string& name,
                               const std::string& what, int most) {
  // (A 1D grating's height is unbounded: its x half-width then.)
  const double hy = t.HalfWidthY();
  const double tilt = IncidentDirectionSine(
      s.source, lambda, std::isfinite(hy) ? std::max(t.HalfWidthX(), hy) : t.HalfWidthX());
  FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(s.elements, s.distance));
  double sine =
      m.b != 0 ? (std::abs(m.d) * 0.5 * axis.extent() + half) / std::abs(m.b) + std::abs(m.d) * tilt
               : HUGE_VAL;
  if (!s.elements.empty()) {
    sine = std::min(
        sine, std::abs(m.c) * half + std::abs(m.d) * (tilt + 4 * lambda / t.SmallestFeature()));
  }
  const double reach = sine / lambda, band = 1 / (4 * axis.pitch);
  if (reach <= band) return OkStatus();
  const double need = std::ceil(4 * reach * axis.extent());
  return InvalidArgumentError(
      name + ": " + std::to_string(axis.n) + " cells over the sensor carry directions up to " +
      FormatNumber(band * lambda, 2) + " (sine), but the light reaching it comes at up to " +
      FormatNumber(reach * lambda, 2) + ": " +
      (need <= most ? "use at least " + FormatNumber(need) + " " + what + ", or a smaller sensor"
                    : "it would need " + FormatNumber(need) + " " + what + " (at most " +
                          std::to_string(most) + "): use a smaller sensor") +
      (s.elements.empty() ? " or a longer distance" : ""));
}

}  // namespace

RayStream::RayStream() = default;
RayStream::~RayStream() = default;

double RayStream::power() const {
  if (xy != nullptr) return weight * xy->total_abs();
  return weight * x->total_abs() * (y != nullptr ? y->total_abs() : 1.0);
}

Status EmitRays(const RayPlan& plan, std::size_t batch,
                const std::function<bool(const RayBatch&)>& sink) {
  batch = std::max<std::size_t>(batch, 1);
  for (std::size_t k = 0; k < plan.streams.size(); ++k) {
    const RayStream& st = *plan.streams[k];
    const std::int64_t n = plan.counts[k];
    const std::uint64_t seed = plan.seed + k * kStreamSeedStep;
    if (n == 0) continue;
    if (st.xy != nullptr) {
      FRINGE_RETURN_IF_ERROR(st.xy->Draw(n, seed, st.weight, [&](RayBatch&& piece) {
        if (piece.size() <= batch) return sink(piece);
        for (std::size_t begin = 0; begin < piece.size(); begin += batch) {
          if (!sink(piece.Slice(begin, std::min(piece.size(), begin + batch)))) return false;
        }
        return true;
      }));
      continue;
    }
    if (!plan.two_d) {
      for (std::int64_t begin = 0; begin < n; begin += static_cast<std::int64_t>(batch)) {
        RayBatch b;
        st.x->Draw(n, seed, st.weight, &b, begin, begin + static_cast<std::int64_t>(batch));
        if (!sink(b)) return CancelledError("rays: the receiver stopped");
      }
      continue;
    }
    RayBatch rx, ry;
    st.x->Draw(n, seed, 1.0, &rx);
    st.y->Draw(n, seed ^ 0x5bd1e995ULL, 1.0, &ry);
    RayBatch pairs = PairRays(rx, ry, plan.distance, plan.sensor_x, plan.sensor_y, seed);
    for (double& w : pairs.weight) w *= st.weight;
    for (std::size_t begin = 0; begin < pairs.size(); begin += batch) {
      if (!sink(pairs.Slice(begin, std::min(pairs.size(), begin + batch))))
        return CancelledError("rays: the receiver stopped");
    }
  }
  return OkStatus();
}

StatusOr<SceneWdf> ComputeSceneWdf(const SceneDesc& s, int samples, const RenderLimits& limits,
                                   bool at_sensor) {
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
  if (at_sensor && !s.elements.empty()) {
    // Behind elements (the paper's Figure 3c): the field their Collins
    // integral gives at the sensor, each pixel the mean of 4 points in it
    // (point samples would fold fringes finer than a pixel into the band),
    // and its WDF: x at the pixels, u over the band they carry, which must
    // hold the directions that reach them.
    const Grid1D sensor = Axis(s.sensor.pixels_x, s.sensor.width);
    FRINGE_RETURN_IF_ERROR(CheckCellsCarryTheLight(s, *t, out.wavelength, half, sensor,
                                                   "sensor.pixelsX", "pixels", 16384));
    FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(s.elements, s.distance));
    constexpr int kPerPixel = 4;
    const Grid1D fine = Grid1D::Symmetric(kPerPixel * sensor.n, sensor.pitch / kPerPixel);
    FRINGE_ASSIGN_OR_RETURN(const Field1D f,
                            FieldAlongX(*t, source, half, fine, s.distance, out.wavelength, samples,
                                        s.sampling_factor, limits, &m));
    FRINGE_ASSIGN_OR_RETURN(const Propagated1D p, PropagateCollins(f, m, out.wavelength, fine,
                                                                   {.tolerance = s.tolerance}));
    Field1D at(sensor);
    for (int j = 0; j < fine.n; ++j) at[j / kPerPixel] += p.field[j] / double(kPerPixel);
    if (WdfRenderBytes(sensor.n) > static_cast<double>(limits.max_wdf_bytes)) {
      return ResourceExhaustedError("the WDF of " + std::to_string(sensor.n) + " pixels needs " +
                                    FormatNumber(WdfRenderBytes(sensor.n)) +
                                    " bytes, over the limit of " +
                                    std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
    }
    out.wdf = Wdf(at);
    out.at_sensor = true;
    return out;
  }
  FRINGE_ASSIGN_OR_RETURN(
      const Field1D f, FieldAlongX(*t, source, half, Axis(s.sensor.pixels_x, s.sensor.width),
                                   s.distance, out.wavelength, samples, s.sampling_factor, limits));
  if (at_sensor) {
    // The band of directions that reach the sensor, at the u pitch the shear
    // over the distance needs (the square WDF's is too coarse past the near
    // field), then each column moved to where it lands.
    const Grid1D sensor = Axis(s.sensor.pixels_x, s.sensor.width);
    const bool exact = true;  // rays land where exact theory puts them (ray map x + z tan)
    const WdfColumns band = ChooseWdfColumns(f.grid, s.distance, sensor.first() - sensor.pitch / 2,
                                             sensor.last() + sensor.pitch / 2, out.wavelength,
                                             out.wavelength, 0, 0, exact);
    if (WdfBandBytes(f.grid.n, band.count) > static_cast<double>(limits.max_wdf_bytes)) {
      return ResourceExhaustedError(
          "the WDF of " + std::to_string(f.grid.n) + " samples by " + std::to_string(band.count) +
          " directions needs " + FormatNumber(WdfBandBytes(f.grid.n, band.count)) +
          " bytes, over the limit of " + std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
    }
    FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D w, WdfBand(f, band));
    FRINGE_ASSIGN_OR_RETURN(out.wdf, FreeSpaceWdf(w, out.wavelength, s.distance, sensor, exact,
                                                  static_cast<double>(limits.max_wdf_bytes)));
    out.at_sensor = true;
    return out;
  }
  // The whole square WDF (the rays' is a band of it: RayWdf).
  if (WdfRenderBytes(f.grid.n) > static_cast<double>(limits.max_wdf_bytes)) {
    return ResourceExhaustedError("the WDF of " + std::to_string(f.grid.n) + " samples needs " +
                                  FormatNumber(WdfRenderBytes(f.grid.n)) +
                                  " bytes, over the limit of " +
                                  std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
  }
  out.wdf = Wdf(f);
  return out;
}

StatusOr<SceneWdf4D> ComputeSceneWdf4D(const SceneDesc& s, int samples_x, int samples_y,
                                       const RenderLimits& limits, bool at_sensor) {
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, limits));
  const std::string default_x = std::to_string(kDefaultWdf4DSamples);
  for (const auto& [name, n, zero] : {std::tuple{"samples", samples_x, default_x.c_str()},
                                      {"samplesY", samples_y, "samples' value"}}) {
    if (n < 0 || n > kMaxWdf4DSamples) {
      return InvalidArgumentError(std::string(name) + " must be 0.." +
                                  std::to_string(kMaxWdf4DSamples) + " for a 4D WDF (0: " + zero +
                                  "), got " + std::to_string(n));
    }
  }
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(s.grating));
  const double hx = t->HalfWidthX(), hy = t->HalfWidthY();
  if (!std::isfinite(hx) || !std::isfinite(hy)) {
    return InvalidArgumentError("grating." + t->KindName() +
                                " must be bounded along x and y for its 4D WDF (set width and "
                                "height)");
  }
  const int nx = samples_x > 0 ? samples_x : kDefaultWdf4DSamples,
            ny = samples_y > 0 ? samples_y : nx;
  // Cells over the grating's bounds, or over the sensor.
  const Grid2D grid =
      at_sensor ? Grid2D{Axis(nx, s.sensor.width),
                         Axis(ny, s.sensor.pixels_y > 1 ? s.sensor.height : s.sensor.width)}
                : Grid2D{Grid1D::Centered(nx, 2 * hx / nx), Grid1D::Centered(ny, 2 * hy / ny)};
  const Grid2D freq{WdfFrequencyGrid(grid.x), WdfFrequencyGrid(grid.y)};
  SceneWdf4D out;
  out.wavelength = SpectrumOf(s).wavelengths.front();
  if (at_sensor) {
    for (const auto& [name, axis, half] :
         {std::tuple{"samples", grid.x, hx}, std::tuple{"samplesY", grid.y, hy}}) {
      FRINGE_RETURN_IF_ERROR(CheckCellsCarryTheLight(s, *t, out.wavelength, half, axis, name,
                                                     "samples", kMaxWdf4DSamples));
    }
  }
  FRINGE_ASSIGN_OR_RETURN(const SampledSource sampled,
                          SampleSource(s.source, {.dimensions = 2,
                                                  .wavelength = out.wavelength,
                                                  .max_lag = 2 * std::hypot(hx, hy),
                                                  .tolerance = kSourceShare * s.tolerance,
                                                  .max_points = kMaxWdf4DSourcePoints}));
  out.source_parts = static_cast<int>(sampled.parts.size());
  // (Several parts hold the sum and one part's WDF at once.)
  const std::int64_t bytes =
      PhaseSpace4D::BytesFor(grid, freq) * (sampled.parts.size() > 1 ? 2 : 1);
  if (bytes > limits.max_wdf_bytes) {
    return ResourceExhaustedError("the 4D WDF of " + std::to_string(nx) + " x " +
                                  std::to_string(ny) + " samples needs " + FormatNumber(bytes) +
                                  " bytes, over the limit of " +
                                  std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
  }
  const Field2D grating = at_sensor ? Field2D() : t->Sample(grid, out.wavelength);
  for (const CoherentSource& part : sampled.parts) {
    Field2D f;
    if (at_sensor) {
      FRINGE_ASSIGN_OR_RETURN(f,
                              FieldAtSensorCells(*t, part.source, s, out.wavelength, grid, limits));
    } else {
      f = IncidentField(part.source, out.wavelength, grid);
      for (std::size_t i = 0; i < f.values.size(); ++i) f.values[i] *= grating.values[i];
    }
    FRINGE_ASSIGN_OR_RETURN(PhaseSpace4D w, Wdf4D(f, limits.max_wdf_bytes));
    if (out.wdf.values.empty()) {  // the first part's own array becomes the sum
      for (float& v : w.values) v = static_cast<float>(v * part.weight);
      out.wdf = std::move(w);
      continue;
    }
    for (std::size_t i = 0; i < w.values.size(); ++i)
      out.wdf.values[i] = static_cast<float>(out.wdf.values[i] + part.weight * w.values[i]);
  }
  return out;
}

namespace {
constexpr std::string_view kWdf4DMagic = "FRWDF4D1";
}  // namespace

std::string SceneWdf4D::Serialize() const {
  ByteWriter out(kWdf4DMagic);
  out.Reserve(96 + wdf.values.size() * sizeof(float));
  out.Put(wavelength);
  out.Put(static_cast<std::int32_t>(source_parts));
  out.PutGrid(wdf.xy);
  out.PutGrid(wdf.uv);
  out.PutVector(wdf.values);
  return out.Take();
}

StatusOr<SceneWdf4D> SceneWdf4D::Deserialize(std::string_view bytes) {
  ByteReader r(bytes, kWdf4DMagic);
  if (!r.magic_ok()) return DataLossError("not a serialized 4D WDF (bad magic)");
  SceneWdf4D out;
  std::int32_t parts = 0;
  if (!r.Get(&out.wavelength) || !r.Get(&parts) || !r.GetGrid(&out.wdf.xy) ||
      !r.GetGrid(&out.wdf.uv)) {
    return DataLossError("serialized 4D WDF is truncated in its header");
  }
  out.source_parts = parts;
  for (const Grid1D* g : {&out.wdf.xy.x, &out.wdf.xy.y, &out.wdf.uv.x, &out.wdf.uv.y}) {
    if (g->n < 1 || g->n > kMaxWdf4DSamples) {
      return DataLossError("serialized 4D WDF has an axis of " + std::to_string(g->n) +
                           " samples, outside 1.." + std::to_string(kMaxWdf4DSamples));
    }
  }
  if (!r.GetVector(&out.wdf.values,
                   static_cast<std::uint64_t>(out.wdf.xy.size()) * out.wdf.uv.size()) ||
      !r.AtEnd()) {
    return DataLossError("serialized 4D WDF is truncated or inconsistent in its values");
  }
  return out;
}

StatusOr<FoundSceneWdf4D> FindOrComputeSceneWdf4D(const SceneDesc& s, int samples_x, int samples_y,
                                                  const RenderLimits& limits, bool at_sensor,
                                                  PreparedWdfStore* store) {
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, limits));  // before its spectrum is read for the key
  // (The defaults' counts, so that 0 and 24 are one entry.)
  const int nx = samples_x > 0 ? samples_x : kDefaultWdf4DSamples,
            ny = samples_y > 0 ? samples_y : nx;
  std::string key = "wdf4d/1|" + CanonicalGrating(s.grating) + "|" + CanonicalSource(s.source) +
                    "|lambda=" + CanonicalNumber(SpectrumOf(s).wavelengths.front()) +
                    "|tol=" + CanonicalNumber(s.tolerance) + "|samples=" + std::to_string(nx) +
                    "," + std::to_string(ny);
  if (at_sensor) {
    key += "|at-sensor|z=" + CanonicalNumber(s.distance) + "|" + CanonicalElements(s.elements) +
           "|sensor=" + CanonicalNumber(s.sensor.width) + "," + CanonicalNumber(s.sensor.height) +
           "," + std::to_string(s.sensor.pixels_x) + "," + std::to_string(s.sensor.pixels_y) +
           "|sampling=" + CanonicalNumber(s.sampling_factor);
  }
  FRINGE_ASSIGN_OR_RETURN(auto found,
                          GetOrComputeAs<SceneWdf4D>(
                              store, key,
                              [&]() -> StatusOr<std::shared_ptr<const SceneWdf4D>> {
                                FRINGE_ASSIGN_OR_RETURN(
                                    SceneWdf4D w,
                                    ComputeSceneWdf4D(s, samples_x, samples_y, limits, at_sensor));
                                return std::make_shared<const SceneWdf4D>(std::move(w));
                              },
                              [](const SceneWdf4D& w) { return w.bytes(); }));
  return FoundSceneWdf4D{std::move(found.first), found.second};
}

StatusOr<RayPlan> PlanSceneRays(const SceneDesc& s, const RaySamplingOptions& options,
                                long long max_rays, const RenderLimits& limits, double tolerance) {
  if (!std::isfinite(tolerance) || tolerance < 0 || tolerance >= 1) {
    return InvalidArgumentError("tolerance must be in [0, 1), got " + FormatNumber(tolerance));
  }
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, limits));
  const auto cancelled = [&options] {
    return options.cancel != nullptr && options.cancel->load()
               ? CancelledError("the rays were cancelled")
               : OkStatus();
  };
  if (options.count < 0 || options.count > max_rays) {
    return options.count < 0
               ? InvalidArgumentError("count must be >= 0, got " + std::to_string(options.count))
               : ResourceExhaustedError("count " + std::to_string(options.count) +
                                        " is over the server's limit of " +
                                        std::to_string(max_rays) + " rays (max-rays)");
  }
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(s.grating));
  const bool one_d = t->IsOneDimensional();
  FRINGE_RETURN_IF_ERROR(CheckRaySource(s, one_d));
  // A 2D scene that is not a product of line factors under a plane wave:
  // its 4D WDF's rays (rays_4d.h).
  const bool four_d = !one_d && !(t->IsSeparable() && std::holds_alternative<PlaneWave>(s.source));
  if (four_d && (!std::isfinite(t->HalfWidthX()) || !std::isfinite(t->HalfWidthY()))) {
    return InvalidArgumentError("grating." + t->KindName() +
                                " must be bounded along x and y for its 4D WDF's rays (set width "
                                "and height)");
  }
  // (A line sensor's 1 um strip is far narrower than the cells' spread
  // along y: a disk's rays had brought 0.41 of its power, 59 % off.)
  if (four_d && s.sensor.pixels_y < 2) {
    return InvalidArgumentError(
        "sensor.pixelsY must be >= 2 for the rays of grating." + t->KindName() +
        " under this source (its 4D WDF's rays are binned on an area sensor), got " +
        std::to_string(s.sensor.pixels_y));
  }
  const double half = t->HalfWidthX();
  if (!std::isfinite(half)) {
    return InvalidArgumentError("grating." + t->KindName() +
                                " must have a finite width along x for its rays (set width)");
  }
  const double tol = tolerance > 0 ? tolerance : s.tolerance;
  const Spectrum spectrum = SpectrumOf(s);
  RayPlan plan;
  plan.two_d = !one_d;
  plan.distance = s.distance;
  plan.seed = options.seed;
  plan.sensor_x = Axis(s.sensor.pixels_x, s.sensor.width);
  plan.sensor_y = Axis(s.sensor.pixels_y, s.sensor.pixels_y > 1 ? s.sensor.height : 1e-6);
  const Grid1D& sx = plan.sensor_x;
  const Grid1D& sy = plan.sensor_y;
  // The y factor b(y) of a separable scene, lit by the plane wave's y tilt.
  const double y_floor = 2.0 / t->SmallestFeature();
  auto y_field = [&](double lambda, double factor) -> StatusOr<Field1D> {
    const auto& pw = std::get<PlaneWave>(s.source);
    FRINGE_ASSIGN_OR_RETURN(
        const Grid1D gy,
        ChooseRenderGrid(t->HalfWidthY(), sy, s.distance, std::abs(std::sin(pw.angle_y)), lambda,
                         lambda, y_floor, false, limits.max_grating_samples, factor));
    Field1D fy = SampleProfile(t->YProfile(), gy, lambda);
    for (int k = 0; k < gy.n; ++k)
      fy[k] *= std::polar(1.0, 2 * std::numbers::pi * gy.at(k) * std::sin(pw.angle_y) / lambda);
    return BandLimitForWdf(fy);
  };
  auto x_field = [&](const SourceDesc& source, double lambda, double factor) {
    return FieldAlongX(*t, source, half, sx, s.distance, lambda, 0, factor, limits);
  };
  // An axis's field: under a plane wave, its band narrowed to where the
  // light lands (a slit on a sensor 100x its width keeps 1/16 of the 45
  // degrees that reach the edge). Rays spread over their cell lay down
  // images of W's spectrum at multiples of 1 / dx (UndoCellAverageAlongX
  // makes the band itself right); pixel averages damp them by
  // sinc(pi pitch / dx), so the grid is then refined up to 4x until
  // dx <= pitch / 4.
  double light_error = 0, narrowest = 1;
  auto ray_field = [&](const auto& field, const Grid1D& sensor, double axis_half, double floor,
                       bool plane_wave, double lambda) -> StatusOr<Field1D> {
    double factor = s.sampling_factor;
    FRINGE_ASSIGN_OR_RETURN(Field1D f, field(factor));
    if (plane_wave) {
      const LightBand light =
          RayLightBand(f, axis_half, sensor, s.distance, lambda, floor, kRayLightShare * tol);
      light_error = std::max(light_error, light.error);
      if (light.band < 1) {
        factor *= light.band;
        FRINGE_ASSIGN_OR_RETURN(f, field(factor));
      }
    }
    const double refine =
        std::min(kMaxRayRefinement, kRayCellsPerPixel * f.grid.pitch / sensor.pitch);
    if (refine > 1) factor *= refine;
    // (What the band keeps in the end, the refinement's widening included.)
    narrowest = std::min(narrowest, factor / s.sampling_factor);
    if (refine <= 1) return f;
    return field(factor);
  };
  // The streams: each wavelength, each point of an extended source's rule.
  double bytes = 0, tables = 0, source_error = 0;
  for (int i = 0; four_d && i < spectrum.size(); ++i) {
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    FRINGE_ASSIGN_OR_RETURN(
        const SampledSource parts,
        SampleSource(s.source, {.dimensions = 2,
                                .wavelength = lambda,
                                .max_lag = 2 * std::hypot(t->HalfWidthX(), t->HalfWidthY()),
                                .tolerance = kSourceShare * tol,
                                .max_points = kMaxWdf4DSourcePoints}));
    source_error = std::max(source_error, parts.error);
    const Grid2D sensor{sx, sy};
    for (const CoherentSource& part : parts.parts) {
      FRINGE_RETURN_IF_ERROR(cancelled());
      // The field on the 2D wave solvers' grid for this part's light,
      // band-limited to the WDF's half band.
      // Rays spread over their cell: as for the line rays, cells over a
      // quarter of a pixel are refined (up to 4x), else their spread blurs
      // the pixels (a 1 mm disk at 0.2 m on 12.5 um pixels, 30 um cells:
      // 2 % too bright, at any count).
      SceneDesc lit = s;
      lit.source = part.source;
      FRINGE_ASSIGN_OR_RETURN(Grid2D grid, WaveGrid2D(lit, *t, lambda, lambda, sensor, limits));
      const double coarse = std::max(grid.x.pitch / sx.pitch, grid.y.pitch / sy.pitch);
      if (kRayCellsPerPixel * coarse > 1) {
        lit.sampling_factor *= std::min(kMaxRayRefinement, kRayCellsPerPixel * coarse);
        FRINGE_ASSIGN_OR_RETURN(grid, WaveGrid2D(lit, *t, lambda, lambda, sensor, limits));
      }
      const double least = RaySampler4D::LeastBytes(grid, t->HalfWidthX(), t->HalfWidthY());
      if (least > static_cast<double>(limits.max_wdf_bytes)) {
        return ResourceExhaustedError(
            "the rays' 4D WDF of a field on " + std::to_string(grid.x.n) + " x " +
            std::to_string(grid.y.n) + " samples holds at least " + FormatNumber(least, 2) +
            " bytes, over the limit of " + std::to_string(limits.max_wdf_bytes) +
            " (max-wdf-bytes): a smaller grating, or a sensor seeing smaller angles, needs fewer");
      }
      Field2D f = FieldLeaving(*t, part.source, lambda, grid);
      BandLimitForWdf2D(&f);
      auto st = std::make_unique<RayStream>();
      st->wavelength = lambda;
      st->weight = spectrum.weights[static_cast<std::size_t>(i)] * part.weight;
      // (Each stream's table is streamed, not held: the limit bounds each
      // one's, what the streams hold together, and their tables together
      // to kMaxStreamedTables times it: every draw walks them all, and a
      // 70-point source had run 93 s.)
      FRINGE_ASSIGN_OR_RETURN(
          RaySampler4D sampler,
          RaySampler4D::Make(f, lambda, s.distance, sx, sy,
                             static_cast<double>(limits.max_wdf_bytes), 0, options.cancel));
      bytes += sampler.held_bytes();
      tables += sampler.table_bytes();
      if (bytes > static_cast<double>(limits.max_wdf_bytes) ||
          tables > kMaxStreamedTables * static_cast<double>(limits.max_wdf_bytes)) {
        return ResourceExhaustedError(
            "the rays' 4D samplers (" + std::to_string(plan.streams.size() + 1) +
            " streams so far: wavelengths x the source's points) hold " + FormatNumber(bytes, 2) +
            " bytes and stream " + FormatNumber(tables, 2) + ", over the limit of " +
            std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes; the streamed, " +
            FormatNumber(kMaxStreamedTables) +
            " times it): fewer wavelengths, a smaller or farther extended source, or fewer "
            "pixels");
      }
      st->xy = std::make_unique<RaySampler4D>(std::move(sampler));
      plan.streams.push_back(std::move(st));
    }
  }
  for (int i = 0; !four_d && i < spectrum.size(); ++i) {
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    FRINGE_ASSIGN_OR_RETURN(const SampledSource parts,
                            SampleSource(s.source, {.dimensions = 1,
                                                    .wavelength = lambda,
                                                    .max_lag = 2 * half,
                                                    .tolerance = kSourceShare * tol}));
    source_error = std::max(source_error, parts.error);
    for (const CoherentSource& part : parts.parts) {
      FRINGE_RETURN_IF_ERROR(cancelled());
      auto st = std::make_unique<RayStream>();
      st->wavelength = lambda;
      st->weight = spectrum.weights[static_cast<std::size_t>(i)] * part.weight;
      FRINGE_ASSIGN_OR_RETURN(
          const Field1D fx,
          ray_field([&](double factor) { return x_field(part.source, lambda, factor); }, sx, half,
                    LineBandFloor(*t), std::holds_alternative<PlaneWave>(part.source), lambda));
      FRINGE_ASSIGN_OR_RETURN(st->wx, RayWdf(fx, sx, s.distance, lambda, limits));
      // Each ray is spread over its x cell: this undoes that box.
      UndoCellAverageAlongX(&st->wx);
      bytes += static_cast<double>(st->wx.values.size()) * sizeof(double);
      if (plan.two_d) {
        FRINGE_ASSIGN_OR_RETURN(
            const Field1D fy, ray_field([&](double factor) { return y_field(lambda, factor); }, sy,
                                        t->HalfWidthY(), y_floor, true, lambda));
        FRINGE_ASSIGN_OR_RETURN(st->wy, RayWdf(fy, sy, s.distance, lambda, limits));
        UndoCellAverageAlongX(&st->wy);
        bytes += static_cast<double>(st->wy.values.size()) * sizeof(double);
      }
      if (bytes > static_cast<double>(limits.max_wdf_bytes)) {
        return ResourceExhaustedError("the rays' WDFs (" + std::to_string(plan.streams.size() + 1) +
                                      " streams so far) need " + FormatNumber(bytes) +
                                      " bytes, over the limit of " +
                                      std::to_string(limits.max_wdf_bytes) + " (max-wdf-bytes)");
      }
      st->x = std::make_unique<RaySampler>(st->wx, lambda, 0, s.distance);
      if (plan.two_d) st->y = std::make_unique<RaySampler>(st->wy, lambda, 0, s.distance);
      plan.streams.push_back(std::move(st));
    }
  }
  std::vector<double> powers;
  for (const auto& st : plan.streams) powers.push_back(st->power());

  // The reference: the scene's own render, pixel averages, as binning sees
  // them; for a 1D scene its row through y = 0.
  SceneDesc averaged = s;
  averaged.sensor.integrate = true;
  // A 1D scene's reference is per wavelength: each plane over its own
  // spread (a beam's w0 / w depends on lambda).
  averaged.output = plan.two_d ? OutputKind::kIntensity : OutputKind::kSpectral;
  RenderOptions render_options;
  render_options.limits = limits;
  render_options.cancel = options.cancel;
  StatusOr<RenderedImage> render = RenderScene(averaged, render_options);
  if (!render.ok() && render.status().code() == StatusCode::kCancelled) return render.status();
  std::vector<double> reference;
  if (render.ok()) {
    const auto& px = render->pixels;
    if (plan.two_d) {
      reference.assign(px.begin(), px.end());
    } else {
      // The row through y = 0, per metre of y of the grating: the source's
      // spread along y (d / (d + z) for a point) is not the rays' (dirY = 0).
      const int row = render->height / 2, channels = render->channels;
      const double y = s.sensor.pixels_y > 1 ? sy.at(sy.n - 1 - row) : 0.0;
      reference.assign(static_cast<std::size_t>(render->width), 0.0);
      for (int c = 0; c < channels && c < spectrum.size(); ++c) {
        const auto k = static_cast<std::size_t>(c);
        const double spread =
            FreeAxisFactor(s.source, spectrum.wavelengths[k], s.distance, Grid1D{1, 1, y}).front();
        for (int j = 0; j < render->width; ++j) {
          const std::size_t at = (static_cast<std::size_t>(row) * render->width + j) * channels + k;
          reference[static_cast<std::size_t>(j)] += spectrum.weights[k] * px[at] / spread;
        }
      }
    }
    plan.render_error = render->diagnostics.estimated_error;
    plan.render_basis = std::string(MethodName(render->diagnostics.method)) + ": " +
                        render->diagnostics.error_basis;
  }
  // The rays a plan emits: its counts, less a 2D stream's evanescent pairs.
  std::int64_t emitted = 0;
  auto binned_error = [&](std::int64_t n) -> StatusOr<double> {
    plan.counts = Allocate(n, powers);
    std::vector<double> binned(reference.size(), 0.0);
    emitted = 0;
    FRINGE_RETURN_IF_ERROR(EmitRays(plan, 1 << 16, [&](const RayBatch& b) {
      if (!cancelled().ok()) return false;
      emitted += static_cast<std::int64_t>(b.size());
      if (binned.empty()) return true;
      const std::vector<double> part =
          plan.two_d ? BinRays2D(b, s.distance, sx, sy) : BinRays(b, s.distance, sx);
      for (std::size_t j = 0; j < binned.size(); ++j) binned[j] += part[j];
      return true;
    }));
    return RelativeL2(binned, reference);
  };

  const double pixels = static_cast<double>(sx.n) * (plan.two_d ? sy.n : 1);
  std::int64_t n = options.count;
  if (n == 0) {
    n = static_cast<std::int64_t>(
        std::min(static_cast<double>(max_rays), std::max(4096.0, std::ceil(pixels / tol))));
  }
  if (!render.ok()) {
    FRINGE_RETURN_IF_ERROR(binned_error(n).status());
    plan.rays = emitted;
    plan.error_basis =
        "rays binned on the sensor: not measured (the render for the check "
        "failed: " +
        render.status().ToString() + ")";
    // Not a silent guess: the count stands unchecked, and says so.
    plan.warnings.push_back(
        {WarningCode::kUndersampled,
         std::to_string(plan.rays) + " rays (pixels / tolerance" +
             (options.count > 0 ? std::string(", or the count asked for") : std::string()) +
             ") are not checked against a render of the scene, which failed: " +
             std::string(render.status().message())});
    return plan;
  }
  // How many times the rays must grow to cut the miss by `ratio`: 1D and
  // paired draws miss as 1 / n, 4D ones as about 1 / sqrt(n).
  auto growth = [four_d](double ratio) { return four_d ? ratio * ratio : ratio; };
  FRINGE_ASSIGN_OR_RETURN(double e, binned_error(n));
  if (options.count == 0) {
    // Systematic draws miss by about 1 / n (4D: 1 / sqrt(n)): doubling halves the miss until
    // what is left is the WDF's own difference from the render.
    bool stalled = false;
    int stalls = 0;
    while (e > tol && !stalled) {
      if (2 * n > max_rays) {
        return ResourceExhaustedError(
            "tolerance " + FormatNumber(tol) + " needs about " +
            FormatNumber(std::ceil(static_cast<double>(n) * growth(e / tol)), 2) + " rays (" +
            std::to_string(n) + " miss the render by " + FormatNumber(e, 2) +
            " on the sensor), over the server's limit of " + std::to_string(max_rays) +
            " (max-rays): ask for a larger tolerance or a count");
      }
      FRINGE_ASSIGN_OR_RETURN(const double next, binned_error(2 * n));
      // Two doublings that do not cut the miss by a quarter (a 4D draw's
      // by a tenth: its noise falls as about 1 / sqrt(rays), not 1 / rays):
      // the floor.
      stalled = next > (four_d ? 0.9 : 0.75) * e && stalls++ > 0;
      n *= 2;
      e = next;
    }
  }
  // (The last measurement was at n: counts and `emitted` are its.)
  plan.rays = emitted;
  plan.binned_error = e;
  plan.error_basis = "binned on the sensor (pixel averages), " + std::to_string(plan.rays) +
                     " rays miss the scene's " + MethodName(render->diagnostics.method) +
                     " render by " + FormatNumber(e, 2) +
                     " (relative L2, measured); the render's own "
                     "estimate " +
                     FormatNumber(plan.render_error, 2) + " (" + render->diagnostics.error_basis +
                     ")";
  if (source_error > 0) {
    plan.error_basis += "; the source's rule " + FormatNumber(source_error, 2);
  }
  if (narrowest < 1) {
    plan.error_basis += "; the rays' directions narrowed to " + FormatNumber(narrowest, 2) +
                        " of those reaching the sensor's edge, where the light lands (its "
                        "left-out light estimated " +
                        FormatNumber(light_error, 2) + ")";
  }
  if (e > tol) {
    const double need = std::ceil(static_cast<double>(n) * growth(e / tol));
    plan.warnings.push_back(
        {WarningCode::kUndersampled,
         std::to_string(plan.rays) + " rays binned on the sensor miss the render by " +
             FormatNumber(e, 2) + ", over the tolerance " + FormatNumber(tol) +
             (options.count > 0 ? ": ask for about " + FormatNumber(need, 2) + " (count)"
                                : ": more rays no longer help (the WDF differs from the render)")});
  }
  return plan;
}

StatusOr<RayBatch> SceneRays(const SceneDesc& s, const RaySamplingOptions& options,
                             long long max_rays, const RenderLimits& limits, double tolerance) {
  FRINGE_ASSIGN_OR_RETURN(const RayPlan plan,
                          PlanSceneRays(s, options, max_rays, limits, tolerance));
  RayBatch all;
  all.Reserve(static_cast<std::size_t>(plan.rays));
  FRINGE_RETURN_IF_ERROR(EmitRays(plan, 1 << 20, [&](const RayBatch& b) {
    all.Append(b);
    return true;
  }));
  return all;
}

}  // namespace fringe
