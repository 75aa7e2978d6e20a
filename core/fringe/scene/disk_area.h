// Exact area of a disk inside an axis-aligned rectangle, for alias-safe
// (area-weighted) sampling of circular apertures.
#pragma once

namespace fringe {

// Area of {(x, y) : (x-cx)^2 + (y-cy)^2 <= r^2} inside [x0, x1] x [y0, y1] (m^2).
// REQUIRES: x0 <= x1, y0 <= y1, r >= 0.
double DiskRectOverlap(double cx, double cy, double r, double x0, double x1, double y0, double y1);

}  // namespace fringe
