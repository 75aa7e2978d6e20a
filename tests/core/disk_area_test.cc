#include "fringe/scene/disk_area.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

// Midpoint-rule reference on a fine grid.
double Reference(double cx, double cy, double r, double x0, double x1, double y0, double y1) {
  const int n = 1500;
  const double dx = (x1 - x0) / n, dy = (y1 - y0) / n;
  long inside = 0;
  for (int j = 0; j < n; ++j) {
    const double y = y0 + (j + 0.5) * dy - cy;
    for (int i = 0; i < n; ++i) {
      const double x = x0 + (i + 0.5) * dx - cx;
      inside += x * x + y * y <= r * r;
    }
  }
  return inside * dx * dy;
}

TEST(DiskRectOverlap, WholeHalfAndQuarterDisks) {
  EXPECT_NEAR(DiskRectOverlap(0, 0, 1, -2, 2, -2, 2), kPi, 1e-14);
  EXPECT_NEAR(DiskRectOverlap(0, 0, 1, 0, 2, -2, 2), kPi / 2, 1e-14);
  EXPECT_NEAR(DiskRectOverlap(0, 0, 1, 0, 2, 0, 2), kPi / 4, 1e-14);
  EXPECT_NEAR(DiskRectOverlap(0.3, -0.2, 1, -0.7, 1.3, -0.2, 0.8), kPi / 2,
              1e-14);  // top edge at y = r
  EXPECT_NEAR(DiskRectOverlap(0.3, -0.2, 1, 0.3, 1.3, -0.2, 0.8), kPi / 4, 1e-14);
  EXPECT_EQ(DiskRectOverlap(0, 0, 1, 1.5, 2, 0, 1), 0.0);
  EXPECT_NEAR(DiskRectOverlap(0, 0, 1, -0.1, 0.1, -0.1, 0.1), 0.04, 1e-15);  // inside
}

TEST(DiskRectOverlap, MatchesFineReferenceOnEdgeCells) {
  const double r = 1.0;
  for (double x0 : {-1.05, -0.6, 0.2, 0.85}) {
    for (double y0 : {-1.02, -0.3, 0.55, 0.9}) {
      const double x1 = x0 + 0.23, y1 = y0 + 0.17;
      EXPECT_NEAR(DiskRectOverlap(0, 0, r, x0, x1, y0, y1), Reference(0, 0, r, x0, x1, y0, y1),
                  2e-5)
          << x0 << "," << y0;
    }
  }
}

TEST(DiskRectOverlap, IsAdditiveOverSplitCells) {
  const double whole = DiskRectOverlap(0.1, 0.2, 0.7, -0.4, 0.9, -0.3, 0.95);
  const double left = DiskRectOverlap(0.1, 0.2, 0.7, -0.4, 0.33, -0.3, 0.95);
  const double right = DiskRectOverlap(0.1, 0.2, 0.7, 0.33, 0.9, -0.3, 0.95);
  EXPECT_NEAR(whole, left + right, 1e-15);
}

// Cells wholly inside or outside the disk skip the chord integrals: split
// an edge cell so that one part takes that shortcut and the other does not,
// and the parts still sum to the whole.
TEST(DiskRectOverlap, WholeCellsAgreeWithTheIntegralBesideThem) {
  const double r = 1.0;
  // [0.5, 0.55] x [0.5, 0.8] lies inside (farthest corner at r^2 0.9425 < 1).
  EXPECT_NEAR(DiskRectOverlap(0, 0, r, 0.5, 0.55, 0.5, 0.8), 0.05 * 0.3, 1e-16);
  EXPECT_NEAR(DiskRectOverlap(0, 0, r, 0.5, 0.75, 0.5, 0.8),
              DiskRectOverlap(0, 0, r, 0.5, 0.55, 0.5, 0.8) +
                  DiskRectOverlap(0, 0, r, 0.55, 0.75, 0.5, 0.8),
              1e-15);
  // [0.85, 0.9] x [0.6, 0.9] lies outside (nearest corner at r^2 1.0825 > 1).
  EXPECT_EQ(DiskRectOverlap(0, 0, r, 0.85, 0.9, 0.6, 0.9), 0.0);
  EXPECT_NEAR(DiskRectOverlap(0, 0, r, 0.6, 0.9, 0.6, 0.9),
              DiskRectOverlap(0, 0, r, 0.6, 0.85, 0.6, 0.9), 1e-15);
  EXPECT_NEAR(DiskRectOverlap(0, 0, r, 0.6, 0.9, 0.6, 0.9), Reference(0, 0, r, 0.6, 0.9, 0.6, 0.9),
              2e-5);
  // Off centre, and a cell whose nearest point is an edge, not a corner.
  EXPECT_EQ(DiskRectOverlap(0.2, -0.1, 0.5, 0.1, 0.3, 0.41, 0.5), 0.0);
  EXPECT_NEAR(DiskRectOverlap(0.2, -0.1, 0.5, 0.1, 0.3, 0.1, 0.3), 0.04, 1e-16);
}

}  // namespace
}  // namespace fringe
