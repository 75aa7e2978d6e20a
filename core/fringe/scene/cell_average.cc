#include "fringe/scene/cell_average.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fringe/base/aligned.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

// What turns q * n fine cell averages into n coarse samples: the fine
// window's spectrum, divided by the fine cells' sinc, cut at the coarse
// Nyquist and shifted by the offset of a coarse cell's centre from its first
// fine cell's, transformed back on the coarse window. Both windows span the
// same length L = m p, so their bins are the same frequencies k / L. Made
// once for every row or column of a size: a sine and a phase per bin, and
// the plans' lookups, had been most of sampling a 315^2 disk (25 ms).
class Decimation {
 public:
  Decimation(int n, int q)
      : n_(n),
        q_(q),
        m_(NextFftSize(2 * n)),
        offset_((m_ - n) / 2),
        forward_(FftPlan::Get1D(m_ * q, FftDirection::kForward)),
        backward_(FftPlan::Get1D(m_, FftDirection::kBackward)) {
    const int mf = m_ * q;
    // In units of the fine pitch h = p / q: a coarse centre sits (q - 1) / 2
    // fine pitches after its first fine cell's centre.
    const double shift = 0.5 * (q - 1);
    factor_.assign(static_cast<std::size_t>(m_), Complex(0));
    for (int k = -(m_ - 1) / 2; k <= (m_ - 1) / 2; ++k) {  // |u| < Nyquist; the Nyquist bin dropped
      const double x = kPi * k / mf;                       // pi u h
      const double gain = (k == 0 ? 1.0 : x / std::sin(x)) / mf;
      factor_[static_cast<std::size_t>(k < 0 ? k + m_ : k)] =
          std::polar(gain, 2 * kPi * k * shift / mf);
    }
  }

  // From `data` (q * n values, stride apart) into out (n, out_stride apart;
  // it may be data).
  void Apply(const Complex* data, std::ptrdiff_t stride, Complex* out, std::ptrdiff_t out_stride) {
    const int mf = m_ * q_;
    a_.assign(static_cast<std::size_t>(mf), Complex(0));
    for (int j = 0; j < q_ * n_; ++j) a_[static_cast<std::size_t>(offset_ * q_ + j)] = data[j * stride];
    forward_.Execute(a_.data());
    b_.assign(static_cast<std::size_t>(m_), Complex(0));
    for (int k = -(m_ - 1) / 2; k <= (m_ - 1) / 2; ++k) {
      const auto bin = static_cast<std::size_t>(k < 0 ? k + m_ : k);
      b_[bin] = a_[static_cast<std::size_t>(k < 0 ? k + mf : k)] * factor_[bin];
    }
    backward_.Execute(b_.data());
    for (int i = 0; i < n_; ++i) out[i * out_stride] = b_[static_cast<std::size_t>(offset_ + i)];
  }

 private:
  int n_, q_, m_, offset_;
  const FftPlan& forward_;
  const FftPlan& backward_;
  AlignedVector<Complex> factor_, a_, b_;
};

}  // namespace

Field1D BandLimitedFromCellAverages(const Field1D& fine, int q, const Grid1D& coarse) {
  Field1D out(coarse);
  if (coarse.n < 2) {
    for (int j = 0; j < fine.grid.n; ++j) out[0] += fine[j] / static_cast<double>(q);
    return out;
  }
  Decimation(coarse.n, q).Apply(fine.values.data(), 1, out.values.data(), 1);
  return out;
}

void UndoCellAverage(Field2D* f) {
  const int nx = f->grid.x.n, ny = f->grid.y.n;
  if (nx >= 2) {
    Decimation along_x(nx, 1);
    for (int iy = 0; iy < ny; ++iy) {
      Complex* row = f->values.data() + static_cast<std::ptrdiff_t>(iy) * nx;
      if (std::all_of(row, row + nx, [](const Complex& v) { return v == Complex(0); })) continue;
      along_x.Apply(row, 1, row, 1);
    }
  }
  if (ny >= 2) {
    Decimation along_y(ny, 1);
    for (int ix = 0; ix < nx; ++ix) {
      Complex* column = f->values.data() + ix;
      bool any = false;
      for (int iy = 0; iy < ny && !any; ++iy) any = column[static_cast<std::ptrdiff_t>(iy) * nx] != Complex(0);
      if (any) along_y.Apply(column, nx, column, nx);
    }
  }
}

void UndoCellAverageAlongX(PhaseSpace2D* w) {
  const int nx = w->x.n, nu = w->u.n;
  if (nx < 2) return;
  Decimation along_x(nx, 1);
  AlignedVector<Complex> column(static_cast<std::size_t>(nx));
  for (int ku = 0; ku < nu; ++ku) {
    bool any = false;
    for (int ix = 0; ix < nx; ++ix) {
      const double v = w->at(ix, ku);
      column[static_cast<std::size_t>(ix)] = Complex(v);
      any = any || v != 0;
    }
    if (!any) continue;
    along_x.Apply(column.data(), 1, column.data(), 1);
    for (int ix = 0; ix < nx; ++ix) w->at(ix, ku) = column[static_cast<std::size_t>(ix)].real();
  }
}

}  // namespace fringe
