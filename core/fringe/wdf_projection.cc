#include "fringe/wdf_projection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <thread>

#include "fringe/fft.h"
#include "fringe/format.h"
#include "fringe/parallel.h"
#include "fringe/propagation_internal.h"
#include "fringe/sampling.h"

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
ShearableWdf ShearableWdf::PrepareColumns(const W& w, int threads) {
  ShearableWdf s;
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

StatusOr<Projection> ShearableWdf::ProjectComplex(double z, double wavelength, double u_offset,
                                                  const Grid1D& sensor, Field1D* values,
                                                  const ProjectionOptions& options) const {
  if (!std::isfinite(z) || z < 0 || z > 1e6) {
    return InvalidArgumentError("distance must be >= 0 and <= 1e6 m, got " + FormatNumber(z));
  }
  return Shear(z, wavelength, u_offset, sensor, values, options);
}

StatusOr<Projection> ShearableWdf::Shear(double z, double wavelength, double u_offset,
                                         const Grid1D& sensor, Field1D* values,
                                         const ProjectionOptions& options) const {
  if (!std::isfinite(z))
    return InvalidArgumentError("shear must be finite, got " + FormatNumber(z));
  if (!std::isfinite(wavelength) || wavelength <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (sensor.n < 1 || !(sensor.pitch > 0)) {
    return InvalidArgumentError("sensor grid must have samples and a pitch > 0");
  }
  Projection out;
  const int size = window_.n, k_count = u_.n;
  const double dx = window_.pitch, du = u_.pitch, dxi = 1.0 / (size * dx);
  const double margin = 2 * dx;
  const internal::Span target = internal::SpanOf(sensor);
  double total = 0, evanescent = 0, missed = 0;
  // The columns whose rays reach the sensor, in u order, with their shifts.
  std::vector<int> used;
  std::vector<double> shifts;
  for (int k = 0; k < k_count; ++k) {
    const double u = u_.at(k) + u_offset, dir = wavelength * u;
    const double power = std::abs(column_power_[static_cast<std::size_t>(k)]);
    total += power;
    if (options.mapping == RayMapping::kExact && std::abs(dir) >= 1) {
      evanescent += power;
      continue;
    }
    const double paraxial = wavelength * z * u;
    const double shift =
        options.mapping == RayMapping::kExact ? z * dir / std::sqrt(1 - dir * dir) : paraxial;
    if (support_hi_ + shift < target.lo - margin || support_lo_ + shift > target.hi + margin) {
      missed += power;
      continue;
    }
    out.mapping_shift =
        std::max(out.mapping_shift,
                 std::abs(z * dir / std::sqrt(std::max(1e-300, 1 - dir * dir)) - paraxial));
    out.max_direction_sine = std::max(out.max_direction_sine, std::abs(dir));
    used.push_back(k);
    shifts.push_back(shift);
  }
  out.evanescent_fraction = total > 0 ? evanescent / total : 0;
  out.missed_fraction = total > 0 ? missed / total : 0;

  // Column k lands shifted by s_k = (i_k + phi_k) dx: its own window moved
  // by i_k whole samples, and within it by phi_k (|phi_k| <= 1/2) through the
  // shift theorem, exactly for a band-limited column. Columns sharing i_k
  // are summed in the Fourier domain and inverted once. The accumulator on
  // the WDF's pitch holds every used column whole, so nothing wraps.
  std::vector<std::int64_t> whole(used.size());
  std::int64_t lo = 0, hi = -1;
  for (std::size_t i = 0; i < used.size(); ++i) {
    whole[i] = static_cast<std::int64_t>(std::llround(shifts[i] / dx));
    lo = i == 0 ? whole[i] : std::min(lo, whole[i]);
    hi = i == 0 ? whole[i] : std::max(hi, whole[i]);
  }
  const std::int64_t span = used.empty() ? 1 : hi - lo + size;
  if (span > (std::int64_t{1} << 28)) {
    return ResourceExhaustedError("the WDF's rays spread over " + std::to_string(span) +
                                  " samples of its pitch on the sensor plane, over 2^28");
  }
  const int acc_n = NextFftSize(static_cast<int>(span) + 2);
  const Grid1D acc_grid{acc_n, dx, window_.origin + static_cast<double>(lo) * dx};
  AlignedVector<Complex> acc(static_cast<std::size_t>(acc_n), Complex(0));
  // Runs of equal i_k (the shifts grow with u) over threads; each thread
  // adds its runs into its own accumulator.
  std::vector<std::size_t> runs;
  for (std::size_t i = 0; i < used.size(); ++i)
    if (i == 0 || whole[i] != whole[i - 1]) runs.push_back(i);
  runs.push_back(used.size());
  const int run_count = static_cast<int>(runs.size()) - 1;
  const int threads =
      options.threads > 0 ? options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int chunks = std::max(1, std::min(run_count, threads));
  std::vector<AlignedVector<Complex>> partial(static_cast<std::size_t>(chunks - 1));
  const FftPlan& inverse = FftPlan::Get1D(size, FftDirection::kBackward);
  const int half = (size + 1) / 2;  // bins 0..half-1 carry xi >= 0
  ParallelFor(run_count, chunks, [&](int begin, int end) {
    const int per = (run_count + chunks - 1) / chunks;
    const int chunk = begin / per;
    Complex* sum = acc.data();
    if (chunk > 0) {
      AlignedVector<Complex>& mine = partial[static_cast<std::size_t>(chunk - 1)];
      mine.assign(static_cast<std::size_t>(acc_n), Complex(0));
      sum = mine.data();
    }
    AlignedVector<Complex> group(static_cast<std::size_t>(size));
    for (int r = begin; r < end; ++r) {
      std::fill(group.begin(), group.end(), Complex(0));
      for (std::size_t i = runs[static_cast<std::size_t>(r)]; i < runs[static_cast<std::size_t>(r) + 1]; ++i) {
        const int k = used[i];
        const double frac = shifts[i] - static_cast<double>(whole[i]) * dx;
        const Complex* g = columns_.data() + static_cast<std::size_t>(k) * size;
        const Complex step = Turn(-dxi * frac);
        const int m = column_extent_[static_cast<std::size_t>(k)];  // bins beyond are zero
        Sweep(g, group.data(), 0, std::min(half, m + 1), 1.0, step);  // xi = 0 upwards
        const int from = std::max(half, size - m);                   // the most negative xi up
        Sweep(g, group.data(), from, size, Turn(-(from - size) * dxi * frac), step);
      }
      inverse.Execute(group.data());
      const std::int64_t at = whole[runs[static_cast<std::size_t>(r)]] - lo;
      const double scale = du / size;
      for (int p = 0; p < size; ++p) sum[at + p] += scale * group[static_cast<std::size_t>(p)];
    }
  });
  for (const auto& part : partial) {
    if (part.empty()) continue;
    for (int p = 0; p < acc_n; ++p) acc[static_cast<std::size_t>(p)] += part[static_cast<std::size_t>(p)];
  }
  FftPlan::Get1D(acc_n, FftDirection::kForward).Execute(acc.data());
  *values = internal::InverseToSensor(acc, acc_grid, sensor, options.threads);
  const double shear_step = std::abs(wavelength * z * du);
  if (shear_step > 1.5 * dx) {
    out.warnings.push_back({WarningCode::kUndersampled,
                            "the WDF's u step shears by " + FormatNumber(shear_step) +
                                " m over this distance, more than 1.5 pitches (" +
                                FormatNumber(1.5 * dx) + " m): use at least " +
                                std::to_string(WdfSamplesForShear(dx, wavelength, z)) +
                                " lag samples"});
  }
  return out;
}

StatusOr<Projection> ShearableWdf::Project(double z, double wavelength, double u_offset,
                                           const Grid1D& sensor,
                                           const ProjectionOptions& options) const {
  Field1D field;
  FRINGE_ASSIGN_OR_RETURN(Projection out,
                          ProjectComplex(z, wavelength, u_offset, sensor, &field, options));
  out.intensity.resize(static_cast<std::size_t>(sensor.n));
  for (int j = 0; j < sensor.n; ++j) out.intensity[static_cast<std::size_t>(j)] = field[j].real();
  out.most_negative = MostNegative(out.intensity);
  WarnIfNegative(out.most_negative,
                 "the WDF is truncated or undersampled (a paraxial projection of a complete WDF is "
                 "never negative; the exact ray map can dip far off axis); refine the sampling",
                 &out.warnings);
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
                   "complete WDF is never negative); refine the sampling",
                   &p.warnings);
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

constexpr char kMagic[8] = {'F', 'R', 'S', 'W', 'D', 'F', '0', '1'};

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

void PutGrid(std::string* out, const Grid1D& g) {
  Put(out, static_cast<std::int32_t>(g.n));
  Put(out, g.pitch);
  Put(out, g.origin);
}

// Reads fixed-size values from a byte string, failing once past its end.
class Reader {
 public:
  explicit Reader(std::string_view b) : b_(b) {}
  template <typename T>
  bool Get(T* v) {
    if (b_.size() - pos_ < sizeof(T) || pos_ > b_.size()) return false;
    std::memcpy(v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool GetGrid(Grid1D* g) {
    std::int32_t n = 0;
    return Get(&n) && Get(&g->pitch) && Get(&g->origin) && (g->n = n) >= 0;
  }
  template <typename T>
  bool GetArray(std::size_t count, T* out) {
    if ((b_.size() - pos_) / sizeof(T) < count) return false;
    std::memcpy(out, b_.data() + pos_, count * sizeof(T));
    pos_ += count * sizeof(T);
    return true;
  }
  bool AtEnd() const { return pos_ == b_.size(); }

 private:
  std::string_view b_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string ShearableWdf::Serialize() const {
  std::string out(kMagic, sizeof kMagic);
  out.reserve(out.size() + 128 + column_power_.size() * sizeof(double) +
              columns_.size() * sizeof(Complex));
  PutGrid(&out, x_);
  PutGrid(&out, u_);
  PutGrid(&out, window_);
  Put(&out, static_cast<std::int32_t>(offset_));
  Put(&out, support_lo_);
  Put(&out, support_hi_);
  Put(&out, static_cast<std::uint64_t>(column_power_.size()));
  out.append(reinterpret_cast<const char*>(column_power_.data()),
             column_power_.size() * sizeof(double));
  Put(&out, static_cast<std::uint64_t>(columns_.size()));
  out.append(reinterpret_cast<const char*>(columns_.data()), columns_.size() * sizeof(Complex));
  return out;
}

StatusOr<ShearableWdf> ShearableWdf::Deserialize(std::string_view bytes) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return DataLossError("not a serialized WDF (bad magic)");
  }
  Reader r(bytes.substr(sizeof kMagic));
  ShearableWdf s;
  std::int32_t offset = 0;
  std::uint64_t powers = 0, columns = 0;
  if (!r.GetGrid(&s.x_) || !r.GetGrid(&s.u_) || !r.GetGrid(&s.window_) || !r.Get(&offset) ||
      !r.Get(&s.support_lo_) || !r.Get(&s.support_hi_) || !r.Get(&powers)) {
    return DataLossError("serialized WDF is truncated in its header");
  }
  s.offset_ = offset;
  if (powers != static_cast<std::uint64_t>(s.u_.n) || s.window_.n < s.x_.n || offset < 0 ||
      offset + s.x_.n > s.window_.n) {
    return DataLossError("serialized WDF has inconsistent sizes");
  }
  s.column_power_.resize(powers);
  if (!r.GetArray(powers, s.column_power_.data()) || !r.Get(&columns) ||
      columns != static_cast<std::uint64_t>(s.u_.n) * static_cast<std::uint64_t>(s.window_.n)) {
    return DataLossError("serialized WDF is truncated or inconsistent in its columns");
  }
  s.columns_.assign(columns, Complex(0));
  if (!r.GetArray(columns, s.columns_.data()) || !r.AtEnd()) {
    return DataLossError("serialized WDF is truncated or has trailing bytes");
  }
  s.ComputeExtents();
  return s;
}

}  // namespace fringe
