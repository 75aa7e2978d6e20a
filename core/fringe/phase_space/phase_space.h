// Phase-space (Wigner) data: distinct types for the real 2D WDF W(x, u), the
// complex cross-WDF, and the real 4D WDF W(x, y, u, v).
#pragma once

#include <cstdint>
#include <vector>

#include "fringe/base/aligned.h"
#include "fringe/base/grid.h"

namespace fringe {

// A real function on (x, u): x in m, u in 1/m. Row-major with u fastest:
// index = ix * u.n + ku.
struct PhaseSpace2D {
  Grid1D x;
  Grid1D u;
  std::vector<double> values;

  PhaseSpace2D() = default;
  PhaseSpace2D(Grid1D gx, Grid1D gu)
      : x(gx), u(gu), values(static_cast<std::size_t>(gx.n) * gu.n, 0.0) {}
  double& at(int ix, int ku) { return values[static_cast<std::size_t>(ix) * u.n + ku]; }
  double at(int ix, int ku) const { return values[static_cast<std::size_t>(ix) * u.n + ku]; }

  // Position marginal sum_u W du (= |t(x)|^2 for a WDF), one value per x.
  std::vector<double> IntegrateOverU() const;
  // Frequency marginal sum_x W dx (= |T(u)|^2 for a WDF), one value per u.
  std::vector<double> IntegrateOverX() const;
};

// A complex function on (x, u), e.g. a cross-WDF W_fg. Same layout.
struct CrossPhaseSpace2D {
  Grid1D x;
  Grid1D u;
  AlignedVector<Complex> values;

  CrossPhaseSpace2D() = default;
  CrossPhaseSpace2D(Grid1D gx, Grid1D gu)
      : x(gx), u(gu), values(static_cast<std::size_t>(gx.n) * gu.n) {}
  Complex& at(int ix, int ku) { return values[static_cast<std::size_t>(ix) * u.n + ku]; }
  const Complex& at(int ix, int ku) const {
    return values[static_cast<std::size_t>(ix) * u.n + ku];
  }
};

// A real function on (x, y, u, v). Index: ((iy * nx + ix) * v.n + kv) * u.n + ku,
// i.e. one (u, v) tile per spatial sample, u fastest.
// Single precision: a value's rounding (2^-24 of it) is far below any
// tolerance a render takes (>= 1e-6), the replies carry floats anyway, and
// the array is the 4D issue's memory: half of it in doubles.
struct PhaseSpace4D {
  Grid2D xy;  // spatial grid
  Grid2D uv;  // frequency grid (uv.x is u, uv.y is v)
  std::vector<float> values;

  PhaseSpace4D() = default;
  PhaseSpace4D(Grid2D s, Grid2D f)
      : xy(s), uv(f), values(static_cast<std::size_t>(s.size() * f.size()), 0.0f) {}
  std::size_t index(int ix, int iy, int ku, int kv) const {
    return ((static_cast<std::size_t>(iy) * xy.x.n + ix) * uv.y.n + kv) * uv.x.n + ku;
  }
  float& at(int ix, int iy, int ku, int kv) { return values[index(ix, iy, ku, kv)]; }
  double at(int ix, int iy, int ku, int kv) const { return values[index(ix, iy, ku, kv)]; }
  // Bytes a 4D array on these grids would take (to check limits before allocating).
  static std::int64_t BytesFor(const Grid2D& s, const Grid2D& f) {
    return s.size() * f.size() * static_cast<std::int64_t>(sizeof(float));
  }
};

}  // namespace fringe
