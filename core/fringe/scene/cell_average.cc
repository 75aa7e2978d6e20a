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

// n coarse samples from q * n fine cell averages `data` (stride apart), in
// place into out (stride apart): the fine window's spectrum, divided by the
// fine cells' sinc, cut at the coarse Nyquist and shifted by the offset of
// a coarse cell's centre from its first fine cell's, transformed back on the
// coarse window. Both windows span the same length L = m p, so their bins
// are the same frequencies k / L.
void Decimate(const Complex* data, std::ptrdiff_t stride, int n, int q, Complex* out,
              std::ptrdiff_t out_stride, AlignedVector<Complex>* fine_buf,
              AlignedVector<Complex>* coarse_buf) {
  const int m = NextFftSize(2 * n), mf = m * q, offset = (m - n) / 2;
  AlignedVector<Complex>& a = *fine_buf;
  AlignedVector<Complex>& b = *coarse_buf;
  a.assign(static_cast<std::size_t>(mf), Complex(0));
  b.assign(static_cast<std::size_t>(m), Complex(0));
  for (int j = 0; j < q * n; ++j) a[static_cast<std::size_t>(offset * q + j)] = data[j * stride];
  FftPlan::Get1D(mf, FftDirection::kForward).Execute(a.data());
  // In units of the fine pitch h = p / q: a coarse centre sits (q - 1) / 2
  // fine pitches after its first fine cell's centre.
  const double shift = 0.5 * (q - 1);
  for (int k = -(m - 1) / 2; k <= (m - 1) / 2; ++k) {  // |u| < Nyquist; the Nyquist bin dropped
    const double x = kPi * k / mf;                     // pi u h
    const double gain = (k == 0 ? 1.0 : x / std::sin(x)) / mf;
    const Complex phase = std::polar(gain, 2 * kPi * k * shift / mf);
    b[static_cast<std::size_t>(k < 0 ? k + m : k)] =
        a[static_cast<std::size_t>(k < 0 ? k + mf : k)] * phase;
  }
  FftPlan::Get1D(m, FftDirection::kBackward).Execute(b.data());
  for (int i = 0; i < n; ++i) out[i * out_stride] = b[static_cast<std::size_t>(offset + i)];
}

}  // namespace

Field1D BandLimitedFromCellAverages(const Field1D& fine, int q, const Grid1D& coarse) {
  Field1D out(coarse);
  if (coarse.n < 2) {
    for (int j = 0; j < fine.grid.n; ++j) out[0] += fine[j] / static_cast<double>(q);
    return out;
  }
  AlignedVector<Complex> a, b;
  Decimate(fine.values.data(), 1, coarse.n, q, out.values.data(), 1, &a, &b);
  return out;
}

void UndoCellAverage(Field2D* f) {
  const int nx = f->grid.x.n, ny = f->grid.y.n;
  AlignedVector<Complex> a, b;
  if (nx >= 2) {
    for (int iy = 0; iy < ny; ++iy) {
      Complex* row = f->values.data() + static_cast<std::ptrdiff_t>(iy) * nx;
      if (std::all_of(row, row + nx, [](const Complex& v) { return v == Complex(0); })) continue;
      Decimate(row, 1, nx, 1, row, 1, &a, &b);
    }
  }
  if (ny >= 2) {
    for (int ix = 0; ix < nx; ++ix) {
      Complex* column = f->values.data() + ix;
      Decimate(column, nx, ny, 1, column, nx, &a, &b);
    }
  }
}

void UndoCellAverageAlongX(PhaseSpace2D* w) {
  const int nx = w->x.n, nu = w->u.n;
  if (nx < 2) return;
  AlignedVector<Complex> a, b, column(static_cast<std::size_t>(nx));
  for (int ku = 0; ku < nu; ++ku) {
    bool any = false;
    for (int ix = 0; ix < nx; ++ix) {
      const double v = w->at(ix, ku);
      column[static_cast<std::size_t>(ix)] = Complex(v);
      any = any || v != 0;
    }
    if (!any) continue;
    Decimate(column.data(), 1, nx, 1, column.data(), 1, &a, &b);
    for (int ix = 0; ix < nx; ++ix) w->at(ix, ku) = column[static_cast<std::size_t>(ix)].real();
  }
}

}  // namespace fringe
