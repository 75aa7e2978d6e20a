// Pictures of phase space in the paper's style: a diverging colour map,
// positive red, negative blue, zero white (Figures 3 and 10), and the tiled
// 4D view (Figure 7).
#pragma once

#include "fringe/base/image.h"
#include "fringe/phase_space/phase_space.h"

namespace fringe {

// Display-encoded sRGB for value v in [-1, 1] (clamped): ColorBrewer RdBu,
// +1 dark red, 0 near-white, -1 dark blue.
struct DisplayRGB {
  float r, g, b;
};
DisplayRGB DivergingColour(double v);

struct PictureOptions {
  double scale = 0.0;    // |W| shown at the ends of the map (0: the maximum |W|)
  double gamma = 1.0;    // shown value sign(w) |w / scale|^gamma (< 1 lifts faint detail)
  int zoom = 1;          // each sample drawn as zoom x zoom pixels
  bool per_tile = true;  // 4D: normalise each (u, v) tile to its own maximum (paper Fig 7)
};

// W(x, u) with x to the right and u upwards.
Image PhaseSpacePicture(const PhaseSpace2D& w, const PictureOptions& options = {});

// The 4D WDF as a grid of (u, v) tiles, one per (x, y) sample (x right, y up;
// u right, v up within a tile), with a one-pixel white gutter.
Image PhaseSpaceTiles(const PhaseSpace4D& w, const PictureOptions& options = {});

}  // namespace fringe
