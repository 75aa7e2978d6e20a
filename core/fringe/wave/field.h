// Space-domain complex fields and their angular spectra: distinct types for
// distinct domains, so a spectrum cannot be handed where a field is expected.
#pragma once

#include <cstdint>

#include "fringe/base/aligned.h"
#include "fringe/base/grid.h"

namespace fringe {

// A complex scalar field (or transmittance) sampled on a 1D spatial grid.
struct Field1D {
  Grid1D grid;                    // x samples (m)
  AlignedVector<Complex> values;  // grid.n samples

  Field1D() = default;
  explicit Field1D(Grid1D g) : grid(g), values(static_cast<std::size_t>(g.n)) {}
  Complex& operator[](int i) { return values[static_cast<std::size_t>(i)]; }
  const Complex& operator[](int i) const { return values[static_cast<std::size_t>(i)]; }
  // Sum of |f|^2 * pitch: the power through the line (relative units * m).
  double Power() const;
};

// A complex field sampled on a 2D spatial grid (index iy * nx + ix).
struct Field2D {
  Grid2D grid;
  AlignedVector<Complex> values;

  Field2D() = default;
  explicit Field2D(Grid2D g) : grid(g), values(static_cast<std::size_t>(g.size())) {}
  Complex& at(int ix, int iy) { return values[static_cast<std::size_t>(iy) * grid.x.n + ix]; }
  const Complex& at(int ix, int iy) const {
    return values[static_cast<std::size_t>(iy) * grid.x.n + ix];
  }
  double Power() const;  // sum |t|^2 dx dy
};

// Angular spectrum T(u) = integral t(x) exp(-i 2 pi u x) dx on a frequency grid
// (u in 1/m; the direction cosine of a plane-wave component is lambda * u).
struct AngularSpectrum1D {
  Grid1D grid;  // u samples (1/m)
  AlignedVector<Complex> values;

  AngularSpectrum1D() = default;
  explicit AngularSpectrum1D(Grid1D g) : grid(g), values(static_cast<std::size_t>(g.n)) {}
  const Complex& operator[](int i) const { return values[static_cast<std::size_t>(i)]; }
};

// The DFT-sampled angular spectrum of a field, zero-padded `oversample` times:
// u_k = (k - M/2) / (M * pitch), M = oversample * n, with the phase of the
// grid's origin included (it is the DTFT of the samples times pitch).
// REQUIRES: oversample >= 1.
AngularSpectrum1D SpectrumOf(const Field1D& field, int oversample = 1);

}  // namespace fringe
