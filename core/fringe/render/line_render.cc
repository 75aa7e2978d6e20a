#include "fringe/render/line_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <span>

#include "fringe/base/format.h"
#include "fringe/base/recent_cache.h"
#include "fringe/base/relative_l2.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_slice.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/planning/decision_tape.h"
#include "fringe/planning/light_band.h"
#include "fringe/planning/paraxial_error.h"
#include "fringe/planning/sampling.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/angular_spectrum.h"
#include "fringe/wave/fresnel.h"
#include "fringe/wave/periodic.h"
#include "fringe/wave/propagation_internal.h"
#include "fringe/wave/ray_matrix.h"

namespace fringe {
namespace {

constexpr int kMaxSourcePoints = 4000;
constexpr double kDirectTermsForAuto = 8e6;  // grating samples x sensor points
// Beyond 45 degrees at the sensor's edge FRESNEL is not tried: its rays land
// z (tan - sin) off, over 0.29 z there, and its window grows with the sensor.
constexpr double kFresnelMaxEdgeSine = 0.7071;
// Seconds per complex multiply-add of the slices' table (AmbiguitySlices::
// PrepareWork, its 30 projections included: the accuracy bench's white
// light, 1.5 ms for 1.0e6 at x0.5 and 3.4 ms for 3.9e6 at x1), and per cell
// a shear projects (a column x its window: 1.7 ns over slits of 28-2744
// samples and 108-8540 columns, once columns within 8 whole samples shared
// an inverse transform; 3.5 ns before), single-threaded on the development
// machine.
constexpr double kSliceWork = 1.2e-9, kProjectWork = 1.7e-9;
// FRESNEL's check is predicted for a grating from this many pixels; below,
// the check takes exact spot values, which no slope sees (fresnel.cc).
constexpr int kMinPredictedPixels = 8;
// Of max_wdf_bytes, the share one block of a streamed WDF's rows may hold
// (the rest: its accumulators, the field, the sensor's planes).
constexpr double kStreamShare = 0.25;

bool IsPlaneWave(const SourceDesc& s) { return std::holds_alternative<PlaneWave>(s); }

// The render's linear sRGB from its spectral planes (none without a visible
// wavelength).
void AddColour(const Spectrum& spectrum, LineRender* out) {
  auto colour = ColourWeights(spectrum);
  if (!colour.ok() || out->spectral.empty()) return;
  out->rgb.resize(out->spectral.front().size());
  for (std::size_t j = 0; j < out->rgb.size(); ++j) {
    XYZ c;
    for (std::size_t i = 0; i < out->spectral.size(); ++i) {
      // ColourWeights already carry the spectrum's weights.
      c.x += (*colour)[i].x * out->spectral[i][j];
      c.y += (*colour)[i].y * out->spectral[i][j];
      c.z += (*colour)[i].z * out->spectral[i][j];
    }
    out->rgb[j] = LinearSrgbFromXyz(c);
  }
}

// What renders an unbounded periodic grating: the method asked for, or for
// AUTO the exact sum of its orders (as cheap as the paraxial one).
MethodChoice PeriodicChoice(const LineScene& scene, const Transmittance& t) {
  MethodChoice c;
  const double lambda = scene.spectrum.size() > 0 ? scene.spectrum.wavelengths.front() : 550e-9;
  c.fresnel_number = t.PeriodX() * t.PeriodX() / (4 * lambda * scene.distance);
  if (scene.method == Method::kAuto) {
    c.method = Method::kAngularSpectrum;
    c.reason =
        "an unbounded periodic grating (width 0): the exact sum of its diffraction orders "
        "(ANGULAR_SPECTRUM), as cheap as a paraxial one, on a sensor of any width";
  } else {
    c.method = scene.method;
    c.reason = std::string(MethodName(scene.method)) +
               " as requested, over the unbounded grating's diffraction orders";
  }
  return c;
}

// Whether an extended source is distant enough that its points' common
// curvature pi a^2 / (lambda d) is within the tolerance (IncoherentParts).
bool DistantSource(const ExtendedSource& s, double half, double lambda, double tolerance) {
  return std::numbers::pi * half * half / (lambda * s.distance) <= tolerance;
}

// The mutually coherent parts of the source. An extended source becomes
// line sources on a Gauss-Chebyshev rule fitted to the grating's width
// (illumination.h: its coherence within a tenth of the tolerance over every
// lag the grating holds); when the source is distant enough that their
// common curvature pi a^2 / (lambda d) is within the tolerance, each becomes
// the plane wave it sends (a shift of the WDF along u, with one achromatic
// WDF).
StatusOr<SampledSource> IncoherentParts(const LineScene& scene, double half, double lambda) {
  FRINGE_ASSIGN_OR_RETURN(SampledSource sampled,
                          SampleSource(scene.source, {.dimensions = 1,
                                                      .wavelength = lambda,
                                                      .max_lag = 2 * half,
                                                      .tolerance = kSourceShare * scene.tolerance,
                                                      .max_points = kMaxSourcePoints}));
  const auto* ext = std::get_if<ExtendedSource>(&scene.source);
  if (ext == nullptr) return sampled;
  if (DistantSource(*ext, half, lambda, scene.tolerance)) {
    for (CoherentSource& p : sampled.parts) {
      const auto& point = std::get<PointSource>(p.source);
      p.source = PlaneWave{std::atan2(-point.x, point.distance), 0};
    }
  }
  return sampled;
}

// What the WDF's partial-coherence path (Eq 13 as lag weights: one WDF of
// the centre point's field, its lags weighed by the disk's coherence with
// each line source's exact tilt) leaves out: LineSourceCoherencePathError.
double CoherencePathError(const ExtendedSource& s, double half, double lambda) {
  return LineSourceCoherencePathError(s, lambda, half);
}

// Whether the WDF's partial-coherence path serves the scene's extended
// source: its model's error (at the shortest wavelength, where it is
// largest) within the source's share of the tolerance.
bool CoherencePathServes(const LineScene& scene, double half) {
  const auto* ext = std::get_if<ExtendedSource>(&scene.source);
  return ext != nullptr && scene.spectrum.size() > 0 &&
         CoherencePathError(*ext, half, scene.spectrum.wavelengths.front()) <=
             kSourceShare * scene.tolerance;
}

// The store key of a line render's prepared WDF: the grating, what else it
// depends on (`what`: "achromatic", or the source and wavelength), its grid
// and its band.
std::string WdfKey(const GratingDesc& grating, const std::string& what, const Grid1D& grid,
                   const WdfColumns& band) {
  return "fringe-wdf/v" + std::to_string(kWdfKeySchema) + "|" + CanonicalGrating(grating) + "|" +
         what + "|grid=" + std::to_string(grid.n) + "," + CanonicalNumber(grid.pitch) + "," +
         CanonicalNumber(grid.origin) + "|lags=" + std::to_string(band.lag_size) +
         "|columns=" + std::to_string(band.first) + "," + std::to_string(band.count);
}

// The ladder rung (LadderWdfColumns) of `need` that `store` holds, if any.
std::optional<WdfColumns> HeldBand(const PreparedWdfStore& store, const GratingDesc& grating,
                                   const std::string& what, const Grid1D& grid,
                                   const WdfColumns& need) {
  for (const WdfColumns& rung : LadderWdfColumns(need))
    if (store.Holds(WdfKey(grating, what, grid, rung))) return rung;
  return std::nullopt;
}

// `what` of an extended source's coherence-weighted WDF at one wavelength.
std::string CoherenceWhat(const SourceDesc& source, double lambda) {
  return CanonicalSource(source) + "|coherence|lambda=" + CanonicalNumber(lambda);
}

// Whether AUTO's exact 1D render should be the direct sum rather than the
// angular spectrum: cheaper (a term costs about 20 FFT butterflies; the
// spectrum is a forward and an inverse transform of its window), or
// grazing light, within 8e6 terms, and resolving the kernel (z >= 4
// pitches).
bool UseDirectSum(const Grid1D& grid, const Grid1D& sensor, double half, double max_sine, double z,
                  double lambda) {
  const double terms = static_cast<double>(grid.n) * sensor.n;
  if (terms > kDirectTermsForAuto || z < 4 * grid.pitch) return false;
  const double window = AngularSpectrumWindowSize(grid, -half, half, sensor, z, lambda);
  return 20 * terms < 2 * window * std::log2(window) || max_sine > 0.9;
}

// The common distance of point-source parts, or 0 if they are not all point
// sources at one distance.
double PointDistance(const std::vector<CoherentSource>& parts) {
  double d = 0;
  for (const CoherentSource& c : parts) {
    const auto* p = std::get_if<PointSource>(&c.source);
    if (p == nullptr || (d > 0 && p->distance != d)) return 0;
    d = p->distance;
  }
  return d;
}

// The direction sines a shared achromatic WDF is shifted by: a plane wave's
// own, else (extended sources, as plane waves) up to `tilt` either way.
std::pair<double, double> SharedSineRange(const SourceDesc& source, double tilt) {
  if (const auto* p = std::get_if<PlaneWave>(&source)) {
    return {std::sin(p->angle_x), std::sin(p->angle_x)};
  }
  return {-tilt, tilt};
}

// What the estimates of MethodChoice rest on.
constexpr const char* kFraunhoferBasis =
    "the phase pi a^2 / (lambda z) Fraunhofer drops across the grating";
constexpr const char* kParaxialBasis =
    "the Fresnel phase error pi a^4 / (4 lambda z^3) plus sin^2(theta) / 2 of the main diffracted "
    "directions";
constexpr const char* kExactBasis = "sampling only: exact scalar theory";

// What a free-space line scene asks of its method, before any method.
struct LineRegime {
  double fresnel_number = 0;      // D^2 / (4 lambda z) at the shortest wavelength
  double max_direction_sine = 0;  // to the sensor's far edge, plus the source's tilt
  double edge_sine = 0;           // to the sensor's far edge from the grating's far edge
  // PHYSICS.md: pi a^4 / (4 lambda z^3), a the grating's half-width (plus a
  // tilted beam's walk-off), is within 1-4x of the measured Fresnel error
  // (a = 5..100 lambda, N = 1..10); the paraxial direction error is
  // sin^2(theta) / 2 of the main directions (a grating's first order, else
  // the main lobe of the smallest feature, plus the tilt).
  double phase_error = 0;
  // The same phase without the walk-off's own terms, pi (a^4 + 4 a^3 b) /
  // (4 lambda z^3) of the grating's half-width a and the walk-off b: what
  // the WDF's exact ray map leaves (it lands each tilted ray where exact
  // theory does; a tilt only shifts the WDF along u, but the free-space
  // transport's third-order term about the tilted ray, its coma 4 a^3 b,
  // stays).
  double own_phase_error = 0;
  double direction_error = 0;
  double fraunhofer_error = 0;  // the phase pi a^2 / (lambda z) Fraunhofer drops
};

LineRegime RegimeOf(const LineScene& scene, const Transmittance& t) {
  const double lambda = scene.spectrum.wavelengths.front(),
               lambda_max = scene.spectrum.wavelengths.back();
  // The light's half-width (regime.h): a beam narrower than the grating
  // sets it, as it sets the Fresnel number every method reports.
  const double half = LitHalfWidth(t.HalfWidthX(), scene.source, lambda_max), z = scene.distance;
  const internal::Span sensor = internal::SpanOf(scene.sensor);
  LineRegime r;
  r.fresnel_number = 4 * half * half / (4 * lambda * z);
  const double a_sensor = std::max(std::abs(sensor.hi + half), std::abs(sensor.lo - half));
  const double tilt = IncidentDirectionSine(scene.source, lambda_max, half);
  r.edge_sine = a_sensor / std::hypot(a_sensor, z);
  r.max_direction_sine = std::min(1.0, r.edge_sine + tilt);
  const double period = t.PeriodX();
  const double spread = period > 0 ? lambda_max / period : lambda_max / t.SmallestFeature();
  const double sine = std::min(1.0, spread + tilt);
  // A tilted beam walks off the axis by z tan(tilt) before it lands.
  const double a = half + z * tilt / std::sqrt(std::max(1e-12, 1 - tilt * tilt));
  r.phase_error = std::numbers::pi * std::pow(std::max(a, half), 4) / (4 * lambda * z * z * z);
  r.own_phase_error = std::numbers::pi * (std::pow(half, 4) + 4 * std::pow(half, 3) * (a - half)) /
                      (4 * lambda * z * z * z);
  r.direction_error = 0.5 * sine * sine;
  r.fraunhofer_error = std::numbers::pi * half * half / (lambda * z);
  return r;
}

// A method the scene asked for by name still says what it costs in error:
// the regime's numbers and the estimate of that method's approximation.
MethodChoice RequestedChoice(const LineScene& scene, const Transmittance& t) {
  MethodChoice c;
  c.method = scene.method;
  c.reason = std::string(MethodName(scene.method)) + " as requested";
  const LineRegime r = RegimeOf(scene, t);
  c.fresnel_number = r.fresnel_number;
  c.max_direction_sine = r.max_direction_sine;
  switch (scene.method) {
    case Method::kFraunhofer:
      c.estimated_error = r.fraunhofer_error;
      c.error_basis = kFraunhoferBasis;
      break;
    case Method::kWdf:
      if (scene.mapping == RayMapping::kExact) {
        c.estimated_error = std::max(r.own_phase_error, 1e-3);
        c.error_basis =
            "the Fresnel phase error pi a^4 / (4 lambda z^3) the WDF's ray transport leaves "
            "(its exact ray map lands rays where exact theory puts them), and sampling";
        break;
      }
      [[fallthrough]];
    case Method::kFresnel:
      c.estimated_error = r.phase_error + r.direction_error;
      c.error_basis = kParaxialBasis;
      break;
    default:
      c.estimated_error = 1e-3;
      c.error_basis = kExactBasis;
  }
  return c;
}

}  // namespace

namespace {

// A predicted time for a reason: two significant digits (a prediction is
// no finer, and the same scene sent by another client words it the same).
std::string Seconds(double s) {
  if (!(s > 0) || !std::isfinite(s)) return FormatNumber(s);
  const double unit = std::pow(10.0, std::floor(std::log10(s)) - 1);
  return FormatNumber(std::round(s / unit) * unit);
}

// The WDF's band of directions under a plane wave: the directions that
// reach the sensor's edge (the grid rule's band at samplingFactor 1),
// narrowed by halves while the light it would leave out (LandingLight, at
// both ends of the spectrum) stays within `budget`, never below the line
// band floor; then scaled by samplingFactor like every grid (so that AUTO's
// convergence check at half the sampling still halves the band). A 100 um
// slit at 5 mm on a 10 mm sensor: 1/16 of the band, 544 kB for 265 MB,
// error 3.2e-3 against the exact solver for a light estimate of 4.3e-3 (5.3e-3 in all). Other
// sources (a point's curvature, an extended source's spread) keep the
// whole band. Returns the grid for that band (`grid`, the rule's at
// samplingFactor, where nothing is narrowed) and the estimate of the light
// its band leaves out.
struct WdfLightGrid {
  Grid1D grid;
  double error = 0;
  double band = 0, reach_band = 0;  // 1/m (reach_band at samplingFactor 1)
  bool narrowed = false;            // band below the rule's at the scene's samplingFactor
};

WdfLightGrid ChooseWdfLightGridUncached(const LineScene& scene, const Transmittance& t,
                                        const Grid1D& grid, double budget, int max_samples) {
  WdfLightGrid out{grid, 0, 1 / (4 * grid.pitch), 1 / (4 * grid.pitch)};
  const auto* wave = std::get_if<PlaneWave>(&scene.source);
  // (AUTO weighs a 2D scene's axes here too: a grating that is not
  // separable has no line of its own.)
  if (wave == nullptr || !scene.elements.empty() || !(budget > 0) || !t.IsSeparable()) return out;
  const double lambda_min = scene.spectrum.wavelengths.front(),
               lambda_max = scene.spectrum.wavelengths.back();
  auto rule_grid = [&](double factor) { return LineGridRule(scene, t, factor, max_samples); };
  const StatusOr<Grid1D> reach = scene.sampling_factor == 1 ? grid : rule_grid(1);
  if (!reach.ok()) return out;
  // The WDF band-limited as the render makes it: an achromatic grating's
  // own, shifted along u by the tilt; one that depends on the wavelength,
  // of the field after it (the tilt in the field, no shift).
  std::vector<LandingLight> lights;
  const Field1D shortest = SampleX(t, *reach, lambda_min);
  for (const double lambda : {lambda_min, lambda_max}) {
    if (t.DependsOnWavelength()) {
      lights.emplace_back(FieldAfterGrating(SampleX(t, *reach, lambda), *wave, lambda),
                          t.HalfWidthX(), scene.distance, lambda, 0.0, scene.sensor, scene.mapping);
    } else {
      lights.emplace_back(shortest, t.HalfWidthX(), scene.distance, lambda,
                          std::sin(wave->angle_x) / lambda, scene.sensor, scene.mapping);
    }
    if (lambda_max == lambda_min) break;
  }
  const double reach_band = 1 / (4 * reach->pitch);
  const LightBand light = ChooseLightBand(lights, reach_band, LineBandFloor(t), budget);
  if (light.band < reach_band) {
    const StatusOr<Grid1D> narrow = rule_grid(scene.sampling_factor * light.band / reach_band);
    if (narrow.ok()) {
      out.grid = *narrow;
      out.narrowed = true;
    }
  }
  out.band = 1 / (4 * out.grid.pitch);
  out.reach_band = reach_band;
  for (const LandingLight& l : lights) out.error = std::max(out.error, l.ErrorOutside(out.band));
  return out;
}

// ChooseWdfLightGridUncached for the last few scenes: AUTO's PredictCosts
// and the render it chooses ask for the same one, and a warm render had
// spent a quarter of its time on it (the grating's spectrum at 4n and up to
// seven rungs over the sensor).
WdfLightGrid ChooseWdfLightGrid(const LineScene& scene, const Transmittance& t, const Grid1D& grid,
                                double budget, int max_samples) {
  if (!std::holds_alternative<PlaneWave>(scene.source)) {
    return ChooseWdfLightGridUncached(scene, t, grid, budget, max_samples);  // (returns at once)
  }
  // Every number as its exact double (the grating's description as the
  // store keys it): no two scenes that differ share an entry.
  auto exact = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return std::string(text);
  };
  auto grid_key = [&](const Grid1D& g) {
    return std::to_string(g.n) + "," + exact(g.pitch) + "," + exact(g.origin);
  };
  const auto& wave = std::get<PlaneWave>(scene.source);
  const std::string key =
      CanonicalGrating(scene.grating) + "|" + exact(wave.angle_x) + "," + exact(wave.angle_y) +
      "|" + exact(scene.distance) + "|" + grid_key(scene.sensor) + "|" + grid_key(grid) + "|" +
      exact(scene.spectrum.wavelengths.front()) + "," + exact(scene.spectrum.wavelengths.back()) +
      "|" + exact(budget) + "|" + exact(scene.sampling_factor) + "|" + std::to_string(max_samples) +
      "|" + (scene.mapping == RayMapping::kExact ? "exact" : "paraxial") +
      (scene.elements.empty() ? "" : "|elements");
  static auto* const recent = new RecentCache<std::string, WdfLightGrid>(64);
  return recent->GetOr(
      key, [&] { return ChooseWdfLightGridUncached(scene, t, grid, budget, max_samples); });
}

// What the light band leaves for the WDF's estimate: half of what the
// tolerance has left after the method's own estimate.
double LightBudget(const LineScene& scene, double estimated_error) {
  return 0.5 * std::max(0.0, scene.tolerance - estimated_error);
}

// Seconds the achromatic WDF's paraxial slices (wdf_slice.h) are predicted
// to take on `grid`, or HUGE_VAL where they do not serve: one wavelength, a
// grating that depends on it, a source other than a plane wave, elements,
// a paraxial estimate (FRESNEL's phase and direction) over half the
// tolerance, or a sensor past FRESNEL's edge. sine_lo / sine_hi: the
// plane waves' tilts.
double SliceSeconds(const LineScene& scene, const Transmittance& t, const Grid1D& grid,
                    double sine_lo, double sine_hi) {
  if (scene.spectrum.size() < 2 || t.DependsOnWavelength() || !IsPlaneWave(scene.source) ||
      !scene.elements.empty()) {
    return HUGE_VAL;
  }
  const LineRegime regime = RegimeOf(scene, t);
  if (regime.phase_error + regime.direction_error > 0.5 * scene.tolerance ||
      regime.edge_sine > kFresnelMaxEdgeSine) {
    return HUGE_VAL;
  }
  // A grating's orders that land z (tan - sin) off fail the render's landing
  // check (each plane's, or the output sum's): the shear would render it
  // after all.
  const double period = t.PeriodX();
  if (period > 0 && t.IsSeparable() && scene.sensor.n >= kMinPredictedPixels &&
      !(PredictedGratingLandingError(t.XProfile(), period, t.HalfWidthX(), sine_hi, scene.spectrum,
                                     scene.sum_is_output, scene.sensor,
                                     scene.distance) <= 0.5 * scene.tolerance)) {
    return HUGE_VAL;
  }
  const double z = scene.distance;
  return kSliceWork * AmbiguitySlices::PrepareWork(grid, scene.spectrum.wavelengths.front() * z,
                                                   scene.spectrum.wavelengths.back() * z,
                                                   z * sine_lo, z * sine_hi, scene.sensor);
}

// Whether a WDF render projects by the slices: they serve (SliceSeconds),
// their table fits max_bytes, and they are predicted cheaper than shearing
// `band`'s cells for every wavelength. Their predicted seconds and the
// shear's in *slice_s and *shear_s.
bool SlicesServe(const LineScene& scene, const Transmittance& t, const Grid1D& grid,
                 const WdfColumns& band, double sine_lo, double sine_hi, double max_bytes,
                 double* slice_s, double* shear_s) {
  const double z = scene.distance;
  *slice_s = SliceSeconds(scene, t, grid, sine_lo, sine_hi);
  *shear_s = kProjectWork * scene.spectrum.size() * band.count *
             NextFftSize(grid.n + 2 * ShearableWdf::kColumnPad);
  return *slice_s < *shear_s &&
         AmbiguitySlices::PrepareBytes(grid, scene.spectrum.wavelengths.front() * z,
                                       scene.spectrum.wavelengths.back() * z, z * sine_lo,
                                       z * sine_hi, scene.sensor) <= max_bytes;
}

}  // namespace

namespace {

// A line's exact term is a Hankel function: 70 ns, measured single-threaded
// over 500-2000 samples onto 1000 pixels (4 ns had been assumed).
constexpr double kDirectTerm = 7e-8;

// FRESNEL's own check of a line render of `samples` over `points` coherent
// parts of the source, in seconds (FresnelCheckTerms' exact terms, each
// kDirectTerm); none behind elements, where FRESNEL is the Collins integral.
double FresnelCheckSeconds(const LineScene& scene, const Transmittance& t, int samples,
                           double points, double estimate, bool check_paraxial) {
  if (!scene.elements.empty() || !std::isfinite(points)) return 0;
  const double phase = FresnelPhaseBound(t.HalfWidthX(), scene.sensor, scene.distance,
                                         scene.spectrum.wavelengths.front());
  return kDirectTerm * scene.spectrum.size() * points *
         FresnelCheckTerms(phase, estimate, scene.tolerance, samples, scene.sensor.n, false,
                           check_paraxial);
}

}  // namespace

PredictedCosts PredictCosts(const LineScene& scene, const Transmittance& t,
                            const PreparedWdfStore* store, double wdf_estimate) {
  // Seconds per unit, measured single-threaded on the development machine
  // (fringe's own FFTs, warm plans; /tmp calibration over slits of 21-1568
  // samples and 21-42000 columns): a FRESNEL chirp-z 8 ns per S log2 S (S =
  // grid + pixels), a projection kProjectWork per cell, the lag FFTs 2.6 ns
  // per (n / 2) M log2 M, preparing 1.1 ns per K L log2 L.
  constexpr double kFresnel = 8e-9, kLags = 2.6e-9, kPrepare = 1.1e-9, kIncident = 30e-9;
  PredictedCosts out;
  const double lambda_min = scene.spectrum.wavelengths.front(),
               lambda_max = scene.spectrum.wavelengths.back();
  const double tilt = IncidentDirectionSine(scene.source, lambda_max, t.HalfWidthX());
  const StatusOr<Grid1D> wave_grid =
      LineGridRule(scene, t, scene.sampling_factor, LineRenderOptions{}.max_samples);
  if (!wave_grid.ok()) return out;
  // The WDF's grid: its band narrowed to where the light lands, as the render does.
  const Grid1D wdf_grid = ChooseWdfLightGrid(scene, t, *wave_grid, LightBudget(scene, wdf_estimate),
                                             LineRenderOptions{}.max_samples)
                              .grid;
  const internal::Span sensor = internal::SpanOf(scene.sensor);
  // (An extended source's WDF carries its tilts in the field: no shift.)
  const auto [sine_lo, sine_hi] = std::holds_alternative<ExtendedSource>(scene.source)
                                      ? std::pair{0.0, 0.0}
                                      : SharedSineRange(scene.source, tilt);
  const WdfColumns band =
      ChooseWdfColumns(wdf_grid, scene.distance, sensor.lo, sensor.hi, lambda_min, lambda_max,
                       sine_lo, sine_hi, scene.mapping == RayMapping::kExact);
  const double n = wdf_grid.n, wavelengths = scene.spectrum.size();
  const double fft = NextFftSize(wave_grid->n + scene.sensor.n);
  const double window = NextFftSize(wdf_grid.n + 2 * ShearableWdf::kColumnPad);
  const double cells = band.count * window, m = band.lag_size;
  // The lags by one FFT of lag_size, or by a chirp-z of lags + columns where
  // that is cheaper (wdf.cc): measured about two transforms of its size.
  const double chirp = NextFftSize(wdf_grid.n + band.count);
  const double lags = std::min(m * std::log2(m), 2 * chirp * std::log2(chirp));
  // An extended source: FRESNEL sums its rule's points; the WDF weighs the
  // lags of one WDF per wavelength by the source's coherence.
  // (A source past the rule's limit of points: FRESNEL cannot.)
  double points = 1;
  const auto* ext = std::get_if<ExtendedSource>(&scene.source);
  if (ext != nullptr) {
    const StatusOr<SampledSource> rule = IncoherentParts(scene, t.HalfWidthX(), lambda_min);
    if (!rule.ok() && rule.status().code() != StatusCode::kResourceExhausted) return out;
    points = rule.ok() ? static_cast<double>(rule->parts.size()) : HUGE_VAL;
  }
  const double prepared = kLags * 0.5 * n * lags + kPrepare * cells * std::log2(window);
  // A point's incident wave and its sum onto the sensor: 30 ns a sample
  // (the 20 points of a 1 mm disk behind a double slit: 0.065 ms a point).
  const double per_point = points > 1 ? kIncident * (wave_grid->n + scene.sensor.n) : 0;
  out.fresnel_check_s = FresnelCheckSeconds(scene, t, wave_grid->n, points, wdf_estimate, true);
  out.fresnel_s =
      wavelengths * points * (kFresnel * fft * std::log2(fft) + per_point) + out.fresnel_check_s;
  const double as_window = AngularSpectrumWindowSize(*wave_grid, -t.HalfWidthX(), t.HalfWidthX(),
                                                     scene.sensor, scene.distance, lambda_min);
  out.angular_spectrum_s =
      wavelengths * points * (kFresnel * as_window * std::log2(as_window) + per_point);
  out.wdf_warm_s = kProjectWork * wavelengths * cells;
  out.wdf_cold_s = out.wdf_warm_s + (ext != nullptr ? wavelengths : 1.0) * prepared;
  // Many wavelengths the render projects by the slices where they serve
  // (the render's own rule, its memory check included): made per render,
  // never cached.
  if (double slice_s = 0, shear_s = 0;
      SlicesServe(scene, t, wdf_grid, band, sine_lo, sine_hi,
                  static_cast<double>(LineRenderOptions{}.max_wdf_bytes), &slice_s, &shear_s)) {
    out.wdf_cold_s = out.wdf_warm_s = slice_s;
    return out;
  }
  // Whether the store holds every WDF this render would prepare, under the
  // keys the render uses: the achromatic one, or one per wavelength.
  if (store != nullptr) {
    out.wdf_cached = true;
    if (ext == nullptr) {
      out.wdf_cached = HeldBand(*store, scene.grating, "achromatic", wdf_grid, band).has_value();
    }
    for (int i = 0; ext != nullptr && i < scene.spectrum.size() && out.wdf_cached; ++i) {
      const double lambda = scene.spectrum.wavelengths[static_cast<std::size_t>(i)];
      const WdfColumns own =
          ChooseWdfColumns(wdf_grid, scene.distance, sensor.lo, sensor.hi, lambda, lambda, 0, 0,
                           scene.mapping == RayMapping::kExact);
      out.wdf_cached =
          HeldBand(*store, scene.grating, CoherenceWhat(scene.source, lambda), wdf_grid, own)
              .has_value();
    }
  }
  return out;
}

namespace {

// A dry run's cost of the line render of `scene` by its chosen method on
// `grid` over `points` coherent parts of the source (PredictCosts' rates;
// the direct sum kDirectTerm a term), and its working memory.
constexpr double kOrderTerm = 1.6e-8;  // an order onto a pixel (RenderPeriodic)

// The slices are the paraxial map: the method's part of `choice`'s
// estimate becomes its (FRESNEL's phase and direction); an explicit WDF's
// exact-ray phase gives way (AUTO's and a paraxial map's already are the
// paraxial one). The light band's and the source's parts stay, and so does
// their basis. Returns the estimate's part beyond the paraxial map's.
double TakeSlicedEstimate(const LineScene& scene, Method asked, const Transmittance& t,
                          MethodChoice* choice) {
  const LineRegime regime = RegimeOf(scene, t);
  const double paraxial = regime.phase_error + regime.direction_error;
  const double method_part = asked == Method::kWdf && scene.mapping == RayMapping::kExact
                                 ? std::max(regime.own_phase_error, 1e-3)
                                 : paraxial;
  choice->estimated_error += std::max(0.0, paraxial - method_part);
  const std::size_t rest = choice->error_basis.find("; ");
  choice->error_basis =
      std::string(kParaxialBasis) + " (the WDF projected paraxially by its slices)" +
      (rest == std::string::npos ? std::string() : choice->error_basis.substr(rest));
  return std::max(0.0, choice->estimated_error - paraxial);
}

void PlanLineCost(const LineScene& scene, const Transmittance& t, const Grid1D& grid, double points,
                  const PreparedWdfStore* store, double estimate, bool comparison,
                  LineRender* out) {
  const PredictedCosts cost = PredictCosts(scene, t, store, estimate);
  const double wavelengths = scene.spectrum.size();
  const double fft = NextFftSize(grid.n + scene.sensor.n);
  switch (scene.method) {
    case Method::kWdf: {
      // PredictCosts prepares once (one achromatic WDF) unless the source is
      // extended; a point source, a beam or a grating that depends on the
      // wavelength prepares one per wavelength.
      const bool achromatic = IsPlaneWave(scene.source) && !t.DependsOnWavelength();
      const bool per_wavelength =
          !achromatic && !std::holds_alternative<ExtendedSource>(scene.source);
      const double prepare = cost.wdf_cold_s - cost.wdf_warm_s;
      out->predicted_seconds = cost.wdf_cached  ? cost.wdf_warm_s
                               : per_wavelength ? cost.wdf_warm_s + wavelengths * prepare
                                                : cost.wdf_cold_s;
      out->predicted_bytes = out->wdf_band_bytes;
      return;
    }
    case Method::kAngularSpectrum:
      out->predicted_seconds = cost.angular_spectrum_s;
      break;
    case Method::kRayleighSommerfeld:
      out->predicted_seconds =
          kDirectTerm * wavelengths * points * static_cast<double>(grid.n) * scene.sensor.n;
      break;
    default:  // FRESNEL, FRAUNHOFER, a system's Collins integral: a chirp-z of grid + pixels
      out->predicted_seconds = std::isfinite(cost.fresnel_s) && cost.fresnel_s > 0
                                   ? cost.fresnel_s - cost.fresnel_check_s
                                   : wavelengths * points * 8e-9 * fft * std::log2(fft);
      // FRESNEL's own check on every pixel, where it runs (fresnel.h; not
      // in a ladder's comparison render), on this render's grid.
      if (scene.method == Method::kFresnel) {
        out->predicted_check_seconds =
            FresnelCheckSeconds(scene, t, grid.n, points, estimate, /*check_paraxial=*/!comparison);
        out->predicted_seconds += out->predicted_check_seconds;
      }
  }
  out->predicted_bytes = 3 * 16 * fft;
}

}  // namespace

Field1D FieldAfterGrating(const Field1D& t, const SourceDesc& source, double lambda) {
  Field1D f = IncidentField(source, lambda, t.grid);
  for (int k = 0; k < t.grid.n; ++k) f[k] *= t[k];
  return f;
}

StatusOr<Grid1D> LineGridRule(const LineScene& scene, const Transmittance& t, double factor,
                              int max_samples) {
  const double lambda_min = scene.spectrum.wavelengths.front(),
               lambda_max = scene.spectrum.wavelengths.back();
  return ChooseRenderGrid(t.HalfWidthX(), scene.sensor, scene.distance,
                          IncidentDirectionSine(scene.source, lambda_max, t.HalfWidthX()),
                          lambda_min, lambda_max, LineBandFloor(t), false, max_samples, factor);
}

StatusOr<MethodChoice> RequestedLineChoice(const LineScene& scene) {
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(scene.grating));
  FRINGE_RETURN_IF_ERROR(ValidateSource(scene.source));
  if (!std::isfinite(t->HalfWidthX()) || !(scene.distance > 0) || scene.spectrum.size() == 0) {
    return InvalidArgumentError(
        "a requested method's estimate needs a bounded grating, a distance "
        "> 0 and a wavelength");
  }
  return RequestedChoice(scene, *t);
}

MethodChoice AngularSpectrumChoice(MethodChoice c) {
  c.method = Method::kAngularSpectrum;
  c.estimated_error = 1e-3;
  c.error_basis = kAngularSpectrumBasis;
  return c;
}

double WdfRenderBytes(int samples) {
  // The real WDF (N^2 doubles) and its transformed columns (N x a window of
  // about 2N complex values).
  const double n = samples;
  return n * n * (sizeof(double) + 2 * sizeof(Complex));
}

MethodChoice SystemChoice(const Transmittance& t, const SourceDesc& source, const RayMatrix& m,
                          double lambda_min, double lambda_max, double distance,
                          std::size_t elements, bool along_y) {
  const double half = LitHalfWidth(along_y ? t.HalfWidthY() : t.HalfWidthX(), source, lambda_max);
  const double period = along_y ? 0.0 : t.PeriodX();
  MethodChoice c;
  c.method = Method::kFresnel;
  c.fresnel_number = half * half / (lambda_min * distance);
  const double spread = period > 0 ? lambda_max / period : lambda_max / t.SmallestFeature();
  const double sine =
      std::min(1.0, std::abs(m.c) * half +
                        std::abs(m.d) * (IncidentDirectionSine(source, lambda_max, half) + spread));
  c.max_direction_sine = sine;
  c.estimated_error = 0.5 * sine * sine;
  c.error_basis = "the paraxial ray-matrix model of the elements: sin^2(theta) / 2";
  c.reason = std::to_string(elements) +
             " element(s): a paraxial first-order system, so FRESNEL as the Collins integral "
             "of its ray matrix, one chirp-z per wavelength";
  return c;
}

StatusOr<MethodChoice> ChooseLineMethod(const LineScene& scene, const PreparedWdfStore* store) {
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(scene.grating));
  FRINGE_RETURN_IF_ERROR(ValidateSource(scene.source));
  if (!std::isfinite(scene.distance) || scene.distance <= 0) {
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(scene.distance));
  }
  if (!(scene.tolerance > 0) || scene.tolerance >= 1) {
    return InvalidArgumentError("tolerance must be in (0, 1), got " +
                                FormatNumber(scene.tolerance));
  }
  const double half = t->HalfWidthX(), z = scene.distance;
  if (IsUnboundedPeriodic(*t)) return PeriodicChoice(scene, *t);
  if (!std::isfinite(half)) return InvalidArgumentError("grating must have a finite width along x");
  if (!scene.elements.empty()) {
    FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(scene.elements, scene.distance));
    return SystemChoice(*t, scene.source, m, scene.spectrum.wavelengths.front(),
                        scene.spectrum.wavelengths.back(), scene.distance, scene.elements.size());
  }
  const double lambda_max = scene.spectrum.wavelengths.back();
  MethodChoice c;
  const LineRegime regime = RegimeOf(scene, *t);
  c.fresnel_number = regime.fresnel_number;
  c.max_direction_sine = regime.max_direction_sine;
  const double period = t->PeriodX();
  const bool sub_wavelength = period > 0 && period < lambda_max;
  const double fraunhofer = regime.fraunhofer_error;
  // Where the sensor reaches far past 45 degrees FRESNEL's own check would
  // flag the result: do not try it (on a 5 m sensor the futile attempt took
  // 31 s before the exact re-render). Nearer the axis it is tried and judged
  // by its own landing-error estimate (paraxial_error.h): a wide sensor that
  // little light reaches does not condemn it.
  const double edge_sine = regime.edge_sine;
  const bool flagged = edge_sine > kFresnelMaxEdgeSine;
  const double paraxial = regime.phase_error + regime.direction_error;
  const bool achromatic =
      !t->DependsOnWavelength() && IsPlaneWave(scene.source) && scene.spectrum.size() > 1;
  // An extended source the WDF can take as lag weights (CoherencePathError):
  // one WDF per wavelength against FRESNEL's sum over the source's points.
  const bool partial = CoherencePathServes(scene, half);
  // A grating's beams can land far enough off (z (tan - sin) at its orders)
  // for FRESNEL's own check to flag it where the estimate above, of phase
  // and direction, does not: predict that check from its orders and, where
  // it would flag, go straight to the exact solver (the bench's pi phase
  // grating: FRESNEL tried and rejected had cost 2.4x the fastest method).
  // Not for the achromatic WDF: its rays land where exact theory puts them
  // (theta = asin(lambda u)).
  const bool paraxial_fits =
      !sub_wavelength && paraxial <= scene.tolerance && (achromatic || !flagged);
  double predicted = 0;
  if (paraxial_fits && period > 0 && t->IsSeparable() && IsPlaneWave(scene.source) &&
      scene.sensor.n >= kMinPredictedPixels) {
    predicted = PredictedGratingLandingError(t->XProfile(), period, half,
                                             std::sin(std::get<PlaneWave>(scene.source).angle_x),
                                             scene.spectrum, scene.sum_is_output, scene.sensor, z);
  }
  const bool predicted_flag = predicted > scene.tolerance;  // NaN: no prediction
  if (!sub_wavelength && IsPlaneWave(scene.source) && fraunhofer <= scene.tolerance) {
    c.method = Method::kFraunhofer;
    c.estimated_error = fraunhofer;
    c.error_basis = kFraunhoferBasis;
    c.reason = "far field: Fresnel number " + FormatNumber(c.fresnel_number) +
               ", so one scaled DFT suffices";
  } else if (paraxial_fits && (achromatic || !predicted_flag)) {
    // One achromatic WDF serves every wavelength, but each projection costs
    // its cells, where FRESNEL costs one transform: the cheaper is taken,
    // unless FRESNEL's own check would flag it (past 45 degrees, or a
    // grating's orders landing off), where the WDF's exact ray map does not.
    const bool weigh = achromatic || partial;
    // Where the store already holds the prepared WDF, its warm cost counts.
    const PredictedCosts cost = weigh ? PredictCosts(scene, *t, store, paraxial) : PredictedCosts{};
    const double wdf_s = cost.wdf_cached ? cost.wdf_warm_s : cost.wdf_cold_s;
    const std::string held = cost.wdf_cached ? ", cached" : "";
    const bool fresnel_fits = !flagged && !predicted_flag;
    c.fresnel_flagged = !fresnel_fits;
    const bool wdf = weigh && cost.wdf_cold_s > 0 &&
                     (!fresnel_fits || scene.paraxial_preference == Method::kWdf ||
                      (scene.paraxial_preference != Method::kFresnel && wdf_s < cost.fresnel_s));
    c.method = wdf ? Method::kWdf : Method::kFresnel;
    c.estimated_error = paraxial;
    c.error_basis = kParaxialBasis;
    c.reason = "paraxial (Fresnel number " + FormatNumber(c.fresnel_number) + "): ";
    if (wdf && partial) {
      c.reason +=
          "the WDF with the extended source's coherence on its lags, one per "
          "wavelength (predicted " +
          Seconds(wdf_s) + " s" + held +
          (std::isfinite(cost.fresnel_s)
               ? " against FRESNEL's " + Seconds(cost.fresnel_s) + " s over the source's points)"
               : "; FRESNEL would sum more of the source's points than its limit)");
    } else if (wdf) {
      c.reason += "one achromatic WDF serves all " + std::to_string(scene.spectrum.size()) +
                  " wavelengths, projected per wavelength (predicted " + Seconds(wdf_s) + " s" +
                  held +
                  (fresnel_fits ? " against FRESNEL's " + Seconds(cost.fresnel_s) + " s)"
                                : "; FRESNEL's rays would land off: its landing check would "
                                  "flag it)");
    } else if (partial) {
      c.reason += "FRESNEL over the extended source's points (predicted " +
                  Seconds(cost.fresnel_s) + " s), cheaper than the WDF with its coherence (" +
                  Seconds(cost.wdf_cold_s) + " s, " + Seconds(cost.wdf_warm_s) + " s cached)";
    } else if (achromatic) {
      c.reason += "FRESNEL, one transform per wavelength (predicted " + Seconds(cost.fresnel_s) +
                  " s), cheaper than one achromatic WDF projected " + "per wavelength (" +
                  Seconds(cost.wdf_cold_s) + " s, " + Seconds(cost.wdf_warm_s) +
                  " s with it cached)";
    } else {
      c.reason += "FRESNEL, one transform per wavelength";
    }
  } else if (const double wdf_error =
                 partial ? std::max(regime.own_phase_error, 1e-3) +
                               CoherencePathError(std::get<ExtendedSource>(scene.source), half,
                                                  scene.spectrum.wavelengths.front())
                         : HUGE_VAL;
             !sub_wavelength && scene.mapping == RayMapping::kExact &&
             wdf_error <= scene.tolerance && [&] {
               // The exact solver sums the source's points, each a
               // transform of its window.
               const PredictedCosts cost = PredictCosts(scene, *t, store, wdf_error);
               const double wdf_s = cost.wdf_cached ? cost.wdf_warm_s : cost.wdf_cold_s;
               if (!(cost.wdf_cold_s > 0 && wdf_s < cost.angular_spectrum_s)) return false;
               c.reason = "outside the paraxial region for FRESNEL (estimate " +
                          FormatNumber(paraxial) +
                          ", each of the source's points a tilted beam), but the WDF's exact rays "
                          "with the source's coherence on its lags meet the tolerance (estimate " +
                          FormatNumber(wdf_error) + "): one WDF per wavelength (predicted " +
                          Seconds(wdf_s) + " s" + (cost.wdf_cached ? ", cached" : "") +
                          ") where ANGULAR_SPECTRUM sums the source's points (" +
                          Seconds(cost.angular_spectrum_s) + " s)";
               return true;
             }()) {
    // (The render adds the source's part, as for the paraxial WDF above.)
    c.method = Method::kWdf;
    c.estimated_error = std::max(regime.own_phase_error, 1e-3);
    c.error_basis =
        "the Fresnel phase error pi a^4 / (4 lambda z^3) the WDF's exact rays leave, and "
        "sampling";
  } else {
    c = AngularSpectrumChoice(std::move(c));
    if (sub_wavelength) {
      c.reason = "period below the wavelength: evanescent orders need exact propagation";
    } else if (paraxial > scene.tolerance) {
      c.reason = "outside the paraxial region (Fresnel error estimate " + FormatNumber(paraxial) +
                 " > tolerance " + FormatNumber(scene.tolerance) + "): exact ANGULAR_SPECTRUM";
    } else if (predicted_flag) {
      c.reason = "paraxial in phase and direction (estimate " + FormatNumber(paraxial) +
                 "), but the grating's orders land z (tan - sin) off: FRESNEL's landing error, "
                 "predicted from them, is " +
                 FormatNumber(predicted) + " > tolerance " + FormatNumber(scene.tolerance) +
                 ", so exact ANGULAR_SPECTRUM";
    } else {
      c.reason = "the sensor reaches outside the paraxial region (sin(theta) " +
                 FormatNumber(edge_sine) + " at its edge > " + FormatNumber(kFresnelMaxEdgeSine) +
                 "): exact ANGULAR_SPECTRUM";
    }
  }
  return c;
}

namespace {

// allow_slices: false re-renders an achromatic WDF by the exact shear where
// its paraxial slices' landing check failed.
StatusOr<LineRender> RenderLineOnce(const LineScene& scene_in, const LineRenderOptions& options,
                                    bool allow_slices = true) {
  LineScene scene = scene_in;
  MethodChoice choice;
  if (scene.method == Method::kAuto) {
    FRINGE_ASSIGN_OR_RETURN(choice,
                            ChooseLineMethodTaped(scene, options.store, options.decisions));
    scene.method = choice.method;
  }
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(scene.grating));
  FRINGE_RETURN_IF_ERROR(ValidateSource(scene.source));
  if (!t->IsSeparable()) {
    return InvalidArgumentError("grating." + t->KindName() +
                                " is not separable: a line render needs t(x) b(y)");
  }
  if (!std::isfinite(scene.distance) || scene.distance <= 0) {
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(scene.distance));
  }
  if (scene.spectrum.size() == 0) return InvalidArgumentError("spectrum must hold a wavelength");
  if (scene_in.method != Method::kAuto) {
    if (scene.elements.empty() && std::isfinite(t->HalfWidthX())) {
      choice = RequestedChoice(scene, *t);
    } else {
      choice.method = scene.method;
      choice.reason = std::string(MethodName(scene.method)) + " as requested";
    }
  }
  const double lambda_min = scene.spectrum.wavelengths.front(),
               lambda_max = scene.spectrum.wavelengths.back();
  // An aperture's own main lobe too: a sensor that sees only small angles
  // (far off, or narrow) had left a 50 um slit one 0.9 mm sample, and
  // FRESNEL 3.3x (the WDF 16x) too dim on axis at 0.5 m.
  const double u_floor = LineBandFloor(*t);
  const double tilt = IncidentDirectionSine(scene.source, lambda_max, t->HalfWidthX());
  // Elements make a paraxial first-order system: its ray matrix carries the
  // WDF (or, for FRESNEL, the Collins integral) from the grating to the sensor.
  const bool system = !scene.elements.empty();
  const internal::Span sensor_span = internal::SpanOf(scene.sensor);
  RayMatrix matrix;
  Grid1D grid;
  bool streamed = false;  // the WDF's band is made and projected in blocks of rows
  WdfColumns streamed_band;
  double held_bytes = 0;
  WdfLightGrid light;               // the WDF's band narrowed to where the light lands
  bool sliced = false;              // the achromatic WDF is projected by its slices (SlicesServe)
  double slice_s = 0, shear_s = 0;  // their predicted seconds, and the shear's
  if (system) {
    if (scene.method != Method::kWdf && scene.method != Method::kFresnel) {
      return InvalidArgumentError(
          std::string("method: a scene with elements is a paraxial ray-matrix system, rendered by "
                      "AUTO, WDF or FRESNEL, not ") +
          MethodName(scene.method));
    }
    FRINGE_ASSIGN_OR_RETURN(matrix, SystemMatrix(scene.elements, scene.distance));
    FRINGE_ASSIGN_OR_RETURN(
        grid, ChooseSystemGrid(t->HalfWidthX(), scene.sensor, matrix, tilt, lambda_min,
                               // A Fourier plane sees the aperture's spectrum directly: 16
                               // samples per smallest feature keep its alias below 1e-3.
                               std::max(u_floor, 4 / t->SmallestFeature()),
                               scene.method == Method::kFresnel, options.max_samples,
                               scene.sampling_factor));
  } else {
    auto choose = [&]() -> StatusOr<Grid1D> {
      streamed = false;
      sliced = false;
      // The WDF's x grid is the field's, as a wave solver's: the shear's
      // u pitch comes from padding its lags (ChooseWdfColumns), not from
      // padding x.
      FRINGE_ASSIGN_OR_RETURN(Grid1D chosen,
                              LineGridRule(scene, *t, scene.sampling_factor, options.max_samples));
      light = {};
      if (scene.method == Method::kWdf) {
        light = ChooseWdfLightGrid(scene, *t, chosen, LightBudget(scene, choice.estimated_error),
                                   options.max_samples);
        chosen = light.grid;
      }
      // An extended source's points carry their tilts in their own fields
      // (or its coherence in the lags): their WDFs' columns are not shifted.
      // Only a distant one's plane waves shift one shared WDF.
      const auto* ext_source = std::get_if<ExtendedSource>(&scene.source);
      const bool own_tilts =
          ext_source != nullptr &&
          (CoherencePathServes(scene, t->HalfWidthX()) ||
           !DistantSource(*ext_source, t->HalfWidthX(), lambda_min, scene.tolerance));
      const auto [sine_lo, sine_hi] =
          own_tilts ? std::pair{0.0, 0.0} : SharedSineRange(scene.source, tilt);
      const WdfColumns band =
          ChooseWdfColumns(chosen, scene.distance, sensor_span.lo, sensor_span.hi, lambda_min,
                           lambda_max, sine_lo, sine_hi, scene.mapping == RayMapping::kExact);
      const double bytes = WdfBandBytes(chosen.n, band.count);
      // Many wavelengths the slices project (below) hold no band at all.
      sliced = scene.method == Method::kWdf && allow_slices && !t->DependsOnWavelength() &&
               !own_tilts &&
               SlicesServe(scene, *t, chosen, band, sine_lo, sine_hi,
                           static_cast<double>(options.max_wdf_bytes), &slice_s, &shear_s);
      if (sliced) {
        held_bytes = 0;
        return chosen;
      }
      // A WDF asked for by name that cannot be held is made and projected a
      // block of rows at a time (ProjectInRowBlocks) where such a block fits;
      // AUTO takes FRESNEL there instead (below).
      streamed = scene.method == Method::kWdf && scene_in.method == Method::kWdf &&
                 bytes > static_cast<double>(options.max_wdf_bytes) &&
                 ShearableWdf::RowsPerBlock(band.count, kStreamShare * options.max_wdf_bytes) >=
                     ShearableWdf::kMinBlockRows;
      held_bytes = bytes;
      if (streamed) streamed_band = band;
      if (scene.method == Method::kWdf && bytes > static_cast<double>(options.max_wdf_bytes) &&
          !streamed) {
        return ResourceExhaustedError(
            "the WDF of " + std::to_string(chosen.n) + " samples by " + std::to_string(band.count) +
            " directions needs " + FormatNumber(bytes) + " bytes, over the limit of " +
            std::to_string(options.max_wdf_bytes) +
            " (max-wdf-bytes): use FRESNEL, a narrower sensor or fewer samples");
      }
      return chosen;
    };
    StatusOr<Grid1D> g = choose();
    // AUTO's WDF needs the shear rule's samples (and N^2 memory); over the
    // limits, FRESNEL (one transform per wavelength) where its own estimate
    // meets the tolerance, else the exact ANGULAR_SPECTRUM (AUTO's WDF for
    // a wide extended source is taken where FRESNEL's is over it).
    if (!g.ok() && g.status().code() == StatusCode::kResourceExhausted &&
        scene_in.method == Method::kAuto && scene.method == Method::kWdf) {
      LineScene fresnel = scene;
      fresnel.method = Method::kFresnel;
      // (Nor FRESNEL where its own check is predicted to flag it: the white
      // light grating example had been rendered by FRESNEL, flagged and
      // rendered again by ANGULAR_SPECTRUM, its plan 6x over.)
      const MethodChoice f = RequestedChoice(fresnel, *t);
      const bool fits = f.estimated_error <= scene.tolerance && !choice.fresnel_flagged;
      scene.method = fits ? Method::kFresnel : Method::kAngularSpectrum;
      choice.method = scene.method;
      choice.estimated_error = fits ? f.estimated_error : 1e-3;
      choice.error_basis = fits ? f.error_basis : kExactBasis;
      choice.reason +=
          "; but that WDF is over its limits (" + g.status().message() + "), so " +
          (fits ? "FRESNEL, one transform per wavelength"
           : choice.fresnel_flagged
               ? std::string("the exact ANGULAR_SPECTRUM (FRESNEL's own check would flag it)")
               : "the exact ANGULAR_SPECTRUM (FRESNEL's estimate " +
                     FormatNumber(f.estimated_error) + " is over the tolerance)");
      g = choose();
    }
    if (!g.ok()) return g.status();
    grid = *g;
    if (light.narrowed) {
      choice.estimated_error += light.error;
      choice.reason += "; its band of directions is " + FormatNumber(light.band, 3) + " 1/m, " +
                       FormatNumber(light.band / (scene.sampling_factor * light.reach_band), 3) +
                       " of what the sensor's edge would need: the light beyond lands within " +
                       FormatNumber(light.error, 2) + " of the intensity";
      choice.error_basis += "; plus the light beyond its band (" + FormatNumber(light.error, 2) +
                            ": the grating's angular spectrum landed on the sensor)";
    }
  }
  // AUTO's exact solver. The direct sum (RAYLEIGH_SOMMERFELD: exact paths, no
  // window, no band limit) where it is cheaper than the angular spectrum's
  // window (which grows with the lateral offset: a 5 m sensor at 5 cm wrapped
  // and band-limited half the power away), or where light is grazing (the
  // spectrum's band limit near 1/lambda cost 1.4e-2 at 72 degrees); and only
  // where it resolves its kernel (z >= 4 pitches). fringe-bench-accuracy
  // measured the direct sum 4-29x slower than ANGULAR_SPECTRUM on ordinary
  // scenes, hence the cost rule.
  if (scene_in.method == Method::kAuto && scene.method == Method::kAngularSpectrum &&
      UseDirectSum(grid, scene.sensor, t->HalfWidthX(), choice.max_direction_sine, scene.distance,
                   lambda_min)) {
    scene.method = Method::kRayleighSommerfeld;
    choice.method = Method::kRayleighSommerfeld;
    choice.reason += "; by direct summation (RAYLEIGH_SOMMERFELD, " +
                     FormatNumber(static_cast<double>(grid.n) * scene.sensor.n) +
                     " terms), exact with no computation window";
  }

  // Partial coherence through the WDF (Eq 13): an extended source's
  // coherence weighs the lags of the centre point's WDF, one WDF per
  // wavelength and no sum over points (however many a rule would need),
  // where what that leaves out (CoherencePathError: each line source's
  // curvature and coma about the centre's) meets a tenth of the tolerance.
  const auto* ext = std::get_if<ExtendedSource>(&scene.source);
  const bool coherence =
      scene.method == Method::kWdf && !system && CoherencePathServes(scene, t->HalfWidthX());
  SampledSource sampled{{{PointSource{0, 0, ext != nullptr ? ext->distance : 1.0}, 1.0}}, 0.0};
  if (!coherence) {
    FRINGE_ASSIGN_OR_RETURN(sampled, IncoherentParts(scene, t->HalfWidthX(), lambda_min));
  }
  const std::vector<CoherentSource>& sources = sampled.parts;
  double source_error = sampled.error;
  if (coherence) {
    const double coherence_error = CoherencePathError(*ext, t->HalfWidthX(), lambda_min);
    source_error = coherence_error;
    choice.reason +=
        "; the extended source's coherence 2 J1(v) / v weighs the WDF's lags (van "
        "Cittert-Zernike, Eq 13, each line source at its exact tilt): one WDF per wavelength, "
        "no sum over points";
    choice.error_basis +=
        "; plus the source as its coherence on the lags, each line source at its exact "
        "tilt (what that leaves out, each one's curvature and coma about the centre's: " +
        FormatNumber(coherence_error) + ")";
  } else if (ext != nullptr) {
    choice.error_basis += "; plus the extended source's rule (" + std::to_string(sources.size()) +
                          " line sources: its coherence 2 J1(v) / v within " +
                          FormatNumber(sampled.error) + ")";
  }
  choice.estimated_error += source_error;
  LineRender out;
  out.choice = choice;
  out.source_error = source_error;
  out.band_error = light.narrowed ? light.error : 0.0;
  out.grating_grid = grid;
  if (scene.method == Method::kWdf) out.wdf_band_bytes = held_bytes;
  if (const double d = t->PeriodX(); d > 0 && d < lambda_max) {
    out.warnings.push_back(
        {WarningCode::kEvanescentDropped,
         "period " + FormatNumber(d) + " m is below the wavelength (" + FormatNumber(lambda_max) +
             " m): every order but the zeroth is evanescent and carries no power to the sensor"});
  }
  out.coherent_components = static_cast<int>(sources.size());
  // A paraxial WDF's rays' landing is checked on the result (below).
  out.landing_checked = scene.method == Method::kWdf &&
                        (scene.mapping == RayMapping::kParaxial || sliced) && !system &&
                        scene.sensor.n >= kMinPredictedPixels;
  if (options.plan_only) {
    // (The slices' estimate, as the render takes it once their table is made.)
    if (sliced) {
      TakeSlicedEstimate(scene, scene_in.method, *t, &choice);
      out.choice = choice;
    }
    PlanLineCost(scene, *t, grid, static_cast<double>(sources.size()), options.store,
                 choice.estimated_error, options.comparison, &out);
    return out;
  }
  // An achromatic WDF: the grating's own, when t does not depend on the
  // wavelength and plane waves (shifts along u) light it.
  const bool plane_waves = std::all_of(sources.begin(), sources.end(), [](const CoherentSource& c) {
    return IsPlaneWave(c.source);
  });
  // Point sources at one distance d on an achromatic grating: the shear fast
  // path. Paraxially a point at x0 is a plane wave through a lens of focal
  // length -d, tilted by -x0 / (lambda d): the grating's own WDF goes through
  // the ray matrix of that lens and free space, and each point is a shift of
  // the sensor by z x0 / d. Taken where the paraxial point source is within
  // the tolerance and paraxial rays land within a pixel of exact ones.
  const double point_d = PointDistance(sources);
  bool point_shear = scene.method == Method::kWdf && !t->DependsOnWavelength() && !system &&
                     point_d > 0 && !coherence && !streamed;
  if (point_shear) {
    double a = t->HalfWidthX();
    for (const CoherentSource& c : sources)
      a = std::max(a, t->HalfWidthX() + std::abs(std::get<PointSource>(c.source).x));
    const double curvature = internal::ParaxialPhaseBound(a, lambda_min, point_d);
    const double sine = std::min(0.9, a / point_d + lambda_max / (4 * grid.pitch));
    const double landing = scene.distance * (sine / std::sqrt(1 - sine * sine) - sine);
    point_shear = curvature <= scene.tolerance &&
                  (scene.mapping == RayMapping::kParaxial || landing <= scene.sensor.pitch);
  }
  out.achromatic_wdf = scene.method == Method::kWdf && !t->DependsOnWavelength() && !system &&
                       (plane_waves || point_shear);
  std::optional<PhaseSpace2D> grating_wdf;
  if (point_shear) grating_wdf = Wdf(BandLimitForWdf(SampleX(*t, grid, lambda_min)));
  // The prepared WDF for `what` (the source and wavelength, when it depends
  // on them) on the band of columns that reach the sensor, from the store
  // when there is one.
  auto prepare = [&](const std::string& what, const WdfColumns& need,
                     const std::function<Field1D()>& field,
                     const std::function<std::vector<double>()>& lag_weights = {}) {
    WdfColumns band = need;
    auto compute = [&] {
      // Only on a miss: a cache hit needs neither the field nor the weights.
      const std::vector<double> mu = lag_weights ? lag_weights() : std::vector<double>{};
      StatusOr<PhaseSpace2D> w =
          WdfBand(BandLimitForWdf(field()), band, {.threads = options.threads, .lag_weights = mu});
      return ShearableWdf::Prepare(*w, options.threads);  // the band fits: ChooseWdfColumns
    };
    if (options.store == nullptr) {
      out.store_uses.push_back(StoreTier::kComputed);
      auto w = std::make_shared<const ShearableWdf>(compute());
      out.wdf_bytes = std::max(out.wdf_bytes, w->bytes());
      return w;
    }
    // A cache keys the band on a ladder (LadderWdfColumns), so that another
    // distance or sensor near this one hits: a held rung serves, else the
    // first rung is computed (at most 2x the lags and columns), within the
    // memory limit.
    if (const auto held = HeldBand(*options.store, scene.grating, what, grid, need)) {
      band = *held;
    } else if (const WdfColumns rung = LadderWdfColumns(need).front();
               WdfBandBytes(grid.n, rung.count) <= static_cast<double>(options.max_wdf_bytes)) {
      band = rung;
    }
    PreparedWdfStore::Found found =
        options.store->GetOrCompute(WdfKey(scene.grating, what, grid, band), compute);
    out.store_uses.push_back(found.tier);
    out.wdf_bytes = std::max(out.wdf_bytes, found.wdf->bytes());
    return found.wdf;
  };
  std::shared_ptr<const ShearableWdf> shared;
  std::optional<AmbiguitySlices> slices;  // the achromatic WDF's paraxial slices
  double slice_others = 0;                // the slices' estimate beyond the paraxial map's
  const bool exact_map = scene.mapping == RayMapping::kExact;
  // A band over max-wdf-bytes, made and projected a block of rows at a
  // time: nothing held whole, nothing cached. The achromatic one projects
  // every wavelength and source part in one pass over its blocks.
  const double block_bytes = kStreamShare * static_cast<double>(options.max_wdf_bytes);
  std::vector<Projection> streamed_all;  // achromatic: [wavelength][part]
  int streamed_passes = 0;
  auto stream = [&](const Field1D& field, const WdfColumns& band, std::span<const double> mu,
                    const std::vector<ProjectionRequest>& requests) {
    const int rows = ShearableWdf::RowsPerBlock(band.count, block_bytes);
    out.wdf_rows_per_block = std::min(rows, field.grid.n);
    out.wdf_bytes = std::max(out.wdf_bytes, static_cast<std::size_t>(ShearableWdf::RowBlockBytes(
                                                out.wdf_rows_per_block, band.count)));
    out.store_uses.push_back(StoreTier::kComputed);
    // Progress over every streamed pass of the render (one per wavelength
    // and source part unless the WDF is achromatic).
    const double passes =
        out.achromatic_wdf ? 1.0 : static_cast<double>(scene.spectrum.size() * sources.size());
    const double start = static_cast<double>(streamed_passes++) / passes;
    std::function<void(double)> progress;
    if (options.progress) {
      progress = [&, start, passes](double share) { options.progress(start + share / passes); };
    }
    return ShearableWdf::ProjectInRowBlocks(
        BandLimitForWdf(field), band, {.threads = options.threads, .lag_weights = mu}, requests,
        {.max_bytes = block_bytes, .cancel = options.cancel, .progress = progress});
  };
  if (out.achromatic_wdf && !point_shear && streamed) {
    std::vector<ProjectionRequest> requests;
    for (const double lambda : scene.spectrum.wavelengths) {
      for (const CoherentSource& part : sources) {
        requests.push_back({scene.distance,
                            lambda,
                            std::sin(std::get<PlaneWave>(part.source).angle_x) / lambda,
                            scene.sensor,
                            {scene.mapping, options.threads}});
      }
    }
    FRINGE_ASSIGN_OR_RETURN(streamed_all,
                            stream(SampleX(*t, grid, lambda_min), streamed_band, {}, requests));
  } else if (out.achromatic_wdf && !point_shear) {
    const auto [sine_lo, sine_hi] = SharedSineRange(scene.source, tilt);
    const WdfColumns need = ChooseWdfColumns(grid, scene.distance, sensor_span.lo, sensor_span.hi,
                                             lambda_min, lambda_max, sine_lo, sine_hi, exact_map);
    // Many wavelengths of a paraxial scene: the WDF's projection by the
    // projection-slice theorem (wdf_slice.h), one table for every
    // wavelength, where it is predicted cheaper than shearing n x K cells
    // per wavelength (SliceSeconds says where it serves). Its landing is
    // checked after (below).
    const double z = scene.distance;
    if (sliced) {
      StatusOr<AmbiguitySlices> table = AmbiguitySlices::Prepare(
          BandLimitForWdf(SampleX(*t, grid, lambda_min)), lambda_min * z, lambda_max * z,
          z * sine_lo, z * sine_hi, scene.sensor, static_cast<double>(options.max_wdf_bytes));
      if (table.ok()) {
        slices = std::move(*table);
        // (Made per render: no store is asked, so none is counted.)
        out.wdf_bytes = std::max(out.wdf_bytes, slices->bytes());
        slice_others = TakeSlicedEstimate(scene, scene_in.method, *t, &choice);
        choice.reason += "; one achromatic WDF for all " + std::to_string(scene.spectrum.size()) +
                         " wavelengths, projected paraxially by the projection-slice theorem "
                         "(its ambiguity function's " +
                         std::to_string(slices->rows()) + " x " + std::to_string(slices->lags()) +
                         " table, each wavelength a line through it; predicted " +
                         Seconds(slice_s) + " s against " + Seconds(shear_s) + " s sheared)";
        out.choice = choice;
      }
    }
    if (!slices)
      shared = prepare("achromatic", need, [&] { return SampleX(*t, grid, lambda_min); });
  }
  if (streamed) {
    // (Said before a per-wavelength WDF has streamed: its blocks' size from the band.)
    const int rows = std::min(ShearableWdf::RowsPerBlock(streamed_band.count, block_bytes), grid.n);
    choice.reason += "; its " + std::to_string(grid.n) + " x " +
                     std::to_string(streamed_band.count) + " cells (" +
                     FormatNumber(held_bytes, 2) +
                     " bytes) are over max-wdf-bytes, so they are made and projected " +
                     std::to_string(rows) + " rows at a time (" +
                     FormatNumber(ShearableWdf::RowBlockBytes(rows, streamed_band.count), 2) +
                     " bytes a block), neither held nor cached";
    out.choice.reason = choice.reason;
  }
  out.intensity.assign(static_cast<std::size_t>(scene.sensor.n), 0.0);
  double own_check = 0;  // FRESNEL's own landing check (fresnel.cc), worst wavelength
  for (int i = 0; i < scene.spectrum.size(); ++i) {
    const double lambda = scene.spectrum.wavelengths[static_cast<std::size_t>(i)];
    std::optional<Field1D> t_samples;
    auto t_sampled = [&]() -> const Field1D& {
      if (!t_samples) t_samples = SampleX(*t, grid, lambda);
      return *t_samples;
    };
    std::vector<double> values(static_cast<std::size_t>(scene.sensor.n), 0.0);
    if (point_shear) {
      std::vector<double> shifts;
      for (const CoherentSource& c : sources)
        shifts.push_back(scene.distance * std::get<PointSource>(c.source).x / point_d);
      const RayMatrix m = Then(ThinLensMatrix(-point_d), FreeSpaceMatrix(scene.distance));
      FRINGE_ASSIGN_OR_RETURN(std::vector<Projection> p,
                              ShearableWdf::ProjectThrough(*grating_wdf, m, lambda, scene.sensor,
                                                           shifts, options.threads));
      for (std::size_t k = 0; k < p.size(); ++k) {
        out.most_negative = std::min(out.most_negative, p[k].most_negative);
        MergeWarnings(std::move(p[k].warnings), &out.warnings);
        for (std::size_t j = 0; j < values.size(); ++j)
          values[j] += sources[k].weight * p[k].intensity[j];
      }
    }
    for (const CoherentSource& part : sources) {
      if (point_shear) break;
      std::vector<double> one;
      if (system) {
        const Field1D f = FieldAfterGrating(t_sampled(), part.source, lambda);
        if (scene.method == Method::kWdf) {
          FRINGE_ASSIGN_OR_RETURN(
              Projection p, ShearableWdf::ProjectThrough(Wdf(BandLimitForWdf(f)), matrix, lambda,
                                                         scene.sensor, options.threads));
          out.most_negative = std::min(out.most_negative, p.most_negative);
          MergeWarnings(std::move(p.warnings), &out.warnings);
          one = std::move(p.intensity);
        } else {
          FRINGE_ASSIGN_OR_RETURN(Propagated1D r, PropagateCollins(f, matrix, lambda, scene.sensor,
                                                                   {.threads = options.threads,
                                                                    .tolerance = scene.tolerance}));
          MergeWarnings(std::move(r.warnings), &out.warnings);
          for (const Complex& v : r.field.values) one.push_back(std::norm(v));
        }
      } else if (scene.method == Method::kWdf) {
        StatusOr<Projection> p = InternalError("unset");
        if (!streamed_all.empty()) {
          p = std::move(streamed_all[static_cast<std::size_t>(i) * sources.size() +
                                     static_cast<std::size_t>(&part - sources.data())]);
        } else if (slices) {
          Projection q;
          q.intensity =
              slices->Project(lambda * scene.distance,
                              scene.distance * std::sin(std::get<PlaneWave>(part.source).angle_x));
          q.most_negative = MostNegative(q.intensity);
          WarnIfNegative(q.most_negative,
                         "the paraxial projection of a complete WDF is never negative: its "
                         "slices' table is undersampled",
                         &q.warnings);
          p = std::move(q);
        } else if (shared) {
          const double u0 = std::sin(std::get<PlaneWave>(part.source).angle_x) / lambda;
          p = shared->Project(scene.distance, lambda, u0, scene.sensor,
                              {scene.mapping, options.threads});
        } else {
          // The field carries the source's tilt: its columns land as they are.
          // Under partial coherence its lags carry the source's coherence.
          std::string what = CanonicalSource(part.source) + "|lambda=" + CanonicalNumber(lambda);
          std::function<std::vector<double>()> weights;
          if (coherence) {
            what = CoherenceWhat(scene.source, lambda);
            weights = [&] {
              return LineSourceCoherence(*ext, lambda, 2.0 * grid.pitch, grid.n / 2 + 1);
            };
          }
          const WdfColumns need = ChooseWdfColumns(grid, scene.distance, sensor_span.lo,
                                                   sensor_span.hi, lambda, lambda, 0, 0, exact_map);
          auto field = [&] { return FieldAfterGrating(t_sampled(), part.source, lambda); };
          if (streamed) {
            const std::vector<double> mu = weights ? weights() : std::vector<double>{};
            StatusOr<std::vector<Projection>> one_part = stream(
                field(), need, mu,
                {{scene.distance, lambda, 0, scene.sensor, {scene.mapping, options.threads}}});
            if (!one_part.ok()) return one_part.status();
            p = std::move(one_part->front());
          } else {
            const auto w = prepare(what, need, field, weights);
            p = w->Project(scene.distance, lambda, 0, scene.sensor,
                           {scene.mapping, options.threads});
          }
        }
        if (!p.ok()) return p.status();
        out.most_negative = std::min(out.most_negative, p->most_negative);
        out.mapping_shift = std::max(out.mapping_shift, p->mapping_shift);
        MergeWarnings(std::move(p->warnings), &out.warnings);
        one = std::move(p->intensity);
      } else {
        const Field1D f = FieldAfterGrating(t_sampled(), part.source, lambda);
        FRINGE_ASSIGN_OR_RETURN(Propagated1D r,
                                Propagate(scene.method, f, scene.distance, lambda, scene.sensor,
                                          {.threads = options.threads,
                                           .tolerance = scene.tolerance,
                                           .paraxial_estimate = choice.estimated_error,
                                           .check_paraxial = !options.comparison}));
        own_check = std::max(own_check, r.sampling.paraxial_error_estimate);
        MergeWarnings(std::move(r.warnings), &out.warnings);
        for (const Complex& v : r.field.values) one.push_back(std::norm(v));
      }
      for (std::size_t j = 0; j < values.size(); ++j) values[j] += part.weight * one[j];
    }
    const double weight = scene.spectrum.weights[static_cast<std::size_t>(i)];
    for (std::size_t j = 0; j < values.size(); ++j) out.intensity[j] += weight * values[j];
    out.spectral.push_back(std::move(values));
  }
  // Where exact and paraxial rays land more than a pixel apart and this
  // render took the paraxial ones, say so (with the exact ones it is no
  // warning: a shipped example had warned of nothing to change).
  if (scene.method == Method::kWdf && scene.mapping == RayMapping::kParaxial &&
      out.mapping_shift > scene.sensor.pitch) {
    out.warnings.push_back(
        {WarningCode::kNonParaxial,
         "exact (theta = asin(lambda u)) and paraxial (theta = lambda u) rays land up to " +
             FormatNumber(out.mapping_shift) +
             " m apart, more than a pixel; this render used the paraxial mapping: use the exact "
             "one"});
  }
  // Paraxial rays land z (tan - sin) off, as FRESNEL's do: the same landing
  // check (paraxial_error.h) on each plane bounds that part (a 4 um grating
  // at 1 mm: the a-priori estimate 0.0097, the error against the exact
  // solver 0.11, this check 0.28).
  if (scene.method == Method::kWdf && (scene.mapping == RayMapping::kParaxial || slices) &&
      !system && scene.sensor.n >= kMinPredictedPixels) {
    double landing = 0;
    if (slices && scene.sum_is_output) {
      // Only the spectral sum is output: its washed-out fringes are what
      // must land within the tolerance (as for FRESNEL, RenderLine).
      landing = ParaxialLandingError(out.intensity, scene.sensor, t->HalfWidthX(), scene.distance);
    } else {
      for (const std::vector<double>& plane : out.spectral) {
        landing = std::max(
            landing, ParaxialLandingError(plane, scene.sensor, t->HalfWidthX(), scene.distance));
      }
    }
    // The slices are the paraxial map: where its rays land off, the exact
    // shear renders it instead.
    if (slices &&
        std::max(landing, choice.estimated_error - slice_others) + slice_others > scene.tolerance) {
      StatusOr<LineRender> sheared = RenderLineOnce(scene_in, options, false);
      if (sheared.ok()) {
        sheared->choice.reason += "; its paraxial slices (tried first) landed " +
                                  FormatNumber(landing, 2) +
                                  " off by the landing check, so it was sheared instead";
      }
      return sheared;
    }
    if (landing > choice.estimated_error) {
      choice.estimated_error = landing;
      choice.error_basis += "; the landing error of its paraxial rays (paraxial_error.h)";
    }
    out.choice = choice;
  }
  // FRESNEL's estimate is also what its own check saw (as in 2D): a
  // grating's far-field orders had been 2.7 % off under 6.9e-5.
  // (Per wavelength: where only the sum of many is output, the sum's own
  // landing check judges it, RenderLine; the worst wavelength's figure had
  // over-reported white light 5-10x.)
  if (own_check > choice.estimated_error && (!scene.sum_is_output || scene.spectrum.size() == 1)) {
    choice.estimated_error = own_check;
    choice.error_basis += "; FRESNEL's own landing check and exact spot checks";
    out.choice = choice;
  }
  // A WDF still says when its own estimate is over the tolerance (FRESNEL's
  // landing check speaks for FRESNEL).
  if (scene.method == Method::kWdf && choice.estimated_error > scene.tolerance) {
    out.warnings.push_back({WarningCode::kNonParaxial,
                            "the WDF's estimated error " + FormatNumber(choice.estimated_error) +
                                " (" + choice.error_basis + ") is over the tolerance " +
                                FormatNumber(scene.tolerance) +
                                (scene.mapping == RayMapping::kParaxial
                                     ? ": use the exact ray map, or set method to "
                                       "ANGULAR_SPECTRUM"
                                     : ": set method to ANGULAR_SPECTRUM or RAYLEIGH_SOMMERFELD")});
  }
  AddColour(scene.spectrum, &out);
  return out;
}

// An unbounded periodic grating under a plane wave: its orders, exactly,
// on any sensor (periodic.h).
StatusOr<LineRender> RenderPeriodic(const LineScene& scene, const Transmittance& t,
                                    const LineRenderOptions& options) {
  FRINGE_RETURN_IF_ERROR(ValidateSource(scene.source));
  const auto* wave = std::get_if<PlaneWave>(&scene.source);
  if (wave == nullptr) {
    return UnimplementedError(
        "grating." + t.KindName() +
        " is unbounded (width 0): rendered under a plane wave, whose field it leaves periodic; "
        "under another source give the grating a width");
  }
  if (!scene.elements.empty()) {
    return UnimplementedError("grating." + t.KindName() +
                              " is unbounded (width 0): elements after it are not rendered yet; "
                              "give the grating a width");
  }
  if (!std::isfinite(scene.distance) || scene.distance <= 0) {
    return InvalidArgumentError("distance must be > 0, got " + FormatNumber(scene.distance));
  }
  if (scene.spectrum.size() == 0) return InvalidArgumentError("spectrum must hold a wavelength");
  LineRender out;
  out.choice = PeriodicChoice(scene, t);
  const Method method = out.choice.method;
  const bool exact = method == Method::kAngularSpectrum || method == Method::kRayleighSommerfeld;
  const double sine = std::sin(wave->angle_x);
  if (options.plan_only) {
    // Each propagating order onto each pixel, twice for a paraxial method
    // (measured against the exact sum).
    const double orders = 2 * std::floor(t.PeriodX() / scene.spectrum.wavelengths.front()) + 1;
    out.predicted_seconds =
        (exact ? 1 : 2) * scene.spectrum.size() * orders * scene.sensor.n * kOrderTerm;
    out.predicted_bytes = 16.0 * scene.sensor.n;
    out.choice.error_basis =
        "measured at render: the orders' coefficients' aliasing (a period's cell averages at n "
        "and n/2 samples)" +
        std::string(exact ? "" : ", and the method against the exact sum of the same orders");
    return out;
  }
  out.intensity.assign(static_cast<std::size_t>(scene.sensor.n), 0.0);
  double error = 0, max_sine = 0;
  for (int i = 0; i < scene.spectrum.size(); ++i) {
    const double lambda = scene.spectrum.wavelengths[static_cast<std::size_t>(i)];
    FRINGE_ASSIGN_OR_RETURN(
        PeriodicLine line, RenderPeriodicLine(t, sine, lambda, scene.distance, scene.sensor, method,
                                              scene.mapping, options.max_samples));
    double e = line.coefficient_error;
    if (!exact) {
      // The paraxial methods are measured against the exact sum of the
      // same orders, which costs as little.
      FRINGE_ASSIGN_OR_RETURN(
          const PeriodicLine truth,
          RenderPeriodicLine(t, sine, lambda, scene.distance, scene.sensor,
                             Method::kAngularSpectrum, scene.mapping, options.max_samples));
      e += RelativeL2(line.intensity, truth.intensity);
    }
    error = std::max(error, e);
    max_sine = std::max(max_sine, line.max_direction_sine);
    out.grating_grid = Grid1D{line.samples_per_period, t.PeriodX() / line.samples_per_period,
                              -0.5 * t.PeriodX() + 0.5 * t.PeriodX() / line.samples_per_period};
    MergeWarnings(std::move(line.warnings), &out.warnings);
    const double weight = scene.spectrum.weights[static_cast<std::size_t>(i)];
    for (std::size_t j = 0; j < out.intensity.size(); ++j) {
      out.intensity[j] += weight * line.intensity[j];
    }
    out.spectral.push_back(std::move(line.intensity));
  }
  out.choice.estimated_error = error;
  out.choice.max_direction_sine = max_sine;
  out.choice.error_basis =
      exact
          ? "the exact sum of the orders; their coefficients' aliasing (one period's cell "
            "averages at n and n/2 samples)"
          : std::string("measured against the exact sum of the same orders (") +
                MethodName(method) + " against ANGULAR_SPECTRUM), plus the coefficients' aliasing";
  if (!exact && error > scene.tolerance) {
    out.warnings.push_back(
        {WarningCode::kNonParaxial, std::string(MethodName(method)) + " is " + FormatNumber(error) +
                                        " off the exact sum of the orders, over the tolerance " +
                                        FormatNumber(scene.tolerance) +
                                        ": use ANGULAR_SPECTRUM (or AUTO)"});
  }
  AddColour(scene.spectrum, &out);
  return out;
}

}  // namespace

StatusOr<LineRender> RenderLine(const LineScene& scene, const LineRenderOptions& options) {
  if (StatusOr<std::unique_ptr<Transmittance>> t = MakeTransmittance(scene.grating);
      t.ok() && IsUnboundedPeriodic(**t)) {
    return RenderPeriodic(scene, **t, options);
  }
  FRINGE_ASSIGN_OR_RETURN(LineRender r, RenderLineOnce(scene, options));
  // AUTO never returns a paraxial result its own solver flags: FRESNEL's
  // landing-error estimate over the sensor (paraxial_error.h) outranks AUTO's
  // estimate (which looks only at the grating's main directions).
  bool flagged = HasWarning(r.warnings, WarningCode::kNonParaxial);
  if (!flagged || r.choice.method != Method::kFresnel) return r;
  StatusOr<std::unique_ptr<Transmittance>> t = MakeTransmittance(scene.grating);
  // Where only the sum over the spectrum is output, it is what must meet the
  // tolerance: each wavelength's displaced fringes wash out in it (white
  // light on a grating: planes 0.8-2.4 % off, their sum 0.23 %).
  if (scene.sum_is_output && r.spectral.size() > 1 && scene.sensor.n >= 8) {
    const double e =
        t.ok() ? ParaxialLandingError(r.intensity, scene.sensor, (*t)->HalfWidthX(), scene.distance)
               : HUGE_VAL;
    if (e <= scene.tolerance) {
      std::erase_if(r.warnings,
                    [](const Warning& w) { return w.code == WarningCode::kNonParaxial; });
      r.choice.estimated_error = std::max(r.choice.estimated_error, e);
      r.choice.error_basis = "FRESNEL's landing error on the spectral sum (paraxial_error.h)";
      r.choice.reason +=
          "; its single-wavelength planes are over the tolerance, but their sum, "
          "the output, is estimated at " +
          FormatNumber(e);
      flagged = false;
    }
  }
  if (scene.method == Method::kAuto && flagged && scene.elements.empty()) {
    LineScene exact = scene;
    const bool direct = t.ok() && UseDirectSum(r.grating_grid, scene.sensor, (*t)->HalfWidthX(),
                                               r.choice.max_direction_sine, scene.distance,
                                               scene.spectrum.wavelengths.front());
    exact.method = direct ? Method::kRayleighSommerfeld : Method::kAngularSpectrum;
    StatusOr<LineRender> again = RenderLineOnce(exact, options);
    if (again.ok()) {
      again->choice = r.choice;
      again->choice.method = exact.method;
      again->choice.estimated_error = 1e-3 + again->source_error;
      again->choice.error_basis = kExactBasis;
      if (again->source_error > 0) again->choice.error_basis += "; plus the extended source's rule";
      again->choice.reason += std::string(
                                  "; but FRESNEL's own landing-error estimate "
                                  "over the sensor flagged it, so re-rendered by ") +
                              MethodName(exact.method);
      return again;
    }
  }
  return r;
}

}  // namespace fringe
