// Helpers for the wave-solver tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "fringe/wave/field.h"
#include "fringe/wave/propagation.h"

namespace fringe::testing {

inline std::vector<double> Intensity(const Field1D& f) {
  std::vector<double> i(static_cast<std::size_t>(f.grid.n));
  for (int k = 0; k < f.grid.n; ++k) i[static_cast<std::size_t>(k)] = std::norm(f[k]);
  return i;
}

// ||a - b|| / ||b||
inline double RelativeL2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / den);
}

using ::fringe::HasWarning;  // core's, in propagation.h

// Position of the local extremum of v nearest index i0 (parabolic refinement).
inline double RefineExtremum(const std::vector<double>& v, int i, const Grid1D& g) {
  const double a = v[static_cast<std::size_t>(i - 1)], b = v[static_cast<std::size_t>(i)],
               c = v[static_cast<std::size_t>(i + 1)];
  const double den = a - 2 * b + c;
  const double shift = den != 0 ? 0.5 * (a - c) / den : 0.0;
  return g.at(i) + shift * g.pitch;
}

// The refined position of the largest sample within +-half samples of the
// one nearest coordinate x.
inline double PeakNear(const std::vector<double>& v, const Grid1D& g, double x, int half) {
  const int guess = static_cast<int>(g.NearestIndex(x));
  int best = guess;
  for (int k = std::max(1, guess - half); k <= std::min(g.n - 2, guess + half); ++k) {
    if (v[static_cast<std::size_t>(k)] > v[static_cast<std::size_t>(best)]) best = k;
  }
  return RefineExtremum(v, best, g);
}

}  // namespace fringe::testing
