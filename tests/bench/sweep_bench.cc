// fringe-bench-sweep: a 256-plane Talbot carpet of a 2048-pixel line against
// one render of one of its planes (z_T, warm), in the same run, on every
// core: a bounded binary grating (1 mm; the sweep's shared angular
// spectrum, each plane a transfer function and a folded inverse FFT) and an
// unbounded one (its orders' coefficients shared, each plane a chirp-z onto
// the sensor). Prints sweep / one-render ratios (issue 19's target: <= 10).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "bench_util.h"
#include "fringe/render/sweep.h"

namespace {

constexpr double kPeriod = 20e-6, kLambda = 550e-9;
constexpr int kPlanes = 256;

fringe::SceneDesc Talbot(double width) {
  fringe::SceneDesc s;
  fringe::AmplitudeGrating g;
  g.period = kPeriod;
  g.width = width;
  s.grating = g;
  s.spectrum = fringe::WavelengthList{{kLambda}, {}};
  s.distance = 2 * kPeriod * kPeriod / kLambda;
  s.sensor.width = 1e-3;
  s.sensor.pixels_x = 2048;
  return s;
}

fringe::SweepAxis Axis(const fringe::SceneDesc& s) {
  return {fringe::SweepParameter::kDistance, s.distance / kPlanes, s.distance, kPlanes};
}

// Both warm: FFTW's plans and the caches made by a first call first.
void BM_OneRender(benchmark::State& state) {
  const fringe::SceneDesc s = Talbot(state.range(0) * 1e-6);
  (void)fringe::RenderScene(s);
  for (auto _ : state) {
    auto r = fringe::RenderScene(s);
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(r->pixels.data());
  }
}

void BM_Sweep(benchmark::State& state) {
  const fringe::SceneDesc s = Talbot(state.range(0) * 1e-6);
  (void)fringe::RenderSweep(s, Axis(s), {},
                            {nullptr, [](int, double, fringe::RenderedImage&&) { return true; }});
  for (auto _ : state) {
    double sum = 0;
    auto r = fringe::RenderSweep(s, Axis(s), {},
                                 {nullptr, [&](int, double, fringe::RenderedImage&& plane) {
                                    sum += plane.pixels.front();
                                    return true;
                                  }});
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(sum);
  }
}

// Width in um (0: unbounded).
BENCHMARK(BM_OneRender)->Arg(1000)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Sweep)->Arg(1000)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  fringe::bench::UseServerMemory();
  std::vector<char*> args = fringe::bench::WithRepetitions(argc, argv);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  fringe::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%-12s %8s %14s %12s %8s\n", "grating", "planes", "one render ms", "sweep ms",
              "ratio");
  for (const char* width : {"1000", "0"}) {
    const double one = reporter.Time(std::string("BM_OneRender/") + width),
                 sweep = reporter.Time(std::string("BM_Sweep/") + width);
    if (one <= 0 || sweep <= 0) continue;
    std::printf("%-12s %8d %14.2f %12.2f %8.2f\n", std::string(width) == "0" ? "unbounded" : "1 mm",
                kPlanes, one, sweep, sweep / one);
  }
  std::printf("2048 pixels, every core; target: a 256-plane sweep <= 10x one render\n");
  return 0;
}
