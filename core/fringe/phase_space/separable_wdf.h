// The 4D WDF of a low-rank transmittance without building a 4D array:
//   W(x, y, u, v) = sum_{r,s} sigma_r sigma_s W_{a_r a_s}(x, u) W_{b_r b_s}(y, v)
// stored as r(r+1)/2 terms (pairs r < s folded with W_{a_s a_r} = conj W_{a_r a_s}):
//   W = sum_j Re(coefficient_j * wx_j(x, u) * wy_j(y, v)).
// A separable (rank-1) t is one term, W_a(x, u) W_b(y, v).
#pragma once

#include <cstdint>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/phase_space/phase_space.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/scene/low_rank.h"

namespace fringe {

struct SeparableWdf {
  struct Term {
    double coefficient = 0;  // sigma_r sigma_s, doubled for r < s
    CrossPhaseSpace2D wx;    // W_{a_r a_s}(x, u)
    CrossPhaseSpace2D wy;    // W_{b_r b_s}(y, v)
  };
  Grid2D xy;  // spatial grid
  Grid2D uv;  // frequency grid
  std::vector<Term> terms;

  double At(int ix, int iy, int ku, int kv) const;
  // Bytes held by the terms (compare PhaseSpace4D::BytesFor).
  std::int64_t Bytes() const;
  // The full 4D array, for small cases and tests.
  // Error: RESOURCE_EXHAUSTED above max_bytes.
  StatusOr<PhaseSpace4D> Materialize(std::int64_t max_bytes) const;
};

SeparableWdf WdfOfLowRank(const LowRankField2D& t, const WdfOptions& options = {});

}  // namespace fringe
