// fringe-bench-propagation: FRESNEL and ANGULAR_SPECTRUM at 1024^2 and 2048^2
// inputs, each beside a bare FFTW forward + inverse pair of the padded window
// it actually uses, all on every core, in the same run. Prints propagator /
// bare-pair ratios (target: <= 1.5).
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <cstdio>
#include <map>
#include <string>
#include <thread>

#include "bench_util.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/angular_spectrum.h"
#include "fringe/wave/fresnel.h"

namespace {

struct Case {
  int n;
  fringe::Field2D input;
  fringe::Grid2D sensor;
};

constexpr double kLambda = 500e-9, kPitch = 1e-6, kZ = 3e-3;

Case MakeCase(int n) {
  // A rectangle over half the grid; the sensor is the input grid itself.
  auto rect = fringe::MakeTransmittance(fringe::RectAperture{0.5 * n * kPitch, 0.5 * n * kPitch});
  const fringe::Grid2D g{fringe::Grid1D::Centered(n, kPitch), fringe::Grid1D::Centered(n, kPitch)};
  return {n, (*rect)->Sample(g, kLambda), g};
}

int Threads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

// cold = true changes the distance by a picometre per iteration, so nothing
// cached from the previous call (the angular spectrum's transfer function)
// applies.
template <typename Solver>
void RunSolver(benchmark::State& state, const Case& c, Solver solve, bool cold = false) {
  fringe::PropagationOptions options;
  options.threads = Threads();
  double z = kZ;
  for (auto _ : state) {
    if (cold) z += 1e-12;
    auto r = solve(c.input, z, kLambda, c.sensor, options);
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(r->field.values.data());
  }
}

void RunBarePair(benchmark::State& state, int nx, int ny) {
  fftw_plan_with_nthreads(Threads());
  const std::size_t size = static_cast<std::size_t>(nx) * ny;
  fftw_complex* a = fftw_alloc_complex(size);
  // FFTW_ESTIMATE, as the solvers use for windows this large.
  fftw_plan fwd = fftw_plan_dft_2d(ny, nx, a, a, FFTW_FORWARD, FFTW_ESTIMATE);
  fftw_plan inv = fftw_plan_dft_2d(ny, nx, a, a, FFTW_BACKWARD, FFTW_ESTIMATE);
  for (std::size_t i = 0; i < size; ++i) a[i][0] = a[i][1] = (i % 7) * 0.1;
  for (auto _ : state) {
    fftw_execute(fwd);
    fftw_execute(inv);
    benchmark::DoNotOptimize(a);
    benchmark::ClobberMemory();
  }
  fftw_destroy_plan(fwd);
  fftw_destroy_plan(inv);
  fftw_free(a);
}

}  // namespace

int main(int argc, char** argv) {
  fringe::bench::UseServerMemory();
  std::vector<char*> args = fringe::bench::WithRepetitions(argc, argv);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  fftw_init_threads();
  std::vector<int> sizes = {1024, 2048};
  struct Row {
    std::string solver;
    int n, wx, wy;
  };
  std::vector<Row> rows;
  std::vector<Case> cases;
  cases.reserve(sizes.size());
  for (int n : sizes) cases.push_back(MakeCase(n));
  for (const Case& c : cases) {
    fringe::PropagationOptions options;
    options.threads = Threads();
    auto fr = fringe::PropagateFresnel(c.input, kZ, kLambda, c.sensor, options);
    auto as = fringe::PropagateAngularSpectrum(c.input, kZ, kLambda, c.sensor, options);
    if (!fr.ok() || !as.ok()) {
      std::fprintf(stderr, "setup failed\n");
      return 1;
    }
    std::printf("n=%d: FRESNEL %s window %dx%d; ANGULAR_SPECTRUM window %dx%d\n", c.n,
                fr->sampling.form.c_str(), fr->sampling.window_x, fr->sampling.window_y,
                as->sampling.window_x, as->sampling.window_y);
    rows.push_back({"FRESNEL", c.n, fr->sampling.window_x, fr->sampling.window_y});
    rows.push_back({"ANGULAR_SPECTRUM", c.n, as->sampling.window_x, as->sampling.window_y});
    rows.push_back({"ANGULAR_SPECTRUM cold", c.n, as->sampling.window_x, as->sampling.window_y});
    const std::string n = std::to_string(c.n);
    benchmark::RegisterBenchmark(
        ("Fresnel/" + n).c_str(),
        [&c](benchmark::State& s) {
          RunSolver(s, c, [](auto&&... a) { return fringe::PropagateFresnel(a...); });
        })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(
        ("AngularSpectrum/" + n).c_str(),
        [&c](benchmark::State& s) {
          RunSolver(s, c, [](auto&&... a) { return fringe::PropagateAngularSpectrum(a...); });
        })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(
        ("AngularSpectrumCold/" + n).c_str(),
        [&c](benchmark::State& s) {
          RunSolver(
              s, c, [](auto&&... a) { return fringe::PropagateAngularSpectrum(a...); }, true);
        })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  for (const Row& r : rows) {
    const std::string name = "BarePair/" + std::to_string(r.wx) + "x" + std::to_string(r.wy);
    bool seen = false;
    for (const Row& q : rows) {
      if (&q == &r) break;
      seen = seen || (q.wx == r.wx && q.wy == r.wy);
    }
    if (seen) continue;
    const int wx = r.wx, wy = r.wy;
    benchmark::RegisterBenchmark(name.c_str(),
                                 [wx, wy](benchmark::State& s) { RunBarePair(s, wx, wy); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  fringe::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%-22s %6s %12s %12s %12s %8s\n", "solver", "n", "window", "solver ms",
              "bare pair ms", "ratio");
  for (const Row& r : rows) {
    const std::string prefix = r.solver == "FRESNEL"            ? "Fresnel/"
                               : r.solver == "ANGULAR_SPECTRUM" ? "AngularSpectrum/"
                                                                : "AngularSpectrumCold/";
    const double t = reporter.Time(prefix + std::to_string(r.n));
    const double b = reporter.Time("BarePair/" + std::to_string(r.wx) + "x" + std::to_string(r.wy));
    if (t <= 0 || b <= 0) continue;
    std::printf("%-22s %6d %5dx%-6d %12.1f %12.1f %8.2f\n", r.solver.c_str(), r.n, r.wx, r.wy, t, b,
                t / b);
  }
  std::printf(
      "threads: %d; target: ratio <= 1.5 (cold: a new distance every call, nothing cached)\n",
      Threads());
  benchmark::Shutdown();
  return 0;
}
