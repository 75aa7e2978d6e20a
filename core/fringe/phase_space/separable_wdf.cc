#include "fringe/phase_space/separable_wdf.h"

#include <string>

namespace fringe {
namespace {

CrossPhaseSpace2D AsCross(const PhaseSpace2D& w) {
  CrossPhaseSpace2D c(w.x, w.u);
  for (std::size_t i = 0; i < w.values.size(); ++i) c.values[i] = w.values[i];
  return c;
}

}  // namespace

double SeparableWdf::At(int ix, int iy, int ku, int kv) const {
  double s = 0;
  for (const Term& t : terms) s += t.coefficient * (t.wx.at(ix, ku) * t.wy.at(iy, kv)).real();
  return s;
}

std::int64_t SeparableWdf::Bytes() const {
  std::int64_t b = 0;
  for (const Term& t : terms) {
    b += static_cast<std::int64_t>((t.wx.values.size() + t.wy.values.size()) * sizeof(Complex));
  }
  return b;
}

StatusOr<PhaseSpace4D> SeparableWdf::Materialize(std::int64_t max_bytes) const {
  const std::int64_t bytes = PhaseSpace4D::BytesFor(xy, uv);
  if (bytes > max_bytes) {
    return ResourceExhaustedError("materialising the 4D WDF needs " + std::to_string(bytes) +
                                  " bytes, limit " + std::to_string(max_bytes));
  }
  PhaseSpace4D w(xy, uv);
  for (int iy = 0; iy < xy.y.n; ++iy)
    for (int ix = 0; ix < xy.x.n; ++ix)
      for (int kv = 0; kv < uv.y.n; ++kv)
        for (int ku = 0; ku < uv.x.n; ++ku) w.at(ix, iy, ku, kv) = At(ix, iy, ku, kv);
  return w;
}

SeparableWdf WdfOfLowRank(const LowRankField2D& t, const WdfOptions& options) {
  SeparableWdf out;
  out.xy = t.grid;
  out.uv = Grid2D{WdfFrequencyGrid(t.grid.x), WdfFrequencyGrid(t.grid.y)};
  for (int r = 0; r < t.rank(); ++r) {
    const auto ur = static_cast<std::size_t>(r);
    for (int s = r; s < t.rank(); ++s) {
      const auto us = static_cast<std::size_t>(s);
      SeparableWdf::Term term;
      term.coefficient = t.sigma[ur] * t.sigma[us] * (r == s ? 1.0 : 2.0);
      if (r == s) {
        term.wx = AsCross(Wdf(t.a[ur], options));
        term.wy = AsCross(Wdf(t.b[ur], options));
      } else {
        // Same grids by construction, so these cannot fail.
        term.wx = std::move(CrossWdf(t.a[ur], t.a[us], options)).value();
        term.wy = std::move(CrossWdf(t.b[ur], t.b[us], options)).value();
      }
      out.terms.push_back(std::move(term));
    }
  }
  return out;
}

}  // namespace fringe
