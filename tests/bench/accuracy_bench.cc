// Speed against accuracy (issue 6): scenes across the regimes (Fresnel
// numbers 0.1-50, Young's slits and pinholes, gratings to 33 degrees, Talbot,
// point and extended sources, 30 wavelengths, separable and non-separable 2D
// apertures, sensor resolutions), every applicable method at several grating
// samplings (the scene's samplingFactor) and AUTO, each timed (median of
// repeats, at least 3 and at least 100 ms of them, after one untimed warm-up:
// FFT plans are per process) and measured against a reference:
//   - a closed form where one exists (a circular aperture on axis, exact);
//   - else RAYLEIGH_SOMMERFELD (exact scalar theory, a direct sum) at twice
//     the rule's sampling, with its own convergence (the same at the rule's
//     sampling) and its distance from ANGULAR_SPECTRUM at that sampling.
// The WDF is timed cold (each render computes and prepares its WDF) and warm
// (WDF_WARM: a store holds the prepared WDF, as a server's cache does after
// the grating's first request).
// Writes a CSV that tests/bench/accuracy_report.py turns into charts and a
// Markdown report.
// Usage: fringe-bench-accuracy --out FILE.csv [--quick] [--repeats N]
//        fringe-bench-accuracy --growth FILE.csv [--repeats N]  (Growth below)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "fringe/base/scratch_pool.h"
#include "bench_scenes.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/render/render.h"
#include "fringe/wave/closed_forms.h"

namespace {

using namespace fringe;
using namespace fringe::bench;

constexpr double kMinTimedMs = 100;
constexpr int kMaxRepeats = 500;

StatusOr<RenderedImage> Render(SceneDesc s, Method m, double sampling,
                               PreparedWdfStore* store = nullptr) {
  s.method = m;
  s.sampling_factor = sampling;
  // A method by name at the sampling the table says (not the ladder AUTO's
  // choice takes).
  s.sampling_factor_given = m != Method::kAuto;
  RenderOptions o;
  o.store = store;
  return RenderScene(s, o);
}

// --finite: every scene by AUTO and every method at the rule's sampling,
// once, no references: each result must hold only finite values (a refusal
// with a clear status is fine). Returns the exit code.
int CheckFinite(const std::string& only) {
  const Method methods[] = {Method::kAuto,
                            Method::kWdf,
                            Method::kFresnel,
                            Method::kAngularSpectrum,
                            Method::kRayleighSommerfeld,
                            Method::kFraunhofer};
  int renders = 0, refused = 0, bad = 0;
  for (Case& c : Cases(false)) {
    if (!only.empty() && c.scene.find(only) == std::string::npos) continue;
    for (Method m : methods) {
      StatusOr<RenderedImage> img = Render(c.desc, m, 1);
      if (!img.ok()) {
        ++refused;
        const StatusCode code = img.status().code();
        if (code != StatusCode::kResourceExhausted && code != StatusCode::kInvalidArgument &&
            code != StatusCode::kUnimplemented) {
          std::printf("FAIL %s by %s: %s\n", c.scene.c_str(), MethodName(m),
                      img.status().ToString().c_str());
          ++bad;
        }
        continue;
      }
      ++renders;
      const bool finite = std::all_of(img->pixels.begin(), img->pixels.end(),
                                      [](float v) { return std::isfinite(v); });
      if (!finite) {
        std::printf("FAIL %s by %s: non-finite values\n", c.scene.c_str(), MethodName(m));
        ++bad;
      }
    }
  }
  std::printf("finite: %d renders, %d refused, %d failed\n", renders, refused, bad);
  return bad == 0 && renders > 0 ? 0 : 1;
}

// --growth FILE.csv: a non-separable scene's cost as it grows (issue 17),
// by the WDF (LOW_RANK) and by FRESNEL in the same run: a disk at 2 cm on
// sensors of 64^2 to 512^2 pixels (1 mm), and disks of 0.15 to 0.6 mm on
// 128^2 (its sensor 3.3 disk widths); the median of `repeats` warm renders
// (after one for the FFT plans), the WDF's bytes held and its rank, and its
// distance from FRESNEL.
int Growth(const std::string& path, int repeats) {
  std::ofstream csv(path);
  csv << "sweep,pixels,diameter_mm,method,median_ms,wdf_bytes,rank,rel_l2_vs_fresnel\n";
  struct Point {
    const char* sweep;
    int pixels;
    double diameter, sensor;
  };
  std::vector<Point> points;
  for (int p : {64, 128, 256, 512}) points.push_back({"pixels", p, 0.3e-3, 1e-3});
  for (double d : {0.15e-3, 0.3e-3, 0.6e-3}) points.push_back({"grating", 128, d, 3.33 * d});
  for (const Point& p : points) {
    SceneDesc s = Square(CircularAperture{p.diameter}, 0.02, p.sensor, p.pixels);
    StatusOr<RenderedImage> fresnel = InternalError("unset");
    for (Method m : {Method::kFresnel, Method::kWdf}) {
      StatusOr<RenderedImage> img = Render(s, m, 1);
      std::vector<double> times;
      for (int r = 0; img.ok() && r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        img = Render(s, m, 1);
        times.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
      }
      if (!img.ok()) {
        std::printf("%s %d %s: %s\n", p.sweep, p.pixels, MethodName(m),
                    img.status().ToString().c_str());
        continue;
      }
      std::sort(times.begin(), times.end());
      if (m == Method::kFresnel) fresnel = img;
      char line[256];
      std::snprintf(line, sizeof line, "%s,%d,%.3g,%s,%.4g,%zu,%d,%.3g\n", p.sweep, p.pixels,
                    p.diameter * 1e3, MethodName(m), times[times.size() / 2],
                    img->diagnostics.wdf_bytes, img->diagnostics.rank,
                    fresnel.ok() ? RelativeL2(img->pixels, fresnel->pixels) : 0.0);
      csv << line;
      std::fputs(line, stdout);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  fringe::ConfigureRenderMemory();  // the server's (bench_util.h: UseServerMemory)
  std::string out_path;
  bool quick = false;
  int repeats = 3;
  std::string only;  // scenes whose name contains this (empty: all)
  bool finite = false;
  std::string growth;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out_path = argv[++i];
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--finite"))
      finite = true;
    else if (!std::strcmp(argv[i], "--growth") && i + 1 < argc)
      growth = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: fringe-bench-accuracy --out FILE.csv [--quick] [--repeats N] "
                   "[--only NAME-PART]\n"
                   "       fringe-bench-accuracy --finite [--only NAME-PART]\n"
                   "       fringe-bench-accuracy --growth FILE.csv [--repeats N]\n");
      return 2;
    }
  }
  if (finite) return CheckFinite(only);
  if (!growth.empty()) return Growth(growth, repeats);
  if (out_path.empty()) {
    std::fprintf(stderr, "fringe-bench-accuracy: --out FILE.csv is required\n");
    return 2;
  }
  std::ofstream csv(out_path);
  csv << "scene,regime,pixels,fresnel_number,angle_deg,method,sampling,chosen,grating_samples,"
         "median_ms,rel_l2_error,reference,reference_convergence,exact_agreement,status,"
         "warnings\n";
  const Method methods[] = {Method::kWdf, Method::kFresnel, Method::kAngularSpectrum,
                            Method::kRayleighSommerfeld, Method::kFraunhofer};
  const std::vector<double> samplings =
      quick ? std::vector<double>{1} : std::vector<double>{0.5, 1, 2};
  for (Case& c : Cases(quick)) {
    if (!only.empty() && c.scene.find(only) == std::string::npos) continue;
    // The reference, its convergence and its agreement with the other exact solver.
    auto ref = Render(c.desc, Method::kRayleighSommerfeld, 2);
    auto coarse = Render(c.desc, Method::kRayleighSommerfeld, 1);
    auto as = Render(c.desc, Method::kAngularSpectrum, 2);
    if (!ref.ok() || !coarse.ok() || !as.ok()) {
      std::fprintf(stderr, "%s: no reference (%s)\n", c.scene.c_str(),
                   (!ref.ok()      ? ref.status()
                    : !coarse.ok() ? coarse.status()
                                   : as.status())
                       .ToString()
                       .c_str());
      continue;
    }
    std::string reference = "RAYLEIGH_SOMMERFELD x2";
    if (c.closed_form) {
      reference = "closed form";
      ref->pixels.assign(ref->pixels.size(), static_cast<float>(*c.closed_form));
    }
    const double convergence = RelativeL2(coarse->pixels, ref->pixels);
    const double agreement = RelativeL2(as->pixels, ref->pixels);
    // warm: the WDF's rows again with a store its untimed first render
    // filled (a cache hit, as a server's second request of the grating).
    auto row = [&](Method m, double sampling, bool warm = false) {
      std::vector<double> times;
      MemoryWdfStore store;
      PreparedWdfStore* const held = warm ? &store : nullptr;
      StatusOr<RenderedImage> img = Render(c.desc, m, sampling, held);  // FFT plans, the store
      // At least `repeats`, and for fast renders as many more as fit in
      // kMinTimedMs (a median of 3 sub-millisecond runs moved by 20 %).
      double spent = 0;
      for (int r = 0; img.ok() && r < kMaxRepeats && (r < repeats || spent < kMinTimedMs); ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        img = Render(c.desc, m, sampling, held);
        times.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        spent += times.back();
      }
      std::sort(times.begin(), times.end());
      std::string warnings;
      if (img.ok()) {
        for (const Warning& w : img->diagnostics.warnings) {
          if (!warnings.empty()) warnings += ";";
          warnings += WarningCodeName(w.code);
        }
      }
      char line[768];
      std::snprintf(
          line, sizeof line, "\"%s\",%s,%d,%.4g,%.3g,%s,%.3g,%s,%d,%.4g,%.4g,%s,%.3g,%.3g,%s,%s\n",
          c.scene.c_str(), c.regime.c_str(), c.desc.sensor.pixels_x * c.desc.sensor.pixels_y,
          c.fresnel_number, c.angle_deg, warm ? "WDF_WARM" : MethodName(m), sampling,
          img.ok() ? MethodName(img->diagnostics.method) : "",
          img.ok() ? img->diagnostics.grating_samples_x : 0,
          img.ok() && !times.empty() ? times[times.size() / 2] : 0.0,
          img.ok() ? RelativeL2(img->pixels, ref->pixels) : -1.0, reference.c_str(), convergence,
          agreement, img.ok() ? "OK" : StatusCodeName(img.status().code()), warnings.c_str());
      csv << line;
      std::fputs(line, stdout);
      std::fflush(stdout);
    };
    for (Method m : methods) {
      for (double sampling : samplings) {
        // The reference itself is not a contestant.
        if (m == Method::kRayleighSommerfeld && sampling == 2 && !c.closed_form) continue;
        row(m, sampling);
        if (m == Method::kWdf) row(m, sampling, true);
      }
    }
    row(Method::kAuto, 1);
  }
  return csv ? 0 : 1;
}
