// The relative L2 distance of two sampled signals (images, lines, binned
// rays), the error measure every estimate in the library is stated in.
#pragma once

#include <cmath>
#include <vector>

namespace fringe {

// ||a - reference|| / ||reference|| over two images' pixels (0 for two zero
// images, infinity against a zero reference).
template <typename A, typename B>
double RelativeL2(const std::vector<A>& a, const std::vector<B>& reference) {
  double d = 0, n = 0;
  for (std::size_t i = 0; i < a.size() && i < reference.size(); ++i) {
    const double diff = static_cast<double>(a[i]) - static_cast<double>(reference[i]);
    d += diff * diff;
    n += static_cast<double>(reference[i]) * static_cast<double>(reference[i]);
  }
  return n > 0 ? std::sqrt(d / n) : (d > 0 ? HUGE_VAL : 0.0);
}

}  // namespace fringe
