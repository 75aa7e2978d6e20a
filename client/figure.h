// Figures people look at: a carpet (a sweep's planes as rows) drawn with
// both axes ticked and labelled in display units and a colour bar, as a
// display-encoded RGB image for PNG. Text is drawn with DejaVu Sans
// (Debian's fonts-dejavu-core, installed by deploy/install-deps.sh); where
// the font cannot be found the figure keeps its ticks without numbers.
#pragma once

#include <string>

#include "fringe/base/image.h"

namespace fringe {

struct FigureAxis {
  std::string label;  // e.g. "x (mm)"
  double first = 0;   // the value at the first sample's centre, in display units
  double last = 0;    // at the last sample's
};

// `carpet`: one channel (drawn with the viridis colour map, 0 to its
// maximum) or RGB (linear sRGB, scaled to its peak). x runs along its
// columns, y down its rows (row 0 at the top).
Image CarpetFigure(const Image& carpet, const FigureAxis& x, const FigureAxis& y,
                   const std::string& value_label);

// Tick values between a and b (either order): 1, 2 or 5 times a power of
// ten apart, about `target` of them.
std::vector<double> NiceTicks(double a, double b, int target = 6);

}  // namespace fringe
