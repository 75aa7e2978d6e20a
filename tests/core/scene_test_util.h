// Helpers for the whole-scene tests.
#pragma once

#include <utility>

#include "fringe/render/render.h"

namespace fringe::testing {

// A scene of `g` at `z` on `sensor` in one wavelength, 550 nm.
inline SceneDesc Scene(GratingDesc g, double z, SensorDesc sensor) {
  SceneDesc s;
  s.grating = std::move(g);
  s.distance = z;
  s.sensor = sensor;
  s.spectrum = WavelengthList{{550e-9}, {}};
  return s;
}

}  // namespace fringe::testing
