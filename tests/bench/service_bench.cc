// The service's two performance claims, measured in one run:
//   cache   a WDF-bound render from the cache vs the same render cold (a cache
//           miss, FFT plans warm): target cached >= 20x faster; and issue
//           17's 0.3 mm disk at 2 cm on a 3 mm, 128^2 sensor by the low-rank
//           WDF (its factors and slices in the memory tier): target >= 10x;
//           (and the same from the disk tier, memory emptied: a restart);
//   gRPC    a 512x512 float image through Render (in-process server on
//           loopback, streamed in chunks) vs RenderScene in-process: target
//           overhead <= 10 %.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "bench_util.h"
#include "convert.h"
#include "json.h"
#include "renderer_service.h"
#include "test_server.h"

namespace {

using fringe::v1::Scene;

Scene Parse(const char* json) {
  Scene s;
  if (!fringe::v1::ParseJson(json, &s).empty()) std::abort();
  return s;
}

// An achromatic amplitude grating by the WDF, one wavelength: the WDF and its
// prepared columns are the work; projecting them is the rest.
const char* kWdfScene = R"({
  "grating": {"amplitudeGrating": {"period": 20e-6, "width": 0.6e-3}},
  "spectrum": {"wavelengths": [550e-9]}, "distance": 2e-3, "method": "WDF",
  "sensor": {"width": 0.4e-3, "pixelsX": 256}})";

// A 512 x 512 image (a separable FRESNEL product plus a 2D wave solver would
// both do; this one is the 2D FRESNEL of a circular aperture).
const char* kImageScene = R"({
  "grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.05,
  "method": "FRESNEL", "spectrum": {"wavelengths": [550e-9]},
  "sensor": {"width": 2e-3, "height": 2e-3, "pixelsX": 512, "pixelsY": 512}})";

double g_server_compute = 0;  // the last render's compute time on the server (s)

bool RenderOnce(fringe::v1::Renderer::Stub& stub, const Scene& scene, std::size_t* floats) {
  grpc::ClientContext ctx;
  fringe::v1::RenderRequest request;
  *request.mutable_scene() = scene;
  auto reader = stub.Render(&ctx, request);
  fringe::v1::RenderResponse r;
  std::vector<float> pixels;
  while (reader->Read(&r)) {
    if (r.has_result()) {
      pixels.resize(static_cast<std::size_t>(r.result().info().float_count()));
      g_server_compute = r.result().metadata().timings().compute_seconds();
    }
    if (r.has_chunk()) {
      std::memcpy(pixels.data() + r.chunk().offset(), r.chunk().data().data(),
                  r.chunk().data().size());
    }
  }
  *floats = pixels.size();
  return reader->Finish().ok();
}

fringe::testing::TestServer& Server() {
  static fringe::testing::TestServer server;
  return server;
}

std::string& DiskDir() {
  static std::string dir;
  return dir;
}

// A server with a disk tier (a temporary folder, removed by main).
fringe::testing::TestServer& DiskServer() {
  static fringe::testing::TestServer server([] {
    char tmpl[] = "/tmp/fringe-bench-cache-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) std::abort();
    DiskDir() = tmpl;
    fringe::server::ServiceConfig config;
    config.cache.disk.dir = DiskDir();
    return config;
  }());
  return server;
}

// Issue 17's disk by the WDF: LOW_RANK (rank 40).
const char* kLowRankScene = R"({
  "grating": {"circularAperture": {"diameter": 3e-4}}, "distance": 0.02, "method": "WDF",
  "sensor": {"width": 3e-3, "height": 3e-3, "pixelsX": 128, "pixelsY": 128}
})";

void Cold(benchmark::State& state, const char* json) {
  auto stub = Server().Stub();
  const Scene scene = Parse(json);
  std::size_t n = 0;
  RenderOnce(*stub, scene, &n);  // plans warm
  for (auto _ : state) {
    state.PauseTiming();
    Server().service().cache().Clear(true, true);
    state.ResumeTiming();
    if (!RenderOnce(*stub, scene, &n)) state.SkipWithError("render failed");
  }
}

void Cached(benchmark::State& state, const char* json) {
  auto stub = Server().Stub();
  const Scene scene = Parse(json);
  std::size_t n = 0;
  RenderOnce(*stub, scene, &n);  // now in the memory tier
  for (auto _ : state) {
    if (!RenderOnce(*stub, scene, &n)) state.SkipWithError("render failed");
  }
}

// From the disk tier: the memory tier emptied before each render (what a
// restarted server pays).
void FromDisk(benchmark::State& state, const char* json) {
  auto stub = DiskServer().Stub();
  const Scene scene = Parse(json);
  std::size_t n = 0;
  RenderOnce(*stub, scene, &n);  // now on disk
  for (auto _ : state) {
    state.PauseTiming();
    DiskServer().service().cache().Clear(true, false);
    state.ResumeTiming();
    if (!RenderOnce(*stub, scene, &n)) state.SkipWithError("render failed");
  }
}

void OverGrpc(benchmark::State& state) {
  auto stub = Server().Stub();
  const Scene scene = Parse(kImageScene);
  std::size_t n = 0;
  RenderOnce(*stub, scene, &n);
  for (auto _ : state) {
    if (!RenderOnce(*stub, scene, &n) || n != 512u * 512u) state.SkipWithError("render failed");
  }
  state.counters["server_compute_ms"] = 1e3 * g_server_compute;
}

void InProcess(benchmark::State& state) {
  const auto scene = fringe::server::SceneFromProto(Parse(kImageScene));
  (void)fringe::RenderScene(*scene);
  for (auto _ : state) {
    auto img = fringe::RenderScene(*scene);
    benchmark::DoNotOptimize(img);
  }
}

BENCHMARK_CAPTURE(Cold, wdf, kWdfScene)
    ->Name("Cache/cold")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(Cached, wdf, kWdfScene)
    ->Name("Cache/cached")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(Cold, low_rank, kLowRankScene)
    ->Name("Cache/low-rank-cold")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(Cached, low_rank, kLowRankScene)
    ->Name("Cache/low-rank-cached")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(FromDisk, low_rank, kLowRankScene)
    ->Name("Cache/low-rank-disk")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(OverGrpc)->Name("Image512/grpc")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(InProcess)->Name("Image512/core")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  fringe::bench::UseServerMemory();
  std::vector<char*> args = fringe::bench::WithRepetitions(argc, argv);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  fringe::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double cold = reporter.Time("Cache/cold"), cached = reporter.Time("Cache/cached");
  const double lr_cold = reporter.Time("Cache/low-rank-cold"),
               lr_cached = reporter.Time("Cache/low-rank-cached");
  const double lr_disk = reporter.Time("Cache/low-rank-disk");
  const double grpc = reporter.Time("Image512/grpc"), core = reporter.Time("Image512/core");
  std::printf("\n%-34s %10s %10s %8s %8s\n", "claim", "measured", "baseline", "ratio", "target");
  if (cold > 0 && cached > 0) {
    std::printf("%-34s %8.3fms %8.3fms %7.1fx %8s\n", "cache: cold / cached (WDF render)", cold,
                cached, cold / cached, ">= 20x");
  }
  if (lr_cold > 0 && lr_cached > 0) {
    std::printf("%-34s %8.3fms %8.3fms %7.1fx %8s\n", "cache: cold / cached (LOW_RANK)", lr_cold,
                lr_cached, lr_cold / lr_cached, ">= 10x");
  }
  if (lr_cold > 0 && lr_disk > 0) {
    std::printf("%-34s %8.3fms %8.3fms %7.1fx %8s\n", "cache: cold / disk (LOW_RANK)", lr_cold,
                lr_disk, lr_cold / lr_disk, "-");
  }
  if (grpc > 0 && core > 0) {
    std::printf("%-34s %8.3fms %8.3fms %7.1f%% %8s\n", "gRPC overhead, 512x512 floats", grpc, core,
                100 * (grpc / core - 1), "<= 10%");
  }
  benchmark::Shutdown();
  if (!DiskDir().empty()) std::filesystem::remove_all(DiskDir());
  return 0;
}
