#include "fringe/phase_space/wdf_slice.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <thread>

#include "fringe/base/bytes.h"
#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/czt.h"
#include "fringe/wave/fft.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

// The lag interpolant: a Kaiser-windowed sinc over kTaps lags each side.
// The table's lags are at twice the Nyquist rate of W's band, where this
// kernel reads a band-limited signal to about 1e-7 of its peak (against
// FRESNEL on a 10 um grating: 7.7e-7 relative L2; at 8 taps 8.3e-6, and
// its dark fringes dipped to -4e-6 of the peak).
constexpr int kTaps = 12;
constexpr double kKaiserBeta = 13.0;

double BesselI0(double x) {
  double sum = 1, term = 1;
  for (int k = 1; k < 40; ++k) {
    term *= (x / (2 * k)) * (x / (2 * k));
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}

double KernelAt(double t) {
  const double a = std::abs(t);
  if (a >= kTaps) return 0;
  const double sinc = a < 1e-12 ? 1.0 : std::sin(std::numbers::pi * t) / (std::numbers::pi * t);
  const double r = a / kTaps;
  return sinc * BesselI0(kKaiserBeta * std::sqrt(1 - r * r)) / BesselI0(kKaiserBeta);
}

// The kernel tabulated at kSteps points per lag, read linearly (its second
// derivative is below 10: the table's error is below 1e-6).
constexpr int kSteps = 2048;
const std::vector<double>& KernelTable() {
  static const std::vector<double> table = [] {
    std::vector<double> t(static_cast<std::size_t>(kTaps * kSteps + 2));
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = KernelAt(static_cast<double>(i) / kSteps);
    return t;
  }();
  return table;
}

double Kernel(const std::vector<double>& table, double t) {
  const double at = std::abs(t) * kSteps;
  const auto i = static_cast<std::size_t>(at);
  if (i + 1 >= table.size()) return 0;
  const double frac = at - static_cast<double>(i);
  return table[i] + frac * (table[i + 1] - table[i]);
}

// f's band-limited interpolant at the points of `fine`: its spectrum from
// a window twice its width (f is band-limited to 1 / (4 dx), so its
// periodic copies stay off), summed at them.
Field1D BandLimitedAt(const Field1D& f, const Grid1D& fine) {
  const int n = f.grid.n, m = NextFftSize(2 * n), offset = (m - n) / 2;
  const Grid1D window{m, f.grid.pitch, f.grid.first() - offset * f.grid.pitch};
  AlignedVector<Complex> a(static_cast<std::size_t>(m), Complex(0));
  std::copy(f.values.begin(), f.values.end(), a.begin() + offset);
  FftPlan::Get1D(m, FftDirection::kForward).Execute(a.data());
  return internal::InverseToSensor(a, window, fine, 1);
}

// f at half its pitch, from its first sample.
std::vector<Complex> HalfPitchSamples(const Field1D& f) {
  const Field1D at = BandLimitedAt(f, {2 * f.grid.n, f.grid.pitch / 2, f.grid.first()});
  return {at.values.begin(), at.values.end()};
}

// The table's frequency pitch and rows: a period past the light's landing
// and the sensor; rows up to where the shortest lambda z's lag leaves the
// grating, or W's x band 1 / (2 dx).
struct TableShape {
  double dxi = 0;
  int rows = 0, lags = 0;
};
TableShape ShapeOf(const Grid1D& field, double lambda_z_min, double lambda_z_max, double walk_lo,
                   double walk_hi, const Grid1D& sensor) {
  const double dx = field.pitch, band = 1 / (4 * dx);
  // The light lands within the support walked off by the tilt and spread by
  // the band; a period L past both it and the sensor keeps every copy of
  // the pattern off the sensor.
  const double lo = field.first() + walk_lo - lambda_z_max * band,
               hi = field.last() + walk_hi + lambda_z_max * band;
  const double sensor_lo = sensor.first() - sensor.pitch, sensor_hi = sensor.last() + sensor.pitch;
  const double period = std::max(hi - sensor_lo, sensor_hi - lo) + 4 * dx;
  TableShape out;
  out.dxi = 1 / period;
  const double xi_max = std::min(field.n * dx / lambda_z_min, 1 / (2 * dx));
  out.rows = static_cast<int>(std::floor(xi_max / out.dxi)) + 1;
  out.lags = field.n + 2 * kTaps;  // lags -kTaps .. n - 1 + kTaps (zero past the field)
  return out;
}

}  // namespace

double AmbiguitySlices::PrepareWork(const Grid1D& field, double lambda_z_min, double lambda_z_max,
                                    double walk_lo, double walk_hi, const Grid1D& sensor) {
  if (field.n < 2 || !(lambda_z_min > 0)) return HUGE_VAL;
  const TableShape shape = ShapeOf(field, lambda_z_min, lambda_z_max, walk_lo, walk_hi, sensor);
  return static_cast<double>(shape.rows) * 2.0 * field.n * shape.lags;
}

double AmbiguitySlices::PrepareBytes(const Grid1D& field, double lambda_z_min, double lambda_z_max,
                                     double walk_lo, double walk_hi, const Grid1D& sensor) {
  if (field.n < 2 || !(lambda_z_min > 0)) return HUGE_VAL;
  const TableShape shape = ShapeOf(field, lambda_z_min, lambda_z_max, walk_lo, walk_hi, sensor);
  const double rows = shape.rows, lags = shape.lags, n2 = 2.0 * field.n;
  return sizeof(Complex) * (rows * n2 + n2 * lags + 2 * rows * lags);
}

StatusOr<AmbiguitySlices> AmbiguitySlices::Prepare(const Field1D& f, double lambda_z_min,
                                                   double lambda_z_max, double walk_lo,
                                                   double walk_hi, const Grid1D& sensor,
                                                   double max_bytes) {
  if (f.grid.n < 2 || sensor.n < 1) {
    return InvalidArgumentError("AmbiguitySlices: the field and the sensor must not be empty");
  }
  if (!(lambda_z_min > 0) || !(lambda_z_max >= lambda_z_min) || !std::isfinite(lambda_z_max)) {
    return InvalidArgumentError("AmbiguitySlices: lambda z must be positive and finite, got " +
                                FormatNumber(lambda_z_min) + ".." + FormatNumber(lambda_z_max));
  }
  const int n = f.grid.n;
  const double dx = f.grid.pitch;
  const TableShape shape = ShapeOf(f.grid, lambda_z_min, lambda_z_max, walk_lo, walk_hi, sensor);
  AmbiguitySlices out;
  out.dxi_ = shape.dxi;
  out.ds_ = dx;
  out.rows_ = shape.rows;
  out.lags_ = shape.lags;
  const double bytes = PrepareBytes(f.grid, lambda_z_min, lambda_z_max, walk_lo, walk_hi, sensor);
  if (bytes > max_bytes) {
    return ResourceExhaustedError("the ambiguity table of " + std::to_string(out.rows_) +
                                  " frequencies by " + std::to_string(out.lags_) + " lags needs " +
                                  FormatNumber(bytes, 2) + " bytes to make, over the limit of " +
                                  FormatNumber(max_bytes) + " (max-wdf-bytes)");
  }

  // B(xi_j, s_m) = h sum_i f2[i - m] conj(f2[i + m]) exp(-i 2 pi xi_j x_i):
  // a product of the rows' phases (rows x 2n) by the lag products (2n x lags).
  const std::vector<Complex> f2 = HalfPitchSamples(f);
  const int n2 = 2 * n;
  const double h = dx / 2, x0 = f.grid.first();
  Eigen::MatrixXcd phases(out.rows_, n2), products(n2, out.lags_);
  for (int j = 0; j < out.rows_; ++j) {
    // exp(-i 2 pi xi x_i) by its step, taken exactly every 32 samples.
    const double xi = j * out.dxi_;
    const Complex step = std::polar(1.0, -2 * std::numbers::pi * xi * h);
    Complex phase;
    for (int i = 0; i < n2; ++i) {
      if (i % 32 == 0) phase = std::polar(h, -2 * std::numbers::pi * xi * (x0 + i * h));
      phases(j, i) = phase;
      phase *= step;
    }
  }
  for (int c = 0; c < out.lags_; ++c) {
    const int m = c - kTaps;
    for (int i = 0; i < n2; ++i) {
      const int a = i - m, b = i + m;
      products(i, c) =
          a >= 0 && a < n2 && b >= 0 && b < n2
              ? f2[static_cast<std::size_t>(a)] * std::conj(f2[static_cast<std::size_t>(b)])
              : Complex(0);
    }
  }
  // Lag m reaches only samples |m| .. 2n - 1 - |m|: blocks of lags multiply
  // just the samples they reach (about half the full product).
  Eigen::MatrixXcd table = Eigen::MatrixXcd::Zero(out.rows_, out.lags_);
  constexpr int kBlock = 16;
  for (int c0 = 0; c0 < out.lags_; c0 += kBlock) {
    const int width = std::min(kBlock, out.lags_ - c0);
    const int m_lo = std::max(0, c0 - kTaps);  // the block's smallest |m|
    const int i0 = m_lo, count = n2 - 2 * m_lo;
    if (count <= 0) break;
    table.middleCols(c0, width).noalias() =
        phases.middleCols(i0, count) * products.block(i0, c0, count, width);
  }
  out.sensor_ = sensor;
  out.chirp_ = std::make_shared<const ChirpZ>(out.rows_, sensor.n, out.dxi_ * sensor.first(),
                                              out.dxi_ * sensor.pitch, +1);
  out.table_.resize(static_cast<std::size_t>(out.rows_) * out.lags_);
  for (int j = 0; j < out.rows_; ++j)
    for (int c = 0; c < out.lags_; ++c)
      out.table_[static_cast<std::size_t>(j) * out.lags_ + c] = table(j, c);
  return out;
}

std::vector<double> AmbiguitySlices::Project(double lambda_z, double walk) const {
  // I^(xi_j) along the line s = lambda z xi_j, read through the kernel.
  const std::vector<double>& kernel = KernelTable();
  std::vector<Complex> spectrum(static_cast<std::size_t>(rows_), Complex(0));
  for (int j = 0; j < rows_; ++j) {
    const double xi = j * dxi_;
    const double at = lambda_z * xi / ds_ + kTaps;  // fractional column
    const int first = static_cast<int>(std::ceil(at - kTaps)),
              last = static_cast<int>(std::floor(at + kTaps));
    if (first >= lags_) break;  // past the grating: the rest is zero
    Complex sum(0);
    const Complex* row = table_.data() + static_cast<std::size_t>(j) * lags_;
    for (int c = std::max(first, 0); c <= std::min(last, lags_ - 1); ++c)
      sum += row[c] * Kernel(kernel, at - c);
    spectrum[static_cast<std::size_t>(j)] =
        sum * std::polar(1.0, -2 * std::numbers::pi * walk * xi);
  }
  // I(x) = dxi (I^(0) + 2 Re sum_j I^(xi_j) exp(i 2 pi xi_j x)) at the
  // sensor's points, by the chirp-z made for them.
  const double dxi = dxi_;
  spectrum[0] *= dxi;
  for (int j = 1; j < rows_; ++j) spectrum[static_cast<std::size_t>(j)] *= 2 * dxi;
  std::vector<Complex> at_sensor(static_cast<std::size_t>(sensor_.n));
  chirp_->Apply(spectrum.data(), at_sensor.data());
  std::vector<double> out(static_cast<std::size_t>(sensor_.n));
  for (int p = 0; p < sensor_.n; ++p)
    out[static_cast<std::size_t>(p)] = at_sensor[static_cast<std::size_t>(p)].real();
  return out;
}

namespace {

// The pairs' frequencies and resampled grid (ProjectPairsBySlices): the
// table's period L, then whatever finer pitch keeps the resampled sums
// exact. A sum over samples at pitch h is the integral where 1 / h exceeds
// the integrand's band: W's x band 1 / (2 dx) plus the largest frequency
// (h = lambda z dxi / 2, so dxi <= 2 / (lambda z (1 / (2 dx) + xi_max))).
PairSlicesShape PairSlicesShapeOf(const Grid1D& grid, double lambda_z, double walk_lo,
                                  double walk_hi, const Grid1D& sensor) {
  const TableShape table = ShapeOf(grid, lambda_z, lambda_z, walk_lo, walk_hi, sensor);
  const double xi_max = std::min(grid.n * grid.pitch / lambda_z, 1 / (2 * grid.pitch));
  PairSlicesShape out;
  out.dxi = std::min(table.dxi, 2 / (lambda_z * (1 / (2 * grid.pitch) + xi_max)));
  out.top = static_cast<int>(std::min(1e9, std::floor(xi_max / out.dxi)));
  out.h = lambda_z * out.dxi / 2;
  out.samples = std::ceil((grid.last() - grid.first()) / out.h) + 1;
  return out;
}

}  // namespace

double PairSlicesWork(const Grid1D& grid, int rank, double lambda_z, double walk_lo, double walk_hi,
                      const Grid1D& sensor) {
  if (grid.n < 2 || !(lambda_z > 0)) return HUGE_VAL;
  const PairSlicesShape s = PairSlicesShapeOf(grid, lambda_z, walk_lo, walk_hi, sensor);
  return (s.top + 1.0) * s.samples * rank * rank;  // xi >= 0 only
}

double PairSlicesBytes(const Grid1D& grid, int rank, double lambda_z, double walk_lo,
                       double walk_hi, const Grid1D& sensor) {
  if (grid.n < 2 || !(lambda_z > 0)) return HUGE_VAL;
  const PairSlicesShape s = PairSlicesShapeOf(grid, lambda_z, walk_lo, walk_hi, sensor);
  const double pairs = rank * (rank + 1.0) / 2, rows = 2.0 * s.top + 1;
  // The resampled factors and a frequency's temporaries, the spectra, the
  // projections at the sensor.
  return sizeof(Complex) * (s.samples * rank * 3 + rank * rank + rows * pairs +
                            pairs * static_cast<double>(sensor.n));
}

StatusOr<PairSlices> PairSlices::Prepare(const std::vector<Field1D>& factors, double lambda_z,
                                         double walk_lo, double walk_hi, const Grid1D& sensor,
                                         double max_bytes, int threads) {
  if (factors.empty() || factors.front().grid.n < 2 || sensor.n < 1) {
    return InvalidArgumentError("PairSlices: no factors, or an empty grid or sensor");
  }
  const Grid1D& grid = factors.front().grid;
  for (const Field1D& f : factors) {
    if (!(f.grid == grid)) {
      return InvalidArgumentError("PairSlices: the factors must share one grid");
    }
  }
  if (!(lambda_z > 0) || !std::isfinite(lambda_z) || !(walk_hi >= walk_lo)) {
    return InvalidArgumentError(
        "PairSlices: lambda z must be positive and finite and the walks ordered, got " +
        FormatNumber(lambda_z) + ", " + FormatNumber(walk_lo) + ".." + FormatNumber(walk_hi));
  }
  const int rank = static_cast<int>(factors.size()), pairs = rank * (rank + 1) / 2;
  const PairSlicesShape shape = PairSlicesShapeOf(grid, lambda_z, walk_lo, walk_hi, sensor);
  const double dxi = shape.dxi, h = shape.h;
  const int top = shape.top;  // rows j = -top .. top
  if (!(shape.samples <= static_cast<double>(1 << 28))) {
    return ResourceExhaustedError("the slices need " + FormatNumber(shape.samples, 2) +
                                  " resampled grating samples (lambda z " +
                                  FormatNumber(lambda_z, 2) + " m is far below its width)");
  }
  const int samples = static_cast<int>(shape.samples);
  const double bytes = PairSlicesBytes(grid, rank, lambda_z, walk_lo, walk_hi, sensor);
  if (bytes > max_bytes) {
    return ResourceExhaustedError("the slices of " + std::to_string(pairs) + " pairs over " +
                                  std::to_string(samples) + " samples need " +
                                  FormatNumber(bytes, 2) + " bytes, over the limit of " +
                                  FormatNumber(max_bytes) + " (max-wdf-bytes)");
  }
  // The factors at pitch h from the grid's first sample.
  const Grid1D fine{samples, h, grid.first()};
  Eigen::MatrixXcd f(samples, rank);
  for (int r = 0; r < rank; ++r) {
    const Field1D at = BandLimitedAt(factors[static_cast<std::size_t>(r)], fine);
    for (int k = 0; k < samples; ++k) f(k, r) = at[k];
  }
  // Per frequency: B_rs(xi_j, j delta) = h sum_k f_r[k - j] f_s*[k + j]
  // exp(-i 2 pi xi_j x_k), all pairs as one matrix product.
  const int rows = 2 * top + 1;
  PairSlices out;
  out.sensor_ = sensor;
  out.dxi_ = dxi;
  out.top_ = top;
  out.pairs_ = pairs;
  out.spectra_.assign(static_cast<std::size_t>(rows) * pairs, Complex(0));
  out.MakeChirp();
  auto spectrum = [&](int c, int j) -> Complex& {
    return out.spectra_[static_cast<std::size_t>(c) * rows + (top + j)];
  };
  // Only xi >= 0: B_rs(-xi, -s) = conj(B_sr(xi, s)) (h real). Each
  // frequency writes its own entries: they run side by side, dealt to the
  // workers in turn (frequency j costs samples - 2 j products: contiguous
  // chunks had left the first worker most of the work).
  const int last = std::min(top, (samples - 1) / 2);  // past it no sample pairs: zero
  const int workers = std::clamp(
      ThreadsFor(threads),
      1, last + 1);
  auto one = [&](int j, Eigen::VectorXcd& phase) {
    const int lo = j, count = samples - 2 * j;
    const double xi = j * dxi;
    phase.resize(count);
    const Complex step = std::polar(1.0, -2 * std::numbers::pi * xi * h);
    Complex p;
    for (int k = 0; k < count; ++k) {
      if (k % 32 == 0) p = std::polar(h, -2 * std::numbers::pi * xi * fine.at(lo + k));
      phase(k) = p;
      p *= step;
    }
    const Eigen::MatrixXcd b =
        phase.asDiagonal() * f.middleRows(lo + j, count).conjugate();          // f_s*[k + j]
    const Eigen::MatrixXcd all = f.middleRows(lo - j, count).transpose() * b;  // f_r[k - j]
    int c = 0;
    for (int r = 0; r < rank; ++r) {
      for (int q = r; q < rank; ++q, ++c) {
        spectrum(c, j) = all(r, q) * dxi;
        if (j > 0) spectrum(c, -j) = std::conj(all(q, r)) * dxi;
      }
    }
  };
  ParallelFor(workers, workers, [&](int begin, int end) {
    Eigen::VectorXcd phase;
    for (int w = begin; w < end; ++w) {
      for (int j = w; j <= last; j += workers) one(j, phase);
    }
  });
  return out;
}

std::vector<Field1D> PairSlices::Project(double walk) const {
  // P_rs(x) = dxi sum_j B_rs(xi_j) exp(-i 2 pi xi_j walk) exp(i 2 pi xi_j x)
  // at the sensor's points: a chirp-z from xi_-top, its first frequency's
  // phase after. (The walk's phase conjugates with B at -xi.)
  const int rows = 2 * top_ + 1;
  std::vector<Complex> walked(static_cast<std::size_t>(rows));
  for (int j = -top_; j <= top_; ++j)
    walked[static_cast<std::size_t>(j + top_)] =
        std::polar(1.0, -2 * std::numbers::pi * walk * j * dxi_);
  std::vector<Field1D> out;
  out.reserve(static_cast<std::size_t>(pairs_));
  std::vector<Complex> in(static_cast<std::size_t>(rows)),
      values(static_cast<std::size_t>(sensor_.n));
  for (int c = 0; c < pairs_; ++c) {
    const Complex* b = spectra_.data() + static_cast<std::size_t>(c) * rows;
    for (int j = 0; j < rows; ++j)
      in[static_cast<std::size_t>(j)] = b[j] * walked[static_cast<std::size_t>(j)];
    chirp_->Apply(in.data(), values.data());
    Field1D pc(sensor_);
    for (int q = 0; q < sensor_.n; ++q)
      pc[q] = values[static_cast<std::size_t>(q)] * first_phase_[static_cast<std::size_t>(q)];
    out.push_back(std::move(pc));
  }
  return out;
}

StatusOr<std::vector<Field1D>> ProjectPairsBySlices(const std::vector<Field1D>& factors,
                                                    double lambda_z, double walk,
                                                    const Grid1D& sensor, double max_bytes) {
  FRINGE_ASSIGN_OR_RETURN(const PairSlices slices,
                          PairSlices::Prepare(factors, lambda_z, walk, walk, sensor, max_bytes));
  return slices.Project(walk);
}

void PairSlices::MakeChirp() {
  const int rows = 2 * top_ + 1;
  chirp_ = std::make_shared<const ChirpZ>(rows, sensor_.n, dxi_ * sensor_.first(),
                                          dxi_ * sensor_.pitch, +1);
  first_phase_.resize(static_cast<std::size_t>(sensor_.n));
  for (int q = 0; q < sensor_.n; ++q)
    first_phase_[static_cast<std::size_t>(q)] =
        std::polar(1.0, -2 * std::numbers::pi * top_ * dxi_ * sensor_.at(q));
}

namespace {
constexpr std::string_view kPairSlicesMagic = "FRPSLC01";
}  // namespace

std::string PairSlices::Serialize() const {
  ByteWriter out(kPairSlicesMagic);
  out.PutGrid(sensor_);
  out.Put(dxi_);
  out.Put(static_cast<std::int32_t>(top_));
  out.Put(static_cast<std::int32_t>(pairs_));
  out.PutVector(spectra_);
  return out.Take();
}

StatusOr<PairSlices> PairSlices::Deserialize(std::string_view bytes) {
  ByteReader r(bytes, kPairSlicesMagic);
  PairSlices out;
  std::int32_t top = 0, pairs = 0;
  // (At least one pair, so that the spectra's bytes bound top; a sensor
  // axis of at most 2^16 pixels.)
  if (!r.GetGrid(&out.sensor_) || !r.Get(&out.dxi_) || !r.Get(&top) || !r.Get(&pairs) || top < 0 ||
      pairs < 1 || out.sensor_.n < 1 || out.sensor_.n > (1 << 16) ||
      !r.GetVector(&out.spectra_,
                   (2 * static_cast<std::uint64_t>(top) + 1) * static_cast<std::uint64_t>(pairs)) ||
      !r.AtEnd() || !std::isfinite(out.dxi_)) {
    return DataLossError("serialized pair slices are truncated or inconsistent");
  }
  out.top_ = top;
  out.pairs_ = pairs;
  out.MakeChirp();
  return out;
}

}  // namespace fringe
