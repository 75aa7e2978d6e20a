// Helpers shared by the core tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/wave/field.h"

namespace fringe::testing {

// Field f(x) sampled at the grid's points.
template <typename F>
Field1D SampleAt(const Grid1D& grid, const F& f) {
  Field1D out(grid);
  for (int i = 0; i < grid.n; ++i) out[i] = f(grid.at(i));
  return out;
}

template <typename V>
double MaxAbs(const V& v) {
  double m = 0;
  for (const auto& x : v) m = std::max(m, static_cast<double>(std::abs(x)));
  return m;
}

}  // namespace fringe::testing

#define EXPECT_STATUS_CODE(expr, code_value)               \
  do {                                                     \
    const ::fringe::Status st_ = (expr);                   \
    EXPECT_EQ(st_.code(), (code_value)) << st_.ToString(); \
  } while (0)
