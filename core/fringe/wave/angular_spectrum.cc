#include "fringe/wave/angular_spectrum.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <list>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kReportedLoss = 1e-9;  // power share below which a drop is not worth a warning
// Evanescent light is not an error (exact theory drops it too): said where
// a share of the power over the tolerance does not propagate (the white
// light grating's high orders, 0.3 %, had warned on a shipped example).

// Matsushima-Shimobaba: beyond this |u| a component crosses more than half
// the window over z and would wrap.
double BandLimit(double lambda, double z, const Grid1D& window) {
  const double du = 1.0 / window.extent();
  return 1.0 / (lambda * std::sqrt(std::pow(2 * du * z, 2) + 1));
}

void Report(double total, double evanescent, double limited, double band_sine, double tolerance,
            SolverSampling* s, std::vector<Warning>* warnings) {
  s->evanescent_fraction = total > 0 ? evanescent / total : 0;
  s->band_limited_fraction = total > 0 ? limited / total : 0;
  if (s->evanescent_fraction > tolerance) {
    warnings->push_back(
        {WarningCode::kEvanescentDropped,
         "dropped " + FormatNumber(s->evanescent_fraction) +
             " of the power as evanescent (|u| > 1/lambda): the grating's sub-wavelength "
             "structure does not propagate, in exact theory too (a shorter spectrum.wavelengths "
             "or a coarser grating carries it)"});
  }
  if (s->band_limited_fraction > kReportedLoss && band_sine < s->max_direction_sine * (1 - 1e-9)) {
    warnings->push_back(
        {WarningCode::kBandLimited,
         "band limiting dropped " + FormatNumber(s->band_limited_fraction) +
             " of the power, including directions that reach the sensor (sin(theta) > " +
             FormatNumber(band_sine) + "); enlarge the window"});
  }
}

// The band limit passes sin(theta) up to about S / (2 z) for a window of
// width S (long z). A window of three times the light's reach
// (internal::LightReach) passes every
// direction that reaches the sensor and leaves room to taper the cut
// smoothly beyond them.
double PassbandExtent(const internal::Span& input, const internal::Span& sensor, double z,
                      double lambda) {
  if (input.empty()) return 0;
  return 3.0 * internal::LightReach(input, sensor, z, lambda);
}

// Near the aperture (z below twice its width) the kernel's wide-angle tails
// reach far, and a 2x window's periodic copies leak into the sensor at the
// percent level; 4x brings that below 0.5 % (measured on a disk at z = 2a).
int PaddingFor(double z, const internal::Span& input, int padding) {
  return z < 2 * input.width() ? std::max(padding, 4) : padding;
}

// Transfer-function weight along one axis: 1 up to the directions that reach
// the sensor (pass), a raised-cosine taper to 0 at the band limit (stop). A
// hard cut would truncate the kernel sharply in space, an error of order
// sqrt(lambda z) / window; the taper makes it negligible.
struct Taper {
  double pass, stop;
  double at(double u) const {
    const double a = std::abs(u);
    if (a <= pass) return 1.0;
    if (a >= stop) return 0.0;
    return 0.5 * (1 + std::cos(kPi * (a - pass) / (stop - pass)));
  }
};

Taper MakeTaper(bool band_limit, double limit, double reach_u, double lambda) {
  if (!band_limit) return {1 / lambda, 1 / lambda};
  return {std::min(reach_u, limit), limit};
}

// sin(theta) of the steepest direction whose light reaches the sensor
// along one axis (internal::LightReach), as u.
double ReachFrequency(const internal::Span& input, const internal::Span& sensor, double z,
                      double lambda) {
  if (input.empty()) return 0;
  const double a = internal::LightReach(input, sensor, z, lambda);
  return a / std::hypot(a, z) / lambda;
}

// A line's taper at z: its band narrows as z grows (the band limit and the
// directions reaching the sensor both do).
Taper PlaneTaper(const PropagationOptions& o, double lambda, double z, const Grid1D& window,
                 const internal::Span& support, const internal::Span& sensor) {
  const double limit = o.band_limit ? BandLimit(lambda, z, window) : 1 / lambda;
  return MakeTaper(o.band_limit, limit, ReachFrequency(support, sensor, z, lambda), lambda);
}

// The 2D transfer function on one quadrant: H depends on u^2 and v^2 only,
// so each factor serves the four bins (+-u, +-v). Cached, because repeated
// propagations of one geometry (the points of an extended source, a server
// rendering many gratings at one distance) would otherwise recompute a square
// root and a sine per bin, as costly here as a 2D FFT.
struct TransferKey {
  int nx, ny;
  double px, py, z, lambda, pass_x, stop_x, pass_y, stop_y;
  bool operator==(const TransferKey&) const = default;
};

struct Transfer {
  int hx = 0, hy = 0;
  AlignedVector<Complex> factor;  // (hy + 1) x (hx + 1): taper weight * exp(i 2 pi z w)
  AlignedVector<float> kept;      // weight^2, or -1 where evanescent
  std::size_t bytes() const {
    return factor.size() * sizeof(Complex) + kept.size() * sizeof(float);
  }
};

// exp(i 2 pi turns). The turns are reduced to [-1/2, 1/2] in double (exact
// to ~1e-12 rad for the 1e4 turns of a long path), then the sine and cosine
// are taken in float: 2e-7 rad, far below any solver's error, at a third of
// the cost of the double functions that dominated an uncached propagation.
Complex UnitPhase(double turns) {
  const float r = static_cast<float>(turns - std::nearbyint(turns));
  const float a = 6.283185307179586f * r;
  return {std::cos(a), std::sin(a)};
}

// exp(i 2 pi turns) in double.
Complex UnitPhaseExact(double turns) {
  return std::polar(1.0, 2 * kPi * (turns - std::nearbyint(turns)));
}

std::shared_ptr<const Transfer> ComputeTransfer(const TransferKey& k, int threads) {
  auto t = std::make_shared<Transfer>();
  t->hx = k.nx / 2;
  t->hy = k.ny / 2;
  const std::size_t w = static_cast<std::size_t>(t->hx) + 1;
  t->factor.resize(w * (t->hy + 1));
  t->kept.resize(w * (t->hy + 1));
  const Taper tx{k.pass_x, k.stop_x}, ty{k.pass_y, k.stop_y};
  const double inv2 = 1 / (k.lambda * k.lambda);
  std::vector<double> u2(w), wx(w);
  for (int i = 0; i <= t->hx; ++i) {
    const double u = internal::BinFrequency(i, k.nx, k.px);
    u2[static_cast<std::size_t>(i)] = u * u;
    wx[static_cast<std::size_t>(i)] = tx.at(u);
  }
  // A square window with equal pitches and tapers is symmetric in u <-> v
  // too: compute the triangle i >= j and mirror it.
  const bool square = k.nx == k.ny && k.px == k.py && k.pass_x == k.pass_y && k.stop_x == k.stop_y;
  ParallelFor(t->hy + 1, threads, [&](int begin, int end) {
    for (int j = begin; j < end; ++j) {
      const double v = internal::BinFrequency(j, k.ny, k.py), v2 = v * v, wy = ty.at(v);
      for (int i = square ? j : 0; i <= t->hx; ++i) {
        const std::size_t at = static_cast<std::size_t>(j) * w + i;
        const double w2 = inv2 - u2[static_cast<std::size_t>(i)] - v2;
        const double weight = wy * wx[static_cast<std::size_t>(i)];
        if (w2 <= 0) {
          t->factor[at] = 0;
          t->kept[at] = -1;
          continue;
        }
        t->factor[at] = weight == 0 ? Complex(0) : weight * UnitPhase(k.z * std::sqrt(w2));
        t->kept[at] = static_cast<float>(weight * weight);
      }
    }
  });
  if (square) {
    ParallelFor(t->hy + 1, threads, [&](int begin, int end) {
      for (int j = begin; j < end; ++j) {
        for (int i = 0; i < j; ++i) {
          const std::size_t at = static_cast<std::size_t>(j) * w + i,
                            mirror = static_cast<std::size_t>(i) * w + j;
          t->factor[at] = t->factor[mirror];
          t->kept[at] = t->kept[mirror];
        }
      }
    });
  }
  return t;
}

std::shared_ptr<const Transfer> CachedTransfer(const TransferKey& key, int threads) {
  constexpr std::size_t kMaxBytes = std::size_t{512} << 20;
  constexpr std::size_t kMaxEntries = 8;
  static std::mutex mu;
  static std::list<std::pair<TransferKey, std::shared_ptr<const Transfer>>> lru;  // front: newest
  {
    std::lock_guard<std::mutex> lock(mu);
    for (auto it = lru.begin(); it != lru.end(); ++it) {
      if (it->first == key) {
        lru.splice(lru.begin(), lru, it);
        return lru.front().second;
      }
    }
  }
  std::shared_ptr<const Transfer> t = ComputeTransfer(key, threads);
  std::lock_guard<std::mutex> lock(mu);
  lru.emplace_front(key, t);
  std::size_t bytes = 0;
  for (const auto& e : lru) bytes += e.second->bytes();
  // Strictly bounded: a transfer over the bound alone is used by its caller
  // (who holds it) and not kept.
  while (!lru.empty() && (lru.size() > kMaxEntries || bytes > kMaxBytes)) {
    bytes -= lru.back().second->bytes();
    lru.pop_back();
  }
  return t;
}

}  // namespace

double AngularSpectrumWindowSize(const Grid1D& input, double support_lo, double support_hi,
                                 const Grid1D& sensor, double distance, double wavelength,
                                 int padding) {
  const internal::Span support{support_lo, support_hi}, target = internal::SpanOf(sensor);
  const int factor = PaddingFor(distance, support, padding);
  const double extent = PassbandExtent(support, target, distance, wavelength);
  const double width =
      std::max(std::max(target.hi, support.hi) - std::min(target.lo, support.lo), extent);
  const double samples = std::max(static_cast<double>(factor) * input.n, width / input.pitch);
  constexpr long long kLargest = 1LL << 30;
  if (!(samples <= static_cast<double>(kLargest))) return samples;  // past any limit
  return internal::ChooseWindow(input, sensor, factor, kLargest, extent).grid.n;
}

StatusOr<AngularSpectrumLine> AngularSpectrumLine::Prepare(const Field1D& input, double z_min,
                                                           double z_max, double lambda,
                                                           const Grid1D& sensor,
                                                           const PropagationOptions& options,
                                                           bool float_phase, Variation variation) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid, z_min, lambda, sensor));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid, z_max, lambda, sensor));
  if (!(z_min <= z_max)) {
    return InvalidArgumentError("the nearest distance must not exceed the farthest, got " +
                                FormatNumber(z_min) + " > " + FormatNumber(z_max));
  }
  if (!(variation.sine_lo <= variation.sine_hi && std::abs(variation.sine_lo) < 1 &&
        std::abs(variation.sine_hi) < 1)) {
    return InvalidArgumentError("the tilts' sines must be in (-1, 1), the first not above the last");
  }
  if (variation.lambda_max == 0) variation.lambda_max = lambda;
  if (!(variation.lambda_max >= lambda && std::isfinite(variation.lambda_max))) {
    return InvalidArgumentError("the longest wavelength must not be below the shortest, got " +
                                FormatNumber(variation.lambda_max) + " < " + FormatNumber(lambda));
  }
  const double lambda_max = variation.lambda_max;
  const internal::Span support = internal::SupportOf(input), target = internal::SpanOf(sensor);
  // The nearest plane needs the most padding, the farthest the widest passband.
  const int padding = PaddingFor(z_min, support, options.padding);
  const double extent = std::max(
      std::max(PassbandExtent(support, target, z_min, lambda),
               PassbandExtent(support, target, z_max, lambda)),
      std::max(PassbandExtent(support, target, z_min, lambda_max),
               PassbandExtent(support, target, z_max, lambda_max)));
  internal::Window w =
      internal::ChooseWindow(input.grid, sensor, padding, options.max_window_samples, extent);
  FRINGE_RETURN_IF_ERROR(internal::CheckWindow(w, "ANGULAR_SPECTRUM", "x"));
  // A sensor on every stride-th window sample (a sweep's grid, laid so): a
  // window of a whole number of strides lets each plane fold its spectrum
  // to window / stride bins, one inverse FFT of that size, and read the
  // sensor's points as they are.
  int first = 0, stride = 0;
  const bool strided = internal::SensorOnWindow(w.grid, sensor, &first, &stride) && stride > 1 &&
                       NextFftSize(stride) == stride;
  if (strided && w.grid.n % stride != 0) {
    const long long n =
        static_cast<long long>(stride) * NextFftSize((w.grid.n + stride - 1) / stride);
    if (n <= options.max_window_samples) {
      const internal::Window wider = internal::ChooseWindow(
          input.grid, sensor, padding, options.max_window_samples,
          std::max(extent, (static_cast<double>(n) - 0.5) * input.grid.pitch));
      if (wider.grid.n == n) w = wider;
    }
  }
  FRINGE_RETURN_IF_ERROR(internal::CheckWindow(w, "ANGULAR_SPECTRUM", "x"));
  FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(w, "ANGULAR_SPECTRUM", "x"));
  AngularSpectrumLine line;
  line.input_ = input;
  line.sensor_ = sensor;
  line.window_ = w.grid;
  line.lambda_ = lambda;
  line.z_min_ = z_min;
  line.z_max_ = z_max;
  line.options_ = options;
  line.float_phase_ = float_phase;
  line.inverse_ = internal::MakeInverseAxis(w.grid, sensor);
  const int n = w.grid.n;
  line.bins_ = n;
  if (internal::SensorOnWindow(w.grid, sensor, &first, &stride) && stride > 1 && n % stride == 0) {
    line.fold_first_ = first;
    line.fold_stride_ = stride;
    line.bins_ = n / stride;
  }
  ScratchBuffer embedded = internal::Embed(input, w);
  const Complex* spectrum = embedded.data();
  FftPlan::Get1D(n, FftDirection::kForward).Execute(embedded.data());
  line.support_lo_ = support.lo;
  line.support_hi_ = support.hi;
  // The kept bins: propagating, and used by the nearest plane (whose band
  // is the widest; a plane's band never widens with z).
  const double inv2 = 1 / (lambda * lambda);
  const Taper nearest = PlaneTaper(options, lambda, z_min, w.grid, support, target),
              nearest_long = PlaneTaper(options, lambda_max, z_min, w.grid, support, target);
  const bool tilted = variation.sine_lo != 0 || variation.sine_hi != 0 || lambda_max != lambda;
  line.variation_ = variation;
  // A bin is kept where some tilt sends it within the nearest plane's band
  // (at either end of the wavelengths: both bounds of the band scale as
  // 1 / lambda).
  const auto kept_at = [&](int k, double l, const Taper& t) {
    const double lo = k / (n * input.grid.pitch) + variation.sine_lo / l,  // BinFrequency's
        hi = lo + (variation.sine_hi - variation.sine_lo) / l;
    const double u = lo <= 0 && hi >= 0 ? 0 : std::min(std::abs(lo), std::abs(hi));
    return u * u < 1 / (l * l) && (u <= t.pass || u < t.stop);
  };
  const auto kept = [&](int k) {
    return kept_at(k, lambda, nearest) || kept_at(k, lambda_max, nearest_long);
  };
  int k_first = 0, k_last = -1;  // the kept bins (contiguous: |u| grows away from the tilts)
  if (!tilted) {
    while (k_first > -(n / 2) && kept(k_first - 1)) --k_first;
    k_last = 0;
    while (k_last < (n + 1) / 2 - 1 && kept(k_last + 1)) ++k_last;
  } else {
    for (int k = -(n / 2); k <= (n + 1) / 2 - 1; ++k) {
      if (!kept(k)) continue;
      if (k_last < k_first) k_first = k;
      k_last = k;
    }
    if (k_last < k_first) k_first = k_last = 0;  // (nothing reaches: one bin, unused)
    line.signed_power_.assign(static_cast<std::size_t>(n) + 1, 0.0);
    for (int i = 0; i < n; ++i) {
      const int k = i - n / 2;
      line.signed_power_[static_cast<std::size_t>(i) + 1] =
          line.signed_power_[static_cast<std::size_t>(i)] +
          std::norm(spectrum[static_cast<std::size_t>(k < 0 ? k + n : k)]);
    }
  }
  line.neg_ = -k_first;
  const int neg = line.neg_;
  const std::size_t size = static_cast<std::size_t>(k_last - k_first + 1);
  line.spectrum_.resize(size);
  line.axial_.resize(size);
  line.frequency_.resize(size);
  line.cumulative_.assign(size + 1, 0.0);
  for (int b = 0; b < n; ++b) {
    const double u = internal::BinFrequency(b, n, input.grid.pitch);
    const double power = std::norm(spectrum[static_cast<std::size_t>(b)]);
    line.total_power_ += power;
    if (u * u >= inv2) line.evanescent_power_ += power;
  }
  double inside = 0;
  for (std::size_t p = 0; p < size; ++p) {
    const int k = static_cast<int>(p) - neg;
    Complex v = spectrum[static_cast<std::size_t>(k < 0 ? k + n : k)];
    const double u = internal::BinFrequency(k < 0 ? k + n : k, n, input.grid.pitch);
    line.cumulative_[p + 1] = line.cumulative_[p] + std::norm(v);
    inside += std::norm(v);
    // Folded: the sensor's first sample's shift, once: times exp(i 2 pi k first / n).
    if (line.fold_stride_ > 1) v *= UnitPhaseExact(static_cast<double>(k) * first / n);
    line.spectrum_[p] = v;
    line.frequency_[p] = std::abs(u);
    line.axial_[p] = u * u < inv2 ? std::sqrt(inv2 - u * u) : 0;  // (0: a tilt's bin only)
  }
  line.outside_power_ =
      std::max(0.0, line.total_power_ - line.evanescent_power_ - inside);
  return line;
}

StatusOr<Propagated1D> AngularSpectrumLine::Begin(double z, double lambda) const {
  if (!(z >= z_min_ * (1 - 1e-12) && z <= z_max_ * (1 + 1e-12))) {
    return InvalidArgumentError("distance " + FormatNumber(z) + " is outside the prepared [" +
                                FormatNumber(z_min_) + ", " + FormatNumber(z_max_) + "] m");
  }
  Propagated1D out;
  out.sampling.form = options_.band_limit ? "band-limited angular spectrum" : "angular spectrum";
  out.sampling.window_x = window_.n;
  internal::Diagnose({support_lo_, support_hi_}, input_.grid.pitch, internal::SpanOf(sensor_), z,
                     lambda, "x", &out.sampling, &out.warnings);
  return out;
}

Field1D AngularSpectrumLine::Inverse(AlignedVector<Complex>& a) const {
  if (fold_stride_ <= 1) {
    return internal::InverseToSensor(a, window_, sensor_, options_.threads, inverse_.get());
  }
  FftPlan::Get1D(bins_, FftDirection::kBackward).Execute(a.data());
  Field1D field(sensor_);
  for (int j = 0; j < sensor_.n; ++j) field[j] = a[static_cast<std::size_t>(j)] / double(window_.n);
  return field;
}

StatusOr<Propagated1D> AngularSpectrumLine::At(double z) const {
  if (!signed_power_.empty()) return At(z, 0.0);  // (a varied line)
  Bins all{0, static_cast<int>(spectrum_.size())};
  return AtPhases(z, nullptr, nullptr, &all);
}

StatusOr<Propagated1D> AngularSpectrumLine::At(double z, double sine, double wavelength) const {
  const double lambda = wavelength > 0 ? wavelength : lambda_, inv2 = 1 / (lambda * lambda);
  if (signed_power_.empty()) {  // (prepared for one wavelength at normal incidence)
    if (sine != 0 || lambda != lambda_) {
      return InvalidArgumentError("this line was prepared for one wavelength at normal incidence");
    }
    return At(z);
  }
  const double span = 1e-12 * (1 + variation_.sine_hi - variation_.sine_lo);
  if (!(sine >= variation_.sine_lo - span && sine <= variation_.sine_hi + span)) {
    return InvalidArgumentError("tilt sine " + FormatNumber(sine) + " is outside the prepared [" +
                                FormatNumber(variation_.sine_lo) + ", " +
                                FormatNumber(variation_.sine_hi) + "]");
  }
  if (!(lambda >= lambda_ * (1 - 1e-12) && lambda <= variation_.lambda_max * (1 + 1e-12))) {
    return InvalidArgumentError("wavelength " + FormatNumber(lambda) + " is outside the prepared [" +
                                FormatNumber(lambda_) + ", " +
                                FormatNumber(variation_.lambda_max) + "] m");
  }
  const internal::Span support{support_lo_, support_hi_}, target = internal::SpanOf(sensor_);
  FRINGE_ASSIGN_OR_RETURN(Propagated1D out, Begin(z, lambda));
  const Taper taper = PlaneTaper(options_, lambda, z, window_, support, target);
  const int n = window_.n;
  const double pitch = input_.grid.pitch, shift = sine / lambda;
  ScratchBuffer folded(static_cast<std::size_t>(bins_));
  AlignedVector<Complex>& a = folded.vector();
  std::fill(a.begin(), a.end(), Complex(0));
  // Each kept bin in the direction it leaves in: weighted by the taper, its
  // transfer phase taken here.
  double limited = 0;
  const int size = static_cast<int>(spectrum_.size());
  for (int p = 0; p < size; ++p) {
    const int k = p - neg_;
    const double u = k / (n * pitch) + shift, au = std::abs(u);
    const double power = std::norm(spectrum_[static_cast<std::size_t>(p)]);
    if (u * u >= inv2) continue;  // evanescent (counted below)
    const double weight = au <= taper.pass ? 1.0 : taper.at(au);
    limited += power * (1 - weight * weight);
    if (weight == 0) continue;
    const double turns = z * std::sqrt(inv2 - u * u);
    const Complex h = float_phase_ ? UnitPhase(turns) : UnitPhaseExact(turns);
    a[static_cast<std::size_t>(((k % bins_) + bins_) % bins_)] +=
        spectrum_[static_cast<std::size_t>(p)] * (weight * h);
  }
  // The bins no tilt keeps: evanescent at this one, or past its band.
  const auto power_below = [&](long long k) {  // the power of bins < k
    const long long i = std::clamp<long long>(k + n / 2, 0, n);
    return signed_power_[static_cast<std::size_t>(i)];
  };
  const double first_k = -neg_, last_k = size - 1 - neg_;
  // Propagating here: k / (n pitch) + shift in (-1/lambda, 1/lambda).
  long long k_lo = static_cast<long long>(std::ceil((-1 / lambda - shift) * n * pitch));
  while (k_lo / (n * pitch) + shift <= -1 / lambda) ++k_lo;
  long long k_hi = static_cast<long long>(std::floor((1 / lambda - shift) * n * pitch));
  while (k_hi / (n * pitch) + shift >= 1 / lambda) --k_hi;
  const double propagating = power_below(k_hi + 1) - power_below(k_lo);
  const double outside_kept =
      std::max(0.0, power_below(std::min<long long>(static_cast<long long>(first_k), k_hi + 1)) -
                        power_below(k_lo)) +
      std::max(0.0, power_below(k_hi + 1) -
                        power_below(std::max<long long>(static_cast<long long>(last_k) + 1, k_lo)));
  limited += outside_kept;
  const double evanescent = std::max(0.0, total_power_ - propagating);
  Report(total_power_, evanescent, limited, lambda * taper.pass, options_.tolerance, &out.sampling,
         &out.warnings);
  out.field = Inverse(a);
  // The carrier: every component's frequency is its bin's plus the tilt's.
  for (int j = 0; j < sensor_.n; ++j) out.field[j] *= UnitPhaseExact(shift * sensor_.at(j));
  return out;
}

std::vector<Complex> AngularSpectrumLine::StepFactors(double dz) const {
  std::vector<Complex> step(axial_.size());
  for (std::size_t p = 0; p < axial_.size(); ++p) step[p] = UnitPhaseExact(dz * axial_[p]);
  return step;
}

AngularSpectrumLine::Steps::Steps(const AngularSpectrumLine& line, double z0, double dz,
                                  const std::vector<Complex>& step)
    : line_(line),
      z0_(z0),
      dz_(dz),
      step_(step),
      phase_(line.axial_.size()),
      current_{0, static_cast<int>(line.axial_.size())} {
  for (std::size_t p = 0; p < line.axial_.size(); ++p) {
    phase_.data()[p] = line.float_phase_ ? UnitPhase(z0 * line.axial_[p])
                                         : UnitPhaseExact(z0 * line.axial_[p]);
  }
}

StatusOr<Propagated1D> AngularSpectrumLine::Steps::Next() {
  if (!line_.signed_power_.empty()) {
    return InvalidArgumentError("a line prepared for tilts or wavelengths does not step: At");
  }
  const bool step = k_ > 0;
  return line_.AtPhases(z0_ + k_++ * dz_, phase_.data(), step ? step_.data() : nullptr,
                        &current_);
}

namespace {

// out[t] += a[t] * b[t] (times weight[t] where given), t < n: complex,
// written out so that it vectorises (std::complex's operator* checks for
// NaN and does not).
void MultiplyAdd(const Complex* a, const Complex* b, const double* weight, Complex* out, int n) {
  const double* x = reinterpret_cast<const double*>(a);
  const double* y = reinterpret_cast<const double*>(b);
  double* o = reinterpret_cast<double*>(out);
  if (weight == nullptr) {
    for (int t = 0; t < 2 * n; t += 2) {
      o[t] += x[t] * y[t] - x[t + 1] * y[t + 1];
      o[t + 1] += x[t] * y[t + 1] + x[t + 1] * y[t];
    }
    return;
  }
  for (int t = 0; t < n; ++t) {
    const double w = weight[t];
    o[2 * t] += w * (x[2 * t] * y[2 * t] - x[2 * t + 1] * y[2 * t + 1]);
    o[2 * t + 1] += w * (x[2 * t] * y[2 * t + 1] + x[2 * t + 1] * y[2 * t]);
  }
}

// The taper's weights at |k| = k0, k0 + 1, ... (count of them, each inside
// (pass, stop), u = |k| du): a raised cosine of an arithmetic progression,
// by the recurrence cos((j + 1) d) = 2 cos(d) cos(j d) - cos((j - 1) d)
// (a cosine a bin had been a tenth of a sweep's time). Its rounding grows
// as about eps j^2 d / pi over j steps, so it restarts from exact cosines
// every kReseed bins: within about 1e-13.
void TaperWeights(double pass, double stop, double du, int k0, int count, double* out) {
  constexpr int kReseed = 256;
  const double scale = std::numbers::pi / (stop - pass), d = scale * du;
  const double first = scale * (k0 * du - pass);
  const double twice = 2 * std::cos(d);
  double before = 0, now = 0;
  for (int j = 0; j < count; ++j) {
    if (j % kReseed == 0) {
      before = std::cos(first + (j - 1) * d);
      now = std::cos(first + j * d);
    }
    out[j] = 0.5 * (1 + now);
    const double next = twice * now - before;
    before = now;
    now = next;
  }
}

// a[t] *= b[t], t < n.
void MultiplyInPlace(Complex* a, const Complex* b, int n) {
  double* x = reinterpret_cast<double*>(a);
  const double* y = reinterpret_cast<const double*>(b);
  for (int t = 0; t < 2 * n; t += 2) {
    const double re = x[t] * y[t] - x[t + 1] * y[t + 1];
    x[t + 1] = x[t] * y[t + 1] + x[t + 1] * y[t];
    x[t] = re;
  }
}

}  // namespace

StatusOr<Propagated1D> AngularSpectrumLine::AtPhases(double z, Complex* phases,
                                                     const Complex* step, Bins* current) const {
  const double lambda = lambda_;
  const internal::Span support{support_lo_, support_hi_}, target = internal::SpanOf(sensor_);
  FRINGE_ASSIGN_OR_RETURN(Propagated1D out, Begin(z, lambda));
  // This plane's band: the kept bins its taper passes, in full up to `pass`.
  const Taper taper = PlaneTaper(options_, lambda, z, window_, support, target);
  const auto used = [&](double u) { return u <= taper.pass || u < taper.stop; };
  const auto passed = [&](double u) { return u <= taper.pass; };
  const int c = neg_, size = static_cast<int>(spectrum_.size());
  const auto edges = [&](auto inside) {  // (frequency_ falls to 0 at c and rises after it)
    const auto begin = frequency_.begin();
    return Bins{static_cast<int>(std::partition_point(begin, begin + c,
                                                      [&](double u) { return !inside(u); }) -
                                 begin),
                static_cast<int>(std::partition_point(begin + c, frequency_.end(), inside) - begin)};
  };
  Bins band = edges(used);
  band.lo = std::max(band.lo, current->lo);
  band.hi = std::min(band.hi, current->hi);
  if (band.hi < band.lo) band.hi = band.lo;
  *current = band;
  const Bins full = edges(passed);
  const int count = band.hi - band.lo;
  // The phases over the band: stepped from the last plane's, or taken here.
  std::optional<ScratchBuffer> own;
  const Complex* phase = nullptr;
  if (phases != nullptr) {
    if (step != nullptr) MultiplyInPlace(phases + band.lo, step + band.lo, count);
    phase = phases;
  } else {
    own.emplace(static_cast<std::size_t>(size));
    // (The axial wavenumber's square root is taken once, at Prepare; the
    // phase in double unless float_phase_: a float one's |H| is off 1 by
    // 1e-7, and the power a propagation conserves to 1e-10 drifts 3e-9.)
    for (int p = band.lo; p < band.hi; ++p) {
      const double turns = z * axial_[static_cast<std::size_t>(p)];  // reduced first: exact
      own->data()[p] = float_phase_ ? UnitPhase(turns) : UnitPhaseExact(turns);
    }
    phase = own->data();
  }
  // The taper's weights (1 over `full`; where pass < |u| < stop, below 1).
  const int pass_lo = std::clamp(full.lo, band.lo, band.hi),
            pass_hi = std::clamp(full.hi, pass_lo, band.hi);
  // Only the taper's bins are weighted: left of the pass band (|k| falls
  // as p rises: made outward, then reversed) and right of it.
  const double du = 1.0 / (window_.n * input_.grid.pitch);
  std::vector<double> left(static_cast<std::size_t>(pass_lo - band.lo)),
      right(static_cast<std::size_t>(band.hi - pass_hi));
  TaperWeights(taper.pass, taper.stop, du, c - pass_lo + 1, pass_lo - band.lo, left.data());
  std::reverse(left.begin(), left.end());
  TaperWeights(taper.pass, taper.stop, du, pass_hi - c, band.hi - pass_hi, right.data());
  // Bin k adds into k mod bins_ (folded: bins_ = window / stride), over runs
  // of consecutive bins; the pass band unweighted.
  ScratchBuffer folded(static_cast<std::size_t>(bins_));  // pooled: no fresh pages a plane
  AlignedVector<Complex>& a = folded.vector();
  std::fill(a.begin(), a.end(), Complex(0));
  // (weight: of bin lo, the next ...; null: 1.)
  const auto accumulate = [&](int lo, int hi, const double* weight) {
    for (int p = lo; p < hi;) {
      const int into = (((p - c) % bins_) + bins_) % bins_;
      const int run = std::min(hi - p, bins_ - into);
      MultiplyAdd(spectrum_.data() + p, phase + p, weight ? weight + (p - lo) : nullptr,
                  a.data() + into, run);
      p += run;
    }
  };
  accumulate(band.lo, pass_lo, left.data());
  accumulate(pass_lo, pass_hi, nullptr);
  accumulate(pass_hi, band.hi, right.data());
  // The power band limiting drops: outside the band, and the taper's share.
  double limited = cumulative_[static_cast<std::size_t>(band.lo)] +
                   (cumulative_.back() - cumulative_[static_cast<std::size_t>(band.hi)]) +
                   outside_power_;
  const auto taper_loss = [&](int lo, const std::vector<double>& weight) {
    for (std::size_t i = 0; i < weight.size(); ++i) {
      limited += std::norm(spectrum_[static_cast<std::size_t>(lo) + i]) *
                 (1 - weight[i] * weight[i]);
    }
  };
  taper_loss(band.lo, left);
  taper_loss(pass_hi, right);
  // (The powers in all and past 1/lambda are the input's, taken at Prepare.)
  Report(total_power_, evanescent_power_, limited, lambda * taper.pass, options_.tolerance,
         &out.sampling, &out.warnings);
  out.field = Inverse(a);
  return out;
}

StatusOr<Propagated1D> PropagateAngularSpectrum(const Field1D& input, double z, double lambda,
                                                const Grid1D& sensor,
                                                const PropagationOptions& options) {
  FRINGE_ASSIGN_OR_RETURN(const AngularSpectrumLine line,
                          AngularSpectrumLine::Prepare(input, z, z, lambda, sensor, options));
  return line.At(z);
}

namespace {

// The 2D window: the passband's extent on each axis where both fit the
// limit, else the least windows that hold the sensor; refused (naming the
// limit) where even those do not, or would wrap onto the sensor.
StatusOr<std::pair<internal::Window, internal::Window>> Windows2D(
    const Grid2D& input, const internal::Span& sx, const internal::Span& sy, double z,
    double lambda, const Grid2D& sensor, const PropagationOptions& options) {
  const internal::Span tx = internal::SpanOf(sensor.x), ty = internal::SpanOf(sensor.y);
  const int padding = PaddingFor(z, sx.width() > sy.width() ? sx : sy, options.padding);
  const long long cap_x = options.max_window_samples / (2LL * input.y.n),
                  cap_y = options.max_window_samples / (2LL * input.x.n);
  internal::Window wx =
      internal::ChooseWindow(input.x, sensor.x, padding, cap_x, PassbandExtent(sx, tx, z, lambda));
  internal::Window wy =
      internal::ChooseWindow(input.y, sensor.y, padding, cap_y, PassbandExtent(sy, ty, z, lambda));
  if (static_cast<long long>(wx.grid.n) * wy.grid.n > options.max_window_samples) {
    // The passband's extent fits each axis but not both: the least windows
    // that hold the sensor (the band limit says what they drop). A higher
    // limit had been refused where a lower one rendered.
    wx = internal::ChooseWindow(input.x, sensor.x, padding, cap_x);
    wy = internal::ChooseWindow(input.y, sensor.y, padding, cap_y);
  }
  FRINGE_RETURN_IF_ERROR(internal::CheckWindow(wx, "ANGULAR_SPECTRUM", "x"));
  FRINGE_RETURN_IF_ERROR(internal::CheckWindow(wy, "ANGULAR_SPECTRUM", "y"));
  const int nx = wx.grid.n, ny = wy.grid.n;
  if (static_cast<long long>(nx) * ny > options.max_window_samples) {
    return ResourceExhaustedError("ANGULAR_SPECTRUM window of " + std::to_string(nx) + "x" +
                                  std::to_string(ny) + " exceeds the window limit of " +
                                  std::to_string(options.max_window_samples) +
                                  " samples (the server's --max-window-samples): shrink "
                                  "sensor.width and sensor.height, or raise the limit");
  }
  FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(wx, "ANGULAR_SPECTRUM", "x"));
  FRINGE_RETURN_IF_ERROR(internal::RefuseIfWrapped(wy, "ANGULAR_SPECTRUM", "y"));
  return std::pair{wx, wy};
}

}  // namespace

StatusOr<std::pair<int, int>> AngularSpectrumWindow2D(const Grid2D& input, double x_lo, double x_hi,
                                                      double y_lo, double y_hi, double z,
                                                      double lambda, const Grid2D& sensor,
                                                      const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.x, z, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.y, z, lambda, sensor.y));
  FRINGE_ASSIGN_OR_RETURN(
      const auto w, Windows2D(input, internal::Span{x_lo, x_hi}, internal::Span{y_lo, y_hi}, z,
                              lambda, sensor, options));
  return std::pair{w.first.grid.n, w.second.grid.n};
}

StatusOr<Propagated2D> PropagateAngularSpectrum(const Field2D& input, double z, double lambda,
                                                const Grid2D& sensor,
                                                const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.x, z, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.y, z, lambda, sensor.y));
  const internal::Span sx = internal::SupportAlongX(input), sy = internal::SupportAlongY(input);
  const internal::Span tx = internal::SpanOf(sensor.x), ty = internal::SpanOf(sensor.y);
  FRINGE_ASSIGN_OR_RETURN(const auto windows,
                          Windows2D(input.grid, sx, sy, z, lambda, sensor, options));
  const internal::Window &wx = windows.first, &wy = windows.second;
  const int nx = wx.grid.n, ny = wy.grid.n;
  Propagated2D out;
  out.sampling.form = options.band_limit ? "band-limited angular spectrum" : "angular spectrum";
  out.sampling.window_x = nx;
  out.sampling.window_y = ny;
  internal::Diagnose(sx, input.grid.x.pitch, internal::SpanOf(sensor.x), z, lambda, "x",
                     &out.sampling, &out.warnings);
  internal::Diagnose(sy, input.grid.y.pitch, internal::SpanOf(sensor.y), z, lambda, "y",
                     &out.sampling, &out.warnings);
  ScratchBuffer window = internal::Embed(input, wx, wy);
  AlignedVector<Complex>& a = window.vector();
  FftPlan::Get2D(nx, ny, FftDirection::kForward, options.threads).Execute(a.data());
  const double lx = options.band_limit ? BandLimit(lambda, z, wx.grid) : 1 / lambda;
  const double ly = options.band_limit ? BandLimit(lambda, z, wy.grid) : 1 / lambda;
  const Taper taper_x =
      MakeTaper(options.band_limit, lx, ReachFrequency(sx, tx, z, lambda), lambda);
  const Taper taper_y =
      MakeTaper(options.band_limit, ly, ReachFrequency(sy, ty, z, lambda), lambda);
  const TransferKey key{nx,     ny,           input.grid.x.pitch, input.grid.y.pitch, z,
                        lambda, taper_x.pass, taper_x.stop,       taper_y.pass,       taper_y.stop};
  const std::shared_ptr<const Transfer> h = CachedTransfer(key, options.threads);
  // Rows in order, each reading its quadrant row with a mirrored index: one
  // sequential pass over the window. Only bins that lose power (evanescent
  // or tapered) are measured; the total is the input's, by Parseval.
  double input_power = 0;
  for (const Complex& v : input.values) input_power += std::norm(v);
  const double total = input_power * static_cast<double>(nx) * ny;
  std::atomic<double> evanescent{0}, limited{0};
  ParallelFor(ny, options.threads, [&](int begin, int end) {
    double e = 0, l = 0;
    const std::size_t qw = static_cast<std::size_t>(h->hx) + 1;
    for (int j = begin; j < end; ++j) {
      const std::size_t q = static_cast<std::size_t>(std::min(j, ny - j)) * qw;
      const Complex* f = h->factor.data() + q;
      const float* kept = h->kept.data() + q;
      Complex* row = a.data() + static_cast<std::size_t>(j) * nx;
      auto apply = [&](int i, int iq) {
        const float k = kept[iq];
        if (k != 1.0f) {
          const double p = std::norm(row[i]);
          e += k < 0 ? p : 0.0;
          l += k < 0 ? 0.0 : p * (1 - k);
        }
        row[i] *= f[iq];
      };
      for (int i = 0; i <= h->hx; ++i) apply(i, i);
      for (int i = h->hx + 1; i < nx; ++i) apply(i, nx - i);
    }
    evanescent += e;
    limited += l;
  });
  Report(total, evanescent, limited, lambda * std::min(taper_x.pass, taper_y.pass),
         options.tolerance, &out.sampling, &out.warnings);
  out.field = internal::InverseToSensor(a, Grid2D{wx.grid, wy.grid}, sensor, options.threads);
  return out;
}

}  // namespace fringe
