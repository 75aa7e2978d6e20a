// Physical sampling grids. Lengths in metres, spatial frequencies in 1/m.
#pragma once

#include <cmath>
#include <cstdint>

namespace fringe {

// n samples at coordinates origin + i * pitch, i = 0..n-1.
struct Grid1D {
  int n = 0;            // number of samples
  double pitch = 0.0;   // sample spacing (m, or 1/m on a frequency axis)
  double origin = 0.0;  // coordinate of sample 0

  double at(int i) const { return origin + i * pitch; }
  double extent() const { return n * pitch; }  // n * pitch (cell-centred span)
  double first() const { return origin; }
  double last() const { return at(n - 1); }
  // Index of the sample nearest to coordinate c (may be outside 0..n-1).
  std::int64_t NearestIndex(double c) const {
    return static_cast<std::int64_t>(std::llround((c - origin) / pitch));
  }

  // n samples with sample n/2 at coordinate 0 (the FFT-friendly centring).
  static Grid1D Centered(int n, double pitch) { return Grid1D{n, pitch, -(n / 2) * pitch}; }
  // n samples with the grid's midpoint at 0: x_i = (i - (n-1)/2) * pitch (the
  // sensor's convention).
  static Grid1D Symmetric(int n, double pitch) { return Grid1D{n, pitch, -0.5 * (n - 1) * pitch}; }

  friend bool operator==(const Grid1D&, const Grid1D&) = default;
};

// A separable 2D grid. Arrays on it are row-major with x fastest:
// index = iy * x.n + ix, and y grows with iy (physical axes, not image rows).
struct Grid2D {
  Grid1D x;
  Grid1D y;

  std::int64_t size() const { return static_cast<std::int64_t>(x.n) * y.n; }
  friend bool operator==(const Grid2D&, const Grid2D&) = default;
};

}  // namespace fringe
