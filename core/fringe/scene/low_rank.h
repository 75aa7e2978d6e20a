// Low-rank (separable) views of 2D transmittances:
//   t(x, y) ~= sum_r sigma_r a_r(x) b_r(y).
// A separable t is rank 1; a non-separable one is reduced by SVD to the
// smallest rank that meets a relative L2 tolerance.
#pragma once

#include <vector>

#include "fringe/wave/field.h"

namespace fringe {

struct LowRankField2D {
  Grid2D grid;
  std::vector<double> sigma;  // singular values, descending, > 0
  std::vector<Field1D> a;     // x factors on grid.x, unit L2 norm (sum |a|^2 = 1)
  std::vector<Field1D> b;     // y factors on grid.y, unit L2 norm
  // Relative L2 (Frobenius) error of the truncation: |t - sum| / |t|.
  double truncation_error = 0.0;

  int rank() const { return static_cast<int>(sigma.size()); }
  Field2D ToField() const;  // the sum, sampled on grid
};

// The exact rank-1 form a(x) b(y) (factors normalised, sigma carries the scale).
LowRankField2D SeparableProduct(const Field1D& a, const Field1D& b);

// Truncated SVD of samples: keeps the fewest terms whose discarded energy is at
// most relative_tolerance^2 of the total, and at most max_rank terms.
LowRankField2D LowRankApproximation(const Field2D& t, double relative_tolerance, int max_rank);

}  // namespace fringe
