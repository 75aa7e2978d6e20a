// The optical regime of a scene: SCENE.md's Fresnel number N = D^2 / (4
// lambda L) and the largest angle present, defined once, from the light
// that reaches the sensor, and reported by every method alike (they had
// each taken their own: Figure 8 far was N = 0.227 by FRESNEL and 0.275 by
// ANGULAR_SPECTRUM, the rotating beam 15.8 against 2.77).
//   D       the width of the light leaving the grating along its wider axis:
//           the grating's extent, or a beam's 1/e^2 width where narrower
//           (illumination.h); an unbounded periodic axis, its period;
//   lambda  the shortest wavelength rendered;
//   L       the distance; behind elements the system's: N = |a| D^2 /
//           (4 lambda |b|) of its ray matrix [a b; c d] (free space: a = 1,
//           b = L; at a focus a = 0, the far field; at an image b = 0, N is
//           infinite: geometric optics).
// The angle: the steepest straight ray from the light's extent to the
// sensor's (through the system: its slope leaving the grating or arriving),
// combined over both axes; along an axis where the light is uniform, the
// source's own direction; along an unbounded periodic axis, the steepest
// propagating order.
#pragma once

#include "fringe/wave/ray_matrix.h"

namespace fringe {

// The light leaving the grating along one axis.
struct AxisLight {
  double half_width = 0;   // m, the light's (kUnbounded: uniform or periodic)
  double period = 0;       // m, an unbounded periodic grating's (0: none)
  double tilt_sine = 0;    // the incident direction's sine along the axis
  double spread_sine = 0;  // what the grating diffracts: lambda_max / its smallest feature
  double sensor_lo = 0, sensor_hi = 0;  // m, the sensor's extent along the axis
};

struct Regime {
  double fresnel_number = 0;  // see above (infinite at an image)
  double max_angle = 0;       // rad
};

Regime RegimeOf(const AxisLight& x, const AxisLight& y, double lambda_min, double lambda_max,
                const RayMatrix& system);

}  // namespace fringe
