#include "fringe/phase_space/phase_space_picture.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace fringe {
namespace {

// ColorBrewer RdBu (11 classes), from +1 (index 0) to -1 (index 10).
constexpr std::array<std::array<int, 3>, 11> kRdBu = {{{103, 0, 31},
                                                       {178, 24, 43},
                                                       {214, 96, 77},
                                                       {244, 165, 130},
                                                       {253, 219, 199},
                                                       {247, 247, 247},
                                                       {209, 229, 240},
                                                       {146, 197, 222},
                                                       {67, 147, 195},
                                                       {33, 102, 172},
                                                       {5, 48, 97}}};

}  // namespace

DisplayRGB DivergingColour(double v) {
  if (!std::isfinite(v)) v = 0;
  const double pos = (1.0 - std::clamp(v, -1.0, 1.0)) * 0.5 * (kRdBu.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(pos), kRdBu.size() - 2);
  const double f = pos - static_cast<double>(i);
  auto mix = [&](int c) {
    return static_cast<float>((kRdBu[i][c] * (1 - f) + kRdBu[i + 1][c] * f) / 255.0);
  };
  return DisplayRGB{mix(0), mix(1), mix(2)};
}

namespace {

template <typename Values>
double MaxAbs(const Values& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// A z x z block at (x, y).
void Fill(Image& img, int x, int y, int z, DisplayRGB c) {
  for (int dy = 0; dy < z; ++dy) {
    for (int dx = 0; dx < z; ++dx) {
      img.at(x + dx, y + dy, 0) = c.r;
      img.at(x + dx, y + dy, 1) = c.g;
      img.at(x + dx, y + dy, 2) = c.b;
    }
  }
}

// The colour of value v on a +-scale map with the given gamma.
DisplayRGB Shade(double v, double scale, double gamma) {
  if (!(scale > 0)) return DivergingColour(0);
  const double r = v / scale;
  return DivergingColour(std::copysign(std::pow(std::min(1.0, std::abs(r)), gamma), r));
}

}  // namespace

Image PhaseSpacePicture(const PhaseSpace2D& w, const PictureOptions& options) {
  const double scale = options.scale > 0 ? options.scale : MaxAbs(w.values);
  const int z = std::max(1, options.zoom);
  Image img(w.x.n * z, w.u.n * z, {"R", "G", "B"}, ImageEncoding::kDisplay);
  for (int ku = 0; ku < w.u.n; ++ku) {
    const int row = (w.u.n - 1 - ku) * z;  // u up
    for (int ix = 0; ix < w.x.n; ++ix)
      Fill(img, ix * z, row, z, Shade(w.at(ix, ku), scale, options.gamma));
  }
  return img;
}

Image PhaseSpaceTiles(const PhaseSpace4D& w, const PictureOptions& options) {
  const int nu = w.uv.x.n, nv = w.uv.y.n, nx = w.xy.x.n, ny = w.xy.y.n;
  const int z = std::max(1, options.zoom);
  const int tw = nu * z + 1, th = nv * z + 1;  // tile plus gutter
  const double global = options.scale > 0 ? options.scale : MaxAbs(w.values);
  Image img(nx * tw + 1, ny * th + 1, {"R", "G", "B"}, ImageEncoding::kDisplay);
  std::fill(img.pixels.begin(), img.pixels.end(), 1.0f);
  for (int iy = 0; iy < ny; ++iy) {
    const int top = (ny - 1 - iy) * th + 1;  // y up
    for (int ix = 0; ix < nx; ++ix) {
      const int left = ix * tw + 1;
      double scale = global;
      if (options.per_tile && options.scale <= 0) {
        // Each tile to its own maximum, but tiles below 1e-3 of the global
        // one stay faint: where the beam has no light, a tile holds only the
        // round-off and truncation of its short lag window.
        scale = 1e-3 * global;
        for (int kv = 0; kv < nv; ++kv)
          for (int ku = 0; ku < nu; ++ku) scale = std::max(scale, std::abs(w.at(ix, iy, ku, kv)));
      }
      for (int kv = 0; kv < nv; ++kv) {
        for (int ku = 0; ku < nu; ++ku) {
          Fill(img, left + ku * z, top + (nv - 1 - kv) * z, z,
               Shade(w.at(ix, iy, ku, kv), scale, options.gamma));
        }
      }
    }
  }
  return img;
}

}  // namespace fringe
