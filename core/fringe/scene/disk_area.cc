#include "fringe/scene/disk_area.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace fringe {
namespace {

// Antiderivative of s(x) = sqrt(r^2 - x^2) on [-r, r].
double ChordPrimitive(double x, double r) {
  x = std::clamp(x, -r, r);
  return 0.5 * (x * std::sqrt(std::max(0.0, r * r - x * x)) + r * r * std::asin(x / r));
}

// Integral over [x0, x1] of clamp(s(x), a, b), s = sqrt(r^2 - x^2) inside the
// disk and 0 outside; exact, piece by piece between the points where s crosses
// a, b or the disk's edge.
double ClampedChordIntegral(double r, double x0, double x1, double a, double b) {
  // (On the stack: a 2D disk's edge cells call this twice each.)
  std::array<double, 8> pts{x0, x1};
  std::size_t count = 2;
  auto add = [&](double x) {
    if (x > x0 && x < x1) pts[count++] = x;
  };
  add(-r);
  add(r);
  for (double c : {a, b}) {
    if (c >= 0 && c <= r) {  // c == r: s touches c at x = 0
      const double xc = std::sqrt(r * r - c * c);
      add(-xc);
      add(xc);
    }
  }
  for (std::size_t i = 1; i < count; ++i) {  // (insertion: at most 8; GCC 12 misreads std::sort's bounds here)
    for (std::size_t j = i; j > 0 && pts[j - 1] > pts[j]; --j) std::swap(pts[j - 1], pts[j]);
  }
  double total = 0;
  for (std::size_t i = 0; i + 1 < count; ++i) {
    const double p = pts[i], q = pts[i + 1];
    if (q <= p) continue;
    const double mid = 0.5 * (p + q);
    const double s = std::abs(mid) < r ? std::sqrt(r * r - mid * mid) : 0.0;
    if (s <= a) {
      total += a * (q - p);
    } else if (s >= b) {
      total += b * (q - p);
    } else {
      total += ChordPrimitive(q, r) - ChordPrimitive(p, r);
    }
  }
  return total;
}

}  // namespace

double DiskRectOverlap(double cx, double cy, double r, double x0, double x1, double y0, double y1) {
  if (r <= 0) return 0.0;
  // A cell wholly inside the disk (its farthest corner within r: the disk
  // is convex) or wholly outside it (its nearest point beyond r), as most of
  // a sampled disk's cells are.
  const double fx = std::max(std::abs(x0 - cx), std::abs(x1 - cx));
  const double fy = std::max(std::abs(y0 - cy), std::abs(y1 - cy));
  if (fx * fx + fy * fy <= r * r) return (x1 - x0) * (y1 - y0);
  const double nx = std::max({0.0, x0 - cx, cx - x1}), ny = std::max({0.0, y0 - cy, cy - y1});
  if (nx * nx + ny * ny >= r * r) return 0.0;
  x0 = std::max(x0 - cx, -r);
  x1 = std::min(x1 - cx, r);
  y0 -= cy;
  y1 -= cy;
  if (x0 >= x1 || y0 >= r || y1 <= -r) return 0.0;
  // Height of the disk column inside [y0, y1] is
  // clamp(s, y0, y1) - clamp(-s, y0, y1) = clamp(s, y0, y1) + clamp(s, -y1, -y0).
  return ClampedChordIntegral(r, x0, x1, y0, y1) + ClampedChordIntegral(r, x0, x1, -y1, -y0);
}

}  // namespace fringe
