#include "fringe/wave/field.h"

#include <cmath>
#include <numbers>

#include "fringe/wave/fft.h"

namespace fringe {

double Field1D::Power() const {
  double s = 0;
  for (const Complex& v : values) s += std::norm(v);
  return s * grid.pitch;
}

double Field2D::Power() const {
  double s = 0;
  for (const Complex& v : values) s += std::norm(v);
  return s * grid.x.pitch * grid.y.pitch;
}

AngularSpectrum1D SpectrumOf(const Field1D& field, int oversample) {
  const int n = field.grid.n;
  const int m = n * oversample;
  AlignedVector<Complex> buf(static_cast<std::size_t>(m), Complex(0));
  for (int i = 0; i < n; ++i) buf[static_cast<std::size_t>(i)] = field[i];
  FftPlan::Get1D(m, FftDirection::kForward).Execute(buf.data());

  const double du = 1.0 / (m * field.grid.pitch);
  AngularSpectrum1D out(Grid1D::Centered(m, du));
  for (int k = 0; k < m; ++k) {
    const int bin = (k - m / 2 + m) % m;  // FFT bin of u_k
    const double u = out.grid.at(k);
    // Sample i sits at origin + i*pitch: the origin contributes a phase.
    const double phase = -2.0 * std::numbers::pi * u * field.grid.origin;
    out.values[static_cast<std::size_t>(k)] =
        buf[static_cast<std::size_t>(bin)] * field.grid.pitch * std::polar(1.0, phase);
  }
  return out;
}

}  // namespace fringe
