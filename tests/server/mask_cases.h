// Image masks against their built-in twins, for every door (gRPC, HTTP, the
// CLI): each case is a PNG mask drawn from a built-in grating kind (8 or 16
// bits, grey or RGBA; amplitude, phase or both) and that kind's own scene.
// The two describe the same t(x, y) cell for cell, so they must render alike
// within the scene's tolerance. The PNGs come from png_writer.h.
#pragma once

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "fringe/v1/fringe.pb.h"
#include "json.h"
#include "png_writer.h"

namespace fringe::testing {

struct MaskCase {
  std::string name;
  std::string amplitude_png, phase_png;  // empty: not given
  v1::Scene mask;                        // grating.image carrying the PNG bytes
  v1::Scene twin;                        // the same t(x, y) by a built-in kind
};

// The scene around a grating: FRESNEL at 1 cm onto a 1 mm, 64 x 64 sensor.
inline v1::Scene SceneAround(const std::string& grating_json) {
  v1::Scene s;
  (void)v1::ParseJson(R"({"grating": )" + grating_json + R"(, "distance": 0.01,
      "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 64, "pixelsY": 64},
      "method": "FRESNEL", "tolerance": 0.01})",
                      &s);
  return s;
}

// A double as JSON, to the last bit.
inline std::string Exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

inline std::vector<MaskCase> MaskCases() {
  constexpr double kPitch = 5e-6;  // m per mask pixel
  constexpr int kN = 64;           // mask pixels per side
  // A centred square of 32 pixels (160 um), pixel (x, y).
  const auto square = [](int x, int y) { return x >= 16 && x < 48 && y >= 16 && y < 48; };
  // A binary phase grating's raised strips (period 8 pixels = 40 um, duty
  // 0.5), centred on x = k period as the built-in draws them.
  const auto strip = [](int x) {
    const double xi = (x - kN / 2 + 0.5) / 8.0;
    const double f = xi - std::floor(xi);
    return f < 0.25 || f >= 0.75;
  };
  // MURA of prime 13 (4k + 1), the standard construction, 4 pixels a cell;
  // cell row j counts up from the bottom, image rows down from the top.
  constexpr int kP = 13, kCell = 4;
  std::vector<int> residue(kP, -1);
  for (int k = 1; k < kP; ++k) residue[(k * k) % kP] = 1;
  const auto mura = [residue](int x, int y) {
    const int i = x / kCell, j = kP - 1 - y / kCell;
    if (i == 0) return false;
    if (j == 0) return true;
    return residue[i] * residue[j] == 1;
  };
  const double pi = std::numbers::pi;

  std::vector<MaskCase> cases;
  const auto add = [&](std::string name, std::string amplitude, std::string phase,
                       const std::string& twin_json) {
    MaskCase c{std::move(name), std::move(amplitude), std::move(phase), {}, SceneAround(twin_json)};
    c.mask = c.twin;
    v1::ImageMask* m = c.mask.mutable_grating()->mutable_image();
    m->set_amplitude(c.amplitude_png);
    m->set_phase(c.phase_png);
    m->set_pixel_pitch(kPitch);
    cases.push_back(std::move(c));
  };
  add("square, amplitude, 8-bit grey",
      EncodePng(kN, kN, 1, 8, [&](int x, int y, int) { return square(x, y) ? 1.0 : 0.0; }), "",
      R"({"rectAperture": {"width": 160e-6, "height": 160e-6}})");
  // RGBA with alpha 0.25: the colour is taken as stored, not times alpha.
  add("MURA 13, amplitude, 16-bit RGBA",
      EncodePng(kP * kCell, kP * kCell, 4, 16,
                [&](int x, int y, int c) { return c == 3       ? 0.25
                                                  : mura(x, y) ? 1.0
                                                               : 0.0; }),
      "", R"({"codedAperture": {"pattern": "MURA", "cellSize": 20e-6, "cells": 13}})");
  // Phase 32768 / 65535 of a turn: the twin's depth is exactly that.
  add("phase grating, phase, 16-bit grey", "",
      EncodePng(kN, kN, 1, 16, [&](int x, int, int) { return strip(x) ? 32768.0 / 65535 : 0.0; }),
      R"({"phaseGrating": {"period": 40e-6, "profile": "BINARY", "phaseDepth": )" +
          Exact(2 * pi * 32768 / 65535) +
          R"(, "designWavelength": 550e-9, "width": 320e-6, "height": 320e-6}})");
  add("square phase grating, amplitude and phase, 8-bit RGBA",
      EncodePng(kN, kN, 4, 8,
                [&](int x, int y, int c) { return c == 3         ? 0.5
                                                  : square(x, y) ? 1.0
                                                                 : 0.0; }),
      EncodePng(kN, kN, 4, 8,
                [&](int x, int, int c) { return c == 3     ? 1.0
                                                : strip(x) ? 128.0 / 255
                                                           : 0.0; }),
      R"({"phaseGrating": {"period": 40e-6, "profile": "BINARY", "phaseDepth": )" +
          Exact(2 * pi * 128 / 255) +
          R"(, "designWavelength": 550e-9, "width": 160e-6, "height": 160e-6}})");
  return cases;
}

// ||a - b|| / ||b||; 1 when the sizes differ.
inline double RelativeL2(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size() || b.empty()) return 1;
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    den += static_cast<double>(b[i]) * b[i];
  }
  return den > 0 ? std::sqrt(num / den) : 1;
}

}  // namespace fringe::testing
