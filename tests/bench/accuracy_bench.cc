// Speed against accuracy (issue 6, first slice): 1D scenes across regimes,
// every applicable method and AUTO, each timed (median of repeats) and
// measured against a reference (RAYLEIGH_SOMMERFELD, exact scalar 1D, with
// its convergence checked against ANGULAR_SPECTRUM), after one untimed
// warm-up run (FFT plans are per process). Writes a CSV that
// tests/bench/accuracy_report.py turns into charts and a Markdown report.
// Usage: fringe-bench-accuracy --out FILE.csv [--quick] [--repeats N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "fringe/render.h"

namespace {

using namespace fringe;

struct Case {
  std::string scene;  // name
  std::string regime;
  double fresnel_number = 0;
  double angle_deg = 0;  // the main diffracted direction
  SceneDesc desc;
};

SceneDesc Line(GratingDesc g, double z, double width, int pixels, SpectrumDesc spectrum) {
  SceneDesc s;
  s.grating = std::move(g);
  s.distance = z;
  s.sensor = {.width = width, .pixels_x = pixels};
  s.spectrum = std::move(spectrum);
  return s;
}

std::vector<Case> Cases(bool quick) {
  const double lambda = 550e-9;
  const WavelengthList mono{{lambda}, {}};
  std::vector<Case> out;
  // A slit across Fresnel numbers N = w^2 / (4 lambda z).
  for (double n : quick ? std::vector<double>{1} : std::vector<double>{0.1, 0.5, 1, 5, 10, 50}) {
    const double w = 100e-6, z = w * w / (4 * lambda * n);
    const double span = 1.5 * w + 6 * lambda * z / w;
    out.push_back({"slit N=" + std::to_string(n).substr(0, 4), "fresnel number", n,
                   lambda / w * 180 / M_PI, Line(Slit{w}, z, span, 512, mono)});
  }
  if (quick) return out;
  out.push_back({"young double slit", "interference", 10e-6 * 10e-6 / (4 * lambda * 5e-3),
                 lambda / 50e-6 * 180 / M_PI,
                 Line(DoubleSlit{10e-6, 50e-6}, 5e-3, 0.8e-3, 400, mono)});
  // Amplitude gratings with first orders from 8 to 33 degrees.
  for (double period : {4e-6, 2e-6, 1.0e-6}) {
    const double a = std::asin(lambda / period) * 180 / M_PI;
    out.push_back(
        {"grating d=" + std::to_string(period * 1e6).substr(0, 3) + "um", "angle",
         20e-6 * 20e-6 / (lambda * 100e-6), a,
         Line(AmplitudeGrating{.period = period, .width = 40e-6}, 100e-6, 200e-6, 400, mono)});
  }
  out.push_back({"phase grating pi", "phase", 0, lambda / 10e-6 * 180 / M_PI,
                 Line(PhaseGrating{.period = 10e-6, .phase_depth = M_PI, .width = 200e-6}, 5e-3,
                      1.2e-3, 400, mono)});
  {
    SceneDesc s = Line(AmplitudeGrating{.period = 20e-6, .width = 0.2e-3},
                       2 * 20e-6 * 20e-6 / lambda, 100e-6, 200, mono);
    out.push_back({"talbot", "talbot", 0, lambda / 20e-6 * 180 / M_PI, s});
  }
  {
    SceneDesc s = Line(DoubleSlit{20e-6, 100e-6}, 0.05, 1.2e-3, 301, mono);
    s.source = PointSource{0, 0, 0.2};
    out.push_back({"point source", "source", 0, 0, s});
    s.source = ExtendedSource{1e-3, 0.2};
    out.push_back({"extended source", "source", 0, 0, s});
  }
  out.push_back({"white light grating 30", "colour", 0, lambda / 10e-6 * 180 / M_PI,
                 Line(AmplitudeGrating{.period = 10e-6, .width = 100e-6}, 20e-3, 3.2e-3, 800,
                      Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30})});
  return out;
}

double RelativeL2(const std::vector<float>& a, const std::vector<float>& b) {
  double d = 0, n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    n += double(b[i]) * b[i];
  }
  return n > 0 ? std::sqrt(d / n) : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path;
  bool quick = false;
  int repeats = 3;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out_path = argv[++i];
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: fringe-bench-accuracy --out FILE.csv [--quick] [--repeats N]\n");
      return 2;
    }
  }
  if (out_path.empty()) {
    std::fprintf(stderr, "fringe-bench-accuracy: --out FILE.csv is required\n");
    return 2;
  }
  std::ofstream csv(out_path);
  csv << "scene,regime,fresnel_number,angle_deg,method,chosen,median_ms,rel_l2_error,"
         "reference_convergence,status,warnings\n";
  const Method methods[] = {
      Method::kWdf,        Method::kFresnel, Method::kAngularSpectrum, Method::kRayleighSommerfeld,
      Method::kFraunhofer, Method::kAuto};
  for (Case& c : Cases(quick)) {
    SceneDesc ref_scene = c.desc;
    ref_scene.method = Method::kRayleighSommerfeld;
    auto ref = RenderScene(ref_scene);
    ref_scene.method = Method::kAngularSpectrum;
    auto check = RenderScene(ref_scene);
    if (!ref.ok() || !check.ok()) {
      std::fprintf(stderr, "%s: no reference (%s)\n", c.scene.c_str(),
                   (!ref.ok() ? ref.status() : check.status()).ToString().c_str());
      continue;
    }
    const double convergence = RelativeL2(check->pixels, ref->pixels);
    for (Method m : methods) {
      SceneDesc s = c.desc;
      s.method = m;
      std::vector<double> times;
      StatusOr<RenderedImage> img = RenderScene(s);  // warm: FFT plans, caches
      for (int r = 0; r < repeats && img.ok(); ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        img = RenderScene(s);
        times.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        if (!img.ok()) break;
      }
      std::sort(times.begin(), times.end());
      std::string warnings;
      if (img.ok()) {
        for (const Warning& w : img->diagnostics.warnings) {
          if (!warnings.empty()) warnings += ";";
          warnings += WarningCodeName(w.code);
        }
      }
      char line[512];
      std::snprintf(line, sizeof line, "\"%s\",%s,%.4g,%.3g,%s,%s,%.4g,%.4g,%.3g,%s,%s\n",
                    c.scene.c_str(), c.regime.c_str(), c.fresnel_number, c.angle_deg, MethodName(m),
                    img.ok() ? MethodName(img->diagnostics.method) : "",
                    img.ok() ? times[times.size() / 2] : 0.0,
                    img.ok() ? RelativeL2(img->pixels, ref->pixels) : -1.0, convergence,
                    img.ok() ? "OK" : StatusCodeName(img.status().code()), warnings.c_str());
      csv << line;
      std::fputs(line, stdout);
    }
  }
  return csv ? 0 : 1;
}
