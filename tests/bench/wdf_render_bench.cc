// fringe-bench-wdf-render: a 1D amplitude grating rendered by the WDF onto a
// 1024-pixel sensor at 30 wavelengths, beside a memory stream of the
// phase-space data the render reads once per wavelength, in the same run.
// Target: render <= 3x the stream. Also prints how the cost grows with
// sensor pixels, wavelengths and grating samples, and (issue 16) an
// extended source's render by FRESNEL (a sum over the source's points)
// against the WDF with the source's coherence on its lags, cold and warm
// (from a store).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>

#include "bench_util.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/line_render.h"
#include "fringe/scene/transmittance.h"

namespace {

constexpr double kZ = 2e-3, kPitch = 0.5e-6;

struct Scene {
  fringe::ShearableWdf wdf;
  std::vector<double> wavelengths;
  fringe::Grid1D sensor;
};

// A 100 um binary grating of 10 um period, its compact WDF: x over the
// grating's own grid (or `samples` when larger), u over the directions that
// reach the sensor at the pitch the shear needs at the longest wavelength.
Scene MakeScene(int pixels, int wavelengths, int samples) {
  fringe::AmplitudeGrating g{.period = 10e-6, .duty_cycle = 0.5, .width = 100e-6};
  auto t = fringe::MakeTransmittance(g);
  const int own = static_cast<int>(std::ceil(2 * (*t)->HalfWidthX() / kPitch)) + 16;
  const fringe::Grid1D grid =
      fringe::Grid1D::Centered(fringe::NextFftSize(std::max(samples, own)), kPitch);
  const fringe::Field1D f = fringe::BandLimitForWdf(fringe::SampleX(**t, grid, 550e-9));
  const fringe::Grid1D sensor = fringe::Grid1D::Symmetric(pixels, 500e-6 / pixels);
  const fringe::WdfColumns band =
      fringe::ChooseWdfColumns(grid, kZ, sensor.first(), sensor.last(), 400e-9, 700e-9, 0, 0, true);
  Scene s{fringe::ShearableWdf::Prepare(*fringe::WdfBand(f, band)), {}, sensor};
  for (int i = 0; i < wavelengths; ++i)
    s.wavelengths.push_back(400e-9 + (i + 0.5) * 300e-9 / wavelengths);
  return s;
}

void BM_Render(benchmark::State& state) {
  const Scene s = MakeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                            static_cast<int>(state.range(2)));
  for (auto _ : state) {
    for (double lambda : s.wavelengths) {
      auto p = s.wdf.Project(kZ, lambda, 0, s.sensor, {.threads = 1});
      benchmark::DoNotOptimize(p->intensity.data());
    }
  }
  state.counters["bytes_per_wavelength"] = static_cast<double>(s.wdf.bytes());
}

// Reads an array as large as the transformed columns once per wavelength.
void BM_Stream(benchmark::State& state) {
  const Scene s = MakeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                            static_cast<int>(state.range(2)));
  fringe::AlignedVector<double> data(s.wdf.bytes() / sizeof(double), 1.0);
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t w = 0; w < s.wavelengths.size(); ++w)
      sum += std::accumulate(data.begin(), data.end(), 0.0);
    benchmark::DoNotOptimize(sum);
  }
}

// {sensor pixels, wavelengths, grating samples (0: the grating's own)}
void Args(benchmark::internal::Benchmark* b) {
  b->Args({1024, 30, 0})->Args({4096, 30, 0})->Args({1024, 10, 0})->Args({1024, 30, 8192});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}
BENCHMARK(BM_Render)->Apply(Args);
BENCHMARK(BM_Stream)->Apply(Args);

// A 2 mm grating (50 um period) at 0.5 m, 1024 pixels over 8 mm, 500 nm,
// under a disk of diameter D (um) at 1 m.
fringe::LineScene Extended(double diameter_um, fringe::Method method) {
  return {.grating = fringe::AmplitudeGrating{.period = 50e-6, .duty_cycle = 0.5, .width = 2e-3},
          .source = fringe::ExtendedSource{diameter_um * 1e-6, 1.0},
          .spectrum = fringe::Spectrum{{500e-9}, {1.0}},
          .distance = 0.5,
          .sensor = fringe::Grid1D::Symmetric(1024, 8e-6),
          .method = method};
}

// {D um, 0 FRESNEL / 1 WDF cold / 2 WDF warm}
void BM_Extended(benchmark::State& state) {
  const double d = static_cast<double>(state.range(0));
  const int kind = static_cast<int>(state.range(1));
  const fringe::LineScene scene =
      Extended(d, kind == 0 ? fringe::Method::kFresnel : fringe::Method::kWdf);
  fringe::MemoryWdfStore store;
  // Once outside the timing: FFT plans (and, warm, the store) filled.
  (void)fringe::RenderLine(scene, {.threads = 1, .store = kind == 2 ? &store : nullptr});
  int points = 0;
  for (auto _ : state) {
    auto r = fringe::RenderLine(scene, {.threads = 1, .store = kind == 2 ? &store : nullptr});
    points = r->coherent_components;
    benchmark::DoNotOptimize(r->intensity.data());
  }
  state.counters["points"] = points;
}
BENCHMARK(BM_Extended)
    ->ArgsProduct({{1000, 2000, 4000, 6000}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  fringe::bench::UseServerMemory();
  std::vector<char*> args = fringe::bench::WithRepetitions(argc, argv);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  fringe::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%-8s %-12s %-9s %12s %12s %8s\n", "pixels", "wavelengths", "samples", "render ms",
              "stream ms", "ratio");
  for (const char* a : {"1024/30/0", "4096/30/0", "1024/10/0", "1024/30/8192"}) {
    const double r = reporter.Time(std::string("BM_Render/") + a + "/"),
                 m = reporter.Time(std::string("BM_Stream/") + a + "/");
    if (r <= 0 || m <= 0) continue;
    int px = 0, wl = 0, n = 0;
    std::sscanf(a, "%d/%d/%d", &px, &wl, &n);
    std::printf("%-8d %-12d %-9s %12.2f %12.2f %8.2f\n", px, wl,
                n ? std::to_string(n).c_str() : "own", r, m, r / m);
  }
  std::printf("one thread each; target: render <= 3x the stream at 1024 pixels, 30 wavelengths\n");
  std::printf("\n%-10s %8s %12s %12s %12s %10s %10s\n", "source um", "points", "FRESNEL ms",
              "WDF cold ms", "WDF warm ms", "cold/FR", "warm/FR");
  for (int d : {1000, 2000, 4000, 6000}) {
    const std::string at = "BM_Extended/" + std::to_string(d) + "/";
    const double f = reporter.Time(at + "0/"), c = reporter.Time(at + "1/"),
                 w = reporter.Time(at + "2/");
    if (f <= 0 || c <= 0 || w <= 0) continue;
    const int points = static_cast<int>(
        fringe::RenderLine(Extended(d, fringe::Method::kFresnel))->coherent_components);
    std::printf("%-10d %8d %12.2f %12.2f %12.2f %10.2f %10.2f\n", d, points, f, c, w, c / f, w / f);
  }
  std::printf(
      "an extended source: FRESNEL sums the source's Gauss-Chebyshev points; the WDF weighs\n"
      "its lags by the coherence 2 J1(v)/v, one WDF per wavelength (warm: from a store)\n");
  benchmark::Shutdown();
  return 0;
}
