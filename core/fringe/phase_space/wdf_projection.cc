#include "fringe/phase_space/wdf_projection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <thread>

#include "fringe/base/bytes.h"
#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

Complex Turn(double turns) { return std::polar(1.0, 2 * kPi * (turns - std::floor(turns))); }

}  // namespace

namespace {

// acc[p] += g[p] rot step^(p - from) for p in [from, to): four independent
// rotation chains (step^4 apart) so the multiplies overlap instead of
// waiting on one recurrence; written out in reals (no complex NaN checks).
void Sweep(const Complex* g, Complex* acc, int from, int to, Complex rot, Complex step) {
  constexpr int kLanes = 4;
  double rr[kLanes], ri[kLanes];
  Complex r = rot;
  for (int j = 0; j < kLanes; ++j) {
    rr[j] = r.real();
    ri[j] = r.imag();
    r *= step;
  }
  const Complex step4 = (step * step) * (step * step);
  const double sr = step4.real(), si = step4.imag();
  const double* gd = reinterpret_cast<const double*>(g);
  double* a = reinterpret_cast<double*>(acc);
  int p = from;
  for (; p + kLanes <= to; p += kLanes) {
    for (int j = 0; j < kLanes; ++j) {
      const double gr = gd[2 * (p + j)], gi = gd[2 * (p + j) + 1];
      a[2 * (p + j)] += gr * rr[j] - gi * ri[j];
      a[2 * (p + j) + 1] += gr * ri[j] + gi * rr[j];
      const double nr = rr[j] * sr - ri[j] * si;
      ri[j] = rr[j] * si + ri[j] * sr;
      rr[j] = nr;
    }
  }
  for (int j = 0; p < to; ++p, ++j) {
    const double gr = gd[2 * p], gi = gd[2 * p + 1];
    a[2 * p] += gr * rr[j] - gi * ri[j];
    a[2 * p + 1] += gr * ri[j] + gi * rr[j];
  }
}

double Magnitude(double v) { return std::abs(v); }
double Magnitude(const Complex& v) { return std::abs(v); }

}  // namespace

template <typename W>
void ShearableWdf::PrepareColumns(const W& w, int threads, ShearableWdf* into) {
  ShearableWdf& s = *into;  // its storage is reused: blocks of rows page-fault once
  s.x_ = w.x;
  s.u_ = w.u;
  const int n = w.x.n, k_count = w.u.n;
  const double dx = w.x.pitch;
  // Each column is shifted by at most half a sample within its own window
  // (the whole samples are an offset into the accumulator): zeros each side
  // keep the interpolation's wrap off the column.
  const int size = NextFftSize(n + 2 * kColumnPad);
  s.offset_ = (size - n) / 2;
  s.window_ = Grid1D{size, dx, w.x.origin - s.offset_ * dx};

  // Where W is non-zero along x.
  int first = n, last = -1;
  for (int ix = 0; ix < n; ++ix) {
    for (int ku = 0; ku < k_count; ++ku) {
      if (Magnitude(w.at(ix, ku)) != 0) {
        first = std::min(first, ix);
        last = std::max(last, ix);
        break;
      }
    }
  }
  s.support_lo_ = first <= last ? w.x.at(first) - 0.5 * dx : 0;
  s.support_hi_ = first <= last ? w.x.at(last) + 0.5 * dx : -1;

  s.columns_.assign(static_cast<std::size_t>(k_count) * size, Complex(0));
  s.column_power_.assign(static_cast<std::size_t>(k_count), 0.0);
  const FftPlan& plan = FftPlan::Get1D(size, FftDirection::kForward);
  ParallelFor(k_count, threads, [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      Complex* col = s.columns_.data() + static_cast<std::size_t>(k) * size;
      Complex power = 0;
      for (int ix = 0; ix < n; ++ix) {
        col[s.offset_ + ix] = w.at(ix, k);
        power += w.at(ix, k);
      }
      s.column_power_[static_cast<std::size_t>(k)] = std::abs(power) * dx * w.u.pitch;
      plan.Execute(col);
    }
  });
  s.ComputeExtents();
}

template <typename W>
ShearableWdf ShearableWdf::PrepareColumns(const W& w, int threads) {
  ShearableWdf s;
  PrepareColumns(w, threads, &s);
  return s;
}

void ShearableWdf::ComputeExtents() {
  const int size = window_.n, k_count = u_.n;
  double peak = 0;
  for (const Complex& v : columns_) peak = std::max(peak, std::norm(v));
  const double floor = 1e-20 * peak;  // (1e-10 in magnitude: above FFT round-off)
  column_extent_.assign(static_cast<std::size_t>(k_count), 0);
  for (int k = 0; k < k_count; ++k) {
    const Complex* g = columns_.data() + static_cast<std::size_t>(k) * size;
    int m = 0;
    for (int p = 1; p < size; ++p) {
      if (std::norm(g[p]) > floor) m = std::max(m, std::min(p, size - p));
    }
    column_extent_[static_cast<std::size_t>(k)] = m;
  }
}

ShearableWdf ShearableWdf::Prepare(const PhaseSpace2D& w, int threads) {
  return PrepareColumns(w, threads);
}

ShearableWdf ShearableWdf::Prepare(const CrossPhaseSpace2D& w, int threads) {
  return PrepareColumns(w, threads);
}

namespace {

Status CheckShear(double z, double wavelength, const Grid1D& sensor) {
  if (!std::isfinite(z))
    return InvalidArgumentError("shear must be finite, got " + FormatNumber(z));
  if (!std::isfinite(wavelength) || wavelength <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (sensor.n < 1 || !(sensor.pitch > 0)) {
    return InvalidArgumentError("sensor grid must have samples and a pitch > 0");
  }
  return OkStatus();
}

Status CheckDistance(double z) {
  if (!std::isfinite(z) || z < 0 || z > 1e6) {
    return InvalidArgumentError("distance must be >= 0 and <= 1e6 m, got " + FormatNumber(z));
  }
  return OkStatus();
}

// UNDERSAMPLED where the u step shears by more than 1.5 pitches over z.
void WarnIfShearTooCoarse(double z, double wavelength, double du, double dx,
                          std::vector<Warning>* warnings) {
  const double shear_step = std::abs(wavelength * z * du);
  if (shear_step > 1.5 * dx) {
    warnings->push_back(
        {WarningCode::kUndersampled, "the WDF's u step shears by " + FormatNumber(shear_step) +
                                         " m over this distance, more than 1.5 pitches (" +
                                         FormatNumber(1.5 * dx) + " m): use at least " +
                                         std::to_string(WdfSamplesForShear(dx, wavelength, z)) +
                                         " lag samples (a scene's: raise samplingFactor)"});
  }
}

// The real part as the intensity, and its negativity judged.
void TakeIntensity(const Field1D& values, Projection* out) {
  out->intensity.resize(static_cast<std::size_t>(values.grid.n));
  for (int j = 0; j < values.grid.n; ++j)
    out->intensity[static_cast<std::size_t>(j)] = values[j].real();
  out->most_negative = MostNegative(out->intensity);
  WarnIfNegative(out->most_negative,
                 "the WDF is truncated or undersampled (a paraxial projection of a complete WDF is "
                 "never negative; the exact ray map can dip far off axis); raise samplingFactor",
                 &out->warnings);
}

}  // namespace

ShearableWdf::Landing ShearableWdf::Land(const Grid1D& u, double dx, double support_lo,
                                         double support_hi, double z, double wavelength,
                                         double u_offset, const Grid1D& sensor,
                                         RayMapping mapping) {
  Landing l;
  const double margin = 2 * dx;
  const internal::Span target = internal::SpanOf(sensor);
  l.fate.assign(static_cast<std::size_t>(u.n), kLands);
  for (int k = 0; k < u.n; ++k) {
    const double uk = u.at(k) + u_offset, dir = wavelength * uk;
    if (mapping == RayMapping::kExact && std::abs(dir) >= 1) {
      l.fate[static_cast<std::size_t>(k)] = kEvanescent;
      continue;
    }
    const double paraxial = wavelength * z * uk;
    const double shift =
        mapping == RayMapping::kExact ? z * dir / std::sqrt(1 - dir * dir) : paraxial;
    if (support_hi + shift < target.lo - margin || support_lo + shift > target.hi + margin) {
      l.fate[static_cast<std::size_t>(k)] = kMisses;
      continue;
    }
    l.mapping_shift = std::max(
        l.mapping_shift, std::abs(z * dir / std::sqrt(std::max(1e-300, 1 - dir * dir)) - paraxial));
    l.max_direction_sine = std::max(l.max_direction_sine, std::abs(dir));
    l.used.push_back(k);
    l.shifts.push_back(shift);
    l.whole.push_back(static_cast<std::int64_t>(std::llround(shift / dx)));
  }
  // Runs of columns whose whole shifts span fewer than kRunSpan samples
  // share one inverse transform, each moved from the run's middle by the
  // phase ramp (at most kRunSpan / 2 + 1/2 samples, within the columns'
  // kColumnPad zeros).
  for (std::size_t i = 0; i < l.used.size(); ++i) {
    if (i == 0 || std::abs(l.whole[i] - l.whole[l.runs.back()]) >= kRunSpan) l.runs.push_back(i);
  }
  l.runs.push_back(l.used.size());
  for (std::size_t r = 0; r + 1 < l.runs.size(); ++r) {
    l.base.push_back((l.whole[l.runs[r]] + l.whole[l.runs[r + 1] - 1]) / 2);
  }
  return l;
}

ShearableWdf::Powers ShearableWdf::PowersOf(const Landing& l,
                                            const std::vector<double>& column_power) {
  Powers p;
  for (std::size_t k = 0; k < column_power.size(); ++k) {
    const double power = std::abs(column_power[k]);
    p.total += power;
    if (l.fate[k] == kEvanescent) p.evanescent += power;
    if (l.fate[k] == kMisses) p.missed += power;
  }
  return p;
}

// Column k lands shifted by s_k = (i_k + phi_k) dx: its own window moved by
// i_k whole samples, and within it by phi_k (|phi_k| <= 1/2) through the
// shift theorem, exactly for a band-limited column. The accumulator on the
// WDF's pitch holds every used column of every window from `lowest` to
// `highest` (their origins, m) whole, so nothing wraps; runs of equal i_k
// are split into one contiguous chunk per thread, each with its own sum.
StatusOr<ShearableWdf::Accumulator> ShearableWdf::MakeAccumulator(const Landing& l, double dx,
                                                                  double lowest, double highest,
                                                                  int window_size, int threads) {
  Accumulator a;
  a.dx = dx;
  // Whole shifts run monotonically with u, up or down (a backward shear).
  const std::int64_t lo = l.used.empty() ? 0 : std::min(l.whole.front(), l.whole.back());
  const std::int64_t hi = l.used.empty() ? -1 : std::max(l.whole.front(), l.whole.back());
  a.spread = static_cast<std::int64_t>(std::llround((highest - lowest) / dx));
  a.window_size = window_size;
  a.origin = lowest + static_cast<double>(lo) * dx;
  const std::int64_t span = l.used.empty() ? 1 : hi - lo + a.spread + window_size;
  if (span > (std::int64_t{1} << 28)) {
    return ResourceExhaustedError("the WDF's rays spread over " + std::to_string(span) +
                                  " samples of its pitch on the sensor plane, over 2^28");
  }
  a.n = NextFftSize(static_cast<int>(span) + 2);
  const int run_count = static_cast<int>(l.runs.size()) - 1;
  a.chunks = std::max(1, std::min(run_count, ThreadsFor(threads)));
  a.per = std::max(1, (run_count + a.chunks - 1) / a.chunks);
  a.start.assign(static_cast<std::size_t>(a.chunks), 0);
  a.parts.resize(static_cast<std::size_t>(a.chunks));
  for (int c = 0; c < a.chunks; ++c) {
    const int r0 = c * a.per, r1 = std::min(run_count, r0 + a.per);
    if (r0 >= r1) continue;
    const std::int64_t a0 = l.base[static_cast<std::size_t>(r0)];
    const std::int64_t a1 = l.base[static_cast<std::size_t>(r1) - 1];
    const std::int64_t first = std::min(a0, a1) - lo, last = std::max(a0, a1) - lo;
    a.start[static_cast<std::size_t>(c)] = first;
    a.parts[static_cast<std::size_t>(c)].assign(
        static_cast<std::size_t>(last - first + a.spread + window_size), Complex(0));
  }
  a.lo = lo;
  return a;
}

void ShearableWdf::Accumulate(const Landing& l, Accumulator* a) const {
  const int size = window_.n;
  const double dx = window_.pitch, du = u_.pitch, dxi = 1.0 / (size * dx);
  // This window's sample 0, in the accumulator's samples.
  const std::int64_t at0 = static_cast<std::int64_t>(
      std::llround((window_.origin - (a->origin - static_cast<double>(a->lo) * dx)) / dx));
  const int run_count = static_cast<int>(l.runs.size()) - 1;
  const FftPlan& inverse = FftPlan::Get1D(size, FftDirection::kBackward);
  const int half = (size + 1) / 2;  // bins 0..half-1 carry xi >= 0
  ParallelFor(a->chunks, a->chunks, [&](int begin, int end) {
    AlignedVector<Complex> group(static_cast<std::size_t>(size));
    for (int c = begin; c < end; ++c) {
      Complex* sum = a->parts[static_cast<std::size_t>(c)].data();
      const int r1 = std::min(run_count, (c + 1) * a->per);
      for (int r = c * a->per; r < r1; ++r) {
        std::fill(group.begin(), group.end(), Complex(0));
        for (std::size_t i = l.runs[static_cast<std::size_t>(r)];
             i < l.runs[static_cast<std::size_t>(r) + 1]; ++i) {
          const int k = l.used[i];
          const double frac =
              l.shifts[i] - static_cast<double>(l.base[static_cast<std::size_t>(r)]) * dx;
          const Complex* g = columns_.data() + static_cast<std::size_t>(k) * size;
          const Complex step = Turn(-dxi * frac);
          const int m = column_extent_[static_cast<std::size_t>(k)];    // bins beyond are zero
          Sweep(g, group.data(), 0, std::min(half, m + 1), 1.0, step);  // xi = 0 upwards
          const int from = std::max(half, size - m);                    // the most negative xi up
          Sweep(g, group.data(), from, size, Turn(-(from - size) * dxi * frac), step);
        }
        inverse.Execute(group.data());
        const std::int64_t at = at0 + l.base[static_cast<std::size_t>(r)] - a->lo -
                                a->start[static_cast<std::size_t>(c)];
        const double scale = du / size;
        for (int p = 0; p < size; ++p) sum[at + p] += scale * group[static_cast<std::size_t>(p)];
      }
    }
  });
}

Field1D ShearableWdf::Finish(Accumulator* a, const Grid1D& sensor, int threads) {
  AlignedVector<Complex> acc(static_cast<std::size_t>(a->n), Complex(0));
  for (std::size_t c = 0; c < a->parts.size(); ++c) {
    const AlignedVector<Complex>& part = a->parts[c];
    const std::int64_t s0 = a->start[c];
    for (std::size_t p = 0; p < part.size(); ++p) acc[static_cast<std::size_t>(s0) + p] += part[p];
    AlignedVector<Complex>().swap(a->parts[c]);
  }
  FftPlan::Get1D(a->n, FftDirection::kForward).Execute(acc.data());
  // The accumulator holds every landing ray within [origin, origin + (n - 1)
  // dx]; its trigonometric interpolant is periodic, so a sensor point beyond
  // would see a copy of the pattern a period away (a ghost image where no
  // ray lands). Only the points within are evaluated; the rest are 0.
  const Grid1D window{a->n, a->dx, a->origin};
  const std::int64_t j0 = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(std::ceil((window.first() - sensor.origin) / sensor.pitch)));
  const std::int64_t j1 = std::min<std::int64_t>(
      sensor.n - 1,
      static_cast<std::int64_t>(std::floor((window.last() - sensor.origin) / sensor.pitch)));
  if (j0 == 0 && j1 == sensor.n - 1) return internal::InverseToSensor(acc, window, sensor, threads);
  Field1D out(sensor);
  if (j1 < j0) return out;
  const Grid1D inside{static_cast<int>(j1 - j0 + 1), sensor.pitch, sensor.at(static_cast<int>(j0))};
  const Field1D part = internal::InverseToSensor(acc, window, inside, threads);
  std::copy(part.values.begin(), part.values.end(), out.values.begin() + j0);
  return out;
}

StatusOr<Projection> ShearableWdf::ProjectComplex(double z, double wavelength, double u_offset,
                                                  const Grid1D& sensor, Field1D* values,
                                                  const ProjectionOptions& options) const {
  FRINGE_RETURN_IF_ERROR(CheckDistance(z));
  return Shear(z, wavelength, u_offset, sensor, values, options);
}

StatusOr<Projection> ShearableWdf::Shear(double z, double wavelength, double u_offset,
                                         const Grid1D& sensor, Field1D* values,
                                         const ProjectionOptions& options) const {
  FRINGE_RETURN_IF_ERROR(CheckShear(z, wavelength, sensor));
  Projection out;
  const double dx = window_.pitch;
  const Landing l =
      Land(u_, dx, support_lo_, support_hi_, z, wavelength, u_offset, sensor, options.mapping);
  out.mapping_shift = l.mapping_shift;
  out.max_direction_sine = l.max_direction_sine;
  const Powers powers = PowersOf(l, column_power_);
  out.evanescent_fraction = powers.total > 0 ? powers.evanescent / powers.total : 0;
  out.missed_fraction = powers.total > 0 ? powers.missed / powers.total : 0;
  FRINGE_ASSIGN_OR_RETURN(Accumulator acc, MakeAccumulator(l, dx, window_.origin, window_.origin,
                                                           window_.n, options.threads));
  Accumulate(l, &acc);
  *values = Finish(&acc, sensor, options.threads);
  WarnIfShearTooCoarse(z, wavelength, u_.pitch, dx, &out.warnings);
  return out;
}

StatusOr<Projection> ShearableWdf::Project(double z, double wavelength, double u_offset,
                                           const Grid1D& sensor,
                                           const ProjectionOptions& options) const {
  Field1D field;
  FRINGE_ASSIGN_OR_RETURN(Projection out,
                          ProjectComplex(z, wavelength, u_offset, sensor, &field, options));
  TakeIntensity(field, &out);
  return out;
}

double ShearableWdf::RowBlockBytes(int rows, int count) {
  return static_cast<double>(count) *
         (rows * sizeof(double) + NextFftSize(rows + 2 * kColumnPad) * sizeof(Complex));
}

int ShearableWdf::RowsPerBlock(int count, double max_bytes) {
  if (count < 1) return 1 << 30;
  // The largest rows with RowBlockBytes(rows) <= max_bytes (it grows with rows).
  int lo = 0, hi = static_cast<int>(std::min(1e9, max_bytes / (count * 8.0))) + 1;
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (RowBlockBytes(mid, count) <= max_bytes ? lo : hi) = mid;
  }
  return lo;
}

StatusOr<std::vector<Projection>> ShearableWdf::ProjectInRowBlocks(
    const Field1D& f, const WdfColumns& band, const WdfOptions& wdf,
    const std::vector<ProjectionRequest>& requests, const RowBlockOptions& options) {
  const double max_bytes = options.max_bytes;
  if (wdf.boundary != WdfBoundary::kZero) {
    return InvalidArgumentError("a WDF made in blocks of rows needs the zero boundary");
  }
  for (const ProjectionRequest& r : requests) {
    FRINGE_RETURN_IF_ERROR(CheckDistance(r.z));
    FRINGE_RETURN_IF_ERROR(CheckShear(r.z, r.wavelength, r.sensor));
  }
  const int n = f.grid.n;
  const double dx = f.grid.pitch;
  const double du = 1.0 / (2.0 * band.lag_size * dx);
  const Grid1D u{band.count, du, (band.first - band.lag_size / 2) * du};
  // W's rows are zero outside f's first and last non-zero samples.
  int first = n, last = -1;
  for (int i = 0; i < n; ++i) {
    if (f[i] != Complex(0)) {
      first = std::min(first, i);
      last = i;
    }
  }
  std::vector<Projection> out(requests.size());
  if (first > last) {
    for (std::size_t r = 0; r < requests.size(); ++r) {
      out[r].intensity.assign(static_cast<std::size_t>(requests[r].sensor.n), 0.0);
    }
    return out;
  }
  const int len = last - first + 1;
  const int most = RowsPerBlock(band.count, max_bytes);
  if (most < kMinBlockRows && most < len) {
    return ResourceExhaustedError(
        "a block of " + std::to_string(kMinBlockRows) + " rows of the WDF's " +
        std::to_string(band.count) + " directions needs " +
        FormatNumber(RowBlockBytes(kMinBlockRows, band.count)) + " bytes, over the limit of " +
        FormatNumber(max_bytes) + " (max-wdf-bytes)");
  }
  // Blocks of cores of most - 2 kRowTaper rows (>= 2 kRowTaper, so that a
  // block's two crossings never overlap; the last one takes the rest),
  // cross-faded over kRowTaper rows each side of a boundary: a raised-cosine
  // partition of unity, so that each block is smooth where it is cut (its
  // shifted columns' ringing stays in its own window) and the blocks' shifts
  // sum to the whole WDF's.
  const int core = len <= most ? len : most - 2 * kRowTaper;
  const int blocks = (len + core - 1) / core;
  auto boundary = [&](int b) { return std::min(first + len, first + b * core); };
  auto rows_of = [&](int b) {
    const int r0 = b == 0 ? first : boundary(b) - kRowTaper;
    const int r1 = b == blocks - 1 ? first + len : boundary(b + 1) + kRowTaper;
    return std::pair<int, int>{std::max(first, r0), std::min(first + len, r1)};
  };
  double lowest = 0, highest = 0;
  int widest = 0;
  for (int b = 0; b < blocks; ++b) {
    const auto [r0, r1] = rows_of(b);
    const int size = NextFftSize(r1 - r0 + 2 * kColumnPad);
    const double origin = f.grid.at(r0) - ((size - (r1 - r0)) / 2) * dx;
    lowest = b == 0 ? origin : std::min(lowest, origin);
    highest = b == 0 ? origin : std::max(highest, origin);
    widest = std::max(widest, size);
  }
  const double support_lo = f.grid.at(first) - 0.5 * dx, support_hi = f.grid.at(last) + 0.5 * dx;
  std::vector<Landing> landings;
  std::vector<Accumulator> sums;
  std::vector<double> column_sum(static_cast<std::size_t>(band.count), 0.0);  // sum_x W dx du
  // Every request's accumulator lives through the pass, so many requests
  // (white light) take one part each and run side by side, rather than one
  // part per thread each (requests x threads x rows had gone past the limit).
  const int threads = ThreadsFor(wdf.threads);
  const bool side_by_side = requests.size() > 1;
  for (const ProjectionRequest& r : requests) {
    landings.push_back(Land(u, dx, support_lo, support_hi, r.z, r.wavelength, r.u_offset, r.sensor,
                            r.options.mapping));
    FRINGE_ASSIGN_OR_RETURN(Accumulator a,
                            MakeAccumulator(landings.back(), dx, lowest, highest, widest,
                                            side_by_side ? 1 : r.options.threads));
    sums.push_back(std::move(a));
  }
  PhaseSpace2D rows;
  ShearableWdf block;
  for (int b = 0; b < blocks; ++b) {
    if (options.cancel != nullptr && options.cancel->load())
      return CancelledError("render cancelled");
    const auto [r0, r1] = rows_of(b);
    FRINGE_RETURN_IF_ERROR(WdfBandRows(f, band, r0, r1 - r0, &rows, wdf));
    for (int i = r0; i < r1; ++i) {
      double weight = 1;
      // The crossing at boundary c: rows c - T .. c + T - 1, the later
      // block rising as sin^2, the earlier falling as cos^2.
      auto rise = [&](int c) {
        const double t = (i - (c - kRowTaper) + 0.5) / (2.0 * kRowTaper);
        return std::pow(std::sin(0.5 * std::numbers::pi * std::clamp(t, 0.0, 1.0)), 2);
      };
      if (b > 0 && i < boundary(b) + kRowTaper) weight *= rise(boundary(b));
      if (b < blocks - 1 && i >= boundary(b + 1) - kRowTaper) weight *= 1 - rise(boundary(b + 1));
      double* row = &rows.at(i - r0, 0);
      for (int k = 0; k < band.count; ++k) {
        row[k] *= weight;
        column_sum[static_cast<std::size_t>(k)] += row[k] * dx * du;
      }
    }
    PrepareColumns(rows, threads, &block);
    ParallelFor(static_cast<int>(requests.size()), side_by_side ? threads : 1,
                [&](int begin, int end) {
                  for (int r = begin; r < end; ++r) {
                    block.Accumulate(landings[static_cast<std::size_t>(r)],
                                     &sums[static_cast<std::size_t>(r)]);
                  }
                });
    if (options.progress) options.progress(static_cast<double>(b + 1) / blocks);
  }
  for (std::size_t r = 0; r < requests.size(); ++r) {
    const ProjectionRequest& q = requests[r];
    Projection& p = out[r];
    p.mapping_shift = landings[r].mapping_shift;
    p.max_direction_sine = landings[r].max_direction_sine;
    const Powers s = PowersOf(landings[r], column_sum);
    p.evanescent_fraction = s.total > 0 ? s.evanescent / s.total : 0;
    p.missed_fraction = s.total > 0 ? s.missed / s.total : 0;
    const Field1D values = Finish(&sums[r], q.sensor, q.options.threads);
    WarnIfShearTooCoarse(q.z, q.wavelength, du, dx, &p.warnings);
    TakeIntensity(values, &p);
  }
  return out;
}

namespace {

// A PhaseSpace2D read with its axes swapped: its x rows become columns.
struct Transposed {
  const PhaseSpace2D& w;
  Grid1D x, u;  // x = w.u, u = w.x
  double at(int i, int k) const { return w.at(k, i); }
};

}  // namespace

StatusOr<Projection> ShearableWdf::ProjectThrough(const PhaseSpace2D& w, const RayMatrix& m,
                                                  double wavelength, const Grid1D& sensor,
                                                  int threads) {
  FRINGE_ASSIGN_OR_RETURN(std::vector<Projection> p,
                          ProjectThrough(w, m, wavelength, sensor, {0.0}, threads));
  return std::move(p.front());
}

StatusOr<std::vector<Projection>> ShearableWdf::ProjectThrough(
    const PhaseSpace2D& w, const RayMatrix& m, double wavelength, const Grid1D& sensor,
    const std::vector<double>& shifts, int threads) {
  if (!std::isfinite(wavelength) || wavelength <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (sensor.n < 1 || !(sensor.pitch > 0) || shifts.empty()) {
    return InvalidArgumentError("sensor grid must have samples and a pitch > 0");
  }
  const double extent_x = w.x.n * w.x.pitch, extent_u = w.u.n * w.u.pitch;
  const double bl = m.b * wavelength;
  const ProjectionOptions paraxial{RayMapping::kParaxial, threads};
  // Columns (a turn below 45 degrees) or rows (steeper), and the scale from
  // the sensor to the sheared coordinate.
  const bool columns = std::abs(bl) * extent_u <= std::abs(m.a) * extent_x;
  const double scale = columns ? m.a : bl;
  std::vector<ScaledGrid> at;
  for (double shift : shifts)
    at.push_back(DivideGrid(Grid1D{sensor.n, sensor.pitch, sensor.origin + shift}, scale));
  ShearableWdf s;
  double shear = 0, lambda = wavelength;
  if (columns) {
    // x_s = a (x + (b / a) lambda u): a free-space shear seen at x_s / a.
    s = PrepareColumns(w, threads);
    shear = m.b / m.a;
  } else {
    // x_s = b lambda (u + (a / (b lambda)) x): rows of fixed x sheared along u.
    const Transposed t{w, w.u, w.x};
    s = PrepareColumns(t, threads);
    shear = m.a / bl;
    lambda = 1.0;
  }
  std::vector<Projection> out;
  for (const ScaledGrid& g : at) {
    Field1D field;
    FRINGE_ASSIGN_OR_RETURN(Projection p, s.Shear(shear, lambda, 0, g.grid, &field, paraxial));
    p.intensity.resize(static_cast<std::size_t>(sensor.n));
    for (int j = 0; j < sensor.n; ++j) {
      p.intensity[static_cast<std::size_t>(j)] =
          field[g.reversed ? sensor.n - 1 - j : j].real() / std::abs(scale);
    }
    p.most_negative = MostNegative(p.intensity);
    WarnIfNegative(p.most_negative,
                   "the WDF is truncated or undersampled (a first-order system's projection of a "
                   "complete WDF is never negative); raise samplingFactor",
                   &p.warnings);
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

constexpr char kMagic[8] = {'F', 'R', 'S', 'W', 'D', 'F', '0', '1'};
constexpr std::string_view kMagicView(kMagic, sizeof kMagic);

}  // namespace

std::string ShearableWdf::Serialize() const {
  ByteWriter out(kMagicView);
  out.Reserve(128 + column_power_.size() * sizeof(double) + columns_.size() * sizeof(Complex));
  out.PutGrid(x_);
  out.PutGrid(u_);
  out.PutGrid(window_);
  out.Put(static_cast<std::int32_t>(offset_));
  out.Put(support_lo_);
  out.Put(support_hi_);
  out.PutVector(column_power_);
  out.PutVector(columns_);
  return out.Take();
}

StatusOr<ShearableWdf> ShearableWdf::Deserialize(std::string_view bytes) {
  ByteReader r(bytes, kMagicView);
  if (!r.magic_ok()) return DataLossError("not a serialized WDF (bad magic)");
  ShearableWdf s;
  std::int32_t offset = 0;
  if (!r.GetGrid(&s.x_) || !r.GetGrid(&s.u_) || !r.GetGrid(&s.window_) || !r.Get(&offset) ||
      !r.Get(&s.support_lo_) || !r.Get(&s.support_hi_)) {
    return DataLossError("serialized WDF is truncated in its header");
  }
  s.offset_ = offset;
  if (s.window_.n < s.x_.n || offset < 0 || offset + s.x_.n > s.window_.n) {
    return DataLossError("serialized WDF has inconsistent sizes");
  }
  if (!r.GetVector(&s.column_power_, static_cast<std::uint64_t>(s.u_.n)) ||
      !r.GetVector(&s.columns_, static_cast<std::uint64_t>(s.u_.n) * s.window_.n)) {
    return DataLossError("serialized WDF is truncated or inconsistent in its columns");
  }
  if (!r.AtEnd()) return DataLossError("serialized WDF has trailing bytes");
  s.ComputeExtents();
  return s;
}

}  // namespace fringe
