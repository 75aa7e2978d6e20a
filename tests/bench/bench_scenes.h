// The accuracy bench's scenes across the regimes (accuracy_bench.cc), shared
// with the plan bench (plan_bench.cc): each a name, its regime, and the scene.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "fringe/render/render.h"
#include "fringe/wave/closed_forms.h"

namespace fringe::bench {

constexpr double kLambda = 550e-9;

struct Case {
  std::string scene;  // name
  std::string regime;
  double fresnel_number = 0;
  double angle_deg = 0;  // the main diffracted direction
  SceneDesc desc;
  std::optional<double> closed_form;  // the one pixel's exact intensity, where known
};

inline std::string Short(double v, int digits = 4) { return std::to_string(v).substr(0, digits); }

inline SceneDesc Line(GratingDesc g, double z, double width, int pixels, SpectrumDesc spectrum) {
  SceneDesc s;
  s.grating = std::move(g);
  s.distance = z;
  s.sensor = {.width = width, .pixels_x = pixels};
  s.spectrum = std::move(spectrum);
  return s;
}

inline SceneDesc Square(GratingDesc g, double z, double width, int pixels) {
  SceneDesc s = Line(std::move(g), z, width, pixels, WavelengthList{{kLambda}, {}});
  s.sensor.height = width;
  s.sensor.pixels_y = pixels;
  return s;
}

inline std::vector<Case> Cases(bool quick) {
  const WavelengthList mono{{kLambda}, {}};
  std::vector<Case> out;
  // A slit across Fresnel numbers N = w^2 / (4 lambda z).
  for (double n : quick ? std::vector<double>{1} : std::vector<double>{0.1, 0.5, 1, 5, 10, 50}) {
    const double w = 100e-6, z = w * w / (4 * kLambda * n);
    const double span = 1.5 * w + 6 * kLambda * z / w;
    out.push_back({"slit N=" + Short(n), "fresnel number", n, kLambda / w * 180 / M_PI,
                   Line(Slit{w}, z, span, 512, mono)});
  }
  if (quick) {
    // One 2D scene against its closed form (a disk on axis at N = 4).
    const double a = 10e-6, z = a * a / (kLambda * 4);
    out.push_back({"disk on axis N=4.00", "closed form", 4, std::atan(a / z) * 180 / M_PI,
                   Square(CircularAperture{2 * a}, z, kLambda / 16, 1),
                   CircularOnAxisExact(a, kLambda, z)});
    return out;
  }
  // Issue 16's rows: the slit's sensor widened at a fixed pixel count (the
  // WDF's band sized by the light, not the sensor), and the slit from 1 mm
  // to 1 m.
  for (double k : {1.0, 10.0, 100.0}) {
    const double w = 100e-6, z = 5e-3;
    out.push_back({"slit sensor " +
                       Short(k, k < 10    ? 1
                                : k < 100 ? 2
                                          : 3) +
                       "x",
                   "sensor width", w * w / (4 * kLambda * z),
                   std::atan(0.5 * k * w / z) * 180 / M_PI, Line(Slit{w}, z, k * w, 512, mono)});
  }
  const std::pair<double, const char*> distances[] = {
      {1e-3, "1mm"}, {1e-2, "1cm"}, {0.1, "10cm"}, {1.0, "1m"}};
  for (const auto& [z, name] : distances) {
    const double w = 100e-6, span = 1.5 * w + 6 * kLambda * z / w;
    out.push_back({std::string("slit z=") + name, "distance", w * w / (4 * kLambda * z),
                   kLambda / w * 180 / M_PI, Line(Slit{w}, z, span, 512, mono)});
  }
  // Young's double slit at three sensor resolutions.
  for (int pixels : {128, 400, 1600}) {
    out.push_back({"young double slit " + std::to_string(pixels) + "px", "resolution",
                   10e-6 * 10e-6 / (4 * kLambda * 5e-3), kLambda / 50e-6 * 180 / M_PI,
                   Line(DoubleSlit{10e-6, 50e-6}, 5e-3, 0.8e-3, pixels, mono)});
  }
  // Amplitude gratings with first orders from 8 to 33 degrees.
  for (double period : {4e-6, 2e-6, 1.0e-6}) {
    const double a = std::asin(kLambda / period) * 180 / M_PI;
    out.push_back(
        {"grating d=" + Short(period * 1e6, 3) + "um", "angle", 20e-6 * 20e-6 / (kLambda * 100e-6),
         a, Line(AmplitudeGrating{.period = period, .width = 40e-6}, 100e-6, 200e-6, 400, mono)});
  }
  out.push_back({"phase grating pi", "phase", 0, kLambda / 10e-6 * 180 / M_PI,
                 Line(PhaseGrating{.period = 10e-6, .phase_depth = M_PI, .width = 200e-6}, 5e-3,
                      1.2e-3, 400, mono)});
  {
    SceneDesc s = Line(AmplitudeGrating{.period = 20e-6, .width = 0.2e-3},
                       2 * 20e-6 * 20e-6 / kLambda, 100e-6, 200, mono);
    out.push_back({"talbot", "talbot", 0, kLambda / 20e-6 * 180 / M_PI, s});
  }
  {
    SceneDesc s = Line(DoubleSlit{20e-6, 100e-6}, 0.05, 1.2e-3, 301, mono);
    s.source = PointSource{0, 0, 0.2};
    out.push_back({"point source", "source", 0, 0, s});
    s.source = ExtendedSource{1e-3, 0.2};
    out.push_back({"extended source", "source", 0, 0, s});
    // Wider disks: about 30, 100 and 300 of FRESNEL's line sources.
    s.sensor.width = 1.3e-3;
    for (double d : {15e-3, 45e-3, 140e-3}) {
      s.source = ExtendedSource{d, 0.2};
      out.push_back(
          {"extended source " + Short(d * 1e3, d < 0.1 ? 2 : 3) + "mm", "source", 0, 0, s});
    }
  }
  out.push_back({"white light grating 30", "colour", 0, kLambda / 10e-6 * 180 / M_PI,
                 Line(AmplitudeGrating{.period = 10e-6, .width = 100e-6}, 20e-3, 3.2e-3, 800,
                      Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30})});
  // 2D: a separable rectangle (two line renders for the paraxial methods), a
  // disk and Young's pinholes (non-separable: 2D solvers, low-rank WDF).
  // The rectangle across Fresnel numbers N = w^2 / (4 lambda z) of its width.
  for (double n : {0.5, 2.0, 10.0}) {
    const double w = 60e-6, z = w * w / (4 * kLambda * n);
    out.push_back({"rect 2D N=" + Short(n), "fresnel number 2D", n, kLambda / 40e-6 * 180 / M_PI,
                   Square(RectAperture{w, 40e-6}, z, 1.5 * w + 6 * kLambda * z / 40e-6, 64)});
  }
  out.push_back({"disk 2D", "2d", 50e-6 * 50e-6 / (4 * kLambda * 2e-3),
                 1.22 * kLambda / 50e-6 * 180 / M_PI,
                 Square(CircularAperture{50e-6}, 2e-3, 240e-6, 64)});
  out.push_back({"young pinholes 2D", "2d", 0, kLambda / 60e-6 * 180 / M_PI,
                 Square(Pinholes{20e-6, {{-30e-6, 0}, {30e-6, 0}}}, 5e-3, 400e-6, 64)});
  // A disk on axis against the exact closed form, where Fresnel's
  // 4 sin^2(pi N / 2) departs from it (N = a^2 / (lambda z)).
  for (double n : {1.0, 4.0, 10.0}) {
    const double a = 10e-6, z = a * a / (kLambda * n);
    SceneDesc s = Square(CircularAperture{2 * a}, z, kLambda / 16, 1);
    out.push_back({"disk on axis N=" + Short(n), "closed form", n, std::atan(a / z) * 180 / M_PI, s,
                   CircularOnAxisExact(a, kLambda, z)});
  }
  return out;
}

}  // namespace fringe::bench
