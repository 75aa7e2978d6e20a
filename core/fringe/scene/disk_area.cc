#include "fringe/scene/disk_area.h"

#include <algorithm>
#include <cmath>
#include <vector>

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
  std::vector<double> pts = {x0, x1};
  auto add = [&](double x) {
    if (x > x0 && x < x1) pts.push_back(x);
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
  std::sort(pts.begin(), pts.end());
  double total = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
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
