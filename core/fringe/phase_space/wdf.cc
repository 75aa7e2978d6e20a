#include "fringe/phase_space/wdf.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/czt.h"
#include "fringe/wave/fft.h"

namespace fringe {
namespace {

// Largest lag |m| whose two samples n+m and n-m both lie on the grid (zero
// boundary); symmetric windows -L..L fit in size bins.
int MaxLag(int n, int size) { return std::min({n, size - 1 - n, (size - 1) / 2}); }

// Lags [first, last] used for sample n: the symmetric on-grid window (zero
// boundary), or one full period -size/2 .. size - size/2 - 1 (periodic).
struct LagRange {
  int first, last;
};
LagRange LagsFor(int n, int size, WdfBoundary boundary) {
  if (boundary == WdfBoundary::kPeriodic) return {-(size / 2), size - size / 2 - 1};
  const int l = MaxLag(n, size);
  return {-l, l};
}

int Wrap(int i, int n) {
  i %= n;
  return i < 0 ? i + n : i;
}

// The lag product f[n+m] g*[n-m] for m = -L..L of fields of len samples,
// written to bin m mod size (size >= len; size == len when periodic). Bins
// outside the window are zeroed.
void FillKernel(const Complex* f, const Complex* g, int n, int len, int size, WdfBoundary boundary,
                Complex* bins) {
  std::fill(bins, bins + size, Complex(0));
  const LagRange lags = LagsFor(n, len, boundary);
  for (int m = lags.first; m <= lags.last; ++m) {
    const int a = Wrap(n + m, len), b = Wrap(n - m, len);
    bins[Wrap(m, size)] = f[a] * std::conj(g[b]);
  }
}

// FFT bin holding centred frequency index k.
inline int BinOf(int k, int size) { return Wrap(k - size / 2, size); }

// Kernels of rows na and nb (nb < 0: none) of f (len samples), zero
// boundary, packed as K_na + i K_nb in size >= len bins, using
// K[-m] = conj(K[m]). The hot loop of Wdf().
// mu (lag weights, or null) scales lag m by mu[m] for m < mu_count.
void FillPackedZero(const Complex* f, int len, int size, int na, int nb, const double* mu,
                    int mu_count, Complex* bins) {
  int la = MaxLag(na, len);
  int lb = nb < 0 ? -1 : MaxLag(nb, len);
  if (mu != nullptr) {  // lags past the weights weigh 0
    la = std::min(la, mu_count - 1);
    lb = std::min(lb, mu_count - 1);
  }
  const int lo = std::min(la, lb), hi = std::max(la, lb);
  const Complex i1(0, 1);
  const double w0 = mu != nullptr ? mu[0] : 1.0;
  bins[0] = w0 * (std::norm(f[na]) + (nb < 0 ? Complex(0) : i1 * std::norm(f[nb])));
  int m = 1;
  for (; m <= lo; ++m) {
    Complex a = f[na + m] * std::conj(f[na - m]);
    Complex b = f[nb + m] * std::conj(f[nb - m]);
    if (mu != nullptr) a *= mu[m], b *= mu[m];
    bins[m] = Complex(a.real() - b.imag(), a.imag() + b.real());
    bins[size - m] = Complex(a.real() + b.imag(), b.real() - a.imag());
  }
  for (; m <= hi; ++m) {  // only the row with the longer window remains
    const double w = mu != nullptr ? mu[m] : 1.0;
    if (la >= m) {
      const Complex a = w * (f[na + m] * std::conj(f[na - m]));
      bins[m] = a;
      bins[size - m] = std::conj(a);
    } else {
      const Complex b = i1 * w * (f[nb + m] * std::conj(f[nb - m]));
      bins[m] = b;
      bins[size - m] = Complex(-b.real(), b.imag());  // i * conj(b / i)
    }
  }
  std::fill(bins + m, bins + (size - m + 1), Complex(0));
}

// Writes scale * Re or Im of an FFT output to a row in centred order, the
// columns [first, first + count): row[j] = bin (first + j - size/2) mod size.
void UnpackCentred(const Complex* spectrum, int size, int first, int count, double scale, bool imag,
                   double* row) {
  for (int j = 0; j < count; ++j) {
    const Complex& v = spectrum[BinOf(first + j, size)];
    row[j] = scale * (imag ? v.imag() : v.real());
  }
}

}  // namespace

Grid1D WdfFrequencyGrid(const Grid1D& x) {
  return Grid1D::Centered(x.n, 1.0 / (2.0 * x.n * x.pitch));
}

PhaseSpace2D Wdf(const Field1D& f, const WdfOptions& options) {
  PhaseSpace2D w;
  Wdf(f, &w, options);
  return w;
}

namespace {

Status CheckColumns(const Field1D& f, const WdfColumns& columns, const WdfOptions& options) {
  if (columns.lag_size < f.grid.n || columns.first < 0 || columns.count < 0 ||
      columns.first + columns.count > columns.lag_size) {
    return InvalidArgumentError(
        "WDF columns [" + std::to_string(columns.first) + ", " +
        std::to_string(columns.first + columns.count) + ") of " + std::to_string(columns.lag_size) +
        " lag bins do not fit a field of " + std::to_string(f.grid.n) + " samples");
  }
  if (options.boundary != WdfBoundary::kZero && columns.lag_size != f.grid.n) {
    return InvalidArgumentError("a WDF band needs the zero boundary (a padded lag wraps a period)");
  }
  if (options.boundary != WdfBoundary::kZero && !options.lag_weights.empty()) {
    return InvalidArgumentError("lag weights (partial coherence) need the zero boundary");
  }
  return OkStatus();
}

}  // namespace

namespace {

// Rows [row0, row0 + rows) of W (rows < 0: all of f's) on `size` lag bins,
// the centred columns [first, first + count).
void FillWdf(const Field1D& f, int size, int first, int count, const WdfOptions& options,
             PhaseSpace2D* out, int row0 = 0, int rows = -1) {
  const int len = f.grid.n;
  if (rows < 0) rows = len;
  out->x = Grid1D{rows, f.grid.pitch, f.grid.at(row0)};
  const double du = 1.0 / (2.0 * size * f.grid.pitch);
  out->u = Grid1D{count, du, (first - size / 2) * du};
  out->values.resize(static_cast<std::size_t>(rows) * count);  // every entry is written below
  PhaseSpace2D& w = *out;
  if (len == 0 || rows == 0 || count == 0) return;
  const double scale = 2.0 * f.grid.pitch;
  const int pairs = (rows + 1) / 2;
  const int row_end = row0 + rows;
  const Complex* fs = f.values.data();
  const double* mu = options.lag_weights.empty() ? nullptr : options.lag_weights.data();
  const int mu_count = static_cast<int>(options.lag_weights.size());
  // A far-field band needs a long lag transform (size ~ lambda z / (2 dx^2))
  // for few columns of a short kernel: there a chirp-z evaluates just those
  // columns from the 2 reach + 1 lags (the double slit of 240 samples at
  // 1 m: 2^20 bins, 1.9 s a WDF by the FFT).
  const int reach = (len - 1) / 2, taps = 2 * reach + 1;
  const double chirp_size = NextFftSize(taps + count);
  if (options.boundary == WdfBoundary::kZero &&
      3 * chirp_size * std::log2(chirp_size) < size * std::log2(static_cast<double>(size))) {
    // Lag m = i - reach of input i; output j at centred frequency (first + j
    // - size / 2) / size cycles a sample, its phase carried back by reach.
    const double f0 = static_cast<double>(first - size / 2) / size, df = 1.0 / size;
    const ChirpZ czt(taps, count, f0, df, -1);
    AlignedVector<Complex> back(static_cast<std::size_t>(count));
    for (int j = 0; j < count; ++j) {
      const double turns = std::fmod((f0 + j * df) * reach, 1.0);
      back[static_cast<std::size_t>(j)] = scale * std::polar(1.0, 2 * std::numbers::pi * turns);
    }
    ParallelFor(pairs, options.threads, [&](int begin, int end) {
      AlignedVector<Complex> lags(static_cast<std::size_t>(taps)),
          y(static_cast<std::size_t>(count));
      for (int p = begin; p < end; ++p) {
        const int na = row0 + 2 * p, nb = na + 1;
        FillPackedZero(fs, len, taps, na, nb < row_end ? nb : -1, mu, mu_count, lags.data());
        std::rotate(lags.begin(), lags.begin() + reach + 1, lags.end());  // m = -reach first
        czt.Apply(lags.data(), y.data());
        double* ra = &w.at(na - row0, 0);
        double* rb = nb < row_end ? &w.at(nb - row0, 0) : nullptr;
        for (int j = 0; j < count; ++j) {
          const Complex v = y[static_cast<std::size_t>(j)] * back[static_cast<std::size_t>(j)];
          ra[j] = v.real();
          if (rb != nullptr) rb[j] = v.imag();
        }
      }
    });
    return;
  }

  const FftPlan& plan = FftPlan::Get1D(size, FftDirection::kForward);
  ParallelFor(pairs, options.threads, [&](int begin, int end) {
    AlignedVector<Complex> bins(static_cast<std::size_t>(size));
    for (int p = begin; p < end; ++p) {
      const int na = row0 + 2 * p, nb = na + 1;
      // Each row's lag kernel is Hermitian, so its DFT is real: row nb rides
      // in the imaginary part of row na's FFT.
      if (options.boundary == WdfBoundary::kZero) {
        FillPackedZero(fs, len, size, na, nb < row_end ? nb : -1, mu, mu_count, bins.data());
      } else {
        FillKernel(fs, fs, na, len, size, options.boundary, bins.data());
        if (nb < row_end) {
          AlignedVector<Complex> kb(static_cast<std::size_t>(size));
          FillKernel(fs, fs, nb, len, size, options.boundary, kb.data());
          for (int i = 0; i < size; ++i)
            bins[static_cast<std::size_t>(i)] += Complex(0, 1) * kb[static_cast<std::size_t>(i)];
        }
      }
      plan.Execute(bins.data());
      UnpackCentred(bins.data(), size, first, count, scale, false, &w.at(na - row0, 0));
      if (nb < row_end)
        UnpackCentred(bins.data(), size, first, count, scale, true, &w.at(nb - row0, 0));
    }
  });
}

}  // namespace

void Wdf(const Field1D& f, PhaseSpace2D* out, const WdfOptions& options) {
  FillWdf(f, f.grid.n, 0, f.grid.n, options, out);
}

StatusOr<PhaseSpace2D> WdfBand(const Field1D& f, const WdfColumns& columns,
                               const WdfOptions& options) {
  FRINGE_RETURN_IF_ERROR(CheckColumns(f, columns, options));
  PhaseSpace2D w;
  FillWdf(f, columns.lag_size, columns.first, columns.count, options, &w);
  return w;
}

Status WdfBandRows(const Field1D& f, const WdfColumns& columns, int first_row, int rows,
                   PhaseSpace2D* out, const WdfOptions& options) {
  FRINGE_RETURN_IF_ERROR(CheckColumns(f, columns, options));
  if (first_row < 0 || rows < 0 || first_row + rows > f.grid.n) {
    return InvalidArgumentError("WDF rows [" + std::to_string(first_row) + ", " +
                                std::to_string(first_row + rows) + ") do not fit a field of " +
                                std::to_string(f.grid.n) + " samples");
  }
  FillWdf(f, columns.lag_size, columns.first, columns.count, options, out, first_row, rows);
  return OkStatus();
}

StatusOr<CrossPhaseSpace2D> CrossWdf(const Field1D& f, const Field1D& g,
                                     const WdfOptions& options) {
  return CrossWdfBand(f, g, {.lag_size = f.grid.n, .first = 0, .count = f.grid.n}, options);
}

StatusOr<CrossPhaseSpace2D> CrossWdfBand(const Field1D& f, const Field1D& g,
                                         const WdfColumns& columns, const WdfOptions& options) {
  if (!(f.grid == g.grid)) {
    return InvalidArgumentError("cross-WDF needs both fields on one grid, got n=" +
                                std::to_string(f.grid.n) + " and n=" + std::to_string(g.grid.n));
  }
  FRINGE_RETURN_IF_ERROR(CheckColumns(f, columns, options));
  const int len = f.grid.n, size = columns.lag_size;
  const double du = 1.0 / (2.0 * size * f.grid.pitch);
  CrossPhaseSpace2D w(f.grid, Grid1D{columns.count, du, (columns.first - size / 2) * du});
  if (len == 0 || columns.count == 0) return w;
  const FftPlan& plan = FftPlan::Get1D(size, FftDirection::kForward);
  const double scale = 2.0 * f.grid.pitch;
  const Complex* fs = f.values.data();
  const Complex* gs = g.values.data();
  ParallelFor(len, options.threads, [&](int begin, int end) {
    AlignedVector<Complex> k(static_cast<std::size_t>(size));
    for (int n = begin; n < end; ++n) {
      FillKernel(fs, gs, n, len, size, options.boundary, k.data());
      plan.Execute(k.data());
      for (int j = 0; j < columns.count; ++j)
        w.at(n, j) = scale * k[static_cast<std::size_t>(BinOf(columns.first + j, size))];
    }
  });
  return w;
}

StatusOr<PhaseSpace4D> Wdf4D(const Field2D& t, std::int64_t max_bytes, const WdfOptions& options) {
  const Grid2D freq{WdfFrequencyGrid(t.grid.x), WdfFrequencyGrid(t.grid.y)};
  const std::int64_t bytes = PhaseSpace4D::BytesFor(t.grid, freq);
  if (bytes > max_bytes) {
    return ResourceExhaustedError(
        "4D WDF of " + std::to_string(t.grid.x.n) + "x" + std::to_string(t.grid.y.n) +
        " samples needs " + std::to_string(bytes) + " bytes, limit " + std::to_string(max_bytes) +
        "; use the separable or low-rank path");
  }
  PhaseSpace4D w(t.grid, freq);
  const int nx = t.grid.x.n, ny = t.grid.y.n;
  const std::int64_t cells = t.grid.size();
  if (cells == 0) return w;
  const FftPlan& plan = FftPlan::Get2D(nx, ny, FftDirection::kForward);
  const double scale = 4.0 * t.grid.x.pitch * t.grid.y.pitch;
  const int pairs = static_cast<int>((cells + 1) / 2);

  // 2D lag kernel t[x+m] t*[x-m] for one spatial sample.
  auto fill = [&](int cell, Complex* bins) {
    const int ix = cell % nx, iy = cell / nx;
    std::fill(bins, bins + cells, Complex(0));
    const LagRange lx = LagsFor(ix, nx, options.boundary), ly = LagsFor(iy, ny, options.boundary);
    for (int my = ly.first; my <= ly.last; ++my) {
      const int ya = Wrap(iy + my, ny), yb = Wrap(iy - my, ny), row = Wrap(my, ny) * nx;
      for (int mx = lx.first; mx <= lx.last; ++mx) {
        bins[row + Wrap(mx, nx)] =
            t.at(Wrap(ix + mx, nx), ya) * std::conj(t.at(Wrap(ix - mx, nx), yb));
      }
    }
  };
  auto unpack = [&](int cell, const Complex* spectrum, bool imag) {
    const int ix = cell % nx, iy = cell / nx;
    for (int kv = 0; kv < ny; ++kv) {
      const int brow = BinOf(kv, ny) * nx;
      for (int ku = 0; ku < nx; ++ku) {
        const Complex z = spectrum[brow + BinOf(ku, nx)];
        w.at(ix, iy, ku, kv) = scale * (imag ? z.imag() : z.real());
      }
    }
  };
  ParallelFor(pairs, options.threads, [&](int begin, int end) {
    AlignedVector<Complex> ka(static_cast<std::size_t>(cells)), kb(static_cast<std::size_t>(cells));
    for (int p = begin; p < end; ++p) {
      const int ca = 2 * p, cb = 2 * p + 1;
      fill(ca, ka.data());
      if (cb < cells) {
        fill(cb, kb.data());
        for (std::int64_t i = 0; i < cells; ++i)
          ka[static_cast<std::size_t>(i)] += Complex(0, 1) * kb[static_cast<std::size_t>(i)];
      }
      plan.Execute(ka.data());
      unpack(ca, ka.data(), false);
      if (cb < cells) unpack(cb, ka.data(), true);
    }
  });
  return w;
}

namespace {

// Filters n values at `data` (stride `stride`) to the WDF's band on a 4x
// zero-padded window (BandLimitForWdf).
void FilterLine(Complex* data, std::ptrdiff_t stride, int n, double pitch, double taper_start,
                AlignedVector<Complex>* scratch) {
  const int m = 4 * n, offset = (m - n) / 2;
  scratch->assign(static_cast<std::size_t>(m), Complex(0));
  for (int i = 0; i < n; ++i) (*scratch)[static_cast<std::size_t>(offset + i)] = data[i * stride];
  FftPlan::Get1D(m, FftDirection::kForward).Execute(scratch->data());
  const double band = 1.0 / (4.0 * pitch), start = taper_start * band;
  for (int k = 0; k < m; ++k) {
    const double u = std::abs((k < (m + 1) / 2 ? k : k - m) / (m * pitch));
    double weight = 1.0;
    if (u >= band) {
      weight = 0.0;
    } else if (u > start) {
      weight = 0.5 * (1 + std::cos(std::numbers::pi * (u - start) / (band - start)));
    }
    (*scratch)[static_cast<std::size_t>(k)] *= weight / m;
  }
  FftPlan::Get1D(m, FftDirection::kBackward).Execute(scratch->data());
  for (int i = 0; i < n; ++i) data[i * stride] = (*scratch)[static_cast<std::size_t>(offset + i)];
}

}  // namespace

Field1D BandLimitForWdf(const Field1D& f, double taper_start) {
  Field1D out = f;
  if (f.grid.n == 0) return out;
  AlignedVector<Complex> scratch;
  FilterLine(out.values.data(), 1, f.grid.n, f.grid.pitch, taper_start, &scratch);
  return out;
}

void BandLimitForWdf2D(Field2D* f, int threads) {
  const int nx = f->grid.x.n, ny = f->grid.y.n;
  if (nx == 0 || ny == 0) return;
  Complex* v = f->values.data();
  ParallelFor(ny, threads, [&](int lo, int hi) {
    AlignedVector<Complex> scratch;
    for (int iy = lo; iy < hi; ++iy)
      FilterLine(v + static_cast<std::ptrdiff_t>(iy) * nx, 1, nx, f->grid.x.pitch, 0.75, &scratch);
  });
  ParallelFor(nx, threads, [&](int lo, int hi) {
    AlignedVector<Complex> scratch;
    for (int ix = lo; ix < hi; ++ix) FilterLine(v + ix, nx, ny, f->grid.y.pitch, 0.75, &scratch);
  });
}

double HalfBandEnergyOutside(const Field1D& f) {
  const AngularSpectrum1D s = SpectrumOf(f, 2);
  const double limit = 1.0 / (4.0 * f.grid.pitch);
  double total = 0, outside = 0;
  for (int k = 0; k < s.grid.n; ++k) {
    const double e = std::norm(s[k]);
    total += e;
    if (std::abs(s.grid.at(k)) >= limit * (1 - 1e-12)) outside += e;
  }
  return total > 0 ? outside / total : 0.0;
}

}  // namespace fringe
