#include "fringe/wave/propagation.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/base/recent_cache.h"
#include "fringe/planning/sampling.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/spectrum.h"
#include "fringe/wave/angular_spectrum.h"
#include "fringe/wave/czt.h"
#include "fringe/wave/fft.h"
#include "fringe/wave/fraunhofer.h"
#include "fringe/wave/fresnel.h"
#include "fringe/wave/propagation_internal.h"
#include "fringe/wave/rayleigh_sommerfeld.h"

namespace fringe {

const char* MethodName(Method method) {
  switch (method) {
    case Method::kAuto:
      return "AUTO";
    case Method::kWdf:
      return "WDF";
    case Method::kFresnel:
      return "FRESNEL";
    case Method::kAngularSpectrum:
      return "ANGULAR_SPECTRUM";
    case Method::kRayleighSommerfeld:
      return "RAYLEIGH_SOMMERFELD";
    case Method::kFraunhofer:
      return "FRAUNHOFER";
  }
  return "UNKNOWN";
}

const char* WarningCodeName(WarningCode code) {
  switch (code) {
    case WarningCode::kUndersampled:
      return "UNDERSAMPLED";
    case WarningCode::kWrapped:
      return "WRAPPED";
    case WarningCode::kEvanescentDropped:
      return "EVANESCENT_DROPPED";
    case WarningCode::kBandLimited:
      return "BAND_LIMITED";
    case WarningCode::kOutsideFarField:
      return "OUTSIDE_FAR_FIELD";
    case WarningCode::kNonParaxial:
      return "NON_PARAXIAL";
    case WarningCode::kNegativeIntensity:
      return "NEGATIVE_INTENSITY";
    case WarningCode::kOverTolerance:
      return "OVER_TOLERANCE";
  }
  return "UNKNOWN";
}

bool HasWarning(const std::vector<Warning>& warnings, WarningCode code) {
  return std::any_of(warnings.begin(), warnings.end(),
                     [code](const Warning& w) { return w.code == code; });
}

void MergeWarnings(std::vector<Warning> from, std::vector<Warning>* into) {
  for (Warning& w : from) {
    if (!HasWarning(*into, w.code)) into->push_back(std::move(w));
  }
}

double MostNegative(const std::vector<double>& intensity) {
  double peak = 0, low = 0;
  for (double v : intensity) {
    peak = std::max(peak, v);
    low = std::min(low, v);
  }
  return peak > 0 && low < 0 ? low / peak : 0.0;
}

void WarnIfNegative(double most_negative, const std::string& cause,
                    std::vector<Warning>* warnings) {
  if (most_negative < -1e-6) {
    warnings->push_back(
        {WarningCode::kNegativeIntensity,
         "intensity reaches " + FormatNumber(most_negative) + " of its peak: " + cause});
  }
}

namespace {

constexpr int kMaxSourcePoints = 20000;

template <typename Field, typename Grid>
StatusOr<std::conditional_t<std::is_same_v<Field, Field1D>, Propagated1D, Propagated2D>> Dispatch(
    Method method, const Field& input, double distance, double wavelength, const Grid& sensor,
    const PropagationOptions& options) {
  switch (method) {
    case Method::kFresnel:
      return PropagateFresnel(input, distance, wavelength, sensor, options);
    case Method::kAngularSpectrum:
      return PropagateAngularSpectrum(input, distance, wavelength, sensor, options);
    case Method::kRayleighSommerfeld:
      return PropagateRayleighSommerfeld(input, distance, wavelength, sensor, options);
    case Method::kFraunhofer:
      return PropagateFraunhofer(input, distance, wavelength, sensor, options);
    case Method::kAuto:
    case Method::kWdf:
      break;
  }
  return InvalidArgumentError(std::string("method ") + MethodName(method) +
                              " is not a wave-optics solver; use FRESNEL, ANGULAR_SPECTRUM, "
                              "RAYLEIGH_SOMMERFELD or FRAUNHOFER");
}

}  // namespace

StatusOr<Propagated1D> Propagate(Method method, const Field1D& input, double distance,
                                 double wavelength, const Grid1D& sensor,
                                 const PropagationOptions& options) {
  return Dispatch(method, input, distance, wavelength, sensor, options);
}

StatusOr<Propagated2D> Propagate(Method method, const Field2D& input, double distance,
                                 double wavelength, const Grid2D& sensor,
                                 const PropagationOptions& options) {
  return Dispatch(method, input, distance, wavelength, sensor, options);
}

namespace {

std::size_t SizeOf(const Grid1D& g) { return static_cast<std::size_t>(g.n); }
std::size_t SizeOf(const Grid2D& g) { return static_cast<std::size_t>(g.size()); }

}  // namespace

StatusOr<SampledSource> IncoherentRule(const SourceDesc& source, bool two_dimensional,
                                       double wavelength, double max_lag, double tolerance) {
  return SampleSource(source, SourceRule{.dimensions = two_dimensional ? 2 : 1,
                                         .wavelength = wavelength,
                                         .max_lag = max_lag,
                                         .tolerance = kSourceShare * tolerance,
                                         .max_points = kMaxSourcePoints});
}

namespace {

template <typename Field, typename Grid, typename Propagator>
StatusOr<Intensity<Grid>> IncoherentSum(const Propagator& propagate, const Field& t,
                                        const SourceDesc& source, double wavelength,
                                        const Grid& sensor, double max_lag, double tolerance) {
  FRINGE_ASSIGN_OR_RETURN(
      const SampledSource sampled,
      IncoherentRule(source, !std::is_same_v<Field, Field1D>, wavelength, max_lag, tolerance));
  const std::vector<CoherentSource>& parts = sampled.parts;
  Intensity<Grid> out;
  out.source_error = sampled.error;
  out.grid = sensor;
  out.values.assign(SizeOf(sensor), 0.0);
  for (const CoherentSource& part : parts) {
    Field u = IncidentField(part.source, wavelength, t.grid);
    for (std::size_t i = 0; i < u.values.size(); ++i) u.values[i] *= t.values[i];
    FRINGE_ASSIGN_OR_RETURN(auto r, propagate(u));
    for (std::size_t j = 0; j < out.values.size(); ++j)
      out.values[j] += part.weight * std::norm(r.field.values[j]);
    if (out.coherent_components++ == 0) out.sampling = r.sampling;
    MergeWarnings(std::move(r.warnings), &out.warnings);
  }
  return out;
}

}  // namespace

StatusOr<Intensity1D> PropagateIntensity(Method method, const Field1D& t, const SourceDesc& source,
                                         double distance, double wavelength, const Grid1D& sensor,
                                         double max_lag, const PropagationOptions& options) {
  return IncoherentSum(
      [&](const Field1D& u) { return Propagate(method, u, distance, wavelength, sensor, options); },
      t, source, wavelength, sensor, max_lag, options.tolerance);
}

StatusOr<Intensity2D> PropagateIntensity(Method method, const Field2D& t, const SourceDesc& source,
                                         double distance, double wavelength, const Grid2D& sensor,
                                         double max_lag, const PropagationOptions& options) {
  return IncoherentSum(
      [&](const Field2D& u) { return Propagate(method, u, distance, wavelength, sensor, options); },
      t, source, wavelength, sensor, max_lag, options.tolerance);
}

StatusOr<Intensity2D> PropagateIntensity(const Propagator2D& propagate, const Field2D& t,
                                         const SourceDesc& source, double wavelength,
                                         const Grid2D& sensor, double max_lag, double tolerance) {
  return IncoherentSum(propagate, t, source, wavelength, sensor, max_lag, tolerance);
}

namespace internal {
namespace {

constexpr double kPi = std::numbers::pi;

Complex Turn(double turns) { return std::polar(1.0, 2 * kPi * (turns - std::floor(turns))); }

Status CheckGrid(const Grid1D& g, const char* what) {
  if (g.n < 1 || g.n > (1 << 24) || !std::isfinite(g.pitch) || g.pitch <= 0 ||
      !std::isfinite(g.origin)) {
    return InvalidArgumentError(std::string(what) +
                                " grid must have 1..16777216 samples and a pitch > 0, got n=" +
                                std::to_string(g.n) + " pitch=" + FormatNumber(g.pitch));
  }
  return OkStatus();
}

// Post-multiplies the chirp-z output by exp(i 2 pi turns_j).
struct Phase {
  double alpha, beta;  // turns_j = alpha + beta j (each reduced before use)
  Complex at(int j) const { return Turn(std::fmod(alpha, 1.0) + std::fmod(beta * j, 1.0)); }
};

}  // namespace

Status ValidateRequest(const Grid1D& input, double distance, double wavelength,
                       const Grid1D& sensor) {
  if (!std::isfinite(distance) || distance <= 0 || distance > 1e6) {
    return InvalidArgumentError("distance must be > 0 and <= 1e6 m, got " + FormatNumber(distance));
  }
  if (!std::isfinite(wavelength) || wavelength < kMinWavelength || wavelength > kMaxWavelength) {
    return InvalidArgumentError("wavelength must be in [" + FormatNumber(kMinWavelength) + ", " +
                                FormatNumber(kMaxWavelength) + "] m, got " +
                                FormatNumber(wavelength));
  }
  FRINGE_RETURN_IF_ERROR(CheckGrid(input, "input"));
  return CheckGrid(sensor, "sensor");
}

Span SpanOf(const Grid1D& g) { return {g.first() - 0.5 * g.pitch, g.last() + 0.5 * g.pitch}; }

namespace {
// mag2: squared magnitudes per sample (norm, not abs: no hypot per sample).
Span SupportFromMask(const Grid1D& g, const std::vector<double>& mag2) {
  const double peak = mag2.empty() ? 0 : *std::max_element(mag2.begin(), mag2.end());
  Span s;
  if (!(peak > 0)) return s;
  // |f| <= 0.1 max: a band-limited hard edge (profile.h) rings past it, a
  // few percent of the step for several samples, and is not support.
  const double floor = 1e-2 * peak;
  int lo = 0, hi = g.n - 1;
  while (mag2[static_cast<std::size_t>(lo)] <= floor) ++lo;
  while (mag2[static_cast<std::size_t>(hi)] <= floor) --hi;
  return {g.at(lo) - 0.5 * g.pitch, g.at(hi) + 0.5 * g.pitch};
}
}  // namespace

Span SupportOf(const Field1D& f) {
  std::vector<double> mag2(static_cast<std::size_t>(f.grid.n));
  for (int i = 0; i < f.grid.n; ++i) mag2[static_cast<std::size_t>(i)] = std::norm(f[i]);
  return SupportFromMask(f.grid, mag2);
}

Span SupportAlongX(const Field2D& f) {
  std::vector<double> mag2(static_cast<std::size_t>(f.grid.x.n), 0.0);
  for (int iy = 0; iy < f.grid.y.n; ++iy) {
    for (int ix = 0; ix < f.grid.x.n; ++ix) {
      double& m = mag2[static_cast<std::size_t>(ix)];
      m = std::max(m, std::norm(f.at(ix, iy)));
    }
  }
  return SupportFromMask(f.grid.x, mag2);
}

Span SupportAlongY(const Field2D& f) {
  std::vector<double> mag2(static_cast<std::size_t>(f.grid.y.n), 0.0);
  for (int iy = 0; iy < f.grid.y.n; ++iy) {
    double& m = mag2[static_cast<std::size_t>(iy)];
    for (int ix = 0; ix < f.grid.x.n; ++ix) m = std::max(m, std::norm(f.at(ix, iy)));
  }
  return SupportFromMask(f.grid.y, mag2);
}

void Diagnose(const Span& input, double pitch, const Span& sensor, double distance,
              double wavelength, const char* axis, SolverSampling* s,
              std::vector<Warning>* warnings) {
  if (input.empty()) return;
  const double d = input.width();
  s->fresnel_number = std::max(s->fresnel_number, d * d / (4 * wavelength * distance));
  const double a = MaxLateralOffset(input, sensor);
  const double sine = a / std::hypot(a, distance);
  s->max_direction_sine = std::max(s->max_direction_sine, sine);
  s->paraxial_phase_error =
      std::max(s->paraxial_phase_error, ParaxialPhaseBound(a, wavelength, distance));
  const double carried = std::min(1.0, wavelength / (2 * pitch));  // sin(theta) the pitch resolves
  if (sine > carried * (1 + 1e-9)) {
    warnings->push_back({WarningCode::kUndersampled,
                         std::string("input pitch ") + FormatNumber(pitch) + " m along " + axis +
                             " carries directions up to sin(theta) = " + FormatNumber(carried) +
                             "; the sensor's edge needs " + FormatNumber(sine) +
                             ": sample at <= " + FormatNumber(wavelength / (2 * sine)) +
                             " m (a scene's: raise samplingFactor)"});
  }
}

double MaxLateralOffset(const Span& input, const Span& sensor) {
  return std::max(std::abs(sensor.hi - input.lo), std::abs(input.hi - sensor.lo));
}

double ParaxialPhaseBound(double a, double wavelength, double distance) {
  return kPi * std::pow(a, 4) / (4 * wavelength * std::pow(distance, 3));
}

// A passband cut at the rays' own directions had dropped most of a far
// field's light: a 100 um slit at 5 cm seen by a 100 um sensor (its main
// lobe 0.0055 wide in sin(theta), the rays' 0.002) was 4.5 % off the exact
// solver, 19 % at samplingFactor 2, for an estimate of 1e-3; two zones
// bring that to 1.0e-3 and 4.2e-4 (one zone 2.3e-3 and 2.0e-3, three 8.7e-4
// and 1.4e-5, at 1.3x the window of two in 2D near the aperture).
double LightReach(const Span& input, const Span& sensor, double z, double lambda) {
  constexpr double kZones = 2;
  return MaxLateralOffset(input, sensor) + kZones * std::sqrt(lambda * z);
}

Window ChooseWindow(const Grid1D& input, const Grid1D& sensor, int min_factor,
                    long long max_samples, double min_extent) {
  const Span in = SpanOf(input), sn = SpanOf(sensor);
  const double lo = std::min(in.lo, sn.lo), hi = std::max(in.hi, sn.hi);
  auto samples = [&](double width) {
    return static_cast<long long>(std::ceil(width / input.pitch - 1e-9));
  };
  const long long minimum = static_cast<long long>(min_factor) * input.n;
  // A window of `size` samples on the input's grid, centred on [lo, hi]
  // (its first sample half a pitch in from its edge: taken at the edge, a
  // window exactly as wide as the sensor had been laid a pitch off it).
  auto lay = [&](int size) {
    Window w;
    const double first = 0.5 * (lo + hi) - 0.5 * (size - 1) * input.pitch;
    w.offset = std::clamp(static_cast<int>(std::lround((input.origin - first) / input.pitch)), 0,
                          size - input.n);
    w.grid = Grid1D{size, input.pitch, input.origin - w.offset * input.pitch};
    const Span ws = SpanOf(w.grid);
    w.covers_sensor = sn.lo >= ws.lo - 1e-9 * input.pitch && sn.hi <= ws.hi + 1e-9 * input.pitch;
    return w;
  };
  // The extent asked for; where it does not fit, the least that holds the
  // input and the sensor (what a transform's result is read from); else the
  // least window, which cannot hold the sensor (covers_sensor false).
  // (Sizes are compared with the limit after rounding to a transform size.)
  auto size_of = [&](long long n) {
    return n < (1LL << 30) ? static_cast<long long>(NextFftSize(static_cast<int>(n))) : n;
  };
  for (const long long n : {std::max(minimum, samples(std::max(hi - lo, min_extent))),
                            std::max(minimum, samples(hi - lo))}) {
    if (size_of(n) > max_samples) continue;
    Window w = lay(static_cast<int>(size_of(n)));
    // The input's grid may lie half a pitch off the sensor's: one more.
    if (!w.covers_sensor && size_of(n + 1) <= max_samples) {
      w = lay(static_cast<int>(size_of(n + 1)));
    }
    if (w.covers_sensor) return w;
  }
  if (size_of(minimum) > max_samples) return Window{};  // grid.n = 0: over the limit
  Window w = lay(static_cast<int>(size_of(minimum)));
  w.covers_sensor = false;
  return w;
}

bool SensorOnWindow(const Grid1D& window, const Grid1D& sensor, int* first, int* stride) {
  const double ratio = sensor.pitch / window.pitch;
  const long long step = std::llround(ratio);
  if (step < 1 || std::abs(ratio - step) > 1e-9 * ratio) return false;
  const double pos = (sensor.origin - window.origin) / window.pitch;
  const long long k = std::llround(pos);
  if (std::abs(pos - k) > 1e-6 || k < 0 || k + (sensor.n - 1) * step >= window.n) return false;
  *first = static_cast<int>(k);
  *stride = static_cast<int>(step);
  return true;
}

namespace {

// The sensor on the window's samples at the window's own pitch.
bool AlignedOn(const Grid1D& window, const Grid1D& sensor, int* first) {
  int stride = 0;
  return SensorOnWindow(window, sensor, first, &stride) && stride == 1;
}

}  // namespace

// Inverse chirp-z along one axis: centred reorder is folded into the input
// phase (bin q = k' - n/2), see InverseToSensor.
struct InverseAxis {
  ChirpZ czt;
  std::vector<Complex> post;  // per sensor sample: the centring's phase
  int n, half;
  InverseAxis(const Grid1D& w, const Grid1D& s)
      : czt(w.n, s.n, (s.origin - w.origin) / (w.n * w.pitch), s.pitch / (w.n * w.pitch), +1),
        n(w.n),
        half(w.n / 2) {
    const Phase phase{-(w.n / 2) * (s.origin - w.origin) / (w.n * w.pitch),
                      -(w.n / 2) * s.pitch / (w.n * w.pitch)};
    post.resize(static_cast<std::size_t>(s.n));
    for (int j = 0; j < s.n; ++j) post[static_cast<std::size_t>(j)] = phase.at(j);
  }
  // Centred copy of FFT-ordered data: c[k'] = a[(k' - n/2) mod n].
  void Centre(const Complex* a, int stride, Complex* c) const {
    for (int k = 0; k < n; ++k)
      c[k] = a[static_cast<std::ptrdiff_t>(((k - half) % n + n) % n) * stride];
  }
};

// The axes of the last few (window, sensor) pairs, shared: a warm WDF
// projection onto the same sensor had spent a fifth of its time making its
// chirp-z and phases (a 2D one, a sincos per pixel), and a warm 1D angular
// spectrum of a 25k-sample window a quarter (its kernel's transform and
// fresh pages). Sixteen small axes (a window and sensor of at most 2^14
// samples together: under 1 MB an axis, 13 MB for all) and four up to 2^18
// (under 13 MB each, 52 MB for all).
namespace {

std::shared_ptr<const InverseAxis> InverseAxisFor(const Grid1D& w, const Grid1D& s) {
  using Axes = RecentCache<std::pair<Grid1D, Grid1D>, std::shared_ptr<const InverseAxis>>;
  static auto* const small = new Axes(16);
  static auto* const large = new Axes(4);
  const int samples = w.n + s.n;
  if (samples > (1 << 18)) return std::make_shared<const InverseAxis>(w, s);
  return (samples <= (1 << 14) ? small : large)->GetOr({w, s}, [&] {
    return std::make_shared<const InverseAxis>(w, s);
  });
}

}  // namespace

std::shared_ptr<const InverseAxis> MakeInverseAxis(const Grid1D& window, const Grid1D& sensor) {
  int first = 0, stride = 0;
  if (SensorOnWindow(window, sensor, &first, &stride)) return nullptr;
  return InverseAxisFor(window, sensor);
}

Field1D InverseToSensor(AlignedVector<Complex>& spectrum, const Grid1D& window,
                        const Grid1D& sensor, int threads) {
  return InverseToSensor(spectrum, window, sensor, threads, MakeInverseAxis(window, sensor).get());
}

Field1D InverseToSensor(AlignedVector<Complex>& spectrum, const Grid1D& window,
                        const Grid1D& sensor, int, const InverseAxis* axis) {
  Field1D out(sensor);
  int first = 0, stride = 0;
  if (axis == nullptr && SensorOnWindow(window, sensor, &first, &stride)) {
    FftPlan::Get1D(window.n, FftDirection::kBackward).Execute(spectrum.data());
    for (int j = 0; j < sensor.n; ++j)
      out[j] = spectrum[static_cast<std::size_t>(first) + static_cast<std::size_t>(j) * stride] /
               double(window.n);
    return out;
  }
  const InverseAxis& ax = *axis;
  ScratchBuffer c(static_cast<std::size_t>(window.n));
  ax.Centre(spectrum.data(), 1, c.data());
  ax.czt.Apply(c.data(), out.values.data());
  for (int j = 0; j < sensor.n; ++j)
    out[j] *= ax.post[static_cast<std::size_t>(j)] / double(window.n);
  return out;
}

Field2D InverseToSensor(AlignedVector<Complex>& spectrum, const Grid2D& window,
                        const Grid2D& sensor, int threads) {
  Field2D out(sensor);
  const int nx = window.x.n, ny = window.y.n, mx = sensor.x.n, my = sensor.y.n;
  const double norm = 1.0 / (double(nx) * ny);
  int fx = 0, fy = 0;
  if (AlignedOn(window.x, sensor.x, &fx) && AlignedOn(window.y, sensor.y, &fy)) {
    FftPlan::Get2D(nx, ny, FftDirection::kBackward, threads).Execute(spectrum.data());
    ParallelFor(my, threads, [&](int b, int e) {
      for (int j = b; j < e; ++j)
        for (int i = 0; i < mx; ++i)
          out.at(i, j) = spectrum[static_cast<std::size_t>(fy + j) * nx + fx + i] * norm;
    });
    return out;
  }
  const std::shared_ptr<const InverseAxis> x_axis = InverseAxisFor(window.x, sensor.x),
                                           y_axis = InverseAxisFor(window.y, sensor.y);
  const InverseAxis &ax = *x_axis, &ay = *y_axis;
  // Rows: centre along y by permuting rows, along x inside the transform input.
  AlignedVector<Complex> rows(static_cast<std::size_t>(ny) * mx);
  ParallelFor(ny, threads, [&](int b, int e) {
    AlignedVector<Complex> c(static_cast<std::size_t>(nx));
    for (int r = b; r < e; ++r) {
      const int src = ((r - ay.half) % ny + ny) % ny;  // centred row r
      ax.Centre(spectrum.data() + static_cast<std::size_t>(src) * nx, 1, c.data());
      ax.czt.Apply(c.data(), rows.data() + static_cast<std::size_t>(r) * mx);
    }
  });
  ay.czt.ApplyMany(rows.data(), mx, 1, out.values.data(), mx, 1, mx, threads);
  ParallelFor(my, threads, [&](int b, int e) {
    for (int j = b; j < e; ++j) {
      const Complex py = ay.post[static_cast<std::size_t>(j)] * norm;
      for (int i = 0; i < mx; ++i) out.at(i, j) *= py * ax.post[static_cast<std::size_t>(i)];
    }
  });
  return out;
}

Field1D DirectSumToSensor(const Field1D& g, const Grid1D& sensor, double scale) {
  const Grid1D& in = g.grid;
  const ChirpZ czt(in.n, sensor.n, sensor.origin * in.pitch / scale,
                   sensor.pitch * in.pitch / scale, -1);
  Field1D out(sensor);
  czt.Apply(g.values.data(), out.values.data());
  const Phase post{-sensor.origin * in.origin / scale, -sensor.pitch * in.origin / scale};
  for (int j = 0; j < sensor.n; ++j) out[j] *= post.at(j) * in.pitch;
  return out;
}

Field2D DirectSumToSensor(const Field2D& g, const Grid2D& sensor, double scale, int threads) {
  const Grid2D& in = g.grid;
  const int ny = in.y.n, mx = sensor.x.n, my = sensor.y.n;
  const ChirpZ cx(in.x.n, mx, sensor.x.origin * in.x.pitch / scale,
                  sensor.x.pitch * in.x.pitch / scale, -1);
  const ChirpZ cy(ny, my, sensor.y.origin * in.y.pitch / scale, sensor.y.pitch * in.y.pitch / scale,
                  -1);
  AlignedVector<Complex> rows(static_cast<std::size_t>(ny) * mx);
  cx.ApplyMany(g.values.data(), 1, in.x.n, rows.data(), 1, mx, ny, threads);
  Field2D out(sensor);
  cy.ApplyMany(rows.data(), mx, 1, out.values.data(), mx, 1, mx, threads);
  const Phase px{-sensor.x.origin * in.x.origin / scale, -sensor.x.pitch * in.x.origin / scale};
  const Phase py{-sensor.y.origin * in.y.origin / scale, -sensor.y.pitch * in.y.origin / scale};
  const double cell = in.x.pitch * in.y.pitch;
  for (int j = 0; j < my; ++j) {
    const Complex fy = py.at(j) * cell;
    for (int i = 0; i < mx; ++i) out.at(i, j) *= fy * px.at(i);
  }
  return out;
}

Status CheckWindow(const Window& w, const char* method, const char* axis) {
  if (w.grid.n == 0) {
    return ResourceExhaustedError(
        std::string(method) + " window along " + axis +
        " exceeds the window limit (the server's --max-window-samples): shrink "
        "the sensor, or raise the limit");
  }
  return OkStatus();
}

Status RefuseIfWrapped(const Window& w, const char* method, const char* axis) {
  if (w.covers_sensor) return OkStatus();
  return ResourceExhaustedError(
      std::string(method) + " needs a computation window along " + axis +
      " that holds the sensor (else its values would wrap around onto it), over "
      "the window limit (the server's --max-window-samples): shrink the sensor, or raise the "
      "limit");
}

void ApplyFresnelOutputPhase(double z, double wavelength, Field1D* field) {
  const double k = 2 * kPi / wavelength;
  const Complex pre = std::polar(1.0, k * z) / std::sqrt(Complex(0, wavelength * z));
  for (int j = 0; j < field->grid.n; ++j) {
    const double x = field->grid.at(j);
    (*field)[j] *= pre * std::polar(1.0, kPi * x * x / (wavelength * z));
  }
}

void ApplyFresnelOutputPhase(double z, double wavelength, Field2D* field) {
  const double k = 2 * kPi / wavelength;
  const Complex pre = std::polar(1.0, k * z) / Complex(0, wavelength * z);
  const Grid2D& g = field->grid;
  for (int j = 0; j < g.y.n; ++j) {
    const double y = g.y.at(j);
    for (int i = 0; i < g.x.n; ++i) {
      const double x = g.x.at(i);
      field->at(i, j) *= pre * std::polar(1.0, kPi * (x * x + y * y) / (wavelength * z));
    }
  }
}

ScratchBuffer Embed(const Field1D& f, const Window& w) {
  ScratchBuffer scratch(static_cast<std::size_t>(w.grid.n));  // pooled: no new pages
  Complex* a = scratch.data();
  std::fill(a, a + w.offset, Complex(0));
  std::copy(f.values.begin(), f.values.end(), a + w.offset);
  std::fill(a + w.offset + f.values.size(), a + w.grid.n, Complex(0));
  return scratch;
}

ScratchBuffer Embed(const Field2D& f, const Window& wx, const Window& wy) {
  const std::size_t nx = static_cast<std::size_t>(wx.grid.n),
                    ny = static_cast<std::size_t>(wy.grid.n);
  ScratchBuffer scratch(nx * ny);  // a window of this size again: no new pages
  const std::size_t in_nx = static_cast<std::size_t>(f.grid.x.n);
  const std::size_t y0 = static_cast<std::size_t>(wy.offset),
                    y1 = y0 + static_cast<std::size_t>(f.grid.y.n);
  const std::size_t x0 = static_cast<std::size_t>(wx.offset), x1 = x0 + in_nx;
  Complex* a = scratch.data();
  // One write pass: zeros around the input, the input in place.
  std::fill(a, a + y0 * nx, Complex(0));
  for (std::size_t y = y0; y < y1; ++y) {
    Complex* row = a + y * nx;
    std::fill(row, row + x0, Complex(0));
    std::copy_n(f.values.data() + (y - y0) * in_nx, in_nx, row + x0);
    std::fill(row + x1, row + nx, Complex(0));
  }
  std::fill(a + y1 * nx, a + ny * nx, Complex(0));
  return scratch;
}

}  // namespace internal
}  // namespace fringe
