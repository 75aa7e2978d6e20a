#include "fringe/render/sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <variant>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/base/relative_l2.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/planning/plan.h"
#include "fringe/planning/sampling.h"
#include "fringe/scene/profile.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/angular_spectrum.h"
#include "fringe/wave/periodic.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

// Planes AUTO plans to choose the sweep's method: every one up to this
// many, else this many evenly spread, the ends included.
constexpr int kPlannedPlanes = 17;
// The shared spectra (one window per wavelength) are held for the whole
// sweep: beyond this the planes are rendered one by one instead.
constexpr double kMaxSharedBytes = 1 << 30;

int MethodRank(Method m) {
  switch (m) {
    case Method::kFraunhofer:
      return 0;
    case Method::kWdf:
      return 1;
    case Method::kFresnel:
      return 2;
    case Method::kAngularSpectrum:
    case Method::kRayleighSommerfeld:  // as exact: AUTO takes it on few pixels, for its cost
      return 3;
    default:
      return -1;
  }
}

std::string PlaneName(const SweepAxis& axis, int index) {
  return "sweep plane " + std::to_string(index) + " (" + SweepFieldName(axis.parameter) + " = " +
         FormatNumber(SweepValue(axis, index)) + " " + SweepUnit(axis.parameter) + ")";
}

// The planes a shared sweep checks against single renders: the first and
// the last. The prepared line's grid is the nearest plane's (the finest any
// plane asks for) and its window holds the farthest plane's passband and
// the nearest one's padding, so the two ends are where its sampling meets a
// plane's own; every plane between is sampled at least as finely as a
// single render of it would be (Sweep.EveryPlaneIsWithinTheToleranceOfA-
// SingleRenderOfIt checks each). A middle check had cost a third of a
// 256-plane carpet.
std::vector<int> CheckedPlanes(int count) {
  return count > 1 ? std::vector<int>{0, count - 1} : std::vector<int>{0};
}

std::vector<int> PlannedIndices(int count) {
  std::vector<int> out;
  const int n = std::min(count, kPlannedPlanes);
  for (int k = 0; k < n; ++k) {
    const int i = n == 1 ? 0 : static_cast<int>(std::lround(double(k) * (count - 1) / (n - 1)));
    if (out.empty() || out.back() != i) out.push_back(i);
  }
  return out;
}

Status CancelledUnless(bool go) {
  return go ? OkStatus() : CancelledError("the sweep's receiver stopped it");
}

// Whether the line carpet applies: one line along x through free space by
// an exact solver, swept in distance under a coherent source, or in the
// plane wave's angle (the grating's spectrum is the same for every tilt:
// AngularSpectrumLine::At(z, sine)).
bool SharedSpectrumApplies(const SceneDesc& s, const SweepAxis& a, const Transmittance& t) {
  if (!s.elements.empty() || s.sensor.pixels_y != 1) return false;
  if (s.method != Method::kAuto && s.method != Method::kAngularSpectrum) return false;
  if (!t.IsSeparable() || !t.YProfile().IsOpen() || !std::isfinite(t.HalfWidthX())) return false;
  if (IsUnboundedPeriodic(t)) return false;
  if (a.parameter == SweepParameter::kAngleX) return std::holds_alternative<PlaneWave>(s.source);
  // In wavelength: one spectrum of a grating that does not depend on it.
  if (a.parameter == SweepParameter::kWavelength) {
    return std::holds_alternative<PlaneWave>(s.source) && !t.DependsOnWavelength();
  }
  if (a.parameter != SweepParameter::kDistance) return false;
  return std::holds_alternative<PlaneWave>(s.source) ||
         std::holds_alternative<PointSource>(s.source) ||
         std::holds_alternative<GaussianBeam>(s.source);
}

// Whether one WDF serves every plane: WDF by name on a bounded line grating
// in free space under a plane wave, swept in distance or in the wave's angle
// (ShearableWdf::Project takes any distance and u offset: each plane one
// shear and one projection).
bool SharedWdfApplies(const SceneDesc& s, const SweepAxis& a, const Transmittance& t) {
  if (s.method != Method::kWdf || !s.elements.empty() || s.sensor.pixels_y != 1) return false;
  if (a.parameter != SweepParameter::kDistance && a.parameter != SweepParameter::kAngleX) {
    return false;
  }
  if (!t.IsSeparable() || !t.YProfile().IsOpen() || !std::isfinite(t.HalfWidthX())) return false;
  return !IsUnboundedPeriodic(t) && std::holds_alternative<PlaneWave>(s.source);
}

// The sines of the plane wave's tilt over the sweep.
std::pair<double, double> SineRange(const SceneDesc& s, const SweepAxis& a) {
  if (a.parameter == SweepParameter::kAngleX) return {std::sin(a.first), std::sin(a.last)};
  const double sine = std::sin(std::get<PlaneWave>(s.source).angle_x);
  return {sine, sine};
}

// The WDF columns the planes' rays use on `grid` at `lambda`: the first
// and last planes' (ChooseWdfColumns), at the finer u step of the two (the
// farther plane's), their union.
WdfColumns SharedColumns(const Grid1D& grid, const SceneDesc& s, const SweepAxis& a,
                         double lambda) {
  const internal::Span target = internal::SpanOf(SensorSamplesX(s));
  // (Not a structured binding: clang's C++20 does not capture one.)
  const std::pair<double, double> sines = SineRange(s, a);
  auto columns = [&](const SceneDesc& plane) {
    return ChooseWdfColumns(grid, plane.distance, target.lo, target.hi, lambda, lambda,
                            sines.first, sines.second, /*exact_map=*/true);
  };
  WdfColumns first = columns(SweepPlaneScene(s, a, 0)), last = columns(SweepPlaneScene(s, a, a.count - 1));
  if (first.lag_size > last.lag_size) std::swap(first, last);
  // first's columns at last's step (u = (k - lag / 2) / (2 lag dx)).
  const double scale = double(last.lag_size) / first.lag_size;
  const double lo = (first.first - first.lag_size / 2) * scale + last.lag_size / 2,
               hi = (first.first + first.count - 1 - first.lag_size / 2) * scale + last.lag_size / 2;
  const int begin = std::clamp(std::min(last.first, static_cast<int>(std::floor(lo))), 0,
                               last.lag_size - 1),
            end = std::clamp(std::max(last.first + last.count - 1, static_cast<int>(std::ceil(hi))),
                             0, last.lag_size - 1);
  return {last.lag_size, begin, std::max(0, end - begin + 1)};
}

// The nearest and farthest planes' distances, and what else varies over
// them (the tilts' sines, the longest wavelength; none for a distance sweep).
struct SharedRange {
  double z_min, z_max;
  AngularSpectrumLine::Variation variation;
};

SharedRange RangeOf(const SceneDesc& s, const SweepAxis& a) {
  if (a.parameter == SweepParameter::kAngleX) {
    return {s.distance, s.distance, {std::sin(a.first), std::sin(a.last), 0}};
  }
  if (a.parameter == SweepParameter::kWavelength) {
    const double sine = std::sin(std::get<PlaneWave>(s.source).angle_x);
    return {s.distance, s.distance, {sine, sine, a.last}};
  }
  return {a.first, a.last, {}};
}

// Whether the unbounded grating's orders serve every plane: a line along x
// swept in distance through free space under a plane wave, by a method its
// orders render (AUTO: ANGULAR_SPECTRUM, their exact sum).
bool SharedOrdersApply(const SceneDesc& s, const SweepAxis& a, const Transmittance& t) {
  if (a.parameter != SweepParameter::kDistance || !s.elements.empty()) return false;
  if (s.sensor.pixels_y != 1 || !IsUnboundedPeriodic(t)) return false;
  if (!t.IsSeparable() || !t.YProfile().IsOpen()) return false;
  if (s.method == Method::kFraunhofer) return false;
  return std::holds_alternative<PlaneWave>(s.source);
}

Spectrum SpectrumOf(const SceneDesc& s) {
  if (!s.spectrum) return DefaultSpectrum();
  StatusOr<Spectrum> sp = MakeSpectrum(*s.spectrum);
  return sp.ok() ? *sp : DefaultSpectrum();
}

LineScene LineOf(const SceneDesc& s, const Spectrum& spectrum) {
  return LineScene{.grating = s.grating,
                   .source = s.source,
                   .spectrum = spectrum,
                   .distance = s.distance,
                   .sensor = SensorSamplesX(s),
                   .method = Method::kAngularSpectrum,
                   .tolerance = s.tolerance,
                   .sampling_factor = s.sampling_factor};
}

// The carpet's grating grid: the rule's at the first and the last plane
// (the nearest and farthest, or the two steepest tilts), the finer of the
// two (every plane's directions carried).
StatusOr<Grid1D> SharedGrid(const SceneDesc& s, const SweepAxis& a, const Transmittance& t,
                            const Spectrum& spectrum, const RenderLimits& limits) {
  // (Each end plane with its own wavelengths: a wavelength sweep's differ.)
  auto rule = [&](int i) {
    const SceneDesc plane = SweepPlaneScene(s, a, i);
    return LineGridRule(
        LineOf(plane, a.parameter == SweepParameter::kWavelength ? SpectrumOf(plane) : spectrum),
        t, s.sampling_factor, limits.max_grating_samples);
  };
  FRINGE_ASSIGN_OR_RETURN(const Grid1D near, rule(0));
  FRINGE_ASSIGN_OR_RETURN(const Grid1D far, rule(a.count - 1));
  const Grid1D& finer = near.pitch <= far.pitch ? near : far;
  // On the sensor's points (a whole number of samples a pixel, one on each
  // point): each plane's inverse transform then lands on the sensor as it
  // is, with no chirp-z (three transforms) between.
  const Grid1D sensor = SensorSamplesX(s);
  const int per = std::max(1, static_cast<int>(std::ceil(sensor.pitch / finer.pitch - 1e-9)));
  const double pitch = sensor.pitch / per;
  const double lo = finer.origin, hi = finer.at(finer.n - 1);
  const double origin = sensor.origin - std::ceil((sensor.origin - lo) / pitch - 1e-9) * pitch;
  const double n = std::floor((hi - origin) / pitch + 1e-9) + 1;  // (compared before any cast)
  if (!(n <= limits.max_grating_samples)) return finer;
  return Grid1D{static_cast<int>(n), pitch, origin};
}

struct SharedCost {
  double bytes = 0, plane_seconds = 0;
  int window = 0;
};

SharedCost PredictShared(const SceneDesc& s, const SweepAxis& a, const Grid1D& grid,
                         const Transmittance& t, const Spectrum& spectrum) {
  SharedCost c;
  const Grid1D sensor = SensorSamplesX(s);
  const SharedRange range = RangeOf(s, a);
  // (A wavelength sweep: one line, its window the longest wavelength's.)
  const std::vector<double> wavelengths = a.parameter == SweepParameter::kWavelength
                                              ? std::vector<double>{a.last}
                                              : spectrum.wavelengths;
  for (double lambda : wavelengths) {
    const double w = std::max(AngularSpectrumWindowSize(grid, -t.HalfWidthX(), t.HalfWidthX(),
                                                        sensor, range.z_min, lambda),
                              AngularSpectrumWindowSize(grid, -t.HalfWidthX(), t.HalfWidthX(),
                                                        sensor, range.z_max, lambda));
    c.window = std::max(c.window, static_cast<int>(std::min(w, 2e9)));
    // What a prepared line holds: its spectrum (16 bytes a bin), its axial
    // wavenumbers (8), the input field (16 a sample), and a run's phases
    // and steps (32 a bin).
    c.bytes += 56 * w + 16.0 * grid.n;
    // A transfer function (a square root and a sine a bin) and a chirp-z
    // inverse onto the sensor (three transforms of the window and pixels).
    const double n = w + sensor.n;
    c.plane_seconds += 2e-8 * w + 3 * 5e-9 * n * std::log2(n);
  }
  return c;
}

std::string Reuse(const SharedCost& c, std::size_t wavelengths, int planes) {
  return "the grating's field and its angular spectrum made once per wavelength (" +
         std::to_string(wavelengths) + ", a window of " + std::to_string(c.window) +
         " samples); each of the " + std::to_string(planes) +
         " planes one transfer function and one inverse transform onto the sensor";
}

}  // namespace

const char* SweepParameterName(SweepParameter p) {
  switch (p) {
    case SweepParameter::kDistance:
      return "DISTANCE";
    case SweepParameter::kAngleX:
      return "ANGLE_X";
    case SweepParameter::kSourceX:
      return "SOURCE_X";
    case SweepParameter::kWavelength:
      return "WAVELENGTH";
  }
  return "?";
}

const char* SweepFieldName(SweepParameter p) {
  switch (p) {
    case SweepParameter::kDistance:
      return "distance";
    case SweepParameter::kAngleX:
      return "source.planeWave.angleX";
    case SweepParameter::kSourceX:
      return "source.pointSource.x";
    case SweepParameter::kWavelength:
      return "spectrum.wavelengths";
  }
  return "?";
}

const char* SweepUnit(SweepParameter p) { return p == SweepParameter::kAngleX ? "rad" : "m"; }

double SweepValue(const SweepAxis& axis, int index) {
  if (axis.count <= 1) return axis.first;
  if (index == axis.count - 1) return axis.last;
  return axis.first + (axis.last - axis.first) * index / (axis.count - 1);
}

SceneDesc SweepPlaneScene(const SceneDesc& scene, const SweepAxis& axis, int index) {
  SceneDesc s = scene;
  const double v = SweepValue(axis, index);
  switch (axis.parameter) {
    case SweepParameter::kDistance:
      s.distance = v;
      break;
    case SweepParameter::kAngleX:
      if (auto* p = std::get_if<PlaneWave>(&s.source)) p->angle_x = v;
      break;
    case SweepParameter::kSourceX:
      if (auto* p = std::get_if<PointSource>(&s.source)) p->x = v;
      break;
    case SweepParameter::kWavelength:
      s.spectrum = WavelengthList{{v}, {}};
      break;
  }
  return s;
}

Status ValidateSweep(const SceneDesc& scene, const SweepAxis& axis, const RenderLimits& limits,
                     int max_planes) {
  if (axis.count < 1 || axis.count > max_planes) {
    return InvalidArgumentError("axis.count must be 1.." + std::to_string(max_planes) + ", got " +
                                std::to_string(axis.count));
  }
  if (!std::isfinite(axis.first)) {
    return InvalidArgumentError("axis.first must be a finite number, got " +
                                FormatNumber(axis.first));
  }
  if (!std::isfinite(axis.last)) {
    return InvalidArgumentError("axis.last must be a finite number, got " +
                                FormatNumber(axis.last));
  }
  if (axis.last < axis.first) {
    return InvalidArgumentError("axis.last must be >= axis.first (a sweep runs upward), got " +
                                FormatNumber(axis.last) + " < " + FormatNumber(axis.first));
  }
  if (axis.count > 1 && !(axis.last > axis.first)) {
    return InvalidArgumentError("axis.last must be > axis.first for " + std::to_string(axis.count) +
                                " planes (the range " + FormatNumber(axis.first) + ".." +
                                FormatNumber(axis.last) + " is empty)");
  }
  if (axis.parameter == SweepParameter::kAngleX &&
      !std::holds_alternative<PlaneWave>(scene.source)) {
    return InvalidArgumentError(
        "axis.parameter ANGLE_X sweeps source.planeWave.angleX: the scene's source must be a "
        "planeWave");
  }
  if (axis.parameter == SweepParameter::kSourceX &&
      !std::holds_alternative<PointSource>(scene.source)) {
    return InvalidArgumentError(
        "axis.parameter SOURCE_X sweeps source.pointSource.x: the scene's source must be a "
        "pointSource");
  }
  // RGB needs each plane's one wavelength visible.
  if (axis.parameter == SweepParameter::kWavelength && scene.output == OutputKind::kRgb &&
      (axis.first < 360e-9 || axis.last > 830e-9)) {
    return InvalidArgumentError(
        "axis: an RGB sweep of the wavelength needs each plane's wavelength visible (360..830 "
        "nm), got " +
        FormatNumber(axis.first) + ".." + FormatNumber(axis.last) +
        " m: narrow the range, or set output to INTENSITY or SPECTRAL");
  }
  // The first and the last plane's scenes (each field's valid values are an
  // interval, so the planes between are valid when both ends are; a scene
  // is not validated 4096 times); the first failure names its plane.
  for (int i : {0, axis.count - 1}) {
    if (Status s = ValidateScene(SweepPlaneScene(scene, axis, i), limits); !s.ok()) {
      return Status(s.code(), PlaneName(axis, i) + ": " + s.message());
    }
  }
  return OkStatus();
}

namespace {

// The planned seconds of the single renders a shared sweep checks its
// planes against (the first and last); `last`: the last one's.
double CheckedPlanesSeconds(const SceneDesc& scene, const SweepAxis& axis, const RenderOptions& dry,
                            double* last = nullptr) {
  double seconds = 0;
  for (int i : CheckedPlanes(axis.count)) {
    StatusOr<RenderPlan> p = PlanScene(SweepPlaneScene(scene, axis, i), dry);
    if (!p.ok()) continue;
    seconds += p->predicted_seconds;
    if (last != nullptr) *last = p->predicted_seconds;
  }
  return seconds;
}

}  // namespace

StatusOr<SweepChoice> PlanSweep(const SceneDesc& scene, const SweepAxis& axis,
                                const RenderOptions& options, int max_planes) {
  FRINGE_RETURN_IF_ERROR(ValidateSweep(scene, axis, options.limits, max_planes));
  FRINGE_ASSIGN_OR_RETURN(std::unique_ptr<Transmittance> t, MakeTransmittance(scene.grating));
  const Spectrum spectrum = SpectrumOf(scene);
  SweepChoice c;
  const SceneDesc first = SweepPlaneScene(scene, axis, 0);
  c.width = first.sensor.pixels_x;
  c.height = first.sensor.pixels_y;
  c.channels = OutputChannels(first);
  RenderOptions dry = options;
  dry.progress = nullptr;
  if (SharedOrdersApply(scene, axis, *t)) {
    c.method = scene.method == Method::kAuto ? Method::kAngularSpectrum : scene.method;
    c.shared = true;
    c.reason = std::string(scene.method == Method::kAuto ? "AUTO: " : "") + MethodName(c.method) +
               " for every plane: an unbounded periodic grating's diffraction orders" +
               (c.method == Method::kAngularSpectrum ? ", summed exactly at each distance" : "");
    c.reuse = "the orders' coefficients made once per wavelength (" +
              std::to_string(spectrum.wavelengths.size()) + "); each of the " +
              std::to_string(axis.count) +
              " planes the orders' phases and their sum at the sensor's points";
    double one = 0;
    const double checks = CheckedPlanesSeconds(scene, axis, dry, &one);
    // (A plane: the orders' phases and one chirp-z, about half a render.)
    c.predicted_seconds = checks + axis.count * 0.5 * one;
    return c;
  }
  if (SharedWdfApplies(scene, axis, *t)) {
    StatusOr<Grid1D> grid = SharedGrid(scene, axis, *t, spectrum, options.limits);
    if (grid.ok()) {
      double bytes = 0, cells = 0;
      int columns = 0;
      for (double lambda : spectrum.wavelengths) {
        const WdfColumns band = SharedColumns(*grid, scene, axis, lambda);
        bytes += WdfBandBytes(grid->n, band.count);  // (every wavelength's held at once)
        cells += static_cast<double>(grid->n) * band.count;
        columns = std::max(columns, band.count);
      }
      if (bytes <= static_cast<double>(options.limits.max_wdf_bytes)) {
        c.method = Method::kWdf;
        c.shared = true;
        c.reason = "WDF as requested, for every plane: one WDF of the grating's field serves them all";
        c.reuse = "the grating's WDF made once per wavelength (" +
                  std::to_string(spectrum.wavelengths.size()) + ", " + std::to_string(grid->n) +
                  " x " + std::to_string(columns) + " cells, the columns any plane's rays use); each of the " +
                  std::to_string(axis.count) + " planes one shear and one projection onto the sensor";
        // (A projection: about 3 ns a cell, measured.)
        c.predicted_seconds = CheckedPlanesSeconds(scene, axis, dry) + axis.count * 3e-9 * cells;
        return c;
      }
    }
  }
  if (SharedSpectrumApplies(scene, axis, *t)) {
    StatusOr<Grid1D> grid = SharedGrid(scene, axis, *t, spectrum, options.limits);
    if (grid.ok()) {
      const SharedCost cost = PredictShared(scene, axis, *grid, *t, spectrum);
      if (cost.bytes <= kMaxSharedBytes) {
        c.method = Method::kAngularSpectrum;
        c.shared = true;
        c.reason = std::string(scene.method == Method::kAuto ? "AUTO: " : "") +
                   "ANGULAR_SPECTRUM for every plane: exact scalar theory at each plane, and "
                   "one angular spectrum of the grating's field serves them all";
        c.reuse = Reuse(cost,
                        axis.parameter == SweepParameter::kWavelength ? 1 : spectrum.wavelengths.size(),
                        axis.count);
        // The checks' single renders, and the planes.
        c.predicted_seconds =
            CheckedPlanesSeconds(scene, axis, dry) + axis.count * cost.plane_seconds;
        return c;
      }
    }
  }
  const std::vector<int> planned = PlannedIndices(axis.count);
  c.planned_planes = static_cast<int>(planned.size());
  int worst = -1;
  std::string worst_reason;
  double seconds = 0;
  for (int i : planned) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(options));
    SceneDesc plane = SweepPlaneScene(scene, axis, i);
    StatusOr<RenderPlan> p = PlanScene(plane, dry);
    if (!p.ok()) return Status(p.status().code(), PlaneName(axis, i) + ": " + p.status().message());
    seconds += p->predicted_seconds;
    const Method m = p->diagnostics.method;
    if (worst < 0 || MethodRank(m) > MethodRank(c.method)) {
      worst = i;
      c.method = m;
      worst_reason = p->diagnostics.reason;
    } else if (MethodRank(m) == MethodRank(c.method) && m == Method::kAngularSpectrum) {
      c.method = m;  // exact either way: the transform scales, the direct sum does not
    }
  }
  c.predicted_seconds = seconds * axis.count / std::max<std::size_t>(1, planned.size());
  if (scene.method != Method::kAuto) {
    c.method = scene.method;
    c.reason = std::string(MethodName(scene.method)) + " as requested, for every plane";
  } else {
    c.reason = "AUTO: " + std::string(MethodName(c.method)) +
               " for every plane, the most exact of AUTO's choices over " +
               std::to_string(planned.size()) +
               " planned planes (the worst plane decides: " + PlaneName(axis, worst) + ": " +
               worst_reason + ")";
  }
  c.reuse = "each plane rendered as its own scene by " + std::string(MethodName(c.method)) +
            ", reusing what the caches hold (a WDF prepared for a nearby distance, a 2D "
            "transfer function at the same distance)";
  return c;
}

namespace {

// One wavelength's intensity on the sensor at a distance, from work
// prepared once.
struct LineIntensity {
  std::vector<double> intensity;
  std::vector<Warning> warnings;
};
// One wavelength's line, prepared once: the intensities of `count`
// consecutive planes from plane `first`, in turn.
using PreparedLine =
    std::function<Status(int first, int count, std::vector<LineIntensity>* planes)>;

// Planes a thread makes in turn within a batch: the angular spectrum's
// phases step from one to the next (AngularSpectrumLine::Steps).
constexpr int kPlanesPerThread = 32;

// A line's carpet (sweep.h): every plane from one prepared line per
// wavelength (the field's angular spectrum, or an unbounded grating's
// orders, or a WDF), checked against single renders of its end planes.
class SharedLineSweep {
 public:
  SharedLineSweep(const SceneDesc& scene, const SweepAxis& axis, const RenderOptions& options,
                  const SweepChoice& choice)
      : scene_(scene), axis_(axis), options_(options), choice_(choice) {}

  // The shared lines and their checks. FAILED_PRECONDITION with
  // over_tolerance() where sharing would take planes over the tolerance.
  Status Prepare() {
    FRINGE_ASSIGN_OR_RETURN(t_, MakeTransmittance(scene_.grating));
    spectrum_ = SpectrumOf(scene_);
    Progress("prepare", 0);
    FRINGE_RETURN_IF_ERROR(IsUnboundedPeriodic(*t_)               ? PrepareOrders()
                           : choice_.method == Method::kWdf ? PrepareWdfs()
                                                            : PrepareSpectra());
    const auto checks = std::chrono::steady_clock::now();
    FRINGE_RETURN_IF_ERROR(Check());
    single_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - checks).count() /
        std::max<std::size_t>(checked_.size(), 1);
    // Sharing that takes planes over the tolerance gives way (before any
    // plane is streamed) to rendering each plane: where the single renders
    // meet it and the difference does not, or where the difference alone
    // is over it. (Where the method itself does not meet it, rendering each
    // plane would not either: the planes say so, below.)
    const double tolerance = scene_.tolerance;
    if ((estimate_ <= tolerance && template_.estimated_error > tolerance) ||
        difference_ > tolerance) {
      over_tolerance_ = true;
      return FailedPreconditionError("the shared planes' estimate " +
                                     FormatNumber(template_.estimated_error, 2) + " (" +
                                     template_.error_basis + ") is over the tolerance " +
                                     FormatNumber(scene_.tolerance));
    }
    return OkStatus();
  }

  // The planes, streamed in order (after Prepare).
  StatusOr<SweepResult> Stream(const SweepSink& sink) {
    SweepResult result;
    result.choice = choice_;
    result.checked_planes = checked_;
    result.check_difference = difference_;
    // Planes in batches, streamed in order: a run of kPlanesPerThread
    // consecutive planes a thread. A batch is all the sweep holds, whatever
    // the count.
    const int threads = ThreadsFor(options_.threads), per_batch = threads * kPlanesPerThread;
    for (int begin = 0; begin < axis_.count; begin += per_batch) {
      FRINGE_RETURN_IF_ERROR(CheckCancelled(options_));
      const int n = std::min(per_batch, axis_.count - begin);
      const int runs = (n + kPlanesPerThread - 1) / kPlanesPerThread;
      std::vector<std::optional<StatusOr<std::vector<RenderedImage>>>> batch(
          static_cast<std::size_t>(runs));
      ParallelFor(runs, threads, [&](int b, int e) {
        for (int r = b; r < e; ++r) {
          const int first = begin + r * kPlanesPerThread;
          batch[static_cast<std::size_t>(r)] =
              Planes(first, std::min(kPlanesPerThread, begin + n - first));
        }
      });
      for (int r = 0; r < runs; ++r) {
        StatusOr<std::vector<RenderedImage>>& run = *batch[static_cast<std::size_t>(r)];
        const int first = begin + r * kPlanesPerThread;
        if (!run.ok()) {
          return Status(run.status().code(),
                        PlaneName(axis_, first) + ": " + run.status().message());
        }
        for (std::size_t k = 0; k < run->size(); ++k) {
          const int i = first + static_cast<int>(k);
          RenderedImage& img = (*run)[k];
          Finish(&img.diagnostics);
          FRINGE_RETURN_IF_ERROR(
              CancelledUnless(sink.plane(i, SweepValue(axis_, i), std::move(img))));
          ++result.planes;
        }
      }
      Progress("sweep", double(begin + n) / axis_.count);
    }
    return result;
  }

  // Whether Prepare stopped because the checks put the shared planes over
  // the tolerance (RenderSweep then renders each plane as its own scene),
  // and what a single render of a checked plane took (s).
  bool over_tolerance() const { return over_tolerance_; }
  double single_seconds() const { return single_seconds_; }

 private:
  // A plane over the tolerance says so (the method's own estimate is; the
  // sharing's difference is within it).
  void Finish(RenderDiagnostics* d) const {
    if (d->estimated_error > scene_.tolerance) {
      d->warnings.push_back({WarningCode::kOverTolerance,
                             "the estimate " + FormatNumber(d->estimated_error, 2) + " (" +
                                 d->error_basis + ") is over the tolerance " +
                                 FormatNumber(scene_.tolerance) + ": " +
                                 MethodName(choice_.method) + " does not meet it here" +
                                 (scene_.method == Method::kAuto
                                      ? std::string("; raise samplingFactor or narrow the range")
                                      : std::string("; method AUTO chooses one that does"))});
    }
  }

  void Progress(const std::string& stage, double f) const {
    if (options_.progress) options_.progress(stage, f);
  }

  // Each wavelength's angular spectrum of the field after the grating.
  Status PrepareSpectra() {
    FRINGE_ASSIGN_OR_RETURN(grid_, SharedGrid(scene_, axis_, *t_, spectrum_, options_.limits));
    const Grid1D sensor = SensorSamplesX(scene_);
    const SharedRange range = RangeOf(scene_, axis_);
    const bool varied = axis_.parameter == SweepParameter::kAngleX ||
                        axis_.parameter == SweepParameter::kWavelength;
    // Swept in angle or wavelength: the grating's field at normal incidence
    // (each plane tilts its directions; one line from the shortest
    // wavelength to the longest).
    SourceDesc source = scene_.source;
    if (varied) std::get<PlaneWave>(source).angle_x = 0;
    const std::vector<double> wavelengths =
        axis_.parameter == SweepParameter::kWavelength ? std::vector<double>{axis_.first}
                                                       : spectrum_.wavelengths;
    for (double lambda : wavelengths) {
      FRINGE_RETURN_IF_ERROR(CheckCancelled(options_));
      // Kept in the store (memory) for the next sweep of this geometry.
      const std::string key =
          "sweep-as/2|" + CanonicalGrating(scene_.grating) + "|" + CanonicalSource(source) +
          "|lambda=" + CanonicalNumber(lambda) + "|grid=" + std::to_string(grid_.n) + "," +
          CanonicalNumber(grid_.pitch) + "," + CanonicalNumber(grid_.origin) +
          "|sensor=" + std::to_string(sensor.n) + "," + CanonicalNumber(sensor.pitch) + "," +
          CanonicalNumber(sensor.origin) + "|z=" + CanonicalNumber(range.z_min) + "," +
          CanonicalNumber(range.z_max) + "|tilts=" + CanonicalNumber(range.variation.sine_lo) +
          "," + CanonicalNumber(range.variation.sine_hi) +
          "|lambdaMax=" + CanonicalNumber(range.variation.lambda_max) +
          "|tolerance=" + CanonicalNumber(scene_.tolerance);
      auto found = GetOrComputeAs<AngularSpectrumLine>(
          options_.store, key,
          [&]() -> StatusOr<std::shared_ptr<const AngularSpectrumLine>> {
            const Field1D f = FieldAfterGrating(SampleX(*t_, grid_, lambda), source, lambda);
            FRINGE_ASSIGN_OR_RETURN(
                AngularSpectrumLine made,
                AngularSpectrumLine::Prepare(f, range.z_min, range.z_max, lambda, sensor,
                                             {.threads = 1, .tolerance = scene_.tolerance},
                                             /*float_phase=*/true, range.variation));
            return std::make_shared<const AngularSpectrumLine>(std::move(made));
          },
          [](const AngularSpectrumLine& l) { return l.bytes(); });
      if (!found.ok()) return found.status();
      store_uses_.push_back(found->second);
      const SweepAxis axis = axis_;
      const double dz = axis.count > 1 ? (axis.last - axis.first) / (axis.count - 1) : 0;
      auto step = std::make_shared<const std::vector<Complex>>(
          varied ? std::vector<Complex>{} : found->first->StepFactors(dz));
      const SceneDesc scene = scene_;
      lines_.push_back([line = found->first, scene, axis, dz, step, varied](
                           int first, int count, std::vector<LineIntensity>* planes) {
        // (One plane, a check's: its own phases; a run in distance: stepped;
        // in angle or wavelength: each plane its own phases.)
        std::optional<AngularSpectrumLine::Steps> steps;
        if (count > 1 && !varied) steps.emplace(*line, SweepValue(axis, first), dz, *step);
        for (int k = 0; k < count; ++k) {
          const SceneDesc plane = SweepPlaneScene(scene, axis, first + k);
          const double sine = std::sin(std::get<PlaneWave>(plane.source).angle_x);
          StatusOr<Propagated1D> made =
              steps    ? steps->Next()
              : varied ? line->At(plane.distance, sine,
                                  axis.parameter == SweepParameter::kWavelength
                                      ? SweepValue(axis, first + k)
                                      : 0.0)
                       : line->At(plane.distance);
          FRINGE_ASSIGN_OR_RETURN(Propagated1D r, std::move(made));
          LineIntensity& out = planes->emplace_back();
          out.intensity.resize(r.field.values.size());
          for (std::size_t j = 0; j < out.intensity.size(); ++j)
            out.intensity[j] = std::norm(r.field.values[j]);
          out.warnings = std::move(r.warnings);
        }
        return OkStatus();
      });
    }
    return OkStatus();
  }

  // Each wavelength's WDF of the grating's field at normal incidence, on
  // the columns every plane's rays use; a plane is its shear and projection
  // (the tilt an offset along u).
  Status PrepareWdfs() {
    FRINGE_ASSIGN_OR_RETURN(grid_, SharedGrid(scene_, axis_, *t_, spectrum_, options_.limits));
    const Grid1D sensor = SensorSamplesX(scene_);
    SourceDesc source = scene_.source;
    std::get<PlaneWave>(source).angle_x = 0;
    for (double lambda : spectrum_.wavelengths) {
      FRINGE_RETURN_IF_ERROR(CheckCancelled(options_));
      const WdfColumns band = SharedColumns(grid_, scene_, axis_, lambda);
      // Kept in the store (memory) for the next sweep of this geometry.
      const std::string key = "sweep-wdf/1|" + CanonicalGrating(scene_.grating) +
                              "|lambda=" + CanonicalNumber(lambda) + "|grid=" +
                              std::to_string(grid_.n) + "," + CanonicalNumber(grid_.pitch) + "," +
                              CanonicalNumber(grid_.origin) + "|lags=" +
                              std::to_string(band.lag_size) + "|columns=" +
                              std::to_string(band.first) + "," + std::to_string(band.count);
      auto found = GetOrComputeAs<ShearableWdf>(
          options_.store, key,
          [&]() -> StatusOr<std::shared_ptr<const ShearableWdf>> {
            const Field1D f = FieldAfterGrating(SampleX(*t_, grid_, lambda), source, lambda);
            FRINGE_ASSIGN_OR_RETURN(const PhaseSpace2D w,
                                    WdfBand(BandLimitForWdf(f), band, {.threads = 1}));
            return std::make_shared<const ShearableWdf>(ShearableWdf::Prepare(w, 1));
          },
          [](const ShearableWdf& w) { return static_cast<double>(w.bytes()); });
      if (!found.ok()) return found.status();
      store_uses_.push_back(found->second);
      const SceneDesc scene = scene_;
      const SweepAxis axis = axis_;
      lines_.push_back([wdf = found->first, scene, axis, sensor, lambda](
                           int first, int count, std::vector<LineIntensity>* planes) {
        for (int k = 0; k < count; ++k) {
          const SceneDesc plane = SweepPlaneScene(scene, axis, first + k);
          const double u0 = std::sin(std::get<PlaneWave>(plane.source).angle_x) / lambda;
          FRINGE_ASSIGN_OR_RETURN(
              Projection p,
              wdf->Project(plane.distance, lambda, u0, sensor, {RayMapping::kExact, 1}));
          planes->push_back({std::move(p.intensity), std::move(p.warnings)});
        }
        return OkStatus();
      });
    }
    return OkStatus();
  }

  // Each wavelength's orders of the unbounded grating.
  Status PrepareOrders() {
    const Grid1D sensor = SensorSamplesX(scene_);
    const double sine = std::sin(std::get<PlaneWave>(scene_.source).angle_x);
    for (double lambda : spectrum_.wavelengths) {
      FRINGE_RETURN_IF_ERROR(CheckCancelled(options_));
      FRINGE_ASSIGN_OR_RETURN(
          PeriodicOrders orders,
          PeriodicOrders::Prepare(*t_, sine, lambda, axis_.first, choice_.method,
                                  options_.limits.max_grating_samples, &sensor));
      const int m = orders.samples_per_period();
      grid_ = Grid1D{m, t_->PeriodX() / m, -0.5 * t_->PeriodX() + 0.5 * t_->PeriodX() / m};
      const SweepAxis axis = axis_;
      lines_.push_back([orders = std::move(orders), sensor, axis](
                           int first, int count, std::vector<LineIntensity>* planes) {
        for (int k = 0; k < count; ++k) {
          FRINGE_ASSIGN_OR_RETURN(
              PeriodicLine r, orders.Line(SweepValue(axis, first + k), sensor, RayMapping::kExact));
          planes->push_back({std::move(r.intensity), std::move(r.warnings)});
        }
        return OkStatus();
      });
    }
    return OkStatus();
  }

  // Planes first .. first + count - 1 from the prepared lines: the
  // wavelengths' intensities composed as a single render composes them.
  StatusOr<std::vector<RenderedImage>> Planes(int first, int count) const {
    std::vector<std::vector<LineIntensity>> lines(lines_.size());  // [wavelength][plane]
    for (std::size_t l = 0; l < lines_.size(); ++l) {
      FRINGE_RETURN_IF_ERROR(lines_[l](first, count, &lines[l]));
    }
    std::vector<RenderedImage> out;
    for (int k = 0; k < count; ++k) {
      const SceneDesc plane = SweepPlaneScene(scene_, axis_, first + k);
      std::vector<std::vector<double>> spectral;
      std::vector<Warning> warnings;
      for (std::vector<LineIntensity>& line : lines) {
        spectral.push_back(std::move(line[static_cast<std::size_t>(k)].intensity));
        MergeWarnings(std::move(line[static_cast<std::size_t>(k)].warnings), &warnings);
      }
      // (A wavelength sweep's plane: its own wavelength.)
      const Spectrum own =
          axis_.parameter == SweepParameter::kWavelength ? SpectrumOf(plane) : spectrum_;
      FRINGE_ASSIGN_OR_RETURN(RenderedImage img, ComposeImage(plane, own, std::move(spectral)));
      RenderDiagnostics& d = img.diagnostics;
      d = template_;
      d.warnings = std::move(warnings);
      const Regime regime = SceneRegimeOf(plane, *t_, own);
      d.fresnel_number = regime.fresnel_number;
      d.max_angle = regime.max_angle;
      out.push_back(std::move(img));
    }
    return out;
  }

  // Single renders of the first and last planes, against the
  // sweep's: their own estimate plus the largest difference bounds every
  // plane's error.
  Status Check() {
    for (int i : CheckedPlanes(axis_.count)) {
      FRINGE_RETURN_IF_ERROR(CheckCancelled(options_));
      Progress("check (plane " + std::to_string(i) + ")", 0);
      SceneDesc plane = SweepPlaneScene(scene_, axis_, i);
      plane.method = choice_.method;
      RenderOptions single = options_;
      single.progress = nullptr;
      StatusOr<RenderedImage> one = RenderScene(plane, single);
      if (!one.ok()) {
        return Status(one.status().code(), PlaneName(axis_, i) + ": " + one.status().message());
      }
      StatusOr<std::vector<RenderedImage>> mine_planes = Planes(i, 1);
      if (!mine_planes.ok()) {
        return Status(mine_planes.status().code(),
                      PlaneName(axis_, i) + ": " + mine_planes.status().message());
      }
      const RenderedImage& mine = mine_planes->front();
      difference_ = std::max(difference_, RelativeL2(mine.pixels, one->pixels));
      estimate_ = std::max(estimate_, one->diagnostics.estimated_error);
      if (checked_.empty()) template_ = one->diagnostics;
      checked_.push_back(i);
    }
    template_.method = choice_.method;
    template_.reason = choice_.reason + "; " + choice_.reuse;
    template_.grating_samples_x = grid_.n;
    template_.grating_pitch_x = grid_.pitch;
    template_.grating_samples_y = 0;
    template_.grating_pitch_y = 0;
    template_.estimated_error = estimate_ + difference_;
    std::string planes;
    for (int i : checked_) planes += (planes.empty() ? "" : ", ") + std::to_string(i);
    template_.error_basis = "single renders of planes " + planes + " (their own estimate " +
                            FormatNumber(estimate_, 2) +
                            "), plus the largest difference of the sweep's planes from them (" +
                            FormatNumber(difference_, 2) + ")";
    template_.store_uses = store_uses_;
    template_.warnings.clear();
    template_.ladder_refinements = 0;
    return OkStatus();
  }


  const SceneDesc scene_;
  const SweepAxis axis_;
  const RenderOptions options_;
  const SweepChoice choice_;
  std::unique_ptr<Transmittance> t_;
  Spectrum spectrum_;
  Grid1D grid_;
  std::vector<PreparedLine> lines_;    // per wavelength
  std::vector<StoreTier> store_uses_;  // each shared spectrum: computed, or a cache tier
  std::vector<int> checked_;
  double difference_ = 0, estimate_ = 0;
  bool over_tolerance_ = false;
  double single_seconds_ = 0;
  RenderDiagnostics template_;
};

StatusOr<SweepResult> PlaneByPlane(const SceneDesc& scene, const SweepAxis& axis,
                                   const RenderOptions& options, const SweepChoice& choice,
                                   const SweepSink& sink) {
  SweepResult result;
  result.choice = choice;
  for (int i = 0; i < axis.count; ++i) {
    FRINGE_RETURN_IF_ERROR(CheckCancelled(options));
    SceneDesc plane = SweepPlaneScene(scene, axis, i);
    plane.method = choice.method;
    RenderOptions one = options;
    if (options.progress) {
      one.progress = [&options, i, n = axis.count](const std::string& stage, double f) {
        options.progress(
            "plane " + std::to_string(i + 1) + " of " + std::to_string(n) + ": " + stage,
            (i + std::clamp(f, 0.0, 1.0)) / n);
      };
    }
    StatusOr<RenderedImage> img = RenderScene(plane, one);
    if (!img.ok()) {
      return Status(img.status().code(), PlaneName(axis, i) + ": " + img.status().message());
    }
    img->diagnostics.reason = choice.reason + "; this plane: " + img->diagnostics.reason;
    FRINGE_RETURN_IF_ERROR(CancelledUnless(sink.plane(i, SweepValue(axis, i), std::move(*img))));
    ++result.planes;
  }
  return result;
}

}  // namespace

StatusOr<SweepResult> RenderSweep(const SceneDesc& scene, const SweepAxis& axis,
                                  const RenderOptions& options, const SweepSink& sink,
                                  int max_planes) {
  if (options.plan != nullptr) return InvalidArgumentError("a sweep has no dry run: PlanSweep");
  const auto start = std::chrono::steady_clock::now();
  if (options.progress) options.progress("plan", 0);
  FRINGE_ASSIGN_OR_RETURN(const SweepChoice choice, PlanSweep(scene, axis, options, max_planes));
  // A shared sweep prepares and checks its lines first, so that the plan
  // the receiver is told is the one that makes the planes.
  SweepChoice chosen = choice;
  std::optional<SharedLineSweep> shared;
  if (choice.shared) {
    shared.emplace(scene, axis, options, choice);
    if (Status s = shared->Prepare(); !s.ok()) {
      if (!shared->over_tolerance()) return s;
      // No silent miss and no loss: the planes as their own scenes (the
      // shared lines freed first).
      chosen.shared = false;
      chosen.reason += "; " + std::string(s.message()) +
                       ", so each plane is rendered as its own scene";
      chosen.reuse.clear();
      chosen.predicted_seconds = axis.count * shared->single_seconds();
      shared.reset();
    }
  }
  if (sink.start) FRINGE_RETURN_IF_ERROR(CancelledUnless(sink.start(chosen)));
  StatusOr<SweepResult> r =
      shared ? shared->Stream(sink) : PlaneByPlane(scene, axis, options, chosen, sink);
  if (r.ok()) {
    r->compute_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return r;
}

}  // namespace fringe
