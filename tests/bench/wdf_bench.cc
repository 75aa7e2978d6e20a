// fringe-bench-wdf: the 1D WDF at N = 1024, 2048, 4096 against the bare FFTW
// work it needs (N complex FFTs of length N, one batched in-place plan made
// with FFTW_MEASURE), both single-threaded, timed in the same run. Prints the
// ratio WDF / bare FFT per N (target: <= 1.3) and the scaling of each.
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "bench_util.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/wave/fft.h"

namespace {

fringe::Field1D Signal(int n) {
  fringe::Field1D f(fringe::Grid1D::Centered(n, 1e-6));
  const double s = n * 0.1e-6;
  for (int i = 0; i < n; ++i) {
    const double x = f.grid.at(i);
    f[i] = std::exp(-x * x / (2 * s * s)) * std::polar(1.0, std::numbers::pi * 1e8 * x * x);
  }
  return f;
}

void BM_Wdf(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const fringe::Field1D f = Signal(n);
  fringe::PhaseSpace2D w;
  fringe::Wdf(f, &w);  // plans and output storage made before timing
  for (auto _ : state) {
    fringe::Wdf(f, &w);
    benchmark::DoNotOptimize(w.values.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n * n);
}

void BM_BareFftw(benchmark::State& state) {
  int n = static_cast<int>(state.range(0));
  fftw_complex* buf = fftw_alloc_complex(static_cast<std::size_t>(n) * n);
  fftw_plan plan = fftw_plan_many_dft(1, &n, n, buf, nullptr, 1, n, buf, nullptr, 1, n,
                                      FFTW_FORWARD, FFTW_MEASURE);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n) * n; ++i) {
    buf[i][0] = std::sin(0.001 * i);
    buf[i][1] = 0;
  }
  for (auto _ : state) {
    fftw_execute(plan);
    benchmark::DoNotOptimize(buf);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n * n);
  fftw_destroy_plan(plan);
  fftw_free(buf);
}

BENCHMARK(BM_Wdf)->Arg(1024)->Arg(2048)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareFftw)
    ->Arg(1024)
    ->Arg(2048)
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  fringe::bench::UseServerMemory();
  std::vector<char*> args = fringe::bench::WithRepetitions(argc, argv);
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  fringe::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%-6s %12s %12s %10s\n", "N", "WDF ms", "bare FFT ms", "WDF/FFT");
  double prev_w = 0, prev_f = 0;
  for (int n : {1024, 2048, 4096}) {
    const double tw = reporter.Time("BM_Wdf/" + std::to_string(n) + "/");
    const double tf = reporter.Time("BM_BareFftw/" + std::to_string(n) + "/");
    if (tw <= 0 || tf <= 0) continue;
    std::printf("%-6d %12.3f %12.3f %10.3f", n, tw, tf, tw / tf);
    if (prev_w > 0)
      std::printf("   scaling x%.2f (WDF) x%.2f (FFT) per doubling", tw / prev_w, tf / prev_f);
    std::printf("\n");
    prev_w = tw;
    prev_f = tf;
  }
  std::printf("medians of repeated runs; target: WDF/FFT <= 1.3 at every N\n");
  benchmark::Shutdown();
  return 0;
}
