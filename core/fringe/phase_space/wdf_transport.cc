#include "fringe/phase_space/wdf_transport.h"

#include <cmath>
#include <numbers>
#include <string>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/czt.h"
#include "fringe/wave/fft.h"

namespace fringe {

StatusOr<PhaseSpace2D> FreeSpaceWdf(const PhaseSpace2D& w, double wavelength, double z,
                                    const Grid1D& x_out, bool exact_map, double max_bytes,
                                    int threads) {
  if (!(wavelength > 0) || !std::isfinite(wavelength)) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (!(z >= 0) || !std::isfinite(z)) {
    return InvalidArgumentError("distance must be >= 0, got " + FormatNumber(z));
  }
  if (w.x.n < 1 || w.u.n < 1 || x_out.n < 1 || !(x_out.pitch > 0)) {
    return InvalidArgumentError("FreeSpaceWdf: empty phase space or output grid");
  }
  const int n = w.x.n, m = NextFftSize(2 * n), count = w.u.n;
  const double dx = w.x.pitch, w0 = w.x.first() - ((m - n) / 2) * dx;
  const double bytes = sizeof(Complex) * static_cast<double>(count) * (m + x_out.n) +
                       sizeof(double) * static_cast<double>(count) * x_out.n;
  if (bytes > max_bytes) {
    return ResourceExhaustedError(
        "the WDF at " + FormatNumber(z) + " m of " + std::to_string(x_out.n) + " x " +
        std::to_string(count) + " samples needs " + FormatNumber(bytes, 2) +
        " bytes to make, over the limit of " + FormatNumber(max_bytes) + " (max-wdf-bytes)");
  }
  // Each column's centred spectrum (k' = k - m/2), its shift a phase ramp,
  // then one chirp-z for all columns to the points of x_out:
  //   W_z(x_j) = (1/m) sum_k' A_k' exp(i 2 pi k' (x_j - shift - w0) / (m dx)).
  AlignedVector<Complex> spectra(static_cast<std::size_t>(m) * count, Complex(0));
  std::vector<double> shifts(static_cast<std::size_t>(count));
  std::vector<bool> propagating(static_cast<std::size_t>(count), true);
  for (int k = 0; k < count; ++k) {
    const double s = wavelength * w.u.at(k);
    if (exact_map) {
      propagating[static_cast<std::size_t>(k)] = std::abs(s) < 1;
      shifts[static_cast<std::size_t>(k)] = std::abs(s) < 1 ? z * s / std::sqrt(1 - s * s) : 0;
    } else {
      shifts[static_cast<std::size_t>(k)] = z * s;
    }
  }
  const FftPlan& forward = FftPlan::Get1D(m, FftDirection::kForward);
  ParallelFor(count, threads, [&](int begin, int end) {
    AlignedVector<Complex> a(static_cast<std::size_t>(m));
    for (int k = begin; k < end; ++k) {
      if (!propagating[static_cast<std::size_t>(k)]) continue;
      std::fill(a.begin(), a.end(), Complex(0));
      for (int i = 0; i < n; ++i) a[static_cast<std::size_t>((m - n) / 2 + i)] = w.at(i, k);
      forward.Execute(a.data());
      Complex* c = spectra.data() + static_cast<std::size_t>(k) * m;
      const double turn = -2 * std::numbers::pi * shifts[static_cast<std::size_t>(k)] / (m * dx);
      for (int q = 0; q < m; ++q) {
        const int centred = q - m / 2;
        c[q] = a[static_cast<std::size_t>((centred + m) % m)] * std::polar(1.0 / m, turn * centred);
      }
    }
  });
  const ChirpZ czt(m, x_out.n, (x_out.first() - w0) / (m * dx), x_out.pitch / (m * dx), +1);
  AlignedVector<Complex> at(static_cast<std::size_t>(x_out.n) * count);
  czt.ApplyMany(spectra.data(), 1, m, at.data(), 1, x_out.n, count, threads);
  PhaseSpace2D out(x_out, w.u);
  const double window_lo = w0, window_hi = w0 + (m - 1) * dx;
  for (int k = 0; k < count; ++k) {
    if (!propagating[static_cast<std::size_t>(k)]) continue;
    const double s = shifts[static_cast<std::size_t>(k)];
    for (int j = 0; j < x_out.n; ++j) {
      const double x = x_out.at(j) - s;              // where the ray landing at x_j left
      if (x < window_lo || x > window_hi) continue;  // the window's copies: zero
      // (k' from -m/2: the phase of the first index.)
      const Complex first = std::polar(1.0, -std::numbers::pi * (x_out.at(j) - w0) / dx);
      out.at(j, k) = (at[static_cast<std::size_t>(k) * x_out.n + j] * first).real();
    }
  }
  return out;
}

}  // namespace fringe
