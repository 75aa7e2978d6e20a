#include "fringe/render/render.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fringe/base/format.h"
#include "fringe/base/relative_l2.h"
#include "fringe/base/scratch_pool.h"
#include "fringe/planning/auto_sampling.h"
#include "fringe/planning/decision_tape.h"
#include "fringe/planning/regime.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/separable_render.h"
#include "fringe/scene/colour.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/profile.h"
#include "fringe/scene/spectrum.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/angular_spectrum.h"
#include "fringe/wave/fresnel.h"
#include "fringe/wave/periodic.h"
#include "fringe/wave/propagation_internal.h"
#include "fringe/wave/ray_matrix.h"
#include "fringe/wave/rayleigh_sommerfeld.h"

namespace fringe {
std::vector<double> FreeAxisFactor(const SourceDesc& s, double lambda, double length,
                                   const Grid1D& axis) {
  std::vector<double> f(static_cast<std::size_t>(axis.n), 1.0);
  double d = 0;
  if (const auto* p = std::get_if<PointSource>(&s)) d = p->distance;
  if (const auto* e = std::get_if<ExtendedSource>(&s)) d = e->distance;
  if (d > 0) std::fill(f.begin(), f.end(), d / (d + length));
  if (const auto* g = std::get_if<GaussianBeam>(&s)) {
    const double zr = std::numbers::pi * g->waist * g->waist / lambda;
    auto radius = [&](double q) { return g->waist * std::sqrt(1 + (q / zr) * (q / zr)); };
    const double w0 = radius(g->waist_distance), w = radius(g->waist_distance + length);
    for (int j = 0; j < axis.n; ++j) {
      const double y = axis.at(j);
      f[static_cast<std::size_t>(j)] = w0 / w * std::exp(-2 * y * y / (w * w));
    }
  }
  return f;
}

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kMaxPixelsPerAxis = 16384;
constexpr int kIntegrateFactor = 4;       // sub-samples per pixel and axis for sensor.integrate
constexpr int kMinWavelengthsToThin = 8;  // AUTO tries fewer wavelengths from here on
constexpr int kThinStep = 4;              // every 4th wavelength, then interpolation
// What the exact solvers report for their sampling before any check.
constexpr double kExactNominalError = 1e-3;
// A dry run's rates, single-threaded seconds (line_render.cc's PredictCosts
// for the line solvers): a chirp-z or transform per S log2 S of its size S,
// a 2D transform's per W log2 W of its window W, a pixel's sum of a part,
// a direct sum's term, a flop of the low-rank WDF's sums and making.
constexpr double kChirpWork = 8e-9, kFft2DWork = 4e-9, kPixelWork = 5e-9, kDirectTerm2D = 2.5e-8,
                 kFlop = 3e-10;
constexpr long long kConvergenceCheckPixels = 64;  // the whole image checked at or below
constexpr int kMaxRefinements = 3;

Status CheckAxis(int pixels, double extent, const char* pixels_name, const char* extent_name,
                 bool need_extent) {
  if (pixels < 1 || pixels > kMaxPixelsPerAxis) {
    return InvalidArgumentError(std::string("sensor.") + pixels_name + " must be 1.." +
                                std::to_string(kMaxPixelsPerAxis) + ", got " +
                                std::to_string(pixels));
  }
  if (need_extent && (!std::isfinite(extent) || extent <= 0 || extent > 10)) {
    return InvalidArgumentError(std::string("sensor.") + extent_name +
                                " must be > 0 and <= 10 m, got " + FormatNumber(extent));
  }
  return OkStatus();
}

// Sample positions along one sensor axis (increasing), oversampled when the
// sensor integrates over its pixels.
Grid1D AxisGrid(int pixels, double extent, bool integrate) {
  const int k = integrate ? kIntegrateFactor : 1;
  const double pitch = (extent > 0 ? extent : 1e-6) / pixels;
  return Grid1D::Symmetric(pixels * k, pitch / k);
}

// The scene with x and y exchanged, for kinds whose transposition is a kind.
std::optional<GratingDesc> Transposed(const GratingDesc& g) {
  auto swap_orientation = [](Orientation o) {
    return o == Orientation::kX ? Orientation::kY
                                : (o == Orientation::kY ? Orientation::kX : Orientation::kXY);
  };
  if (const auto* r = std::get_if<RectAperture>(&g)) return RectAperture{r->height, r->width};
  if (const auto* a = std::get_if<AmplitudeGrating>(&g)) {
    AmplitudeGrating t = *a;
    std::swap(t.width, t.height);
    t.orientation = swap_orientation(a->orientation);
    return t;
  }
  if (const auto* p = std::get_if<PhaseGrating>(&g)) {
    PhaseGrating t = *p;
    std::swap(t.width, t.height);
    t.orientation = swap_orientation(p->orientation);
    return t;
  }
  return std::nullopt;
}

// The grating's period along y (0 where it is not periodic along y).
double PeriodAlongY(const GratingDesc& g) {
  if (const std::optional<GratingDesc> turned = Transposed(g)) {
    if (StatusOr<std::unique_ptr<Transmittance>> t = MakeTransmittance(*turned); t.ok()) {
      return (*t)->PeriodX();
    }
  }
  return 0.0;
}

SourceDesc Transposed(const SourceDesc& s) {
  if (const auto* p = std::get_if<PlaneWave>(&s)) return PlaneWave{p->angle_y, p->angle_x};
  if (const auto* p = std::get_if<PointSource>(&s)) return PointSource{p->y, p->x, p->distance};
  return s;
}

// Coherent sources whose field is a product f(x) g(y).
bool IsSeparableSource(const SourceDesc& s) {
  return std::holds_alternative<PlaneWave>(s) || std::holds_alternative<PointSource>(s) ||
         std::holds_alternative<GaussianBeam>(s);
}

// The total length of the system (for the free axis of a 1D scene).
double PathLength(const std::vector<ElementDesc>& elements, double distance) {
  double length = distance;
  for (const ElementDesc& e : elements) {
    if (const auto* p = std::get_if<PropagateElement>(&e)) length += p->distance;
    if (const auto* g = std::get_if<GrinElement>(&e)) length += g->length;
  }
  return length;
}

// How demanding a method is, for combining the x and y choices of a 2D scene.
int Rank(Method m) {
  switch (m) {
    case Method::kFraunhofer:
      return 0;
    case Method::kWdf:
      return 1;
    case Method::kFresnel:
      return 2;
    default:
      return 3;
  }
}

bool IsParaxialSeparable(Method m) {
  return m == Method::kWdf || m == Method::kFresnel || m == Method::kFraunhofer;
}

// Spectral planes on the sensor's sample grid (iy * nx + ix, iy upwards).
struct Planes {
  Grid1D x, y;
  std::vector<std::vector<double>> spectral;
};

void Progress(const RenderOptions& o, const std::string& stage, double fraction) {
  if (o.progress) o.progress(stage, fraction);
}

// Whether the scene gives its own sampling: a method asked for by name with
// samplingFactor given (or other than 1), taken as given (convergence
// studies) rather than sampled by the ladder.
bool SamplingGiven(const SceneDesc& s) {
  return s.method != Method::kAuto && (s.sampling_factor_given || s.sampling_factor != 1.0);
}

// A dry run's record of one pass (RenderOptions::plan).
void Plan(const RenderOptions& o, PlannedPass pass) {
  if (o.plan != nullptr) o.plan->push_back(std::move(pass));
}

void TakeChoice(const MethodChoice& c, RenderDiagnostics* d) {
  d->method = c.method;
  d->reason = c.reason;
  d->fresnel_number = std::max(d->fresnel_number, c.fresnel_number);
  d->max_angle = std::max(d->max_angle, std::asin(std::min(1.0, c.max_direction_sine)));
  d->estimated_error = std::max(d->estimated_error, c.estimated_error);
  if (!c.error_basis.empty()) d->error_basis = c.error_basis;
}

// A product's error from its lines': for I = Ix Iy with each factor off by
// a relative L2 e, ||Ix' Iy' - Ix Iy|| / ||Ix Iy|| <= ex + ey + ex ey (the
// factors' norms multiply).
double ProductOfLinesError(double ex, double ey) { return ex + ey + ex * ey; }

// A product's two lines' choices, taken as TakeChoice takes one, their
// errors summed (ProductOfLinesError), where the larger of the two had been
// kept. The estimate already taken (AUTO's 2D paraxial estimate) stays
// where it is larger.
void TakeProductChoice(const MethodChoice& x, const MethodChoice& y, RenderDiagnostics* d) {
  const double before = d->estimated_error;
  const std::string before_basis = d->error_basis;
  TakeChoice(x, d);
  TakeChoice(y, d);
  const double sum = ProductOfLinesError(x.estimated_error, y.estimated_error);
  if (before >= sum) {
    d->estimated_error = before;
    if (!before_basis.empty()) {
      d->error_basis = before_basis;
      return;
    }
  }
  d->estimated_error = std::max(before, sum);
  d->error_basis =
      (x.error_basis == y.error_basis ? "each line: " + x.error_basis
                                      : "x: " + x.error_basis + "; y: " + y.error_basis) +
      "; the product's the sum of its lines' (ex + ey + ex ey)";
}

void TakeLine(const LineRender& r, RenderDiagnostics* d, bool along_y) {
  (along_y ? d->grating_samples_y : d->grating_samples_x) = r.grating_grid.n;
  (along_y ? d->grating_pitch_y : d->grating_pitch_x) = r.grating_grid.pitch;
  d->achromatic_wdf = r.achromatic_wdf;
  d->landing_checked = d->landing_checked || r.landing_checked;
  d->wdf_bytes = std::max(d->wdf_bytes, r.wdf_bytes);
  d->wdf_rows_per_block = std::max(d->wdf_rows_per_block, r.wdf_rows_per_block);
  d->coherent_components = std::max(d->coherent_components, r.coherent_components);
  d->most_negative = std::min(d->most_negative, r.most_negative);
  d->source_error = std::max(d->source_error, r.source_error);
  d->band_error = std::max(d->band_error, r.band_error);
  MergeWarnings(r.warnings, &d->warnings);
  d->store_uses.insert(d->store_uses.end(), r.store_uses.begin(), r.store_uses.end());
}

LineRenderOptions LineOptions(const RenderOptions& o) {
  LineRenderOptions lo{o.threads, o.limits.max_grating_samples, o.limits.max_wdf_bytes, o.store,
                       o.cancel};
  lo.plan_only = o.plan != nullptr;
  lo.comparison = o.comparison;
  lo.decisions = o.decisions;
  return lo;
}

PlannedPass LinePass(const SceneDesc& s, const LineRender& r, int wavelengths, bool along_y) {
  PlannedPass p;
  p.what = std::string("a line render along ") + (along_y ? "y" : "x");
  p.method = r.choice.method;
  p.sampling_factor = s.sampling_factor;
  (along_y ? p.samples_y : p.samples_x) = r.grating_grid.n;
  p.wavelengths = wavelengths;
  p.components = r.coherent_components;
  p.seconds = r.predicted_seconds;
  p.bytes = r.predicted_bytes;
  return p;
}

LineScene LineOf(const SceneDesc& s, const GratingDesc& g, const SourceDesc& src,
                 const Spectrum& spectrum, const Grid1D& axis, Method method) {
  return LineScene{.grating = g,
                   .source = src,
                   .elements = s.elements,
                   .spectrum = spectrum,
                   .distance = s.distance,
                   .sensor = axis,
                   .method = method,
                   .tolerance = s.tolerance,
                   .sampling_factor = s.sampling_factor,
                   .sum_is_output = s.output == OutputKind::kIntensity,
                   .paraxial_preference = s.paraxial_preference};
}

// 1D along x (or, transposed, along y): one line render times the free axis.
StatusOr<Planes> RenderOneDimensional(const SceneDesc& s, const GratingDesc& g, bool along_y,
                                      const Spectrum& spectrum, Planes planes,
                                      const RenderOptions& o, RenderDiagnostics* d) {
  const Grid1D& axis = along_y ? planes.y : planes.x;
  const Grid1D& free = along_y ? planes.x : planes.y;
  const SourceDesc src = along_y ? Transposed(s.source) : s.source;
  LineScene line = LineOf(s, g, src, spectrum, axis, s.method);
  LineRenderOptions lo = LineOptions(o);
  if (o.progress) lo.progress = [&o](double f) { Progress(o, "render", f); };
  FRINGE_ASSIGN_OR_RETURN(LineRender r, RenderLine(line, lo));
  TakeChoice(r.choice, d);
  TakeLine(r, d, along_y);
  if (o.plan != nullptr) {
    Plan(o, LinePass(s, r, spectrum.size(), along_y));
    return planes;
  }
  const double length = PathLength(s.elements, s.distance);
  for (int i = 0; i < spectrum.size(); ++i) {
    const std::vector<double> f =
        FreeAxisFactor(src, spectrum.wavelengths[static_cast<std::size_t>(i)], length, free);
    std::vector<double> plane = TakeDoubles(static_cast<std::size_t>(planes.x.n) * planes.y.n);
    for (int iy = 0; iy < planes.y.n; ++iy) {
      for (int ix = 0; ix < planes.x.n; ++ix) {
        const int a = along_y ? iy : ix, b = along_y ? ix : iy;
        plane[static_cast<std::size_t>(iy) * planes.x.n + ix] =
            r.spectral[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)] *
            f[static_cast<std::size_t>(b)];
      }
    }
    planes.spectral.push_back(std::move(plane));
  }
  return planes;
}

// A product of paraxial line renders is the 2D paraxial result; the 2D
// kernel's cross term, k (x - xi)^2 (y - eta)^2 / (4 z^3), is in no line's
// own check. Where the exact 2D sum over every pixel is cheap it is
// compared with the product, at the line renders' own grids, for each
// wavelength while the terms last: a crossed grating under a point source
// at N = 0.042 had been 0.012 off, its lines' checks 0.0034 (a seeded
// battery). Free space only (the sources a product takes are coherent).
constexpr double kProductCheckTerms = 1e6;

double ProductCheckTerms(const Grid1D& gx, const Grid1D& gy, const Planes& planes) {
  return static_cast<double>(gx.n) * gy.n * planes.x.n * planes.y.n;
}

// The grating the product's 2D check sums, or null where the check does
// not apply: scenes with elements, more than kProductCheckTerms terms, or a
// grating unbounded along an axis (its line is one period's orders, which
// no finite exact sum stands for).
std::unique_ptr<Transmittance> ProductCheckGrating(const SceneDesc& s, const Grid1D& gx,
                                                   const Grid1D& gy, const Planes& planes) {
  if (!s.elements.empty() || ProductCheckTerms(gx, gy, planes) > kProductCheckTerms) return {};
  StatusOr<std::unique_ptr<Transmittance>> t = MakeTransmittance(s.grating);
  if (!t.ok() || !std::isfinite((*t)->HalfWidthX()) || !std::isfinite((*t)->HalfWidthY())) return {};
  return std::move(*t);
}

// The wavelengths the 2D check sums while its terms last.
int ProductCheckWavelengths(const Grid1D& gx, const Grid1D& gy, const Spectrum& spectrum,
                            const Planes& planes) {
  return static_cast<int>(std::min<double>(
      spectrum.size(), std::floor(kProductCheckTerms / ProductCheckTerms(gx, gy, planes))));
}

Status CheckProductIn2D(const SceneDesc& s, const Grid1D& gx, const Grid1D& gy,
                        const Spectrum& spectrum, const Planes& planes, const RenderOptions& o,
                        RenderDiagnostics* d) {
  // (Not in a ladder's comparison render, whose pixels alone are read.)
  if (o.comparison) return OkStatus();
  const std::unique_ptr<Transmittance> t = ProductCheckGrating(s, gx, gy, planes);
  if (t == nullptr) return OkStatus();
  const Grid2D grid{gx, gy}, sensor{planes.x, planes.y};
  const double max_lag = std::hypot(gx.extent(), gy.extent());
  double worst = 0;
  for (int i = 0; i < ProductCheckWavelengths(gx, gy, spectrum, planes); ++i) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    StatusOr<Intensity2D> exact = PropagateIntensity(
        Method::kRayleighSommerfeld, t->Sample(grid, lambda), s.source, s.distance, lambda,
        sensor, max_lag, {.threads = o.threads, .tolerance = s.tolerance});
    if (!exact.ok()) return OkStatus();  // (the check is not the render's to fail)
    worst = std::max(worst, RelativeL2(planes.spectral[static_cast<std::size_t>(i)], exact->values));
  }
  // (Said where it is within the estimate too: what was measured. Once: a
  // held-out render's second subset keeps the first's words.)
  const std::string said = "; the product of line renders against an exact 2D sum on every pixel";
  if (d->error_basis.find(said) == std::string::npos) {
    d->error_basis +=
        said + " (" + FormatNumber(worst, 2) + (worst > d->estimated_error ? ")" : ", within it)");
  }
  d->estimated_error = std::max(d->estimated_error, worst);
  if (worst > s.tolerance && !HasWarning(d->warnings, WarningCode::kNonParaxial)) {
    d->warnings.push_back(
        {WarningCode::kNonParaxial,
         "the product of line renders is " + FormatNumber(worst, 2) +
             " off an exact 2D sum on every pixel (the 2D kernel's cross term, which no product "
             "holds), over the tolerance " +
             FormatNumber(s.tolerance) +
             ": set method to ANGULAR_SPECTRUM or RAYLEIGH_SOMMERFELD (exact), or AUTO"});
  }
  return OkStatus();
}

// Whether a product's lines go by the line ladder (ProductLine): wave
// solvers' lines, where the scene does not give its sampling, and not on a
// few pixels, where the whole image is checked (RenderSceneSampled).
// (Nor a line of an unbounded periodic factor: its orders, exactly, take
// no sampling factor.)
bool ProductLadderApplies(const SceneDesc& s, const LineScene& line, Method line_method) {
  if (SamplingGiven(s) || line_method == Method::kWdf || line_method == Method::kFraunhofer ||
      static_cast<long long>(s.sensor.pixels_x) * s.sensor.pixels_y <= kConvergenceCheckPixels) {
    return false;
  }
  const StatusOr<std::unique_ptr<Transmittance>> t = MakeTransmittance(line.grating);
  return t.ok() && !IsUnboundedPeriodic(**t);
}

// A product's line, by the line ladder (ConvergeSampling with its offset
// check) as a 1D scene's line is: line renders are cheap (a FRESNEL line of
// 2048 pixels: under a millisecond, unless its own check sums), and
// without it a FRESNEL product had had no check of its sampling at all (a
// 1 mm square at 10 cm asked for 1e-4 had come back 1.43e-4 off its closed
// form, unwarned). Not the WDF (a doubled sampling quadruples its phase
// space) nor FRAUNHOFER.
StatusOr<LineRender> ProductLine(const SceneDesc& s, const LineScene& line,
                                 const RenderOptions& o) {
  const LineRenderOptions lo = LineOptions(o);
  FRINGE_ASSIGN_OR_RETURN(LineRender first, RenderLine(line, lo));
  const Method method = first.choice.method;
  if (o.plan != nullptr || !ProductLadderApplies(s, line, method) || first.intensity.empty()) {
    return first;
  }
  // The line as an image of its spectral planes, for the ladder to compare.
  auto image_of = [](const LineRender& r) {
    RenderedImage img;
    img.width = static_cast<int>(r.intensity.size());
    img.height = static_cast<int>(r.spectral.size());  // (a rendered line has its planes)
    for (const std::vector<double>& plane : r.spectral)
      img.pixels.insert(img.pixels.end(), plane.begin(), plane.end());
    img.diagnostics.method = r.choice.method;
    img.diagnostics.reason = r.choice.reason;
    img.diagnostics.estimated_error = r.choice.estimated_error;
    img.diagnostics.error_basis = r.choice.error_basis;
    img.diagnostics.grating_samples_x = r.grating_grid.n;
    img.diagnostics.grating_pitch_x = r.grating_grid.pitch;
    return img;
  };
  std::vector<LineRender> made;
  made.push_back(first);
  SceneDesc at_line = s;
  at_line.sampling_factor = line.sampling_factor;
  // Each line is held to e with 2e + e^2 = the tolerance (about half of
  // it): the product's error is the sum of its lines' (TakeProductChoice).
  at_line.tolerance = std::sqrt(1 + s.tolerance) - 1;
  const RenderAt render = [&](const SceneDesc& at, RenderRole role) -> StatusOr<RenderedImage> {
    LineScene l = line;
    l.method = method;
    l.sampling_factor = at.sampling_factor;
    LineRenderOptions as = lo;
    as.comparison = IsComparison(lo.comparison, role);
    FRINGE_ASSIGN_OR_RETURN(LineRender r, RenderLine(l, as));
    made.push_back(std::move(r));
    return image_of(made.back());
  };
  FRINGE_ASSIGN_OR_RETURN(
      const RenderedImage checked,
      ConvergeSampling(at_line, image_of(first), kMaxRefinements,
                       "a product's line, so its sampling is checked against half of it", render,
                       {.offset = true}));
  // The line the ladder kept: the first, or its last doubling.
  std::size_t k = 0;
  for (std::size_t i = 0; i < made.size(); ++i) {
    if (made[i].grating_grid.pitch == checked.diagnostics.grating_pitch_x &&
        made[i].grating_grid.n == checked.diagnostics.grating_samples_x) {
      k = i;
    }
  }
  LineRender kept = std::move(made[k]);
  kept.choice.reason = checked.diagnostics.reason;
  kept.choice.estimated_error = checked.diagnostics.estimated_error;
  kept.choice.error_basis = checked.diagnostics.error_basis;
  MergeWarnings(std::vector<Warning>(checked.diagnostics.warnings), &kept.warnings);
  return kept;
}

// A separable t under a separable source, paraxially: I = Ix(x) Iy(y).
StatusOr<Planes> RenderProduct(const SceneDesc& s, const GratingDesc& gy, const Spectrum& spectrum,
                               Method method, Planes planes, const RenderOptions& o,
                               RenderDiagnostics* d) {
  const LineScene lx = LineOf(s, s.grating, s.source, spectrum, planes.x, method),
                  ly = LineOf(s, gy, Transposed(s.source), spectrum, planes.y, method);
  FRINGE_ASSIGN_OR_RETURN(LineRender rx, ProductLine(s, lx, o));
  Progress(o, "render", 0.5);
  FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
  FRINGE_ASSIGN_OR_RETURN(LineRender ry, ProductLine(s, ly, o));
  TakeLine(rx, d, false);
  TakeLine(ry, d, true);
  // The lines were asked for `method`, so they say "as requested"; AUTO's
  // reason for choosing it (already in d) is the one to keep.
  const std::string reason = d->reason;
  TakeProductChoice(rx.choice, ry.choice, d);
  if (s.method == Method::kAuto && !reason.empty()) d->reason = reason;
  if (o.plan != nullptr) {
    PlannedPass p = LinePass(s, rx, spectrum.size(), false);
    const PlannedPass py = LinePass(s, ry, spectrum.size(), true);
    p.what = "two line renders (x and y) multiplied";
    p.samples_y = py.samples_y;
    p.components = std::max(p.components, py.components);
    // (The line ladder's comparisons at half and 3/4 of the sampling, where
    // it runs: without FRESNEL's own check.)
    auto laddered = [&](const LineScene& line, const LineRender& r, double seconds) {
      return ProductLadderApplies(s, line, r.choice.method)
                 ? seconds + (seconds - r.predicted_check_seconds) * (0.5 + 0.75)
                 : seconds;
    };
    p.seconds = laddered(lx, rx, p.seconds) + laddered(ly, ry, py.seconds);
    const Grid1D &rgx = rx.grating_grid, &rgy = ry.grating_grid;
    if (!o.comparison && ProductCheckGrating(s, rgx, rgy, planes) != nullptr) {
      p.seconds += kDirectTerm2D * ProductCheckTerms(rgx, rgy, planes) *
                   ProductCheckWavelengths(rgx, rgy, spectrum, planes);
    }
    p.bytes = std::max(p.bytes, py.bytes);
    Plan(o, p);
    return planes;
  }
  // Each 1D factor is normalised as a line source; their product is the 2D one.
  for (int i = 0; i < spectrum.size(); ++i) {
    const auto& fx = rx.spectral[static_cast<std::size_t>(i)];
    const auto& fy = ry.spectral[static_cast<std::size_t>(i)];
    std::vector<double> plane = TakeDoubles(static_cast<std::size_t>(planes.x.n) * planes.y.n);
    for (int iy = 0; iy < planes.y.n; ++iy)
      for (int ix = 0; ix < planes.x.n; ++ix)
        plane[static_cast<std::size_t>(iy) * planes.x.n + ix] =
            fx[static_cast<std::size_t>(ix)] * fy[static_cast<std::size_t>(iy)];
    planes.spectral.push_back(std::move(plane));
  }
  FRINGE_RETURN_IF_ERROR(
      CheckProductIn2D(s, rx.grating_grid, ry.grating_grid, spectrum, planes, o, d));
  return planes;
}

// t = a(x) b(y) unbounded and periodic along one axis, bounded along the
// other, under a plane wave, exactly (ANGULAR_SPECTRUM or
// RAYLEIGH_SOMMERFELD): per wavelength, each diffraction order of the
// periodic factor carries the bounded one as a line propagated at the
// order's effective wavelength (periodic.h, RenderPeriodicStrip).
StatusOr<Planes> RenderStrip(const SceneDesc& s, bool periodic_along_y, const Spectrum& spectrum,
                             Method method, Planes planes, const RenderOptions& o,
                             RenderDiagnostics* d) {
  const std::optional<GratingDesc> turned = Transposed(s.grating);
  if (!turned) return InternalError("a separable grating without its transpose");
  FRINGE_ASSIGN_OR_RETURN(const auto tp, MakeTransmittance(periodic_along_y ? *turned : s.grating));
  FRINGE_ASSIGN_OR_RETURN(const auto tb, MakeTransmittance(periodic_along_y ? s.grating : *turned));
  const auto& wave = std::get<PlaneWave>(s.source);
  const double sine_p = std::sin(periodic_along_y ? wave.angle_y : wave.angle_x);
  const double sine_b = std::sin(periodic_along_y ? wave.angle_x : wave.angle_y);
  const Grid1D& along = periodic_along_y ? planes.y : planes.x;
  const Grid1D& across = periodic_along_y ? planes.x : planes.y;
  const double lambda_min = spectrum.wavelengths.front(), lambda_max = spectrum.wavelengths.back();
  const double floor = LineBandFloor(*tb);
  FRINGE_ASSIGN_OR_RETURN(
      const Grid1D grid,
      ChooseRenderGrid(tb->HalfWidthX(), across, s.distance, sine_b, lambda_min, lambda_max, floor,
                       false, o.limits.max_grating_samples, s.sampling_factor));
  (periodic_along_y ? d->grating_samples_x : d->grating_samples_y) = grid.n;
  (periodic_along_y ? d->grating_pitch_x : d->grating_pitch_y) = grid.pitch;
  if (o.plan != nullptr) {
    d->method = method;
    d->estimated_error = std::max(d->estimated_error, kExactNominalError);
    d->error_basis = "sampling only: each order's exact line propagation (scalar theory)";
    // Each propagating order: a line of `across` (a chirp-z's work) onto the sensor.
    const double orders = 2 * std::floor(tp->PeriodX() / lambda_min) + 1;
    const double fft = NextFftSize(grid.n + across.n);
    PlannedPass p;
    p.what = "the periodic axis's orders, each an exact line render of the other axis";
    p.method = method;
    p.sampling_factor = s.sampling_factor;
    (periodic_along_y ? p.samples_x : p.samples_y) = grid.n;
    p.wavelengths = spectrum.size();
    p.seconds =
        spectrum.size() * orders *
        (kChirpWork * fft * std::log2(fft) + kPixelWork * static_cast<double>(along.n) * across.n);
    p.bytes = 16.0 * static_cast<double>(along.n) * across.n;
    Plan(o, p);
    return planes;
  }
  double coefficient_error = 0, evanescent = 0, sine = 0;
  for (int i = 0; i < spectrum.size(); ++i) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
    Progress(o, "render", static_cast<double>(i) / spectrum.size());
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    Field1D b = SampleX(*tb, grid, lambda);
    for (int j = 0; j < grid.n; ++j)
      b.values[j] *= std::polar(1.0, 2 * kPi * sine_b * grid.at(j) / lambda);
    FRINGE_ASSIGN_OR_RETURN(
        PeriodicStrip strip,
        RenderPeriodicStrip(*tp, b, sine_p, lambda, s.distance, along, across, method,
                            {.threads = o.threads, .tolerance = s.tolerance},
                            o.limits.max_grating_samples));
    MergeWarnings(std::move(strip.warnings), &d->warnings);
    (periodic_along_y ? d->grating_samples_y : d->grating_samples_x) = strip.samples_per_period;
    (periodic_along_y ? d->grating_pitch_y : d->grating_pitch_x) =
        tp->PeriodX() / std::max(1, strip.samples_per_period);
    coefficient_error = std::max(coefficient_error, strip.coefficient_error);
    evanescent = std::max(evanescent, strip.evanescent_share);
    sine = std::max(sine, strip.max_direction_sine);
    std::vector<double> plane(static_cast<std::size_t>(planes.x.n) * planes.y.n);
    for (int j = 0; j < across.n; ++j) {
      for (int k = 0; k < along.n; ++k) {
        const std::size_t at = periodic_along_y ? static_cast<std::size_t>(k) * planes.x.n + j
                                                : static_cast<std::size_t>(j) * planes.x.n + k;
        plane[at] = strip.intensity[static_cast<std::size_t>(j) * along.n + k];
      }
    }
    planes.spectral.push_back(std::move(plane));
  }
  d->method = method;
  d->estimated_error =
      std::max(d->estimated_error, 1e-3 + coefficient_error + std::sqrt(evanescent));
  d->error_basis =
      "sampling only: each order's exact line propagation (scalar theory), the orders' "
      "coefficients from a period's cell averages (" +
      FormatNumber(coefficient_error, 2) + ")" +
      (evanescent > 0 ? ", and the evanescent orders left out (" + FormatNumber(evanescent, 2) + ")"
                      : std::string());
  // The steepest direction: the steepest order along the periodic axis with
  // the wave's tilt along the other.
  d->max_angle =
      std::max(d->max_angle, std::asin(std::min(1.0, std::sqrt(sine * sine + sine_b * sine_b))));
  return planes;
}

// An extended source's rule adds its own error (illumination.h).
void AddSourceRuleError(double source_error, RenderDiagnostics* d) {
  if (!(source_error > 0)) return;
  d->estimated_error += source_error;
  d->source_error = std::max(d->source_error, source_error);
  d->error_basis += "; plus the extended source's rule (" + std::to_string(d->coherent_components) +
                    " coherent points: its coherence 2 J1(v) / v within " +
                    FormatNumber(source_error) + ")";
}

// RenderSeparable's options for a scene: its factoring's tolerance a tenth
// of the scene's (at most 1e-3), the server's limits, and the store under
// the grating's canonical text (each part's factors and slices kept there).
SeparableRenderOptions LowRankOptions(const SceneDesc& s, const RenderOptions& o) {
  return {.tolerance = std::min(1e-3, s.tolerance / 10),
          .max_samples = o.limits.max_grating_samples,
          .threads = o.threads,
          .sampling_factor = s.sampling_factor,
          .max_bytes = static_cast<double>(o.limits.max_wdf_bytes),
          .source_tolerance = s.tolerance,
          .cancel = o.cancel,
          .store = o.store,
          .store_key = o.store != nullptr ? CanonicalGrating(s.grating) : ""};
}

// RenderSeparable's distance for a scene: its own; behind elements the
// system's free-space equivalent's |b|, its lens and conjugation set in
// `options` (EquivalentFreeSpace: the Collins integral's kernel, so the
// low-rank WDF's pairs are projected as without elements).
StatusOr<double> LowRankDistance(const SceneDesc& s, SeparableRenderOptions* options) {
  if (s.elements.empty()) return s.distance;
  FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(s.elements, s.distance));
  FRINGE_ASSIGN_OR_RETURN(const FreeSpaceEquivalent e, EquivalentFreeSpace(m));
  options->chirp = e.chirp;
  options->conjugate = e.conjugate;
  return e.distance;
}

// A low-rank t by the WDF under any source: RenderSeparable per wavelength
// (each part prepared once per scene when there is a store: a render seen
// before pays its sums only). Its estimate gains what the factoring dropped (twice the field's
// truncation in intensity) and the extended source's rule error.
StatusOr<Planes> RenderLowRank(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum,
                               Planes planes, const RenderOptions& o, RenderDiagnostics* d) {
  const Grid2D sensor{planes.x, planes.y};
  SeparableRenderOptions options = LowRankOptions(s, o);
  FRINGE_ASSIGN_OR_RETURN(const double z, LowRankDistance(s, &options));
  if (o.plan != nullptr) {
    // Its factoring is not made in a dry run: the grid and the making's
    // work are, and the sums are priced as much again (the rank is found
    // when factored).
    // A separable t under a source whose coherent parts are separable (a
    // plane wave, a point, a Gaussian beam, an extended source's points):
    // rank 1. Anything else: found when factored (0).
    const bool rank_one = t.IsSeparable() && (IsSeparableSource(s.source) ||
                                              std::holds_alternative<ExtendedSource>(s.source));
    d->rank = rank_one ? 1 : 0;
    PlannedPass p;
    p.what = "the low-rank WDF: t factored, then pairs of 1D (cross-)WDF projections";
    p.factored = true;
    p.method = Method::kWdf;
    p.sampling_factor = s.sampling_factor;
    p.wavelengths = spectrum.size();
    double source = 0, tilt = 0;
    for (int i = 0; i < spectrum.size(); ++i) {
      FRINGE_ASSIGN_OR_RETURN(
          const SeparablePlan plan,
          PlanSeparable(t, s.source, spectrum.wavelengths[static_cast<std::size_t>(i)], z, sensor,
                        options));
      p.samples_x = d->grating_samples_x = plan.grid.x.n;
      p.samples_y = d->grating_samples_y = plan.grid.y.n;
      d->grating_pitch_x = plan.grid.x.pitch;
      d->grating_pitch_y = plan.grid.y.pitch;
      p.components = d->coherent_components = plan.points;
      p.seconds += 2 * kFlop * plan.making_work;
      p.bytes = std::max(p.bytes, plan.bytes);
      source = std::max(source, plan.source_error);
      tilt = std::max(tilt, plan.shared_tilt_error);
    }
    if (tilt > 0) {
      d->estimated_error += tilt;
      d->error_basis += "; plus the source's points taken as tilts of one factoring (" +
                        FormatNumber(tilt, 2) + ")";
    }
    AddSourceRuleError(source, d);
    Plan(o, p);
    return planes;
  }
  double worst_truncation = 0, worst_source = 0, worst_tilt = 0;
  for (int i = 0; i < spectrum.size(); ++i) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
    Progress(o, "render", static_cast<double>(i) / spectrum.size());
    FRINGE_ASSIGN_OR_RETURN(
        SeparableRender r,
        RenderSeparable(t, s.source, spectrum.wavelengths[static_cast<std::size_t>(i)], z, sensor,
                        options));
    d->store_uses.insert(d->store_uses.end(), r.store_uses.begin(), r.store_uses.end());
    worst_truncation = std::max(worst_truncation, r.truncation_error);
    worst_source = std::max(worst_source, r.source_error);
    worst_tilt = std::max(worst_tilt, r.shared_tilt_error);
    d->coherent_components = r.source_parts;
    d->wdf_bytes = std::max(d->wdf_bytes, static_cast<std::size_t>(r.bytes));
    d->rank = r.rank;
    d->grating_samples_x = r.grating_grid.x.n;
    d->grating_samples_y = r.grating_grid.y.n;
    d->grating_pitch_x = r.grating_grid.x.pitch;
    d->grating_pitch_y = r.grating_grid.y.pitch;
    d->most_negative = std::min(d->most_negative, r.most_negative);
    MergeWarnings(r.warnings, &d->warnings);
    planes.spectral.push_back(std::move(r.intensity));
  }
  if (worst_truncation > 0) {
    d->estimated_error += 2 * worst_truncation;
    d->error_basis += "; plus the low-rank field's truncation (" +
                      FormatNumber(worst_truncation, 2) + ", twice in intensity)";
  }
  if (worst_tilt > 0) {
    d->estimated_error += worst_tilt;
    d->error_basis += "; plus the source's points taken as tilts of one factoring (" +
                      FormatNumber(worst_tilt, 2) + ")";
  }
  AddSourceRuleError(worst_source, d);
  return planes;
}

// A scene behind elements: the system's paraxial estimate along each axis
// (SystemChoice), the worse kept; along y by the grating's transposed
// description where it has one, else by its height (a disk, pinholes, a
// mask).
StatusOr<MethodChoice> SystemChoiceBothAxes(const SceneDesc& s, const Transmittance& t,
                                            const Spectrum& spectrum) {
  FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(s.elements, s.distance));
  const double lambda_min = spectrum.wavelengths.front(), lambda_max = spectrum.wavelengths.back();
  MethodChoice c =
      SystemChoice(t, s.source, m, lambda_min, lambda_max, s.distance, s.elements.size());
  std::optional<MethodChoice> cy;
  if (auto gy = Transposed(s.grating)) {
    if (auto ty = MakeTransmittance(*gy); ty.ok()) {
      cy = SystemChoice(**ty, Transposed(s.source), m, lambda_min, lambda_max, s.distance,
                        s.elements.size());
    }
  }
  if (!cy) {
    cy = SystemChoice(t, Transposed(s.source), m, lambda_min, lambda_max, s.distance,
                      s.elements.size(), true);
  }
  c.fresnel_number = std::max(c.fresnel_number, cy->fresnel_number);
  c.max_direction_sine = std::max(c.max_direction_sine, cy->max_direction_sine);
  c.estimated_error = std::max(c.estimated_error, cy->estimated_error);
  return c;
}

constexpr double kDirectTerms2DForAuto = 2e7;  // grating samples x sensor pixels

}  // namespace

StatusOr<Grid2D> WaveGrid2D(const SceneDesc& s, const Transmittance& t, double lambda_min,
                            double lambda_max, const Grid2D& sensor, const RenderLimits& limits) {
  // Where the light is: a beam narrower than the grating is sampled over its
  // own width (a 100 um beam in a 4 mm disk had asked for 19683^2 samples).
  const double beam =
      std::max(SampledHalfWidth(s.source, lambda_min), SampledHalfWidth(s.source, lambda_max));
  const double hx = std::min(t.HalfWidthX(), beam), hy = std::min(t.HalfWidthY(), beam);
  const double tilt = IncidentDirectionSine(s.source, lambda_max, std::max(hx, hy));
  // A grating's own first order, or an aperture's main lobe: a sensor that
  // sees only small angles had left two 4 um pinholes 25 um samples (Young's
  // visibility under a disk 0.13 off van Cittert-Zernike, silently).
  // Along each axis its own: a period's first order; a separable kind's
  // factor (a rectangle's side: the feature is the whole width, 1 / half);
  // else the kind's smallest feature (disks, pinholes, cells: the same both
  // ways). (The smallest feature of both axes on y had sampled a 5 mm
  // grating's height at its 5 um strips.)
  const double feature = 2.0 / t.SmallestFeature();
  const double period_y = PeriodAlongY(s.grating);
  auto axis_floor = [&](double period, double half) {
    if (period > 0) return 1.2 / period;
    if (t.IsSeparable()) return std::isfinite(half) && half > 0 ? 1.0 / half : 0.0;
    return feature;
  };
  const double floor_x = axis_floor(t.PeriodX(), hx), floor_y = axis_floor(period_y, hy);
  // Behind elements: what the system's Collins integral needs along each
  // axis (a Fourier plane sees the aperture's spectrum directly: 16 samples
  // per smallest feature keep its alias below 1e-3, as a line render's).
  auto axis = [&](double half, const Grid1D& to, double floor) -> StatusOr<Grid1D> {
    if (s.elements.empty()) {
      return ChooseRenderGrid(half, to, s.distance, tilt, lambda_min, lambda_max, floor, false,
                              limits.max_grating_samples, s.sampling_factor);
    }
    FRINGE_ASSIGN_OR_RETURN(const RayMatrix m, SystemMatrix(s.elements, s.distance));
    return ChooseSystemGrid(half, to, m, tilt, lambda_min, std::max(floor, 4 / t.SmallestFeature()),
                            true, limits.max_grating_samples, s.sampling_factor);
  };
  FRINGE_ASSIGN_OR_RETURN(const Grid1D gx, axis(hx, sensor.x, floor_x));
  FRINGE_ASSIGN_OR_RETURN(const Grid1D gy, axis(hy, sensor.y, floor_y));
  const Grid2D grid{gx, gy};
  if (grid.size() > limits.max_window_samples) {
    return ResourceExhaustedError("the 2D grating grid needs " + std::to_string(grid.size()) +
                                  " samples, over the limit of " +
                                  std::to_string(limits.max_window_samples) +
                                  " (the server's --max-window-samples): shrink sensor.width and "
                                  "sensor.height, lower samplingFactor, or raise the limit");
  }
  return grid;
}

namespace {

// A dry run's pass of RenderWave2D: per wavelength and coherent part of the
// source, ANGULAR_SPECTRUM's transforms of its window (angular_spectrum.h),
// FRESNEL's (or the Collins integral's) chirp-z rows then columns of grid +
// sensor, the direct sum's terms.
StatusOr<PlannedPass> Wave2DPass(const SceneDesc& s, const Transmittance& t,
                                 const Spectrum& spectrum, Method method, const Grid2D& grid,
                                 const Grid2D& sensor, bool system, const RenderOptions& o,
                                 RenderDiagnostics* d) {
  const double lambda_min = spectrum.wavelengths.front(), lambda_max = spectrum.wavelengths.back();
  const double max_lag = 2 * std::hypot(t.HalfWidthX(), t.HalfWidthY());
  const StatusOr<SampledSource> rule =
      IncoherentRule(s.source, true, lambda_min, max_lag, s.tolerance);
  const double points = rule.ok() ? static_cast<double>(rule->parts.size()) : 1.0;
  // FRESNEL's check is given the estimate before the source rule's error,
  // as the render gives it (RenderWave2D adds that error after its solves).
  const double paraxial_estimate = d->estimated_error;
  if (rule.ok()) {
    d->coherent_components = static_cast<int>(rule->parts.size());
    AddSourceRuleError(rule->error, d);
  }
  // Where the light leaves the grating (a beam narrower than it: its own
  // width, as WaveGrid2D samples it).
  const double beam =
      std::max(SampledHalfWidth(s.source, lambda_min), SampledHalfWidth(s.source, lambda_max));
  const double hx = std::min(t.HalfWidthX(), beam), hy = std::min(t.HalfWidthY(), beam);
  double window = 0, per_point = 0;
  if (method == Method::kRayleighSommerfeld) {
    // The solver sums the nonzero samples: at most those over the light's
    // bounding box (its own check, made here on that count).
    const double inside = std::min(static_cast<double>(grid.size()),
                                   (2 * hx / grid.x.pitch + 1) * (2 * hy / grid.y.pitch + 1));
    FRINGE_RETURN_IF_ERROR(
        CheckDirectTerms(static_cast<long long>(inside * static_cast<double>(sensor.size()))));
    per_point = kDirectTerm2D * inside * static_cast<double>(sensor.size());
    window = static_cast<double>(grid.size());
  } else if (method == Method::kAngularSpectrum && !system) {
    // The solver's own window at each end of the spectrum, its refusals
    // (the window limit, a window that would wrap) made here.
    const PropagationOptions options{.threads = o.threads,
                                     .max_window_samples = o.limits.max_window_samples,
                                     .tolerance = s.tolerance};
    for (double lambda : {lambda_min, lambda_max}) {
      FRINGE_ASSIGN_OR_RETURN(
          const auto w,
          AngularSpectrumWindow2D(grid, -hx, hx, -hy, hy, s.distance, lambda, sensor, options));
      window = std::max(window, static_cast<double>(w.first) * w.second);
    }
    per_point = kFft2DWork * window * std::log2(window);
  } else {
    window = static_cast<double>(NextFftSize(grid.x.n + sensor.x.n)) *
             NextFftSize(grid.y.n + sensor.y.n);
    per_point = kFft2DWork * window * std::log2(window);
    // FRESNEL's own check on every pixel, where it runs (fresnel.h; not
    // in a ladder's comparison render).
    if (method == Method::kFresnel && !system) {
      const double phase = std::max(FresnelPhaseBound(hx, sensor.x, s.distance, lambda_min),
                                    FresnelPhaseBound(hy, sensor.y, s.distance, lambda_min));
      per_point += kDirectTerm2D * FresnelCheckTerms(phase, paraxial_estimate, s.tolerance,
                                                     static_cast<double>(grid.size()),
                                                     static_cast<double>(sensor.size()), true,
                                                     /*check_paraxial=*/!o.comparison);
    }
  }
  PlannedPass p;
  p.what = system ? "the 2D Collins integral (rows, then columns)" : "the 2D field";
  p.method = method;
  p.sampling_factor = s.sampling_factor;
  p.samples_x = grid.x.n;
  p.samples_y = grid.y.n;
  p.wavelengths = spectrum.size();
  p.components = static_cast<int>(points);
  p.seconds = spectrum.size() * points *
              (per_point + kPixelWork * (static_cast<double>(grid.size()) +
                                         static_cast<double>(sensor.size())));
  p.bytes = 16.0 * 2 * window;
  return p;
}

// Everything else: a 2D wave solver on the sampled field; behind elements,
// FRESNEL as the system's Collins integral, rows then columns.
StatusOr<Planes> RenderWave2D(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum,
                              Method method, Planes planes, const RenderOptions& o,
                              RenderDiagnostics* d) {
  const double hx = t.HalfWidthX(), hy = t.HalfWidthY();
  FRINGE_ASSIGN_OR_RETURN(
      const Grid2D grid, WaveGrid2D(s, t, spectrum.wavelengths.front(), spectrum.wavelengths.back(),
                                    Grid2D{planes.x, planes.y}, o.limits));
  const Grid1D &gx = grid.x, &gy = grid.y;
  d->grating_samples_x = gx.n;
  d->grating_samples_y = gy.n;
  d->grating_pitch_x = gx.pitch;
  d->grating_pitch_y = gy.pitch;
  const Grid2D sensor{planes.x, planes.y};
  // AUTO's 2D solver: the direct sum (exact) where it is cheaper than a
  // transform of the padded window (a term costs about 20 FFT butterflies)
  // and resolves its kernel; a small sensor near a disk took 5.4 ms by the
  // spectrum, band-limited 14 % off its closed form, and 2.4 ms by the sum.
  const double terms = static_cast<double>(grid.size()) * static_cast<double>(sensor.size());
  const double window = 4.0 * static_cast<double>(grid.size());
  std::optional<RayMatrix> system;
  if (!s.elements.empty()) {
    FRINGE_ASSIGN_OR_RETURN(system, SystemMatrix(s.elements, s.distance));
  }
  if (s.method == Method::kAuto && !system &&
      (method == Method::kAngularSpectrum || method == Method::kFresnel) &&
      terms <= kDirectTerms2DForAuto && 20 * terms < window * std::log2(window) &&
      s.distance >= 4 * std::max(gx.pitch, gy.pitch)) {
    // Exact whichever solver led here: a FRESNEL choice's paraxial error
    // is not carried (AngularSpectrumChoice's figure, the ladder's to
    // measure). The held-out wavelengths' render comes here with the first
    // ones' estimate, its source rule's error included: kept.
    if (method == Method::kFresnel || d->error_basis == kAngularSpectrumBasis) {
      d->estimated_error = AngularSpectrumChoice(MethodChoice{}).estimated_error + d->source_error;
      d->error_basis = "sampling only: the direct sum is exact scalar theory";
    }
    method = Method::kRayleighSommerfeld;
    d->method = method;
    d->reason += "; by direct summation (RAYLEIGH_SOMMERFELD, " + FormatNumber(terms) +
                 " terms), exact and cheaper than a transform of the padded window";
  }
  if (o.plan != nullptr) {
    FRINGE_ASSIGN_OR_RETURN(
        PlannedPass p, Wave2DPass(s, t, spectrum, method, grid, sensor, system.has_value(), o, d));
    Plan(o, std::move(p));
    return planes;
  }
  double source_error = 0;
  for (int i = 0; i < spectrum.size(); ++i) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
    Progress(o, "render", static_cast<double>(i) / spectrum.size());
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    const Field2D field = t.Sample(grid, lambda);
    const PropagationOptions options{.threads = o.threads,
                                     .max_window_samples = o.limits.max_window_samples,
                                     .tolerance = s.tolerance,
                                     .paraxial_estimate = d->estimated_error,
                                     .check_paraxial = !o.comparison};
    const double max_lag = 2 * std::hypot(hx, hy);
    FRINGE_ASSIGN_OR_RETURN(
        Intensity2D r, system ? PropagateIntensity(
                                    [&](const Field2D& u) {
                                      return PropagateCollins(u, *system, lambda, sensor, options);
                                    },
                                    field, s.source, lambda, sensor, max_lag, s.tolerance)
                              : PropagateIntensity(method, field, s.source, s.distance, lambda,
                                                   sensor, max_lag, options));
    d->coherent_components = std::max(d->coherent_components, r.coherent_components);
    source_error = std::max(source_error, r.source_error);
    // FRESNEL's own landing check (fresnel.cc) may see more than the
    // choice's estimate did: the estimate reports the larger.
    d->estimated_error = std::max(d->estimated_error, r.sampling.paraxial_error_estimate);
    MergeWarnings(std::move(r.warnings), &d->warnings);
    planes.spectral.push_back(std::move(r.values));
  }
  AddSourceRuleError(source_error, d);
  return planes;
}

// The scene's regime (regime.h), the same whatever the method: the light
// leaving the grating along each axis, as the scene's grating and source
// make it.
Regime SceneRegime(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum,
                   const Planes& planes) {
  const double lambda_min = spectrum.wavelengths.front(), lambda_max = spectrum.wavelengths.back();
  const auto* plane = std::get_if<PlaneWave>(&s.source);
  auto axis = [&](double grating_half, double period, double plane_tilt, const Grid1D& sensor) {
    AxisLight l;
    // (A beam is widest at the longest wavelength.)
    l.half_width = LitHalfWidth(grating_half, s.source, lambda_max);
    l.period = std::isfinite(l.half_width) ? 0.0 : period;
    const internal::Span span = internal::SpanOf(sensor);
    l.sensor_lo = span.lo;
    l.sensor_hi = span.hi;
    const double reach =
        std::isfinite(l.half_width) ? l.half_width : std::max(std::abs(span.lo), std::abs(span.hi));
    l.tilt_sine = plane != nullptr ? std::sin(plane_tilt)
                                   : IncidentDirectionSine(s.source, lambda_max, reach);
    l.spread_sine = std::min(1.0, lambda_max / (period > 0 ? period : t.SmallestFeature()));
    return l;
  };
  const double period_y = std::isfinite(t.HalfWidthY()) ? 0.0 : PeriodAlongY(s.grating);
  const AxisLight x = axis(t.HalfWidthX(), t.PeriodX(), plane ? plane->angle_x : 0, planes.x);
  const AxisLight y = axis(t.HalfWidthY(), period_y, plane ? plane->angle_y : 0, planes.y);
  const StatusOr<RayMatrix> m = SystemMatrix(s.elements, s.distance);
  return RegimeOf(x, y, lambda_min, lambda_max, m.ok() ? *m : FreeSpaceMatrix(s.distance));
}

// Point samples alias a pattern finer than twice their pitch. Light from a
// grating of width D reaches a sensor point over a spread of directions of
// sine D / sqrt(z^2 + D^2 / 4), so its intensity holds fringes down to
// lambda / (that spread): UNDERSAMPLED when the pitch is over half of it and
// the sensor takes point samples (integrate: false).
void WarnIfSensorAliases(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum,
                         RenderDiagnostics* d) {
  if (s.sensor.integrate || !s.elements.empty()) return;
  const double lambda = spectrum.wavelengths.front(), z = s.distance;
  auto check = [&](double half, int pixels, double extent, const char* axis) {
    if (pixels < 2 || !std::isfinite(half)) return;
    const double width = 2 * half, pitch = extent / pixels;
    const double finest = lambda * std::sqrt(z * z + width * width / 4) / width;
    if (pitch > 0.5 * finest) {
      d->sensor_aliases = true;
      d->warnings.push_back(
          {WarningCode::kUndersampled,
           std::string("the sensor's pitch along ") + axis + " (" + FormatNumber(pitch) +
               " m) cannot resolve fringes down to " + FormatNumber(finest) +
               " m: its point samples alias; set sensor.integrate for pixel averages, or use at "
               "least " +
               std::to_string(static_cast<long long>(std::ceil(2 * extent / finest))) + " pixels"});
    }
  };
  // The light's width sets the finest fringes: a beam's, where narrower. A
  // beam whose whole width lies inside the grating's smallest feature (an
  // aperture it does not reach the edges of) stays smooth: no fringes.
  const double lambda_max = spectrum.wavelengths.back();
  if (t.SmallestFeature() >= 2 * SampledHalfWidth(s.source, lambda_max)) return;
  check(LitHalfWidth(t.HalfWidthX(), s.source, lambda_max), s.sensor.pixels_x, s.sensor.width, "x");
  check(LitHalfWidth(t.HalfWidthY(), s.source, lambda_max), s.sensor.pixels_y, s.sensor.height,
        "y");
}

// The image the contract asks for, from spectral planes on the sample grid.
StatusOr<RenderedImage> Compose(const SceneDesc& s, const Spectrum& spectrum,
                                const Planes& planes) {
  RenderedImage img;
  img.width = s.sensor.pixels_x;
  img.height = s.sensor.pixels_y;
  img.wavelengths = spectrum.wavelengths;
  const int k = s.sensor.integrate ? kIntegrateFactor : 1;
  const int kx = k, ky = s.sensor.pixels_y > 1 ? k : (planes.y.n == 1 ? 1 : k);
  std::vector<double> weights = spectrum.weights;
  std::vector<std::array<double, 3>> mix;  // per wavelength, per channel
  if (s.output == OutputKind::kIntensity) {
    img.channel_names = {"Y"};
    for (double w : weights) mix.push_back({w, 0, 0});
  } else if (s.output == OutputKind::kRgb) {
    FRINGE_ASSIGN_OR_RETURN(const std::vector<XYZ> xyz, ColourWeights(spectrum));
    img.channel_names = {"R", "G", "B"};
    for (const XYZ& c : xyz) {
      const LinearRGB rgb = LinearSrgbFromXyz(c);
      mix.push_back({rgb.r, rgb.g, rgb.b});
    }
  } else {
    for (double lambda : spectrum.wavelengths)
      img.channel_names.push_back(FormatNumber(lambda * 1e9) + "nm");
  }
  img.channels = static_cast<int>(img.channel_names.size());
  img.pixels = TakeFloats(static_cast<std::size_t>(img.width) * img.height * img.channels);
  std::fill(img.pixels.begin(), img.pixels.end(), 0.0f);  // (warm pages when reused)
  const double cell = 1.0 / (kx * ky);
  if (kx == 1 && ky == 1) {
    // Point samples: row by row and plane by plane, the same sums in the
    // same order as below (a 2048 x 2048 image had spent a quarter of its
    // render here).
    const std::size_t c_count = static_cast<std::size_t>(img.channels);
    for (int row = 0; row < img.height; ++row) {
      const int py = img.height - 1 - row;
      float* out = &img.pixels[static_cast<std::size_t>(row) * img.width * c_count];
      for (std::size_t i = 0; i < planes.spectral.size(); ++i) {
        const double* in = &planes.spectral[i][static_cast<std::size_t>(py) * planes.x.n];
        if (s.output == OutputKind::kSpectral) {
          for (int px = 0; px < img.width; ++px)
            out[px * c_count + i] = static_cast<float>(0.0 + in[px]);  // (-0 as +0, as below)
        } else if (c_count == 1) {
          const double w = mix[i][0];
          for (int px = 0; px < img.width; ++px) out[px] += static_cast<float>(w * in[px]);
        } else {
          for (int px = 0; px < img.width; ++px)
            for (std::size_t c = 0; c < c_count; ++c)
              out[px * c_count + c] += static_cast<float>(mix[i][c] * in[px]);
        }
      }
    }
    return img;
  }
  for (int row = 0; row < img.height; ++row) {
    const int py = img.height - 1 - row;  // row 0 at the top: the largest y
    for (int px = 0; px < img.width; ++px) {
      float* out = &img.pixels[(static_cast<std::size_t>(row) * img.width + px) * img.channels];
      for (std::size_t i = 0; i < planes.spectral.size(); ++i) {
        double v = 0;
        for (int sy = 0; sy < ky; ++sy)
          for (int sx = 0; sx < kx; ++sx)
            v += planes.spectral[i][static_cast<std::size_t>(py * ky + sy) * planes.x.n + px * kx +
                                    sx];
        v *= cell;
        if (s.output == OutputKind::kSpectral) {
          out[i] = static_cast<float>(v);
        } else {
          for (int c = 0; c < img.channels; ++c) out[c] += static_cast<float>(mix[i][c] * v);
        }
      }
    }
  }
  return img;
}

// The scene's spectral planes for `spectrum`, by the dimension and method
// the scene needs.
// AUTO's method before any render, as RenderPlanes and RenderLine choose it:
// along the one varying axis of a 1D scene, else the more demanding of the
// two axes' choices. (FRESNEL's own check may still send a flagged result to
// the exact solver afterwards.)
StatusOr<MethodChoice> ChooseAutoMethod(const SceneDesc& s, const Transmittance& t,
                                        const Spectrum& spectrum, const Planes& planes,
                                        DecisionTape* tape) {
  const bool separable = t.IsSeparable();
  const bool along_x = separable && t.YProfile().IsOpen();
  const bool along_y = separable && !along_x && t.XProfile().IsOpen();
  if (along_y) {
    return ChooseLineMethodTaped(
        LineOf(s, *Transposed(s.grating), Transposed(s.source), spectrum, planes.y, Method::kAuto),
        nullptr, tape);
  }
  FRINGE_ASSIGN_OR_RETURN(
      MethodChoice choice,
      ChooseLineMethodTaped(LineOf(s, s.grating, s.source, spectrum, planes.x, Method::kAuto),
                            nullptr, tape));
  if (along_x) return choice;
  if (auto gy = Transposed(s.grating)) {
    LineScene probe = LineOf(s, *gy, Transposed(s.source), spectrum, planes.y, Method::kAuto);
    FRINGE_ASSIGN_OR_RETURN(const MethodChoice cy,
                            ChooseLineMethodTaped(probe, nullptr, tape));
    // A product's error is the sum of its lines' (TakeProductChoice): where
    // two FRESNEL lines each meet the tolerance but their sum does not, the
    // exact solver at once, rather than the product rendered and then
    // rendered again exactly.
    const double ex = choice.estimated_error, ey = cy.estimated_error;
    const double sum = ProductOfLinesError(ex, ey);
    // (FRESNEL's or the WDF's lines: both paraxial, priced against each
    // other with FRESNEL's own check, so either may serve a product.)
    if (separable && IsSeparableSource(s.source) && IsParaxialSeparable(choice.method) &&
        IsParaxialSeparable(cy.method) && choice.method != Method::kFraunhofer &&
        cy.method != Method::kFraunhofer && sum > s.tolerance) {
      MethodChoice exact = AngularSpectrumChoice(choice);
      exact.fresnel_number = std::max(choice.fresnel_number, cy.fresnel_number);
      exact.max_direction_sine = std::max(choice.max_direction_sine, cy.max_direction_sine);
      exact.reason = "paraxial along each axis (estimates " + FormatNumber(ex, 2) +
                     " and " + FormatNumber(ey, 2) + "), but a product's error is their sum, " +
                     FormatNumber(sum, 2) + " > tolerance " + FormatNumber(s.tolerance) +
                     ": exact ANGULAR_SPECTRUM";
      return exact;
    }
    if (Rank(cy.method) > Rank(choice.method)) choice = cy;
  }
  return choice;
}

// A method asked for by name on a 2D scene still says what it costs in
// error: the regime and estimate of that method along each axis, the more
// demanding kept (wide-angle pinholes by the paraxial LOW_RANK WDF had been
// 13.9 % off the exact solver under an estimate of 0).
MethodChoice RequestedPlaneChoice(const SceneDesc& s, const Spectrum& spectrum,
                                  const Planes& planes, Method method) {
  MethodChoice c;
  c.method = method;
  c.reason = std::string(MethodName(method)) + " as requested";
  if (!s.elements.empty()) return c;
  // The 2D WDF paths (separable, low-rank) project paraxially.
  auto line = [&](const GratingDesc& g, const SourceDesc& src, const Grid1D& axis) {
    LineScene l = LineOf(s, g, src, spectrum, axis, method);
    l.mapping = RayMapping::kParaxial;
    return RequestedLineChoice(l);
  };
  if (auto cx = line(s.grating, s.source, planes.x); cx.ok()) c = *cx;
  if (auto gy = Transposed(s.grating)) {
    auto cy = line(*gy, Transposed(s.source), planes.y);
    if (cy.ok()) {
      c.fresnel_number = std::max(c.fresnel_number, cy->fresnel_number);
      c.max_direction_sine = std::max(c.max_direction_sine, cy->max_direction_sine);
      if (cy->estimated_error > c.estimated_error) {
        c.estimated_error = cy->estimated_error;
        c.error_basis = cy->error_basis;
      }
    }
  }
  return c;
}

// AUTO's rank-aware choice for a non-separable t where a paraxial method
// serves: the low-rank WDF where its predicted work is less than FRESNEL's,
// else FRESNEL. FRESNEL's: per wavelength and coherent point of the source,
// two transforms of the padded window (10 W log2 W flops, W = 4 x the 2D
// solvers' grid). The WDF's: its sums, once its parts are prepared - found
// in the store (a scene rendered before) or, where the source's points
// share one factoring and FRESNEL would pay for 8 or more points, made
// there now (the render then finds them; their making is then counted).
// Otherwise preparing them (the factoring's SVD and the slices, several
// transforms' worth) is not predicted to pay: FRESNEL. The reason says which and both numbers;
// `made` gets the store uses of what the forecast found or prepared.
StatusOr<bool> RankAwareChoice(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum,
                               const Planes& planes, const RenderOptions& o, std::string* reason,
                               std::vector<StoreTier>* made) {
  SeparableRenderOptions options = LowRankOptions(s, o);
  const StatusOr<double> equivalent = LowRankDistance(s, &options);
  if (!equivalent.ok()) {  // an image (b = 0): nothing for the WDF to project over
    *reason += "; t is not separable and the elements image it onto the sensor: FRESNEL";
    return false;
  }
  const double z = *equivalent;
  const Grid2D sensor{planes.x, planes.y};
  StatusOr<Grid2D> grid =
      WaveGrid2D(s, t, spectrum.wavelengths.front(), spectrum.wavelengths.back(),
                 Grid2D{planes.x, planes.y}, o.limits);
  const double window = grid.ok() ? 4.0 * static_cast<double>(grid->size()) : HUGE_VAL;
  double fresnel = 0, wdf = 0;
  int rank = 0, points = 1;
  bool prepared = options.store != nullptr, found = true, dry_priced = false;
  for (int i = 0; i < spectrum.size() && prepared; ++i) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
    const double lambda = spectrum.wavelengths[static_cast<std::size_t>(i)];
    // (A dry run loads nothing from the cache: it only asks what it holds.)
    const bool peek = o.plan != nullptr;
    StatusOr<SeparableForecast> f =
        ForecastSeparable(t, s.source, lambda, z, sensor, false, options, HUGE_VAL, peek);
    const bool would_make = f.ok() && !f->prepared && f->parts == 1 && f->points >= 8;
    // A dry run makes nothing: it prices the making (PlanSeparable) against
    // the same gate, and the sums as much again (their rank is found when
    // factored).
    const bool make = would_make && o.plan == nullptr;
    if (would_make && !make) {
      const double fresnel_work = f->points * 10 * window * std::log2(window);
      const StatusOr<SeparablePlan> sp = PlanSeparable(t, s.source, lambda, z, sensor, options);
      if (!sp.ok() || sp->making_work > fresnel_work) {
        prepared = false;
        break;
      }
      found = false;
      dry_priced = true;
      points = f->points;
      wdf += 2 * sp->making_work;
      fresnel += fresnel_work;
      continue;
    }
    // Found (in memory, or loaded from disk or redis): where from is
    // reported, the render then finding them in memory.
    if (f.ok() && f->prepared)
      made->insert(made->end(), f->store_uses.begin(), f->store_uses.end());
    if (make) {
      found = false;
      // (Not made where making it alone is priced over FRESNEL's work.)
      f = ForecastSeparable(t, s.source, lambda, z, sensor, true, options,
                            f->points * 10 * window * std::log2(window));
      if (f.ok()) made->insert(made->end(), f->store_uses.begin(), f->store_uses.end());
    }
    if (!f.ok() && f.status().code() == StatusCode::kCancelled) return f.status();
    if (!f.ok() || !f->prepared) {
      prepared = false;
      break;
    }
    points = f->points;
    rank = std::max(rank, f->rank);
    wdf += f->sum_work + (make ? f->prepare_work : 0.0);
    fresnel += f->points * 10 * window * std::log2(window);
  }
  if (!prepared) {
    *reason +=
        "; but t is not separable: FRESNEL, one 2D transform per wavelength and source point "
        "(the low-rank WDF's factoring and slices are not held, and are predicted to cost more)";
    return false;
  }
  const bool low_rank = wdf < fresnel;
  if (o.plan != nullptr && found) {
    *reason +=
        "; t is not separable: the low-rank WDF, its factors and slices in the cache (the render "
        "prices their sums against FRESNEL's transforms)";
    return true;
  }
  if (dry_priced) {
    *reason += "; t is not separable: the low-rank WDF (its factoring made at render, predicted " +
               FormatNumber(wdf, 2) + " flops to make and sum, its sums priced as its making), " +
               "FRESNEL " + FormatNumber(fresnel, 2) + " (a 2D transform for each of " +
               std::to_string(points) + " source points), so " + (low_rank ? "the WDF" : "FRESNEL");
    return low_rank;
  }
  *reason += "; t is not separable: the low-rank WDF (rank " + std::to_string(rank) + ", its " +
             (found ? "factors and slices in the cache" : "points walks of one factoring") +
             ") predicted " + FormatNumber(wdf, 2) +
             (found ? " flops to sum" : " flops to make and sum") + ", FRESNEL " +
             FormatNumber(fresnel, 2) + " (a 2D transform for each of " + std::to_string(points) +
             " source point" + (points == 1 ? "" : "s") + "), so " +
             (low_rank ? "the WDF" : "FRESNEL");
  return low_rank;
}

// AUTO going back on a paraxial render it will not return: `render` runs
// the exact solver `method` on d's diagnostics less what the paraxial
// render alone had (its warnings, estimate, WDF memory and store uses),
// with `reason` and `dimension_reason`; the solver adds its own (its
// method where it sums directly, its source rule's error). d takes them
// where it succeeds and keeps its own where it fails.
StatusOr<Planes> RenderExactInstead(
    Method method, std::string reason, std::string dimension_reason, Dimension dimension,
    const std::function<StatusOr<Planes>(RenderDiagnostics*)>& render, RenderDiagnostics* d) {
  RenderDiagnostics exact = *d;
  exact.method = method;
  exact.reason = std::move(reason);
  exact.dimension = dimension;
  exact.dimension_reason = std::move(dimension_reason);
  exact.warnings.clear();
  exact.estimated_error = 1e-3;
  exact.error_basis = kAngularSpectrumBasis;
  exact.wdf_bytes = 0;
  exact.wdf_rows_per_block = 0;
  exact.store_uses.clear();
  StatusOr<Planes> e = render(&exact);
  if (e.ok()) *d = std::move(exact);
  return e;
}

StatusOr<Planes> RenderPlanes(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum,
                              const Planes& planes, const RenderOptions& o, RenderDiagnostics* d) {
  const bool separable = t.IsSeparable();
  const bool along_x = separable && t.YProfile().IsOpen();
  const bool along_y = separable && !along_x && t.XProfile().IsOpen();
  if (along_x || along_y) {
    d->dimension = Dimension::k1D;
    d->dimension_reason = std::string("t is uniform along ") + (along_x ? "y" : "x") +
                          ": one line render along " + (along_x ? "x" : "y");
    const GratingDesc g = along_x ? s.grating : *Transposed(s.grating);
    return RenderOneDimensional(s, g, along_y, spectrum, planes, o, d);
  } else {
    Method method = s.method;
    MethodChoice choice;
    // Unbounded along one axis (width or height 0) and periodic there: a
    // product of line renders, that axis by its diffraction orders
    // (periodic.h); an exact 2D solve of such a grating is not built yet.
    auto unbounded_along_y = [&] {
      const std::optional<GratingDesc> turned = Transposed(s.grating);
      if (!turned) return false;
      StatusOr<std::unique_ptr<Transmittance>> ty = MakeTransmittance(*turned);
      return ty.ok() && IsUnboundedPeriodic(**ty);
    };
    const bool unbounded = IsUnboundedPeriodic(t) || unbounded_along_y();
    if (unbounded) {
      if (!separable || !IsSeparableSource(s.source) || !s.elements.empty()) {
        return UnimplementedError(
            "grating." + t.KindName() +
            " is unbounded along one axis and bounded along the other: rendered as a product of "
            "line renders under a plane wave, without elements; give it both a width and a "
            "height, or make it 1D (height 0)");
      }
      if (method == Method::kAuto) {
        method = Method::kFresnel;
        choice.method = method;
        choice.reason =
            "the grating is unbounded along one axis: a product of paraxial line renders, the "
            "unbounded axis by its diffraction orders (each axis's error measured or estimated)";
      } else if ((method == Method::kAngularSpectrum || method == Method::kRayleighSommerfeld) &&
                 std::holds_alternative<PlaneWave>(s.source)) {
        choice.method = method;
        choice.reason =
            std::string(MethodName(method)) +
            " as requested: the grating is unbounded and periodic along one axis, so each of its "
            "diffraction orders carries the other axis's factor as a line, propagated exactly at "
            "the order's effective wavelength 1 / sqrt(1/lambda^2 - u_k^2)";
        TakeChoice(choice, d);
        d->dimension = Dimension::kSeparable;
        d->dimension_reason =
            "t = a(x) b(y) under a plane wave, one factor unbounded and periodic: its orders, each "
            "with an exact line render of the other factor";
        return RenderStrip(s, !IsUnboundedPeriodic(t), spectrum, method, planes, o, d);
      } else if (!IsParaxialSeparable(method) || method == Method::kFraunhofer) {
        return UnimplementedError(
            std::string("method ") + MethodName(method) + " for grating." + t.KindName() +
            " unbounded along one axis and bounded along the other under this source is not "
            "rendered: use AUTO, FRESNEL or WDF (products of line renders), ANGULAR_SPECTRUM or "
            "RAYLEIGH_SOMMERFELD under a plane wave, or make it 1D (height 0)");
      } else {
        choice.method = method;
        choice.reason = std::string(MethodName(method)) + " as requested";
      }
      TakeChoice(choice, d);
      d->dimension = Dimension::kSeparable;
      d->dimension_reason =
          "t = a(x) b(y) under a plane wave, one factor unbounded and periodic: two line renders "
          "multiplied";
      StatusOr<Planes> p = RenderProduct(s, *Transposed(s.grating), spectrum, method, planes, o, d);
      // AUTO never returns a product its own estimate puts over the
      // tolerance (a binary 4 um grating's orders at 60 degrees: 0.33 off):
      // the exact order-by-order render instead.
      if (p.ok() && s.method == Method::kAuto && d->estimated_error > s.tolerance &&
          std::holds_alternative<PlaneWave>(s.source)) {
        StatusOr<Planes> e = RenderExactInstead(
            Method::kAngularSpectrum,
            choice.reason + "; but the product's estimate (" + FormatNumber(d->estimated_error, 2) +
                ") is over the tolerance, so ANGULAR_SPECTRUM order by order: each order "
                "carries the other axis's factor as a line at its effective wavelength",
            "t = a(x) b(y) under a plane wave, one factor unbounded and periodic: its orders, "
            "each with an exact line render of the other factor",
            d->dimension,
            [&](RenderDiagnostics* exact) {
              return RenderStrip(s, !IsUnboundedPeriodic(t), spectrum, Method::kAngularSpectrum,
                                 planes, o, exact);
            },
            d);
        if (e.ok()) return e;
      }
      return p;
    }
    if (method == Method::kAuto) {
      FRINGE_ASSIGN_OR_RETURN(choice, ChooseAutoMethod(s, t, spectrum, planes, o.decisions));
      method = choice.method;
    } else {
      choice = RequestedPlaneChoice(s, spectrum, planes, method);
    }
    // A non-separable t where a paraxial method serves: the low-rank WDF or
    // FRESNEL, by predicted work (RankAwareChoice).
    // Without a store of the caller's, one for this render keeps what the
    // forecast prepares for the render to find.
    const bool product = separable && IsSeparableSource(s.source);
    // (Its uses are not reported: there is no cache to speak of.)
    MemoryWdfStore scratch;
    RenderOptions with_store = o;
    std::vector<StoreTier> forecast_uses;
    if (s.method == Method::kAuto && (method == Method::kWdf || method == Method::kFresnel) &&
        !product) {
      // Both are paraxial: their estimate is FRESNEL's on each axis (a 1D
      // WDF choice rests on the exact ray map, which LOW_RANK does not use);
      // behind elements the system's.
      MethodChoice paraxial;
      if (s.elements.empty()) {
        paraxial = RequestedPlaneChoice(s, spectrum, planes, Method::kFresnel);
      } else {
        FRINGE_ASSIGN_OR_RETURN(paraxial, SystemChoiceBothAxes(s, t, spectrum));
        choice.reason = std::to_string(s.elements.size()) +
                        " element(s): a paraxial first-order system, by FRESNEL (its Collins "
                        "integral) or the low-rank WDF (through its free-space equivalent: the "
                        "field times a thin lens of power (1 - a) / b, then free space over |b|)";
      }
      if (paraxial.estimated_error > s.tolerance && !s.elements.empty()) {
        method = Method::kFresnel;  // no exact solver goes through elements: FRESNEL says so
        choice.method = method;
        choice.reason += "; but the paraxial estimate (" +
                         FormatNumber(paraxial.estimated_error, 2) +
                         ") is over the tolerance and no exact solver goes through elements, so "
                         "FRESNEL, which warns";
      } else if (paraxial.estimated_error > s.tolerance) {
        choice = AngularSpectrumChoice(std::move(choice));
        method = choice.method;
        choice.reason += "; but t is not separable and the paraxial estimate (" +
                         FormatNumber(paraxial.estimated_error, 2) +
                         ") is over the tolerance, so ANGULAR_SPECTRUM";
      } else {
        choice.estimated_error = paraxial.estimated_error;
        choice.error_basis = paraxial.error_basis;
        if (s.paraxial_preference == Method::kWdf || s.paraxial_preference == Method::kFresnel) {
          // (The held-out wavelengths: the first ones' method, unforecast.)
          method = s.paraxial_preference;
          choice.reason += std::string("; t is not separable: ") + MethodName(method) +
                           ", as the first wavelengths were rendered";
        } else {
          if (with_store.store == nullptr) with_store.store = &scratch;
          FRINGE_ASSIGN_OR_RETURN(
              const bool low_rank,
              RankAwareChoice(s, t, spectrum, planes, with_store, &choice.reason, &forecast_uses));
          method = low_rank ? Method::kWdf : Method::kFresnel;
          // (Priced at render on what the factoring finds: no plan holds it.)
          if (o.decisions != nullptr && o.plan == nullptr) o.decisions->CountMade();
          d->rank_forecast = true;
        }
        choice.method = method;
      }
    }
    TakeChoice(choice, d);
    if (o.store != nullptr)
      d->store_uses.insert(d->store_uses.end(), forecast_uses.begin(), forecast_uses.end());
    if (product && IsParaxialSeparable(method)) {
      d->dimension = Dimension::kSeparable;
      d->dimension_reason =
          "t = a(x) b(y) under a separable source, paraxially: two line renders multiplied";
      StatusOr<Planes> p = RenderProduct(s, *Transposed(s.grating), spectrum, method, planes, o, d);
      const bool flagged = HasWarning(d->warnings, WarningCode::kNonParaxial);
      // AUTO never returns a paraxial result its own solver flags, or its
      // lines' summed estimate puts over the tolerance: the exact 2D solver
      // instead, when it fits.
      const double product_error = d->estimated_error;
      const bool over = p.ok() && product_error > s.tolerance;
      if (p.ok() && (flagged || over) && s.method == Method::kAuto &&
          (method == Method::kFresnel || method == Method::kWdf) && s.elements.empty()) {
        StatusOr<Planes> e = RenderExactInstead(
            Method::kAngularSpectrum,
            choice.reason +
                (flagged ? std::string("; but ") +
                               (method == Method::kFresnel
                                    ? "FRESNEL's own landing-error estimate over the sensor"
                                    : "the WDF's own estimate") +
                               " flagged it"
                         : "; but the product's estimate (" + FormatNumber(product_error, 2) +
                               ", its lines' summed) is over the tolerance") +
                ", so re-rendered by ANGULAR_SPECTRUM",
            "an exact 2D solver (the paraxial product was flagged)", Dimension::k2D,
            [&](RenderDiagnostics* exact) {
              return RenderWave2D(s, t, spectrum, Method::kAngularSpectrum, planes, o, exact);
            },
            d);
        if (e.ok()) return e;
        d->warnings.push_back({WarningCode::kNonParaxial,
                               "AUTO tried the exact 2D solver for this paraxial result, "
                               "but " +
                                   e.status().message()});
      }
      return p;
    } else if (!s.elements.empty() && method != Method::kWdf) {
      if (method != Method::kFresnel) {
        return UnimplementedError(std::string("method ") + MethodName(method) +
                                  " behind elements with grating." + t.KindName() +
                                  (!separable                     ? " (not separable)"
                                   : !IsSeparableSource(s.source) ? " under this source"
                                                                  : "") +
                                  " is not rendered: a scene with elements is a paraxial "
                                  "ray-matrix system; use AUTO or FRESNEL (the system's Collins "
                                  "integral), or WDF (the low-rank WDF through it)");
      }
      FRINGE_ASSIGN_OR_RETURN(MethodChoice c, SystemChoiceBothAxes(s, t, spectrum));
      c.reason = (s.method == Method::kAuto ? choice.reason : std::string("FRESNEL as requested")) +
                 "; t (or its source) is not separable: that integral in 2D, its kernel "
                 "separable, so rows then columns";
      TakeChoice(c, d);
      d->dimension = Dimension::k2D;
      d->dimension_reason =
          "t or the source is not separable: a 2D Collins integral (rows, then columns)";
      if (c.estimated_error > s.tolerance) {
        d->warnings.push_back(
            {WarningCode::kNonParaxial,
             "the paraxial ray-matrix model's estimated error " +
                 FormatNumber(c.estimated_error, 2) + " (rays leave the system at sines up to " +
                 FormatNumber(c.max_direction_sine, 2) + ") is over the tolerance " +
                 FormatNumber(s.tolerance) +
                 ": no exact solver goes through elements; use a longer focal length or a smaller "
                 "grating, or raise tolerance"});
      }
      return RenderWave2D(s, t, spectrum, Method::kFresnel, planes, o, d);
    } else if (method == Method::kWdf) {
      if (!s.elements.empty()) {
        // The system's paraxial estimate along each axis (as FRESNEL's
        // there), not free space's over the last gap.
        FRINGE_ASSIGN_OR_RETURN(MethodChoice c, SystemChoiceBothAxes(s, t, spectrum));
        c.method = Method::kWdf;
        c.reason = s.method == Method::kAuto
                       ? choice.reason
                       : "WDF as requested; t (or its source) is not separable: the low-rank WDF "
                         "through the " +
                             std::to_string(s.elements.size()) +
                             " element(s) as their free-space equivalent (the field times a thin "
                             "lens of power (1 - a) / b, then free space over |b|: the Collins "
                             "integral's kernel)";
        d->estimated_error = d->fresnel_number = d->max_angle = 0;
        TakeChoice(c, d);
      }
      const double model_error = d->estimated_error;  // (paraxial; RenderLowRank adds its own)
      StatusOr<Planes> r = RenderLowRank(s, t, spectrum, planes, with_store, d);
      // What the forecast made, the render found: one computation, reported
      // once (not also as a hit).
      if (!forecast_uses.empty()) d->store_uses = forecast_uses;
      if (o.store == nullptr) d->store_uses.clear();
      d->dimension = d->rank == 1 ? Dimension::kSeparable : Dimension::kLowRank;
      d->dimension_reason = "t has rank " + std::to_string(d->rank) + ": " +
                            std::to_string(d->rank * (d->rank + 1) / 2) +
                            " pairs of 1D (cross-)WDF projections, no 4D array";
      if (o.plan != nullptr && d->rank == 0) {  // a dry run: not factored
        d->dimension_reason =
            "t is not separable: factored at render into a low rank r, then r(r+1)/2 pairs of "
            "1D (cross-)WDF projections, no 4D array";
      }
      // AUTO never returns the low-rank WDF over its tolerance: FRESNEL.
      if (r.ok() && s.method == Method::kAuto && d->estimated_error > s.tolerance) {
        RenderDiagnostics fresnel = *d;
        fresnel.warnings.clear();
        fresnel.store_uses.clear();
        fresnel.estimated_error = choice.estimated_error;
        fresnel.error_basis = choice.error_basis;
        fresnel.wdf_bytes = 0;
        fresnel.rank = 1;
        fresnel.most_negative = 0;
        fresnel.method = Method::kFresnel;  // (RenderWave2D may sum directly, and say so)
        fresnel.reason = choice.reason + "; but its estimate (" +
                         FormatNumber(d->estimated_error, 2) +
                         ") is over the tolerance, so FRESNEL";
        StatusOr<Planes> f = RenderWave2D(s, t, spectrum, Method::kFresnel, planes, o, &fresnel);
        if (f.ok()) {
          fresnel.dimension = Dimension::k2D;
          fresnel.dimension_reason = "t is not separable: a 2D wave solver";
          *d = std::move(fresnel);
          return f;
        }
      }
      // Its cross-WDFs are projected paraxially: say when that is over the
      // tolerance.
      if (d->estimated_error > s.tolerance && !HasWarning(d->warnings, WarningCode::kNonParaxial)) {
        d->warnings.push_back(
            {WarningCode::kNonParaxial,
             "the low-rank WDF's estimated error " + FormatNumber(d->estimated_error) + " (" +
                 d->error_basis + ") is over the tolerance " + FormatNumber(s.tolerance) +
                 (d->estimated_error > 2 * model_error
                      ? ": most of it the low-rank field's own (rank " + std::to_string(d->rank) +
                            "), which FRESNEL does not have: set method to FRESNEL"
                  : s.elements.empty() ? ": set method to ANGULAR_SPECTRUM or RAYLEIGH_SOMMERFELD"
                                       : ": no exact solver goes through elements; use a longer "
                                         "focal length or a smaller grating, or raise "
                                         "tolerance")});
      }
      return r;
    } else {
      d->dimension = Dimension::k2D;
      d->dimension_reason = "t is not separable, or the method is exact: a 2D wave solver";
      StatusOr<Planes> r = RenderWave2D(s, t, spectrum, method, planes, o, d);
      // AUTO's exact 2D solver over its window limit: a separable scene can
      // still be rendered paraxially, and says how far off that may be.
      if (!r.ok() && r.status().code() == StatusCode::kResourceExhausted &&
          s.method == Method::kAuto && product) {
        const std::string why = r.status().message();
        StatusOr<Planes> p =
            RenderProduct(s, *Transposed(s.grating), spectrum, Method::kFresnel, planes, o, d);
        d->warnings.push_back(
            {WarningCode::kNonParaxial,
             "rendered by FRESNEL, whose paraxial error estimate is over the tolerance " +
                 FormatNumber(s.tolerance) +
                 ", because the exact solver AUTO needs is over its window limit (" + why + ")"});
        d->method = Method::kFresnel;
        d->reason = choice.reason + "; but its window is over the limit, so FRESNEL (paraxial)";
        d->dimension = Dimension::kSeparable;
        d->dimension_reason = "t = a(x) b(y): two paraxial line renders multiplied";
        return p;
      }
      return r;
    }
  }
}

// Options whose progress maps onto [start, start + share] of the caller's.
RenderOptions Share(const RenderOptions& o, double start, double share) {
  RenderOptions sub = o;
  if (o.progress) {
    sub.progress = [&o, start, share](const std::string& stage, double f) {
      o.progress(stage, start + share * f);
    };
  }
  return sub;
}

Spectrum Subset(const Spectrum& all, const std::vector<int>& indices) {
  Spectrum sub;
  for (int i : indices) {
    sub.wavelengths.push_back(all.wavelengths[static_cast<std::size_t>(i)]);
    sub.weights.push_back(1.0 / indices.size());
  }
  return sub;
}

// AUTO models no more wavelengths than the result needs: it renders every
// kThinStep-th wavelength and two held-out midpoints; if interpolating
// linearly in lambda predicts the held-out planes within tolerance / 2
// (relative L2), the others are interpolated, else they are rendered too.
StatusOr<Planes> RenderFewerWavelengths(const SceneDesc& s, const Transmittance& t,
                                        const Spectrum& spectrum, const Planes& planes,
                                        const RenderOptions& o, RenderDiagnostics* d) {
  const int n = spectrum.size();
  std::vector<int> coarse;
  for (int i = 0; i < n; i += kThinStep) coarse.push_back(i);
  if (coarse.back() != n - 1) coarse.push_back(n - 1);
  std::vector<int> held;
  for (std::size_t k : {std::size_t{0}, coarse.size() / 2 - 1}) {
    const int mid = (coarse[k] + coarse[k + 1]) / 2;
    if (mid != coarse[k] && std::find(held.begin(), held.end(), mid) == held.end())
      held.push_back(mid);
  }
  std::vector<int> first = coarse;
  first.insert(first.end(), held.begin(), held.end());
  std::sort(first.begin(), first.end());
  const double share = static_cast<double>(first.size()) / n;
  FRINGE_ASSIGN_OR_RETURN(
      Planes got, RenderPlanes(s, t, Subset(spectrum, first), planes, Share(o, 0, share), d));
  if (o.plan != nullptr) {
    d->wavelengths_rendered = static_cast<int>(first.size());
    d->wavelength_reason = "renders " + std::to_string(first.size()) + " of " + std::to_string(n) +
                           " wavelengths (every " + std::to_string(kThinStep) +
                           "th and two held out) and interpolates the rest in lambda where the "
                           "held-out error is within tolerance / 2; else renders the other " +
                           std::to_string(n - static_cast<int>(first.size())) + " too";
    return got;
  }
  std::vector<std::optional<std::vector<double>>> all(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < first.size(); ++k)
    all[static_cast<std::size_t>(first[k])] = std::move(got.spectral[k]);
  auto interpolate = [&](int i) {
    const auto hi = std::upper_bound(coarse.begin(), coarse.end(), i);
    const int b = *hi, a = *(hi - 1);
    const double la = spectrum.wavelengths[static_cast<std::size_t>(a)],
                 lb = spectrum.wavelengths[static_cast<std::size_t>(b)];
    const double w = (spectrum.wavelengths[static_cast<std::size_t>(i)] - la) / (lb - la);
    const auto &pa = *all[static_cast<std::size_t>(a)], &pb = *all[static_cast<std::size_t>(b)];
    std::vector<double> p(pa.size());
    for (std::size_t j = 0; j < p.size(); ++j) p[j] = (1 - w) * pa[j] + w * pb[j];
    return p;
  };
  double diff = 0, norm = 0;
  for (int i : held) {
    const std::vector<double> p = interpolate(i);
    const auto& truth = *all[static_cast<std::size_t>(i)];
    for (std::size_t j = 0; j < p.size(); ++j) {
      diff += (p[j] - truth[j]) * (p[j] - truth[j]);
      norm += truth[j] * truth[j];
    }
  }
  const double error = norm > 0 ? std::sqrt(diff / norm) : 0;
  d->wavelength_interpolation_error = error;
  std::vector<int> rest;
  for (int i = 0; i < n; ++i)
    if (!all[static_cast<std::size_t>(i)]) rest.push_back(i);
  if (error <= 0.5 * s.tolerance) {
    d->wavelengths_rendered = static_cast<int>(first.size());
    d->wavelength_reason = "rendered " + std::to_string(first.size()) + " of " + std::to_string(n) +
                           " wavelengths and interpolated the rest in lambda: "
                           "held-out error " +
                           FormatNumber(error) + " <= tolerance / 2";
    for (int i : rest) all[static_cast<std::size_t>(i)] = interpolate(i);
  } else {
    d->wavelength_reason = "every wavelength rendered: interpolating from every " +
                           std::to_string(kThinStep) + "th missed by " + FormatNumber(error) +
                           " > tolerance / 2";
    // The choice and grid reported stay the first subset's: it holds the
    // spectrum's ends, which set the grid and the Fresnel number, as the
    // plan has them (the rest, chosen again, had reported a coarser grid
    // and a smaller Fresnel number in its reason than the plan's).
    const RenderDiagnostics chosen = *d;
    // The rest by the first subset's paraxial method where AUTO weighs
    // FRESNEL against the WDF by time: one method per render, the plan's,
    // with AUTO's checks kept. (Chosen again, the white-light grating's
    // rest had taken FRESNEL, 0.023 s against the WDF's 0.037 s made
    // again, where the first subset and the plan had the WDF.)
    SceneDesc rest_scene = s;
    if (chosen.method == Method::kFresnel || chosen.method == Method::kWdf)
      rest_scene.paraxial_preference = chosen.method;
    FRINGE_ASSIGN_OR_RETURN(Planes more, RenderPlanes(rest_scene, t, Subset(spectrum, rest), planes,
                                                      Share(o, share, 1 - share), d));
    // (Where the rest took another method or dimension, it says so itself.)
    if (d->method == chosen.method && d->dimension == chosen.dimension) {
      d->reason = chosen.reason;
      d->grating_samples_x = chosen.grating_samples_x;
      d->grating_samples_y = chosen.grating_samples_y;
      d->grating_pitch_x = chosen.grating_pitch_x;
      d->grating_pitch_y = chosen.grating_pitch_y;
    }
    for (std::size_t k = 0; k < rest.size(); ++k)
      all[static_cast<std::size_t>(rest[k])] = std::move(more.spectral[k]);
  }
  Planes out{planes.x, planes.y, {}};
  for (auto& p : all) out.spectral.push_back(std::move(*p));
  return out;
}

}  // namespace

const char* OutputKindName(OutputKind kind) {
  switch (kind) {
    case OutputKind::kIntensity:
      return "INTENSITY";
    case OutputKind::kRgb:
      return "RGB";
    case OutputKind::kSpectral:
      return "SPECTRAL";
  }
  return "?";
}

const char* DimensionName(Dimension d) {
  switch (d) {
    case Dimension::k1D:
      return "1D";
    case Dimension::kSeparable:
      return "SEPARABLE";
    case Dimension::kLowRank:
      return "LOW_RANK";
    case Dimension::k2D:
      return "2D";
  }
  return "?";
}

Status ValidateScene(const SceneDesc& s, const RenderLimits& limits) {
  FRINGE_RETURN_IF_ERROR(CheckAxis(s.sensor.pixels_x, s.sensor.width, "pixelsX", "width", true));
  FRINGE_RETURN_IF_ERROR(
      CheckAxis(s.sensor.pixels_y, s.sensor.height, "pixelsY", "height", s.sensor.pixels_y > 1));
  const long long pixels = static_cast<long long>(s.sensor.pixels_x) * s.sensor.pixels_y;
  if (pixels > limits.max_pixels) {
    return ResourceExhaustedError("sensor has " + std::to_string(pixels) +
                                  " pixels, over the server's limit of " +
                                  std::to_string(limits.max_pixels) + " (max-pixels)");
  }
  if (!std::isfinite(s.tolerance) || s.tolerance <= 0 || s.tolerance >= 1) {
    return InvalidArgumentError("tolerance must be in (0, 1), got " + FormatNumber(s.tolerance));
  }
  if (!(s.sampling_factor >= kMinSamplingFactor && s.sampling_factor <= kMaxSamplingFactor)) {
    return InvalidArgumentError("samplingFactor must be in [" + FormatNumber(kMinSamplingFactor) +
                                ", " + FormatNumber(kMaxSamplingFactor) + "], got " +
                                FormatNumber(s.sampling_factor));
  }
  FRINGE_RETURN_IF_ERROR(MakeTransmittance(s.grating).status());
  FRINGE_RETURN_IF_ERROR(ValidateSource(s.source));
  FRINGE_RETURN_IF_ERROR(SystemMatrix(s.elements, s.distance).status());
  Spectrum spectrum = DefaultSpectrum();
  if (s.spectrum) {
    FRINGE_ASSIGN_OR_RETURN(spectrum, MakeSpectrum(*s.spectrum));
  }
  // A period below the wavelength leaves only evanescent orders besides the
  // zeroth: paraxial methods would propagate them as if they were real.
  double period = 0;
  std::string kind;
  if (const auto* a = std::get_if<AmplitudeGrating>(&s.grating)) {
    period = a->period;
    kind = "amplitudeGrating";
  } else if (const auto* p = std::get_if<PhaseGrating>(&s.grating)) {
    period = p->period;
    kind = "phaseGrating";
  }
  const bool paraxial_method =
      s.method == Method::kWdf || s.method == Method::kFresnel || s.method == Method::kFraunhofer;
  if (paraxial_method && period > 0 && period < spectrum.wavelengths.back()) {
    return InvalidArgumentError(
        "grating." + kind + ".period " + FormatNumber(period) + " m is below the wavelength " +
        FormatNumber(spectrum.wavelengths.back()) + " m: its orders are evanescent, which " +
        MethodName(s.method) + " cannot represent; use AUTO or ANGULAR_SPECTRUM");
  }
  if (spectrum.size() > limits.max_wavelengths) {
    return ResourceExhaustedError("spectrum has " + std::to_string(spectrum.size()) +
                                  " wavelengths, over the server's limit of " +
                                  std::to_string(limits.max_wavelengths) + " (max-wavelengths)");
  }
  return OkStatus();
}

namespace {

// Sensors of at most this many pixels: AUTO checks that the sampling has
// converged, doubling it up to kMaxRefinements times. The grid rule's band
// holds the directions from the grating to the sensor, which for a sensor of
// a few pixels is not what converges slowest: on the axis of a disk the whole
// rim adds coherently, and at N = 4 the rule's sampling was 2.5 % off the
// closed form. Such renders are cheap.

StatusOr<RenderedImage> RenderSceneOnce(const SceneDesc& s, const RenderOptions& o);

Planes SensorPlanes(const SceneDesc& s) {
  Planes planes{
      AxisGrid(s.sensor.pixels_x, s.sensor.width, s.sensor.integrate),
      AxisGrid(s.sensor.pixels_y, s.sensor.height, s.sensor.integrate && s.sensor.pixels_y > 1),
      {}};
  if (s.sensor.pixels_y == 1) planes.y = Grid1D{1, 1e-6, 0.0};
  return planes;
}

bool IsExactSolver(Method m) {
  return m == Method::kAngularSpectrum || m == Method::kRayleighSommerfeld;
}

// A 2D sensor of more than kConvergenceCheckPixels with an exact solver
// (AUTO's choice, or asked for by name): the rule's grid carries the WDF's
// half band, twice what a wave solver needs, so start at half the rule's
// sampling and let the ladder say whether that meets the tolerance (up to
// twice the rule's sampling). In 2D the check at a quarter costs 1/16 of the
// rule's render, so a rejected start costs 1.3x the rule's render and an
// accepted one about a third of it (the bench's rectangle at N = 10: 3.95x
// -> 1.06x the fastest method). In 1D the check is a whole render's overhead
// and a rejected start (a grating whose orders a quarter cuts) cost 2x:
// measured 3.5x the fastest, so 1D starts at the rule (and is checked
// against half of it, RenderLargeSensor).
bool OneDimensional(const SceneDesc& s, const Transmittance& t) {
  return s.sensor.pixels_y == 1 ||
         (t.IsSeparable() && (t.XProfile().IsOpen() || t.YProfile().IsOpen()));
}

// The ladder's further renders keep the first one's method: a check in
// which AUTO chose again (the WDF at half the sampling of the white-light
// example) had measured two methods' difference, not the sampling's, at 9x
// the cost.
RenderAt PinnedTo(Method method, const RenderOptions& o) {
  return [method, &o](const SceneDesc& at, RenderRole role) {
    SceneDesc pinned = at;
    pinned.method = method;
    RenderOptions as = o;
    as.comparison = IsComparison(o.comparison, role);
    return RenderSceneOnce(pinned, as);
  };
}

// `reason`, where given, replaces the render's own (the ladder adds to it).
StatusOr<RenderedImage> ExactByTheLadder(const SceneDesc& s, const RenderOptions& o,
                                         const std::string& why, const std::string& reason = "") {
  SceneDesc half = s;
  half.sampling_factor = s.sampling_factor / 2;
  FRINGE_ASSIGN_OR_RETURN(RenderedImage img, RenderSceneOnce(half, o));
  if (!IsExactSolver(img.diagnostics.method)) return img;
  if (!reason.empty()) img.diagnostics.reason = reason;
  const Method method = img.diagnostics.method;
  return ConvergeSampling(half, std::move(img), 2, why, PinnedTo(method, o));
}

// AUTO's FRESNEL on a 2D field its own landing check flagged (fresnel.cc;
// a grating that is not separable, which RenderPlanes does not re-render):
// an exact solver (the direct sum on few pixels, else ANGULAR_SPECTRUM) by
// the ladder from half the sampling, which fits where the rule's grid may
// not. A 0.5 mm disk at 1 cm on a 3 mm sensor had come
// back from FRESNEL at 0.014 over the tolerance. Where the exact render
// fails, FRESNEL's result, its warning saying what AUTO tried.
StatusOr<RenderedImage> ExactWhereFresnelFlagged(const SceneDesc& s, RenderedImage fresnel,
                                                 const RenderOptions& o) {
  const RenderDiagnostics& d = fresnel.diagnostics;
  if (s.method != Method::kAuto || d.method != Method::kFresnel || d.dimension != Dimension::k2D ||
      !s.elements.empty() || !HasWarning(d.warnings, WarningCode::kNonParaxial)) {
    return fresnel;
  }
  // On a few pixels the direct sum (no window) at half FRESNEL's grid costs
  // less than the angular spectrum's padded window (8 x 8 pixels had taken a
  // 16M-sample window, 0.7 GB).
  const double pixels = static_cast<double>(s.sensor.pixels_x) * s.sensor.pixels_y;
  const double terms = 0.25 * d.grating_samples_x * d.grating_samples_y * pixels;
  SceneDesc exact = s;
  exact.method =
      terms <= kDirectTerms2DForAuto ? Method::kRayleighSommerfeld : Method::kAngularSpectrum;
  StatusOr<RenderedImage> img = ExactByTheLadder(
      exact, o, "an exact solver, so the coarsest sampling that meets the tolerance",
      d.reason + "; but FRESNEL's own landing check put it at " +
          FormatNumber(d.estimated_error, 2) + ", over the tolerance, so " +
          MethodName(exact.method));
  if (img.ok() || img.status().code() == StatusCode::kCancelled) return img;
  for (Warning& w : fresnel.diagnostics.warnings) {
    if (w.code != WarningCode::kNonParaxial) continue;
    w.message += std::string("; AUTO tried ") + MethodName(exact.method) +
                 " at half the sampling, but " + img.status().message() +
                 ": shrink sensor.width and sensor.height, or raise the server's "
                 "--max-window-samples";
  }
  return fresnel;
}

// AUTO's exact solver over its window limit even at half the sampling:
// FRESNEL, warning that its estimate is over the tolerance and what to
// change (a 0.4 mm disk at 5 mm on a 3 mm sensor had been refused).
StatusOr<RenderedImage> FresnelWhereExactIsRefused(const SceneDesc& s, const Status& refused,
                                                   const RenderOptions& o) {
  SceneDesc paraxial = s;
  paraxial.method = Method::kFresnel;
  StatusOr<RenderedImage> img = RenderSceneOnce(paraxial, o);
  if (!img.ok()) return img.status().code() == StatusCode::kCancelled ? img.status() : refused;
  RenderDiagnostics& d = img->diagnostics;
  d.reason =
      "AUTO: the paraxial estimate is over the tolerance, but the exact solver is over its "
      "window limit (" +
      refused.message() + "), so FRESNEL";
  if (!HasWarning(d.warnings, WarningCode::kNonParaxial)) {
    d.warnings.push_back(
        {WarningCode::kNonParaxial,
         "FRESNEL's estimated error " + FormatNumber(d.estimated_error, 2) +
             " is over the tolerance " + FormatNumber(s.tolerance) +
             ", and the exact solver is over its window limit: shrink sensor.width and "
             "sensor.height, increase distance, or raise the server's --max-window-samples"});
  }
  return img;
}

StatusOr<RenderedImage> RenderLargeSensor(const SceneDesc& s, const RenderOptions& o) {
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(s.grating));
  const Spectrum spectrum = s.spectrum ? *MakeSpectrum(*s.spectrum) : DefaultSpectrum();
  SceneDesc half = s;
  half.sampling_factor = s.sampling_factor / 2;
  bool exact = IsExactSolver(s.method);
  if (s.method == Method::kAuto) {
    StatusOr<MethodChoice> plan =
        ChooseAutoMethod(s, *t, spectrum, SensorPlanes(s), o.decisions);
    exact = plan.ok() && IsExactSolver(plan->method);
  }
  if (!OneDimensional(s, *t) && half.sampling_factor / 2 >= kMinSamplingFactor) {
    if (exact) {
      StatusOr<RenderedImage> img = ExactByTheLadder(
          s, o,
          s.method == Method::kAuto
              ? "an exact solver, so AUTO takes the coarsest sampling that meets the tolerance"
              : "an exact solver, sampled as AUTO would: the coarsest sampling that meets the "
                "tolerance");
      if (img.ok() || img.status().code() == StatusCode::kCancelled) return img;
    }
  }
  StatusOr<RenderedImage> img = RenderSceneOnce(s, o);
  if (!img.ok()) {
    if (img.status().code() == StatusCode::kResourceExhausted && s.method == Method::kAuto &&
        exact && s.elements.empty()) {
      return FresnelWhereExactIsRefused(s, img.status(), o);
    }
    return img.status();
  }
  // A line render by a wave solver is checked against half its sampling
  // (milliseconds in 1D): the rule's grid had left a tilted slit's dark
  // tails 3-15 % off under an estimate of 1e-3 (a seeded battery: 3 of 40
  // silently over the tolerance). Not the WDF, whose doubled sampling
  // quadruples its phase space.
  if (OneDimensional(s, *t) && img->diagnostics.method != Method::kWdf) {
    const Method method = img->diagnostics.method;
    FRINGE_ASSIGN_OR_RETURN(
        img, ConvergeSampling(s, *std::move(img), kMaxRefinements,
                              "a line render, so its sampling is checked against half of it",
                              PinnedTo(method, o), {.offset = true}));
  }
  // A 2D FRESNEL render (t not separable, which no line ladder checks) is
  // checked against half its sampling, a quarter of its cost: it had had
  // no check of its sampling at all. One doubling (4x) at most where it
  // fails; past it UNDERSAMPLED gives the last change. (Not one FRESNEL's
  // own check flagged: AUTO renders that exactly, below; and before that,
  // so that a doubling it flags goes exact too.)
  if (!OneDimensional(s, *t) && img->diagnostics.method == Method::kFresnel &&
      img->diagnostics.dimension == Dimension::k2D && s.elements.empty() &&
      !HasWarning(img->diagnostics.warnings, WarningCode::kNonParaxial)) {
    FRINGE_ASSIGN_OR_RETURN(
        img, ConvergeSampling(s, *std::move(img), 1,
                              "a 2D FRESNEL render, so its sampling is checked against half of it",
                              PinnedTo(Method::kFresnel, o)));
  }
  return ExactWhereFresnelFlagged(s, *std::move(img), o);
}

// A result whose own estimate is over the tolerance says so, naming what
// to change, unless a warning already gives the figure (the paraxial or far
// field model's, or the ladder's that had not converged): the Talbot
// example by the WDF had estimated 0.046 against 0.01 without a word.
void WarnIfOverTolerance(const SceneDesc& s, RenderDiagnostics* d) {
  if (!(d->estimated_error > s.tolerance)) return;
  // (An exact solver's nominal 1e-3 is not a measured figure: under a
  // tolerance below it, 50 of 60 renders had warned, most 1e-5 off.)
  if (IsExactSolver(d->method) && d->estimated_error <= kExactNominalError) return;
  for (const Warning& w : d->warnings) {
    if (w.code == WarningCode::kNonParaxial || w.code == WarningCode::kOutsideFarField ||
        (w.code == WarningCode::kUndersampled &&
         w.message.find("had not converged") != std::string::npos)) {
      return;
    }
  }
  d->warnings.push_back(
      {WarningCode::kOverTolerance,
       "the estimated error " + FormatNumber(d->estimated_error, 2) + " (" + d->error_basis +
           ") is over the tolerance " + FormatNumber(s.tolerance) +
           (s.method == Method::kAuto
                ? ": no method AUTO has meets it here; raise tolerance, or change the scene"
                : ": set method to AUTO, or raise tolerance")});
}

// A method asked for by name is sampled as AUTO's choice is (issue 18),
// unless the scene gives its own sampling (SamplingGiven).
StatusOr<RenderedImage> RenderSceneSampled(const SceneDesc& s, const RenderOptions& o) {
  const long long pixels = static_cast<long long>(s.sensor.pixels_x) * s.sensor.pixels_y;
  if (SamplingGiven(s)) return RenderSceneOnce(s, o);
  if (pixels > kConvergenceCheckPixels) {
    FRINGE_RETURN_IF_ERROR(ValidateScene(s, o.limits));
    return RenderLargeSensor(s, o);
  }
  FRINGE_ASSIGN_OR_RETURN(RenderedImage img, RenderSceneOnce(s, o));
  const Method method = img.diagnostics.method;
  const LadderChecks checks{.offset = img.diagnostics.dimension == Dimension::k1D &&
                                      method != Method::kWdf};
  FRINGE_ASSIGN_OR_RETURN(img, ConvergeSampling(s, std::move(img), kMaxRefinements,
                                                "a sensor of " + std::to_string(pixels) +
                                                    " pixels, so the sampling is checked for "
                                                    "convergence",
                                                PinnedTo(method, o), checks));
  // (A few pixels are where FRESNEL's spot checks see most: 8 x 8 pixels of
  // a 0.3 mm disk at 5 mm on a 3 mm sensor had come back 0.125 off.)
  return ExactWhereFresnelFlagged(s, std::move(img), o);
}

}  // namespace

StatusOr<RenderedImage> RenderScene(const SceneDesc& s, const RenderOptions& o) {
  FRINGE_ASSIGN_OR_RETURN(RenderedImage img, RenderSceneSampled(s, o));
  WarnIfOverTolerance(s, &img.diagnostics);
  return img;
}

namespace {

StatusOr<RenderedImage> RenderSceneOnce(const SceneDesc& s, const RenderOptions& o) {
  FRINGE_RETURN_IF_ERROR(ValidateScene(s, o.limits));
  FRINGE_RETURN_IF_ERROR(CheckCancelled(o));
  const Spectrum spectrum = s.spectrum ? *MakeSpectrum(*s.spectrum) : DefaultSpectrum();
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(s.grating));
  Planes planes = SensorPlanes(s);
  RenderDiagnostics d;
  d.wavelengths = spectrum.size();
  d.wavelengths_rendered = spectrum.size();
  Progress(o, "plan", 0);

  StatusOr<Planes> result = s.method == Method::kAuto && spectrum.size() >= kMinWavelengthsToThin
                                ? RenderFewerWavelengths(s, *t, spectrum, planes, o, &d)
                                : RenderPlanes(s, *t, spectrum, planes, o, &d);
  if (!result.ok()) return result.status();
  const Regime regime = SceneRegime(s, *t, spectrum, planes);
  d.fresnel_number = regime.fresnel_number;
  d.max_angle = regime.max_angle;
  WarnIfSensorAliases(s, *t, spectrum, &d);
  if (o.plan != nullptr) {  // a dry run: the image's shape and what made it, no pixels
    RenderedImage img;
    img.width = s.sensor.pixels_x;
    img.height = s.sensor.pixels_y;
    img.channels = OutputChannels(s);
    img.wavelengths = spectrum.wavelengths;
    img.diagnostics = std::move(d);
    return img;
  }
  Progress(o, "compose", 1);
  FRINGE_ASSIGN_OR_RETURN(RenderedImage img, Compose(s, spectrum, *result));
  for (std::vector<double>& plane : result->spectral) GiveBack(std::move(plane));
  img.diagnostics = std::move(d);
  return img;
}

}  // namespace

Grid1D SensorSamplesX(const SceneDesc& s) { return SensorPlanes(s).x; }

Status CheckCancelled(const RenderOptions& o) {
  if (o.cancel != nullptr && o.cancel->load()) return CancelledError("render cancelled");
  return OkStatus();
}

int OutputChannels(const SceneDesc& s) {
  if (s.output == OutputKind::kIntensity) return 1;
  if (s.output == OutputKind::kRgb) return 3;
  if (!s.spectrum) return DefaultSpectrum().size();
  const StatusOr<Spectrum> spectrum = MakeSpectrum(*s.spectrum);
  return spectrum.ok() ? spectrum->size() : 1;
}

StatusOr<RenderedImage> ComposeImage(const SceneDesc& s, const Spectrum& spectrum,
                                     std::vector<std::vector<double>> spectral) {
  Planes planes = SensorPlanes(s);
  planes.spectral = std::move(spectral);
  return Compose(s, spectrum, planes);
}

Regime SceneRegimeOf(const SceneDesc& s, const Transmittance& t, const Spectrum& spectrum) {
  return SceneRegime(s, t, spectrum, SensorPlanes(s));
}

}  // namespace fringe
