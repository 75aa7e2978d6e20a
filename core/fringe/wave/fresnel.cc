#include "fringe/wave/fresnel.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/base/relative_l2.h"
#include "fringe/planning/paraxial_error.h"
#include "fringe/wave/fft.h"
#include "fringe/wave/propagation_internal.h"
#include "fringe/wave/rayleigh_sommerfeld.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kParaxialLimit = 0.5;  // rad of Fresnel phase error before we warn

double HalfWidth(const internal::Span& s) {
  return s.empty() ? 0.0 : std::max(std::abs(s.lo), std::abs(s.hi));
}

bool UseTransferFunction(FresnelForm form, double pitch, double critical) {
  if (form == FresnelForm::kTransferFunction) return true;
  if (form == FresnelForm::kImpulseResponse) return false;
  return pitch >= critical;
}

// Every spot-check point costs the input's samples in exact terms: keep the
// check well below the render's own cost.
constexpr double kSpotCheckTerms = 3e7;
// Below this many pixels along an axis the slopes the landing estimate needs
// are not there: exact intensities are checked too, at up to kSpotCheckPoints
// points per axis. (At 8 x 8 pixels a 0.3 mm disk at 5 mm on a 3 mm sensor
// had been estimated 0.018 by the slopes alone, 0.125 off.)
constexpr int kSlopePixels = 17;
constexpr int kSpotCheckPoints = 8;
// Where the exact sum over every sensor pixel costs at most this many terms
// (a line's term is 70 ns, a 2D one 25 ns: at most 0.07 s, paid by each
// of the ladder's candidates, not its comparison renders: RenderRole),
// FRESNEL's result is compared with it whole: the measured
// paraxial error at this sampling, not an estimate of it. Strided spot
// checks had seen 0.0053 of a grating's far-field orders 0.027 off on an
// aliasing sensor, and a phase grating's overlapping orders under a point
// source had been 0.063 off under an a-priori 0.0098 (a seeded battery).
constexpr double kFullCheckTerms = 1e6;
// The caller's a-priori estimate (PropagationOptions::paraxial_estimate)
// asks for that check from this share of the tolerance on.
constexpr double kFullCheckShare = 0.1;

bool FullCheckFits(double input_samples, double sensor_samples) {
  return input_samples * sensor_samples <= kFullCheckTerms;
}

// Whether FRESNEL's result is checked: past kParaxialLimit of the phase
// bound, or where the caller's estimate reaches kFullCheckShare of the
// tolerance and the whole exact check is cheap.
bool ChecksParaxial(double phase_error, double input_samples, double sensor_samples,
                    const PropagationOptions& options) {
  if (!options.check_paraxial) return false;
  return phase_error > kParaxialLimit ||
         (options.paraxial_estimate > kFullCheckShare * options.tolerance &&
          FullCheckFits(input_samples, sensor_samples));
}
// Up to `points` sensor samples at a whole-pixel stride from the first
// pixel: the sensor's edge is where paraxial rays land farthest off (a
// centred subset had left both edges out; the 1D check adds the last pixel).
Grid1D SpotGrid(const Grid1D& sensor, int points) {
  const int m = std::max(1, std::min(points, sensor.n));
  if (m == 1) return Grid1D{1, sensor.pitch, sensor.at(0)};
  const int stride = (sensor.n - 1) / (m - 1);
  return Grid1D{m, stride * sensor.pitch, sensor.at(0)};
}

int Index(const Grid1D& sensor, double x) {
  return static_cast<int>(std::lround((x - sensor.origin) / sensor.pitch));
}

double MeanSquare(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x * x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

// The relative L2 error the exact intensities at the spot points imply:
// their RMS difference from the paraxial ones there (at `indices` of `all`)
// over the paraxial intensity's RMS on the whole sensor.
double SpotCheckError(const std::vector<double>& exact, const std::vector<std::size_t>& indices,
                      const std::vector<double>& all) {
  std::vector<double> diff(exact.size());
  for (std::size_t j = 0; j < exact.size(); ++j) diff[j] = exact[j] - all[indices[j]];
  const double norm = MeanSquare(all);
  return norm > 0 ? std::sqrt(MeanSquare(diff) / norm) : 0.0;
}

std::vector<double> IntensityOf(const AlignedVector<Complex>& field) {
  std::vector<double> out(field.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::norm(field[i]);
  return out;
}

// The relative L2 distance of FRESNEL's intensity `all` from the exact
// (RAYLEIGH_SOMMERFELD) one of the same input on every sensor pixel, or
// nullopt where that cannot be summed.
template <typename Field, typename Grid>
std::optional<double> FullCheckError(const Field& input, const std::vector<double>& all, double z,
                                     double lambda, const Grid& sensor, int threads) {
  const auto exact = PropagateRayleighSommerfeld(input, z, lambda, sensor, {.threads = threads});
  if (!exact.ok()) return std::nullopt;
  return RelativeL2(all, IntensityOf(exact->field.values));
}

// The relative L2 intensity error of a paraxial result: the landing error
// of paraxial_error.h (a pattern displaced by z (tan - sin)), and where an
// axis has too few pixels for slopes, the larger of that and exact
// (RAYLEIGH_SOMMERFELD) intensities at a strided subset of the sensor against
// the FRESNEL ones there, which sees relative phase errors between zones too
// (a circular aperture on axis at N = 10). A check at every sensor size cost
// 2-5x the FRESNEL render itself (an exact term per input sample and point).
// Slopes also say nothing where the pixels are coarser than the pattern's
// finest fringes, lambda z / D (a grating's far-field orders between the
// pixels: 1.9 % off under a landing estimate of 2.4e-4): spot checks there
// too.
bool SlopesHold(const Grid1D& sensor, double half, double z, double lambda) {
  return sensor.n >= kSlopePixels && !(sensor.pitch > lambda * z / (2 * half));
}

double ParaxialErrorEstimate(const Field1D& input, const Field1D& result, double z, double lambda,
                             const Grid1D& sensor, double half, int threads) {
  const std::vector<double> all = IntensityOf(result.values);
  if (FullCheckFits(input.grid.n, sensor.n)) {
    if (const auto e = FullCheckError(input, all, z, lambda, sensor, threads)) return *e;
  }
  double error = ParaxialLandingError(all, sensor, half, z);
  if (SlopesHold(sensor, half, z, lambda)) return error;
  const int points = static_cast<int>(
      std::min<double>(kSpotCheckPoints, kSpotCheckTerms / std::max(1, input.grid.n)));
  const Grid1D spots = SpotGrid(sensor, points);
  StatusOr<Propagated1D> exact =
      PropagateRayleighSommerfeld(input, z, lambda, spots, {.threads = threads});
  if (!exact.ok()) return error;
  std::vector<std::size_t> indices;
  for (int j = 0; j < spots.n; ++j) {
    indices.push_back(static_cast<std::size_t>(Index(sensor, spots.at(j))));
  }
  const std::vector<double> strided = IntensityOf(exact->field.values);
  // Also, each counted once exactly, the last pixel and the brightest ones,
  // where a pattern of narrow peaks (a grating's far-field orders between
  // strided spots) carries its error; the strided spots stand for the rest
  // (the brightest taken as typical had over-reported white light 5-10x).
  std::vector<std::size_t> order(all.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const std::size_t bright =
      std::min<std::size_t>(static_cast<std::size_t>(points / 2), all.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(bright), order.end(),
                    [&all](std::size_t a, std::size_t b) { return all[a] > all[b]; });
  order.resize(bright);
  order.push_back(all.size() - 1);
  double extra_sq = 0, strided_sq = 0;
  std::size_t extras = 0;
  for (const std::size_t i : order) {
    if (std::find(indices.begin(), indices.end(), i) != indices.end()) continue;
    StatusOr<Propagated1D> one = PropagateRayleighSommerfeld(
        input, z, lambda, Grid1D{1, sensor.pitch, sensor.at(static_cast<int>(i))},
        {.threads = threads});
    if (!one.ok()) break;
    indices.push_back(i);  // (so that a pixel is counted once)
    const double d = std::norm(one->field.values[0]) - all[i];
    extra_sq += d * d;
    ++extras;
  }
  for (int j = 0; j < spots.n; ++j) {
    const double d =
        strided[static_cast<std::size_t>(j)] - all[indices[static_cast<std::size_t>(j)]];
    strided_sq += d * d;
  }
  double all_sq = 0;
  for (const double v : all) all_sq += v * v;
  const double rest = static_cast<double>(all.size() - extras);
  const double total_sq = extra_sq + rest * strided_sq / std::max(1, spots.n);
  return std::max(error, all_sq > 0 ? std::sqrt(total_sq / all_sq) : 0.0);
}

double ParaxialErrorEstimate(const Field2D& input, const Field2D& result, double z, double lambda,
                             const Grid2D& sensor, double half_x, double half_y, int threads) {
  const std::vector<double> all = IntensityOf(result.values);
  if (FullCheckFits(static_cast<double>(input.grid.size()), static_cast<double>(sensor.size()))) {
    if (const auto e = FullCheckError(input, all, z, lambda, sensor, threads)) return *e;
  }
  double error = ParaxialLandingError(all, sensor.x, sensor.y, half_x, half_y, z);
  if (SlopesHold(sensor.x, half_x, z, lambda) && SlopesHold(sensor.y, half_y, z, lambda)) {
    return error;
  }
  const int side = static_cast<int>(std::min<double>(
      kSpotCheckPoints,
      std::sqrt(kSpotCheckTerms / std::max<double>(1, static_cast<double>(input.grid.size())))));
  if (side < 2) return error;  // (the check would cost more than its budget)
  const Grid2D spots{SpotGrid(sensor.x, side), SpotGrid(sensor.y, side)};
  StatusOr<Propagated2D> exact =
      PropagateRayleighSommerfeld(input, z, lambda, spots, {.threads = threads});
  if (!exact.ok()) return error;
  std::vector<std::size_t> indices;
  for (int iy = 0; iy < spots.y.n; ++iy) {
    for (int ix = 0; ix < spots.x.n; ++ix) {
      indices.push_back(static_cast<std::size_t>(Index(sensor.y, spots.y.at(iy))) * sensor.x.n +
                        static_cast<std::size_t>(Index(sensor.x, spots.x.at(ix))));
    }
  }
  return std::max(error, SpotCheckError(IntensityOf(exact->field.values), indices, all));
}

// Past kParaxialLimit of the phase bound pi a^4 / (4 lambda z^3) the result
// is checked (ParaxialErrorEstimate): NON_PARAXIAL when the estimate is over
// the tolerance.
void WarnParaxial(double estimate, double tolerance, SolverSampling* s,
                  std::vector<Warning>* warnings) {
  s->paraxial_error_estimate = estimate;
  if (estimate > tolerance) {
    warnings->push_back({WarningCode::kNonParaxial,
                         "the Fresnel approximation's phase error reaches about " +
                             FormatNumber(s->paraxial_phase_error) +
                             " rad (pi a^4 / (4 lambda z^3)), and its intensity error (against "
                             "exact sums on every pixel where cheap, else rays landing "
                             "z (tan - sin) off and exact spot checks) is about " +
                             FormatNumber(estimate) + " > tolerance " + FormatNumber(tolerance) +
                             "; set method to ANGULAR_SPECTRUM or RAYLEIGH_SOMMERFELD (exact), or AUTO"});
  }
}

// Sampling checks of the chosen form along one axis.
void CheckForm(bool tf, double pitch, double critical, double support, double lambda, double z,
               const char* axis, std::vector<Warning>* warnings) {
  if (tf && pitch < critical * (1 - 1e-9)) {
    warnings->push_back({WarningCode::kUndersampled,
                         std::string("transfer function undersampled along ") + axis + ": pitch " +
                             FormatNumber(pitch) + " m < lambda z / L = " + FormatNumber(critical) +
                             " m; use the impulse-response form (a scene's: change samplingFactor)"});
  }
  if (!tf && support > 0 && pitch > lambda * z / support * (1 + 1e-9)) {
    warnings->push_back({WarningCode::kUndersampled,
                         std::string("impulse response undersampled along ") + axis + ": pitch " +
                             FormatNumber(pitch) +
                             " m > lambda z / D = " + FormatNumber(lambda * z / support) +
                             " m; use the transfer-function form (a scene's: raise samplingFactor)"});
  }
}

}  // namespace

double FresnelCheckTerms(double phase_error, double paraxial_estimate, double tolerance,
                         double input_samples, double sensor_samples, bool two_dimensional,
                         bool check_paraxial) {
  const PropagationOptions asked{.tolerance = tolerance,
                                 .paraxial_estimate = paraxial_estimate,
                                 .check_paraxial = check_paraxial};
  if (!ChecksParaxial(phase_error, input_samples, sensor_samples, asked)) return 0;
  if (FullCheckFits(input_samples, sensor_samples)) return input_samples * sensor_samples;
  // The strided spots (and in 1D the brightest and the last pixel).
  const double points =
      two_dimensional ? kSpotCheckPoints * kSpotCheckPoints : kSpotCheckPoints * 1.5 + 1;
  return std::min(points * input_samples, kSpotCheckTerms);
}

double FresnelPhaseBound(double half, const Grid1D& sensor, double distance, double wavelength) {
  return internal::ParaxialPhaseBound(
      internal::MaxLateralOffset({-half, half}, internal::SpanOf(sensor)), wavelength, distance);
}

StatusOr<Propagated1D> PropagateFresnel(const Field1D& input, double z, double lambda,
                                        const Grid1D& sensor, const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid, z, lambda, sensor));
  const internal::Window w =
      internal::ChooseWindow(input.grid, sensor, options.padding, options.max_window_samples);
  FRINGE_RETURN_IF_ERROR(internal::CheckWindow(w, "FRESNEL", "x"));
  Propagated1D out;
  const double pitch = input.grid.pitch, critical = lambda * z / w.grid.extent();
  // (Not the transfer function on a window that cannot hold the sensor,
  // unless asked for: the impulse response needs no window.)
  const bool tf = UseTransferFunction(options.fresnel_form, pitch, critical) &&
                  (w.covers_sensor || options.fresnel_form == FresnelForm::kTransferFunction);
  out.sampling.critical_pitch = critical;
  const internal::Span support = internal::SupportOf(input);
  internal::Diagnose(support, pitch, internal::SpanOf(sensor), z, lambda, "x", &out.sampling,
                     &out.warnings);
  CheckForm(tf, pitch, critical, support.width(), lambda, z, "x", &out.warnings);
  const double k = 2 * kPi / lambda;
  if (tf) {
    out.sampling.form = "transfer function";
    out.sampling.window_x = w.grid.n;
    FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(w, "FRESNEL", "x"));
    ScratchBuffer window = internal::Embed(input, w);
    AlignedVector<Complex>& a = window.vector();
    FftPlan::Get1D(w.grid.n, FftDirection::kForward).Execute(a.data());
    for (int b = 0; b < w.grid.n; ++b) {
      const double u = internal::BinFrequency(b, w.grid.n, pitch);
      a[static_cast<std::size_t>(b)] *= std::polar(1.0, k * z - kPi * lambda * z * u * u);
    }
    out.field = internal::InverseToSensor(a, w.grid, sensor, options.threads);
  } else {
    out.sampling.form = "impulse response (chirp-z)";
    out.sampling.window_x = input.grid.n;
    Field1D g = input;
    for (int i = 0; i < g.grid.n; ++i) {
      const double xi = g.grid.at(i);
      g[i] *= std::polar(1.0, kPi * xi * xi / (lambda * z));
    }
    out.field = internal::DirectSumToSensor(g, sensor, lambda * z);
    internal::ApplyFresnelOutputPhase(z, lambda, &out.field);
  }
  if (ChecksParaxial(out.sampling.paraxial_phase_error, input.grid.n, sensor.n, options)) {
    WarnParaxial(ParaxialErrorEstimate(input, out.field, z, lambda, sensor, HalfWidth(support),
                                       options.threads),
                 options.tolerance, &out.sampling, &out.warnings);
  }
  return out;
}

StatusOr<Propagated2D> PropagateFresnel(const Field2D& input, double z, double lambda,
                                        const Grid2D& sensor, const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.x, z, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.y, z, lambda, sensor.y));
  const internal::Window wx = internal::ChooseWindow(
      input.grid.x, sensor.x, options.padding, options.max_window_samples / (2LL * input.grid.y.n));
  const internal::Window wy = internal::ChooseWindow(
      input.grid.y, sensor.y, options.padding, options.max_window_samples / (2LL * input.grid.x.n));
  // Only the transfer function needs the padded window; where it does not
  // fit, the impulse response (a chirp-z from the input to the sensor) needs
  // none (a 0.3 mm disk at 5 mm on a 3 mm sensor had been refused for a
  // 10290^2 window it would not have used).
  const bool window_fits =
      wx.grid.n > 0 && wy.grid.n > 0 && wx.covers_sensor && wy.covers_sensor &&
      static_cast<long long>(wx.grid.n) * wy.grid.n <= options.max_window_samples;
  if (!window_fits && options.fresnel_form == FresnelForm::kTransferFunction) {
    FRINGE_RETURN_IF_ERROR(internal::CheckWindow(wx, "FRESNEL", "x"));
    FRINGE_RETURN_IF_ERROR(internal::CheckWindow(wy, "FRESNEL", "y"));
    FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(wx, "FRESNEL", "x"));
    FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(wy, "FRESNEL", "y"));
    return ResourceExhaustedError("FRESNEL window of " + std::to_string(wx.grid.n) + "x" +
                                  std::to_string(wy.grid.n) + " exceeds the window limit of " +
                                  std::to_string(options.max_window_samples) +
                                  " samples (the server's --max-window-samples): shrink "
                                  "sensor.width and sensor.height, or raise the limit");
  }
  Propagated2D out;
  const double px = input.grid.x.pitch, py = input.grid.y.pitch;
  auto extent = [](const internal::Window& w, const Grid1D& in, const Grid1D& to) {
    if (w.grid.n > 0) return w.grid.extent();
    const internal::Span a = internal::SpanOf(in), b = internal::SpanOf(to);
    return std::max(a.hi, b.hi) - std::min(a.lo, b.lo);
  };
  const double cx = lambda * z / extent(wx, input.grid.x, sensor.x),
               cy = lambda * z / extent(wy, input.grid.y, sensor.y);
  // One form for both axes: the transfer function only if both axes allow it.
  const bool tf = window_fits && (options.fresnel_form == FresnelForm::kAuto
                                      ? (px >= cx && py >= cy)
                                      : options.fresnel_form == FresnelForm::kTransferFunction);
  out.sampling.critical_pitch = std::max(cx, cy);
  const internal::Span sx = internal::SupportAlongX(input), sy = internal::SupportAlongY(input);
  internal::Diagnose(sx, px, internal::SpanOf(sensor.x), z, lambda, "x", &out.sampling,
                     &out.warnings);
  internal::Diagnose(sy, py, internal::SpanOf(sensor.y), z, lambda, "y", &out.sampling,
                     &out.warnings);
  CheckForm(tf, px, cx, sx.width(), lambda, z, "x", &out.warnings);
  CheckForm(tf, py, cy, sy.width(), lambda, z, "y", &out.warnings);
  const double k = 2 * kPi / lambda;
  if (tf) {
    out.sampling.form = "transfer function";
    out.sampling.window_x = wx.grid.n;
    out.sampling.window_y = wy.grid.n;
    FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(wx, "FRESNEL", "x"));
    FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(wy, "FRESNEL", "y"));
    const int nx = wx.grid.n, ny = wy.grid.n;
    ScratchBuffer window = internal::Embed(input, wx, wy);
    AlignedVector<Complex>& a = window.vector();
    FftPlan::Get2D(nx, ny, FftDirection::kForward, options.threads).Execute(a.data());
    // H is separable: exp(ikz) Hx(u) Hy(v).
    AlignedVector<Complex> hx(static_cast<std::size_t>(nx)), hy(static_cast<std::size_t>(ny));
    for (int b = 0; b < nx; ++b) {
      const double u = internal::BinFrequency(b, nx, px);
      hx[static_cast<std::size_t>(b)] = std::polar(1.0, k * z - kPi * lambda * z * u * u);
    }
    for (int b = 0; b < ny; ++b) {
      const double v = internal::BinFrequency(b, ny, py);
      hy[static_cast<std::size_t>(b)] = std::polar(1.0, -kPi * lambda * z * v * v);
    }
    ParallelFor(ny, options.threads, [&](int begin, int end) {
      for (int j = begin; j < end; ++j) {
        Complex* row = a.data() + static_cast<std::size_t>(j) * nx;
        const Complex h = hy[static_cast<std::size_t>(j)];
        for (int i = 0; i < nx; ++i) row[i] *= h * hx[static_cast<std::size_t>(i)];
      }
    });
    out.field = internal::InverseToSensor(a, Grid2D{wx.grid, wy.grid}, sensor, options.threads);
  } else {
    out.sampling.form = "impulse response (chirp-z)";
    out.sampling.window_x = input.grid.x.n;
    out.sampling.window_y = input.grid.y.n;
    Field2D g = input;
    for (int iy = 0; iy < g.grid.y.n; ++iy) {
      const double eta = g.grid.y.at(iy);
      for (int ix = 0; ix < g.grid.x.n; ++ix) {
        const double xi = g.grid.x.at(ix);
        g.at(ix, iy) *= std::polar(1.0, kPi * (xi * xi + eta * eta) / (lambda * z));
      }
    }
    out.field = internal::DirectSumToSensor(g, sensor, lambda * z, options.threads);
    internal::ApplyFresnelOutputPhase(z, lambda, &out.field);
  }
  if (ChecksParaxial(out.sampling.paraxial_phase_error, static_cast<double>(input.grid.size()),
                     static_cast<double>(sensor.size()), options)) {
    WarnParaxial(ParaxialErrorEstimate(input, out.field, z, lambda, sensor, HalfWidth(sx),
                                       HalfWidth(sy), options.threads),
                 options.tolerance, &out.sampling, &out.warnings);
  }
  return out;
}

}  // namespace fringe
