// Integration tests of the gRPC service: a real server on an ephemeral
// loopback port, real stubs, every RPC, the cache tiers, concurrency, bad
// input with its exact status codes, and cancellation.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "convert.h"
#include "fringe/base/scratch_pool.h"
#include "fringe/render/sweep.h"
#include "fringe/wave/closed_forms.h"
#include "fringe/wave/fft.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "image_file.h"
#include "json.h"
#include "mask_cases.h"
#include "test_server.h"
#include "wdf_cache.h"

namespace fringe {
namespace {

namespace fs = std::filesystem;

v1::Scene SceneFromJson(const std::string& json) {
  v1::Scene s;
  const std::string error = v1::ParseJson(json, &s);
  EXPECT_EQ(error, "");
  return s;
}

// A WDF scene (achromatic amplitude grating, three wavelengths): AUTO picks
// the WDF and the cache holds it.
const char* kGratingScene = R"({
  "grating": {"amplitudeGrating": {"period": 20e-6, "width": 0.2e-3}},
  "spectrum": {"wavelengths": [500e-9, 550e-9, 600e-9]},
  "distance": 1.5e-3, "method": "WDF",
  "sensor": {"width": 100e-6, "pixelsX": 200}})";

using testing::Render;
using testing::Rendered;

TEST(Service, RenderStreamsProgressThenTheFloatImageAndMatchesTheCore) {
  testing::TestServer server;
  auto stub = server.Stub();
  const v1::Scene scene = SceneFromJson(kGratingScene);
  const Rendered r = Render(*stub, scene);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_FALSE(r.progress.empty());
  EXPECT_EQ(r.result.info().width(), 200);
  EXPECT_EQ(r.result.info().height(), 1);
  EXPECT_EQ(r.result.metadata().method(), v1::WDF);
  EXPECT_EQ(r.result.metadata().dimension(), "1D");
  EXPECT_GT(r.result.metadata().timings().compute_seconds(), 0);
  // With a cache of its own, as the server has (a cache keys WDF bands on a
  // ladder: LadderWdfColumns).
  server::WdfCache cache(server::CacheConfig{});
  auto core = RenderScene(*server::SceneFromProto(scene), {.store = &cache});
  ASSERT_TRUE(core.ok());
  ASSERT_EQ(r.pixels.size(), core->pixels.size());
  for (std::size_t i = 0; i < r.pixels.size(); ++i) EXPECT_FLOAT_EQ(r.pixels[i], core->pixels[i]);
}

// Issue 21: the CLI's files made on the server. A render's file comes in
// ordered chunks of at most 1 MiB after the floats, its pixels the floats
// bit for bit; a folder sweep sends each plane's PNG after the plane; bad
// formats are refused naming fileFormat before any work.
struct FileStream {
  grpc::Status status;
  std::vector<std::pair<std::string, std::string>> files;  // name, bytes
  std::vector<float> pixels;
  int planes = 0;
  bool ordered = true;  // chunk offsets contiguous, sizes agreed, <= 1 MiB
};

template <typename Response>
void TakeFileChunk(const Response& r, FileStream* out, std::string* open) {
  const v1::FileChunk& f = r.file();
  out->ordered = out->ordered && f.offset() == static_cast<std::int64_t>(open->size()) &&
                 f.data().size() <= (1u << 20) &&
                 static_cast<std::int64_t>(open->size() + f.data().size()) <= f.size();
  *open += f.data();
  if (f.last()) {
    out->ordered = out->ordered && static_cast<std::int64_t>(open->size()) == f.size();
    out->files.emplace_back(f.name(), std::move(*open));
    open->clear();
  }
}

FileStream RenderFileOf(v1::Renderer::Stub& stub, const v1::Scene& scene,
                        const std::string& format, bool omit_floats) {
  grpc::ClientContext ctx;
  v1::RenderRequest request;
  *request.mutable_scene() = scene;
  request.set_file_format(format);
  request.set_omit_floats(omit_floats);
  auto reader = stub.Render(&ctx, request);
  FileStream out;
  std::string open;
  v1::RenderResponse r;
  while (reader->Read(&r)) {
    if (r.has_result()) out.pixels.resize(r.result().info().float_count());
    if (r.has_chunk()) {
      out.ordered = out.ordered && out.files.empty() && open.empty();  // floats first
      if (!r.chunk().data().empty()) {  // (the empty last chunk of omitted floats)
        std::memcpy(out.pixels.data() + r.chunk().offset(), r.chunk().data().data(),
                    r.chunk().data().size());
      }
    }
    if (r.has_file()) TakeFileChunk(r, &out, &open);
  }
  out.status = reader->Finish();
  return out;
}

std::vector<float> DecodedPixels(const std::string& bytes, const std::string& ext) {
  const fs::path path = fs::temp_directory_path() / ("fringe-file-test-" +
                                                     std::to_string(::getpid()) + ext);
  std::ofstream(path, std::ios::binary) << bytes;
  StatusOr<Image> image = ReadImageFile(path.string());
  fs::remove(path);
  EXPECT_TRUE(image.ok()) << image.status().message();
  return image.ok() ? image->pixels : std::vector<float>{};
}

TEST(Service, TheServerEncodesTheClisFilesAfterTheFloats) {
  testing::TestServer server;
  auto stub = server.Stub();
  // 2048 x 600 floats: several chunks of floats and of the file.
  const v1::Scene scene = SceneFromJson(R"({
      "grating": {"rectAperture": {"width": 1e-3, "height": 1e-3}}, "distance": 0.1,
      "method": "FRESNEL", "sensor": {"width": 4e-3, "height": 1.2e-3, "pixelsX": 2048,
      "pixelsY": 600}})");
  const FileStream exr = RenderFileOf(*stub, scene, ".exr", false);
  ASSERT_TRUE(exr.status.ok()) << exr.status.error_message();
  ASSERT_EQ(exr.files.size(), 1u);
  EXPECT_TRUE(exr.ordered);
  EXPECT_EQ(exr.files[0].first, "");
  EXPECT_GT(exr.files[0].second.size(), 4u << 20);
  EXPECT_EQ(exr.files[0].second.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));  // EXR
  ASSERT_EQ(exr.pixels.size(), 2048u * 600);
  const std::vector<float> decoded = DecodedPixels(exr.files[0].second, ".exr");
  ASSERT_EQ(decoded.size(), exr.pixels.size());
  EXPECT_EQ(std::memcmp(decoded.data(), exr.pixels.data(), decoded.size() * sizeof(float)), 0);
  // The file alone (the CLI's request), and TIFF the same floats.
  const FileStream tif = RenderFileOf(*stub, scene, ".tif", true);
  ASSERT_TRUE(tif.status.ok()) << tif.status.error_message();
  EXPECT_TRUE(tif.pixels.empty());
  ASSERT_EQ(tif.files.size(), 1u);
  EXPECT_EQ(DecodedPixels(tif.files[0].second, ".tif"), decoded);
  const FileStream png = RenderFileOf(*stub, scene, ".png", true);
  ASSERT_EQ(png.files.size(), 1u);
  EXPECT_EQ(png.files[0].second.substr(1, 3), "PNG");
  // Another scene of the same size takes the first one's pooled buffers:
  // its floats equal a render with the pool emptied first.
  v1::Scene other = scene;
  other.mutable_grating()->mutable_rect_aperture()->set_width(0.4e-3);
  const Rendered pooled = Render(*stub, other);
  ASSERT_TRUE(pooled.status.ok());
  SetScratchPoolBytes(0);
  auto fresh = RenderScene(*server::SceneFromProto(other), {});
  SetScratchPoolBytes(std::size_t{256} << 20);
  ASSERT_TRUE(fresh.ok());
  ASSERT_EQ(pooled.pixels.size(), fresh->pixels.size());
  EXPECT_EQ(std::memcmp(pooled.pixels.data(), fresh->pixels.data(),
                        fresh->pixels.size() * sizeof(float)), 0);
  EXPECT_NE(pooled.pixels, exr.pixels);

  // Refused before any work, naming the field.
  const FileStream jpg = RenderFileOf(*stub, scene, ".jpg", true);
  EXPECT_EQ(jpg.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(jpg.status.error_message().find(
                "fileFormat must be \".exr\", \".tif\", \".tiff\" or \".png\", got \".jpg\""),
            std::string::npos)
      << jpg.status.error_message();
  v1::Scene spectral = scene;
  spectral.set_output(v1::SPECTRAL);
  const FileStream sp = RenderFileOf(*stub, spectral, ".png", true);
  EXPECT_EQ(sp.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(sp.status.error_message().find("cannot hold a SPECTRAL image"), std::string::npos);

  // A folder sweep: each plane's PNG, named, after the plane.
  {
    grpc::ClientContext ctx;
    v1::SweepRequest request;
    *request.mutable_scene() = SceneFromJson(R"({
        "grating": {"slit": {"width": 1e-4}}, "distance": 0.05,
        "sensor": {"width": 2e-3, "height": 1e-3, "pixelsX": 64, "pixelsY": 16}})");
    request.mutable_axis()->set_parameter(v1::DISTANCE);
    request.mutable_axis()->set_first(0.04);
    request.mutable_axis()->set_last(0.05);
    request.mutable_axis()->set_count(3);
    request.set_file_format("/");
    request.set_omit_floats(true);
    auto reader = stub->RenderSweep(&ctx, request);
    FileStream out;
    std::string open;
    std::vector<int> planes_before_file;
    v1::SweepResponse r;
    while (reader->Read(&r)) {
      if (r.has_plane()) ++out.planes;
      if (r.has_file()) {
        TakeFileChunk(r, &out, &open);
        if (r.file().last()) planes_before_file.push_back(out.planes);
      }
    }
    ASSERT_TRUE(reader->Finish().ok());
    EXPECT_TRUE(out.ordered);
    ASSERT_EQ(out.files.size(), 3u);
    EXPECT_EQ(out.files[1].first, "plane-0001.png");
    EXPECT_EQ(planes_before_file, (std::vector<int>{1, 2, 3}));
    // A 2D sweep's one file is a stack: EXR only.
    grpc::ClientContext ctx2;
    request.set_file_format(".png");
    auto refused = stub->RenderSweep(&ctx2, request);
    while (refused->Read(&r)) {
    }
    const grpc::Status status = refused->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("a 2D sweep's file is a stack"), std::string::npos)
        << status.error_message();
  }
  // The WDF's file and its picture are one or the other.
  v1::WdfRequest wdf;
  *wdf.mutable_scene() = SceneFromJson(kGratingScene);
  wdf.set_file_format(".exr");
  v1::WdfResponse reply;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub->ComputeWdf(&ctx, wdf, &reply).ok());
    EXPECT_TRUE(reply.values().empty());
    EXPECT_EQ(DecodedPixels(reply.file(), ".exr").size(),
              static_cast<std::size_t>(reply.samples_x()) * reply.samples_u());
  }
  wdf.set_picture(true);
  grpc::ClientContext ctx;
  const grpc::Status both = stub->ComputeWdf(&ctx, wdf, &reply);
  EXPECT_EQ(both.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(both.error_message().find("fileFormat and picture are both given"), std::string::npos);
}

// The dry run over gRPC: the plan in milliseconds, nothing rendered or
// cached, and the same plan again in the render's metadata beside what it
// measured.
TEST(Service, PlanReturnsTheRendersPlanWithoutRenderingIt) {
  testing::TestServer server;
  auto stub = server.Stub();
  v1::PlanRequest request;
  *request.mutable_scene() = SceneFromJson(kGratingScene);
  v1::RenderPlan plan;
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub->Plan(&ctx, request, &plan).ok());
  EXPECT_EQ(plan.choice().method(), v1::WDF);
  EXPECT_EQ(plan.choice().dimension(), "1D");
  EXPECT_FALSE(plan.choice().request_id().empty());
  EXPECT_EQ(plan.width(), 200);
  ASSERT_GE(plan.passes_size(), 1);
  EXPECT_EQ(plan.passes(0).method(), v1::WDF);
  EXPECT_GT(plan.passes(0).grating_samples_x(), 0);
  EXPECT_EQ(plan.passes(0).wavelengths(), 3);
  EXPECT_GT(plan.predicted_seconds(), 0);
  EXPECT_GT(plan.memory_bytes(), 0);
  EXPECT_GT(plan.error_budget_size(), 0);
  EXPECT_FALSE(plan.choice().has_timings());
  // Nothing prepared: the cache is as empty as before.
  EXPECT_EQ(server.service().cache().Stats().tiers.front().entries, 0);
  const Rendered r = Render(*stub, request.scene());
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  const v1::RenderMetadata& m = r.result.metadata();
  ASSERT_TRUE(m.has_plan());
  EXPECT_EQ(m.plan().choice().method(), m.method());
  EXPECT_EQ(m.plan().passes(0).grating_samples_x(), m.sampling().grating_samples_x());
  EXPECT_EQ(m.plan().choice().fresnel_number(), m.fresnel_number());
  // WDF as requested: no choice of AUTO's to take.
  EXPECT_EQ(m.plan().decisions(), 0);
  // AUTO's: the render took the plan's choices, and made none of its own.
  v1::Scene automatic = request.scene();
  automatic.clear_method();
  const Rendered a = Render(*stub, automatic);
  ASSERT_TRUE(a.status.ok()) << a.status.error_message();
  const v1::RenderMetadata& am = a.result.metadata();
  EXPECT_GT(am.plan().decisions(), 0);
  EXPECT_EQ(am.plan_decisions_taken(), am.plan().decisions());
  EXPECT_EQ(am.decisions_made_at_render(), 0);
  // A bad scene is refused as Render refuses it, naming the field.
  v1::PlanRequest bad = request;
  bad.mutable_scene()->mutable_sensor()->set_pixels_x(0);
  grpc::ClientContext ctx2;
  const grpc::Status refused = stub->Plan(&ctx2, bad, &plan);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.error_message().find("pixelsX"), std::string::npos) << refused.error_message();
}

// One overall bar over the ladder's passes (issue 20: the fraction had
// reached 1 and started again for the check).
TEST(Service, ProgressIsOneBarOverTheLaddersPasses) {
  testing::TestServer server;
  auto stub = server.Stub();
  const v1::Scene scene = SceneFromJson(R"({
    "grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.01,
    "method": "ANGULAR_SPECTRUM",
    "sensor": {"width": 3e-3, "height": 3e-3, "pixelsX": 192, "pixelsY": 192}})");
  const Rendered r = Render(*stub, scene);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  // The render, its check at half the sampling, and (the sensor's point
  // samples alias) its check at 3/4.
  ASSERT_EQ(r.result.metadata().plan().passes_size(), 3);
  ASSERT_GE(r.progress.size(), 3u);
  bool last = false;
  for (std::size_t i = 0; i < r.progress.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(r.progress[i].fraction(), r.progress[i - 1].fraction()) << i;
    }
    EXPECT_NE(r.progress[i].stage().find(" of 3)"), std::string::npos) << r.progress[i].stage();
    last = last || r.progress[i].stage().find("(pass 3 of 3)") != std::string::npos;
  }
  EXPECT_TRUE(last);
}

TEST(Service, LargeImagesComeInChunksOfAtMostOneMebibyte) {
  testing::TestServer server;
  auto stub = server.Stub();
  v1::Scene scene = SceneFromJson(R"({"grating": {"slit": {"width": 100e-6}}, "distance": 0.05,
      "sensor": {"width": 4e-3, "height": 4e-3, "pixelsX": 1024, "pixelsY": 640}})");
  const Rendered r = Render(*stub, scene);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_GE(r.chunks, 3);  // 2.6 MB of floats
  EXPECT_EQ(r.pixels.size(), 1024u * 640u);
  // Pixel (512, 320) sits at x = y = +half a pitch: the slit's closed form there.
  const double x = 0.5 * 4e-3 / 1024;
  EXPECT_NEAR(r.pixels[320 * 1024 + 512], SlitFresnelIntensity(-50e-6, 50e-6, 550e-9, 0.05, x),
              1e-3);
}

TEST(Service, SecondIdenticalRequestIsACacheHitAndSoIsARestartFromDisk) {
  const fs::path dir = fs::temp_directory_path() / ("fringe-cache-" + std::to_string(getpid()));
  fs::remove_all(dir);
  server::ServiceConfig config;
  config.cache.disk.dir = dir.string();
  const v1::Scene scene = SceneFromJson(kGratingScene);
  std::vector<float> first;
  {
    testing::TestServer server(config);
    auto stub = server.Stub();
    const Rendered a = Render(*stub, scene);
    ASSERT_TRUE(a.status.ok()) << a.status.error_message();
    EXPECT_EQ(a.result.metadata().cache().hits(), 0);
    EXPECT_GT(a.result.metadata().cache().misses(), 0);
    const Rendered b = Render(*stub, scene);
    ASSERT_TRUE(b.status.ok());
    EXPECT_GT(b.result.metadata().cache().hits(), 0);
    EXPECT_EQ(b.result.metadata().cache().misses(), 0);
    EXPECT_EQ(b.result.metadata().cache().tiers(0), "memory");
    EXPECT_EQ(a.pixels, b.pixels);
    first = a.pixels;
  }
  {
    testing::TestServer restarted(config);
    auto stub = restarted.Stub();
    const Rendered c = Render(*stub, scene);
    ASSERT_TRUE(c.status.ok());
    EXPECT_EQ(c.result.metadata().cache().misses(), 0);
    EXPECT_EQ(c.result.metadata().cache().tiers(0), "disk");
    EXPECT_EQ(c.pixels, first);
  }
  // A corrupted file is detected, counted, recomputed and replaced.
  int corrupted = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".wdf") continue;
    std::fstream f(e.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(e.path()) / 2));
    f.put('\x5a').put('\xa5');
    ++corrupted;
  }
  ASSERT_GT(corrupted, 0);
  {
    testing::TestServer again(config);
    auto stub = again.Stub();
    const Rendered d = Render(*stub, scene);
    ASSERT_TRUE(d.status.ok());
    EXPECT_GT(d.result.metadata().cache().misses(), 0);  // recomputed, not served
    EXPECT_EQ(d.pixels, first);
    const server::CacheStatsSnapshot stats = again.service().cache().Stats();
    ASSERT_EQ(stats.tiers.size(), 2u);
    EXPECT_EQ(stats.tiers[1].corrupt, corrupted);
    // A truncated file too.
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.path().extension() == ".wdf") fs::resize_file(e.path(), 100);
  }
  {
    testing::TestServer last(config);
    auto stub = last.Stub();
    const Rendered e = Render(*stub, scene);
    ASSERT_TRUE(e.status.ok());
    EXPECT_EQ(e.pixels, first);
    EXPECT_GT(last.service().cache().Stats().tiers[1].corrupt, 0);
  }
  fs::remove_all(dir);
}

// A scene's 4D WDF is kept like the 1D ones (issue 17): a second request
// is a memory hit, a restarted server's a disk hit, each the same floats;
// another sample count is another entry.
TEST(Service, TheFourDWdfIsAMemoryHitThenADiskHitAfterARestart) {
  const fs::path dir = fs::temp_directory_path() / ("fringe-cache4d-" + std::to_string(getpid()));
  fs::remove_all(dir);
  server::ServiceConfig config;
  config.cache.disk.dir = dir.string();
  v1::WdfRequest four;
  *four.mutable_scene() = SceneFromJson(
      R"({"grating": {"circularAperture": {"diameter": 100e-6}}, "distance": 0.02,
          "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 16, "pixelsY": 16}})");
  four.set_four_d(true);
  four.set_samples(12);
  auto ask = [&](testing::TestServer& server) {
    v1::WdfResponse w;
    grpc::ClientContext ctx;
    const grpc::Status st = server.Stub()->ComputeWdf(&ctx, four, &w);
    EXPECT_TRUE(st.ok()) << st.error_message();
    return w;
  };
  std::string first;
  {
    testing::TestServer server(config);
    const v1::WdfResponse a = ask(server), b = ask(server);
    EXPECT_EQ(a.metadata().cache().misses(), 1);
    EXPECT_EQ(a.metadata().cache().hits(), 0);
    EXPECT_EQ(b.metadata().cache().hits(), 1);
    ASSERT_EQ(b.metadata().cache().tiers_size(), 1);
    EXPECT_EQ(b.metadata().cache().tiers(0), "memory");
    EXPECT_EQ(a.values(), b.values());
    ASSERT_EQ(a.values().size(), std::size_t{12} * 12 * 12 * 12 * 4);
    first = a.values();
    four.set_samples(10);
    EXPECT_EQ(ask(server).metadata().cache().misses(), 1);
    four.set_samples(12);
  }
  {
    testing::TestServer restarted(config);
    const v1::WdfResponse c = ask(restarted);
    EXPECT_EQ(c.metadata().cache().misses(), 0);
    ASSERT_EQ(c.metadata().cache().tiers_size(), 1);
    EXPECT_EQ(c.metadata().cache().tiers(0), "disk");
    EXPECT_EQ(c.values(), first);
    EXPECT_EQ(c.samples_x(), 12);
    EXPECT_NEAR(c.x_pitch() * 12, 100e-6, 1e-12);
  }
  fs::remove_all(dir);
}

TEST(Service, SixteenConcurrentClientsGetTheSameAnswerFromOneComputation) {
  server::ServiceConfig config;
  config.max_concurrent_renders = 16;
  testing::TestServer server(config);
  const v1::Scene scene = SceneFromJson(kGratingScene);
  std::vector<Rendered> results(16);
  std::vector<std::thread> clients;
  for (int i = 0; i < 16; ++i) {
    clients.emplace_back([&, i] {
      auto stub = server.Stub();
      results[static_cast<std::size_t>(i)] = Render(*stub, scene);
    });
  }
  for (auto& c : clients) c.join();
  for (const Rendered& r : results) {
    ASSERT_TRUE(r.status.ok()) << r.status.error_message();
    EXPECT_EQ(r.pixels, results[0].pixels);
  }
  const server::CacheStatsSnapshot stats = server.service().cache().Stats();
  EXPECT_EQ(stats.computations, 1);  // one WDF for all 16 (single flight, then memory)
}

TEST(Service, EveryBadInputClassGetsItsCodeAndTheServerKeepsServing) {
  server::ServiceConfig config;
  config.limits.max_pixels = 1 << 16;
  testing::TestServer server(config);
  auto stub = server.Stub();
  struct Case {
    const char* json;
    grpc::StatusCode code;
    const char* words;
  };
  const Case cases[] = {
      {R"({"distance": 0.1, "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "grating: exactly one kind"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1, "sensor": {"width": 1e-3}})",
       grpc::StatusCode::INVALID_ARGUMENT, "sensor.pixelsX must be 1..16384, got 0"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": -1,
          "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "distance"},
      {R"({"grating": {"slit": {"width": "NaN"}}, "distance": 0.1,
          "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "width"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1, "spectrum": {"weights": [1]},
          "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "spectrum.weights needs"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1,
          "spectrum": {"band": {"min": 4e-7, "max": 7e-7, "count": 0}},
          "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "spectrum.band.count"},
      {R"({"grating": {"amplitudeGrating": {"period": 4e-7, "width": 1e-5}}, "distance": 1e-5,
          "method": "FRESNEL", "sensor": {"width": 1e-5, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "below the wavelength"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1,
          "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 1024, "pixelsY": 1024}})",
       grpc::StatusCode::RESOURCE_EXHAUSTED, "max-pixels"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1,
          "elements": [{"grating": {"slit": {"width": 1e-4}}}],
          "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::UNIMPLEMENTED, "elements[0].grating"},
      {R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1, "samplingFactor": 0.1,
          "sensor": {"width": 1e-3, "pixelsX": 8}})",
       grpc::StatusCode::INVALID_ARGUMENT, "samplingFactor must be in [0.25, 16], got 0.1"},
  };
  for (const Case& c : cases) {
    const Rendered r = Render(*stub, SceneFromJson(c.json));
    EXPECT_EQ(r.status.error_code(), c.code) << c.json << "\n" << r.status.error_message();
    EXPECT_NE(r.status.error_message().find(c.words), std::string::npos)
        << r.status.error_message();
  }
  // Still serving.
  auto health = grpc::health::v1::Health::NewStub(server.Channel());
  grpc::ClientContext ctx;
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("fringe.v1.Renderer");
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(health->Check(&ctx, request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_TRUE(Render(*stub, SceneFromJson(kGratingScene)).status.ok());
}

TEST(Masks, EveryImageMaskThroughGrpcEqualsItsBuiltInTwin) {
  testing::TestServer server;
  auto stub = server.Stub();
  for (const testing::MaskCase& c : testing::MaskCases()) {
    const Rendered mask = Render(*stub, c.mask), twin = Render(*stub, c.twin);
    ASSERT_TRUE(mask.status.ok()) << c.name << ": " << mask.status.error_message();
    ASSERT_TRUE(twin.status.ok()) << c.name << ": " << twin.status.error_message();
    EXPECT_LT(testing::RelativeL2(mask.pixels, twin.pixels), c.twin.tolerance()) << c.name;
  }
}

TEST(Masks, BadMasksGetClearErrors) {
  testing::TestServer server;
  auto stub = server.Stub();
  const auto refused = [&](const std::string& amplitude, const std::string& words) {
    v1::Scene s = testing::MaskCases().front().mask;
    s.mutable_grating()->mutable_image()->set_amplitude(amplitude);
    const Rendered r = Render(*stub, s);
    EXPECT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << words;
    EXPECT_NE(r.status.error_message().find(words), std::string::npos) << r.status.error_message();
  };
  refused("GIF89a not a png at all, but long enough to hold a header",
          "grating.image.amplitude must be PNG bytes");
  // A 100-byte PNG whose header declares 100000 x 100000 pixels: refused
  // from its header, before any decoding.
  std::string huge = testing::EncodePng(1, 1, 1, 8, [](int, int, int) { return 1.0; });
  for (int i = 0; i < 2; ++i) {
    const std::uint32_t side = 100000;
    for (int b = 0; b < 4; ++b) huge[16 + 4 * i + b] = static_cast<char>(side >> (24 - 8 * b));
  }
  refused(huge, "the PNG declares 100000x100000 pixels; at most 16384 per side");
  std::string truncated = testing::MaskCases().front().amplitude_png;
  truncated.resize(truncated.size() / 2);
  refused(truncated, "grating.image.amplitude: the PNG is truncated");
  // A file name is the CLI's to read, never the server's.
  v1::Scene named = testing::MaskCases().front().mask;
  named.mutable_grating()->mutable_image()->set_amplitude_file("/etc/passwd");
  const Rendered r = Render(*stub, named);
  EXPECT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(r.status.error_message().find("grating.image.amplitudeFile (/etc/passwd) is read by "
                                          "the fringe CLI"),
            std::string::npos)
      << r.status.error_message();
}

TEST(Service, ACancelledRenderStopsPromptly) {
  testing::TestServer server;
  auto stub = server.Stub();
  // 2D FRESNEL over 200 wavelengths: many seconds of work.
  const char* const kScene = R"({
      "grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.05,
      "method": "FRESNEL", "spectrum": %s,
      "sensor": {"width": 2e-3, "height": 2e-3, "pixelsX": 256, "pixelsY": 256}})";
  const auto with = [&](const std::string& spectrum) {
    std::string json(kScene);
    json.replace(json.find("%s"), 2, spectrum);
    return SceneFromJson(json);
  };
  const v1::Scene scene = with(R"({"band": {"min": 4e-7, "max": 7e-7, "count": 200}})");
  // Warm up first: the first render of a geometry in a process spends ~1 s
  // before its first wavelength (FFTW planning), and that is not
  // interruptible. Measured plans, as a server's.
  SetFftPlanningEffort(FftEffort::kMeasure);
  (void)Render(*stub, scene, 3.0);  // warm, then cancelled (or done): either way
  // What one wavelength costs on this build (a sanitizer's is ~10x a
  // release's): the render may finish the wavelength it is in.
  const v1::Scene three = with(R"({"wavelengths": [4e-7, 5.5e-7, 7e-7]})");
  (void)Render(*stub, three);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(Render(*stub, three).status.ok());
  const double per_wavelength =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 3;
  SetFftPlanningEffort(FftEffort::kEstimate);
  const auto start = std::chrono::steady_clock::now();
  const Rendered r = Render(*stub, scene, 0.3);
  EXPECT_EQ(r.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  // The server notices and frees its slot soon after.
  while (server.service().in_flight() > 0 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(server.service().in_flight(), 0);
  // Within two wavelengths of the deadline (plus 0.1 s of scheduling), where
  // not stopping would take the ~200 wavelengths left.
  const double bound = 0.3 + 0.1 + 2 * per_wavelength;
  EXPECT_LT(seconds, bound) << "the render went on after its deadline (one wavelength is "
                            << per_wavelength << " s)";
  EXPECT_LT(bound, 0.3 + 0.5 * 200 * per_wavelength) << "the bound is too loose to test";
}

// Issue 19: a sweep streams its info, then each plane's header and floats,
// then a summary; the planes equal the core's sweep; bad ranges are
// refused naming the field; it holds one render slot, and a cancelled one
// frees it within 150 ms.
struct SweptReply {
  grpc::Status status;
  v1::SweepInfo info;
  std::vector<v1::SweepPlane> planes;
  std::vector<std::vector<float>> pixels;
  v1::SweepSummary summary;
};

SweptReply Sweep(v1::Renderer::Stub& stub, const v1::SweepRequest& request,
                 grpc::ClientContext* ctx) {
  SweptReply out;
  auto reader = stub.RenderSweep(ctx, request);
  v1::SweepResponse r;
  while (reader->Read(&r)) {
    if (r.has_info()) out.info = r.info();
    if (r.has_plane()) {
      out.planes.push_back(r.plane());
      out.pixels.emplace_back(static_cast<std::size_t>(r.plane().info().float_count()));
    }
    if (r.has_chunk() && !out.pixels.empty()) {
      std::memcpy(out.pixels.back().data() + r.chunk().offset(), r.chunk().data().data(),
                  r.chunk().data().size());
    }
    if (r.has_summary()) out.summary = r.summary();
  }
  out.status = reader->Finish();
  return out;
}

v1::SweepRequest TalbotSweep(int count) {
  v1::SweepRequest request;
  *request.mutable_scene() = SceneFromJson(R"({
      "grating": {"amplitudeGrating": {"period": 20e-6, "width": 1e-3}},
      "spectrum": {"wavelengths": [550e-9]}, "distance": 1e-3,
      "sensor": {"width": 100e-6, "pixelsX": 200}})");
  request.mutable_axis()->set_parameter(v1::DISTANCE);
  request.mutable_axis()->set_first(0.1e-3);
  request.mutable_axis()->set_last(1.4545e-3);
  request.mutable_axis()->set_count(count);
  return request;
}

TEST(Service, ASweepStreamsEachPlaneAsTheCoreMakesIt) {
  testing::TestServer server;
  auto stub = server.Stub();
  const v1::SweepRequest request = TalbotSweep(8);
  grpc::ClientContext ctx;
  const SweptReply r = Sweep(*stub, request, &ctx);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_EQ(r.info.method(), v1::ANGULAR_SPECTRUM);
  EXPECT_EQ(r.info.values_size(), 8);
  EXPECT_EQ(r.info.field(), "distance");
  EXPECT_EQ(r.info.plane().width(), 200);
  EXPECT_EQ(r.info.plane().float_count(), 200);
  ASSERT_EQ(r.planes.size(), 8u);
  EXPECT_EQ(r.summary.planes(), 8);
  EXPECT_GT(r.summary.timings().compute_seconds(), 0);
  std::vector<std::vector<float>> core;
  const SceneDesc scene = *server::SceneFromProto(request.scene());
  ASSERT_TRUE(RenderSweep(scene, *server::SweepAxisFromProto(request.axis()), {},
                          {nullptr,
                           [&](int, double, RenderedImage&& img) {
                             core.push_back(img.pixels);
                             return true;
                           }})
                  .ok());
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(r.planes[i].index(), i);
    EXPECT_DOUBLE_EQ(r.planes[i].value(), r.info.values(i));
    EXPECT_EQ(r.planes[i].metadata().method(), v1::ANGULAR_SPECTRUM);
    EXPECT_EQ(r.pixels[i], core[i]) << "plane " << i;
  }
  // Refused before any work, naming the field.
  v1::SweepRequest reversed = request;
  reversed.mutable_axis()->set_last(0.05e-3);
  grpc::ClientContext bad;
  const SweptReply refused = Sweep(*stub, reversed, &bad);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(refused.status.error_message(),
            "axis.last must be >= axis.first (a sweep runs upward), got 5e-05 < 0.0001");
  EXPECT_TRUE(refused.planes.empty());
  // An axis parameter the enum lacks.
  v1::SweepRequest unknown = request;
  unknown.mutable_axis()->set_parameter(static_cast<v1::SweepParameter>(9));
  grpc::ClientContext bad_parameter;
  const SweptReply odd = Sweep(*stub, unknown, &bad_parameter);
  EXPECT_EQ(odd.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(odd.status.error_message(),
            "axis.parameter must be DISTANCE, ANGLE_X, SOURCE_X or WAVELENGTH, got 9");
  // The dry run: the info and an empty summary, no plane, no slot.
  v1::SweepRequest dry = request;
  dry.set_plan_only(true);
  grpc::ClientContext planned_ctx;
  const SweptReply planned = Sweep(*stub, dry, &planned_ctx);
  ASSERT_TRUE(planned.status.ok()) << planned.status.error_message();
  EXPECT_EQ(planned.info.method(), v1::ANGULAR_SPECTRUM);
  EXPECT_EQ(planned.info.reason(), r.info.reason());
  EXPECT_GT(planned.info.predicted_seconds(), 0);
  EXPECT_TRUE(planned.planes.empty());
  EXPECT_EQ(planned.summary.planes(), 0);
}

TEST(Service, ASweepHoldsOneRenderSlotAndACancelledOneFreesItPromptly) {
  server::ServiceConfig config;
  config.max_concurrent_renders = 1;
  testing::TestServer server(config);
  auto stub = server.Stub();
  // Many planes of a 2D scene, each its own render: seconds of work.
  v1::SweepRequest request;
  *request.mutable_scene() = SceneFromJson(R"({
      "grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.05,
      "method": "FRESNEL", "sensor": {"width": 2e-3, "height": 2e-3, "pixelsX": 64,
      "pixelsY": 64}})");
  request.mutable_axis()->set_parameter(v1::DISTANCE);
  request.mutable_axis()->set_first(0.02);
  request.mutable_axis()->set_last(0.2);
  request.mutable_axis()->set_count(4000);
  grpc::ClientContext ctx;
  auto reader = stub->RenderSweep(&ctx, request);
  v1::SweepResponse r;
  int planes = 0;
  // What a plane takes on this build (a sanitizer's is ~10x a release's):
  // the sweep may finish the plane it is in.
  std::chrono::steady_clock::time_point first_plane;
  while (planes < 3 && reader->Read(&r)) {
    if (!r.has_plane()) continue;
    if (++planes == 1) first_plane = std::chrono::steady_clock::now();
  }
  ASSERT_EQ(planes, 3);
  const double per_plane =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - first_plane).count() / 2;
  EXPECT_EQ(server.service().in_flight(), 1);
  // The sweep is one render: another is refused while it runs.
  const Rendered other = Render(*stub, request.scene());
  EXPECT_EQ(other.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const auto start = std::chrono::steady_clock::now();
  ctx.TryCancel();
  while (server.service().in_flight() > 0 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  while (reader->Read(&r)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_EQ(server.service().in_flight(), 0);
  // Within 150 ms (the issue's bound) of a release build's cancel, where
  // the plane in flight may finish first (a 64^2 FRESNEL render, a few ms
  // here, tens under a sanitizer).
  EXPECT_LT(seconds, 0.15 + per_plane)
      << "the slot stayed held after the cancel (a plane is " << per_plane << " s)";
  // (Not stopping would take the ~4000 planes left.)
  EXPECT_LT(0.15 + per_plane, 0.5 * 3997 * per_plane) << "the bound is too loose to test";
}

// Planning rays may take many seconds (an extended source's points, each
// a 4D stream weighed, then doublings checked against a render): a client
// whose deadline passes frees the slot soon after, where the plan left
// alone runs about 17 s here (each step checks the flag: a 4D stream per
// 64th of its cells, a draw per batch).
TEST(Service, ARaysRequestPastItsDeadlineStopsPlanning) {
  testing::TestServer server;
  auto stub = server.Stub();
  v1::RaysRequest rays;
  *rays.mutable_scene() = SceneFromJson(R"({
      "grating": {"circularAperture": {"diameter": 0.1e-3}}, "distance": 0.02,
      "source": {"extendedSource": {"diameter": 1e-3, "distance": 0.5}},
      "spectrum": {"wavelengths": [550e-9]},
      "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 16, "pixelsY": 16}})");
  const auto start = std::chrono::steady_clock::now();
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  auto reader = stub->RenderRays(&ctx, rays);
  v1::RaysResponse r;
  while (reader->Read(&r)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  while (server.service().in_flight() > 0 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(server.service().in_flight(), 0);
  EXPECT_LT(seconds, 3.0) << "planning went on after the deadline";
}

// Issue 17: a LOW_RANK scene's factors and slices are kept like the WDFs:
// the second identical render is a memory hit, a restarted server's a disk
// hit, each with the first's floats.
TEST(Service, ALowRankSceneIsAMemoryHitThenADiskHitAfterARestart) {
  const fs::path dir = fs::temp_directory_path() / ("fringe-lowrank-" + std::to_string(getpid()));
  fs::remove_all(dir);
  server::ServiceConfig config;
  config.cache.disk.dir = dir.string();
  const v1::Scene scene = SceneFromJson(R"({"grating": {"circularAperture": {"diameter": 3e-4}},
      "distance": 0.02, "method": "WDF",
      "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 24, "pixelsY": 24}})");
  std::vector<float> first;
  {
    testing::TestServer server(config);
    auto stub = server.Stub();
    const Rendered a = Render(*stub, scene), b = Render(*stub, scene);
    ASSERT_TRUE(a.status.ok()) << a.status.error_message();
    ASSERT_TRUE(b.status.ok()) << b.status.error_message();
    EXPECT_EQ(a.result.metadata().dimension(), "LOW_RANK");
    EXPECT_EQ(a.result.metadata().cache().misses(), 1);
    EXPECT_EQ(b.result.metadata().cache().hits(), 1);
    EXPECT_EQ(b.result.metadata().cache().tiers(0), "memory");
    EXPECT_EQ(a.pixels, b.pixels);
    first = a.pixels;
  }
  {
    testing::TestServer restarted(config);
    const Rendered c = Render(*restarted.Stub(), scene);
    ASSERT_TRUE(c.status.ok()) << c.status.error_message();
    EXPECT_EQ(c.result.metadata().cache().misses(), 0);
    ASSERT_EQ(c.result.metadata().cache().tiers_size(), 1);
    EXPECT_EQ(c.result.metadata().cache().tiers(0), "disk");
    EXPECT_EQ(c.pixels, first);
  }
  // AUTO under an extended source weighs the WDF by its part (made by the
  // forecast, then kept): after a restart it says where that part came
  // from (it had said "memory", where the render found it after the
  // forecast loaded it).
  v1::Scene extended = scene;
  extended.set_method(v1::AUTO);
  extended.mutable_source()->mutable_extended_source()->set_diameter(1e-3);
  extended.mutable_source()->mutable_extended_source()->set_distance(0.5);
  {
    testing::TestServer server(config);
    const Rendered a = Render(*server.Stub(), extended);
    ASSERT_TRUE(a.status.ok()) << a.status.error_message();
    EXPECT_EQ(a.result.metadata().method(), v1::WDF) << a.result.metadata().reason();
    EXPECT_EQ(a.result.metadata().cache().misses(), 1);
  }
  {
    testing::TestServer restarted(config);
    const Rendered b = Render(*restarted.Stub(), extended);
    ASSERT_TRUE(b.status.ok()) << b.status.error_message();
    EXPECT_EQ(b.result.metadata().method(), v1::WDF);
    ASSERT_EQ(b.result.metadata().cache().tiers_size(), 1);
    EXPECT_EQ(b.result.metadata().cache().tiers(0), "disk");
  }
  fs::remove_all(dir);
}

// An entry its decoder cannot read (throwing, as on an allocation its
// sizes ask for) is corrupt like one that fails its checks: removed,
// counted, recomputed and written again, never a failed request.
TEST(WdfCache, AnEntryItsDecoderThrowsOnIsRecomputed) {
  const fs::path dir = fs::temp_directory_path() / ("fringe-throws-" + std::to_string(getpid()));
  fs::remove_all(dir);
  const server::CacheConfig config{.disk = {.dir = dir.string()}};
  int computed = 0;
  auto compute = [&]() -> StatusOr<PreparedWdfStore::Computed> {
    ++computed;
    return PreparedWdfStore::Computed{std::make_shared<const int>(7), 64};
  };
  bool throws = false;
  const PreparedWdfStore::ObjectCodec codec{
      [](const void* o) { return std::to_string(*static_cast<const int*>(o)); },
      [&](std::string_view bytes) -> StatusOr<PreparedWdfStore::Computed> {
        if (throws) throw std::bad_alloc();
        return PreparedWdfStore::Computed{
            std::make_shared<const int>(std::stoi(std::string(bytes))), 64};
      }};
  {
    server::WdfCache cache(config);
    ASSERT_TRUE(cache.GetOrComputeObject("test/a", compute, &codec).ok());
  }
  {
    server::WdfCache cache(config);
    auto found = cache.GetOrComputeObject("test/a", compute, &codec);
    ASSERT_TRUE(found.ok());
    EXPECT_EQ(found->tier, StoreTier::kDisk);
    EXPECT_EQ(computed, 1);
  }
  throws = true;
  {
    server::WdfCache cache(config);
    auto found = cache.GetOrComputeObject("test/a", compute, &codec);
    ASSERT_TRUE(found.ok()) << found.status();
    EXPECT_EQ(found->tier, StoreTier::kComputed);
    EXPECT_EQ(*std::static_pointer_cast<const int>(found->object), 7);
    EXPECT_EQ(computed, 2);
    EXPECT_EQ(cache.Stats().tiers[1].corrupt, 1);
    EXPECT_TRUE(fs::exists(cache.PathFor("test/a")));  // written again
  }
  fs::remove_all(dir);
}

// The memory tier keeps other prepared objects beside the WDFs: bounded by
// the same bytes (the oldest evicted), an error returned and not kept.
TEST(WdfCache, KeepsOtherObjectsInMemoryWithinItsBytes) {
  server::WdfCache cache(server::CacheConfig{.memory_bytes = 10000});
  int computed = 0;
  auto get = [&](const std::string& key) {
    return cache.GetOrComputeObject(
        key,
        [&]() -> StatusOr<PreparedWdfStore::Computed> {
          ++computed;
          return PreparedWdfStore::Computed{std::make_shared<const int>(computed), 6000};
        },
        nullptr);
  };
  auto a = get("lowrank/a");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->tier, StoreTier::kComputed);
  EXPECT_TRUE(cache.Holds("lowrank/a"));
  auto again = get("lowrank/a");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->tier, StoreTier::kMemory);
  EXPECT_EQ(*std::static_pointer_cast<const int>(again->object), 1);
  ASSERT_TRUE(get("lowrank/b").ok());  // 12 kB > 10 kB: a is evicted
  EXPECT_FALSE(cache.Holds("lowrank/a"));
  EXPECT_EQ(get("lowrank/a")->tier, StoreTier::kComputed);
  EXPECT_EQ(computed, 3);
  const server::CacheStatsSnapshot stats = cache.Stats();
  EXPECT_EQ(stats.tiers.front().hits, 1);
  EXPECT_GE(stats.tiers.front().evictions, 1);
  auto failed = cache.GetOrComputeObject(
      "lowrank/c",
      [] { return StatusOr<PreparedWdfStore::Computed>(ResourceExhaustedError("too big")); },
      nullptr);
  EXPECT_EQ(failed.status().code(), StatusCode::kResourceExhausted);
  EXPECT_FALSE(cache.Holds("lowrank/c"));
}

// Issue 16 item 6 through the server: a second user's render of the same
// grating at a new distance is a cache hit (the band's ladder), equal to a
// cold server's render there. (One wavelength: several of a paraxial scene
// take the WDF's slices, cheaper than a hit and made per render,
// wdf_slice_test.cc.)
TEST(Service, TheSameGratingAtANewDistanceIsACacheHit) {
  auto at = [](double z) {
    return SceneFromJson(R"({
      "grating": {"amplitudeGrating": {"period": 20e-6, "width": 0.2e-3}},
      "spectrum": {"wavelengths": [550e-9]},
      "method": "WDF", "sensor": {"width": 2e-3, "pixelsX": 400}, "distance": )" +
                         std::to_string(z) + "}");
  };
  testing::TestServer server;
  auto stub = server.Stub();
  const Rendered first = Render(*stub, at(0.07));
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  EXPECT_GT(first.result.metadata().cache().misses(), 0);
  const Rendered second = Render(*stub, at(0.08));
  ASSERT_TRUE(second.status.ok()) << second.status.error_message();
  EXPECT_GT(second.result.metadata().cache().hits(), 0);
  EXPECT_EQ(second.result.metadata().cache().misses(), 0);
  testing::TestServer cold_server;
  auto cold_stub = cold_server.Stub();
  const Rendered cold = Render(*cold_stub, at(0.08));
  ASSERT_TRUE(cold.status.ok());
  EXPECT_GT(cold.result.metadata().cache().misses(), 0);
  EXPECT_EQ(second.pixels, cold.pixels);
}

// Issue 16 item 7 through the server: AUTO takes the WDF wherever the cache
// holds it warm and that is the cheapest method (a 2 mm grating under a 4 mm
// disk: FRESNEL sums 32 points; the cached coherence-weighted WDF is one
// projection), from memory and, after a restart, from disk.
TEST(Service, AutoTakesTheWdfTheCacheHoldsForAnExtendedSource) {
  const fs::path dir = fs::temp_directory_path() / ("fringe-warm-" + std::to_string(getpid()));
  fs::remove_all(dir);
  server::ServiceConfig config;
  config.cache.disk.dir = dir.string();
  const char* json = R"({
    "grating": {"amplitudeGrating": {"period": 50e-6, "width": 2e-3}},
    "source": {"extendedSource": {"diameter": 4e-3, "distance": 1.0}},
    "spectrum": {"wavelengths": [500e-9]},
    "distance": 0.5, "sensor": {"width": 8.192e-3, "pixelsX": 1024}})";
  v1::Scene scene = SceneFromJson(json);
  std::vector<float> by_wdf;
  {
    testing::TestServer server(config);
    auto stub = server.Stub();
    const Rendered cold = Render(*stub, scene);
    ASSERT_TRUE(cold.status.ok()) << cold.status.error_message();
    EXPECT_EQ(cold.result.metadata().method(), v1::FRESNEL) << cold.result.metadata().reason();
    v1::Scene wdf = scene;
    wdf.set_method(v1::WDF);
    const Rendered filled = Render(*stub, wdf);
    ASSERT_TRUE(filled.status.ok()) << filled.status.error_message();
    by_wdf = filled.pixels;
    const Rendered warm = Render(*stub, scene);
    ASSERT_TRUE(warm.status.ok());
    EXPECT_EQ(warm.result.metadata().method(), v1::WDF) << warm.result.metadata().reason();
    EXPECT_GT(warm.result.metadata().cache().hits(), 0);
    EXPECT_EQ(warm.result.metadata().cache().misses(), 0);
    EXPECT_EQ(warm.pixels, by_wdf);
    double diff = 0, norm = 0;
    for (std::size_t i = 0; i < warm.pixels.size(); ++i) {
      diff += std::pow(warm.pixels[i] - cold.pixels[i], 2);
      norm += std::pow(cold.pixels[i], 2);
    }
    EXPECT_LT(std::sqrt(diff / norm), 0.01);
  }
  {
    testing::TestServer restarted(config);
    auto stub = restarted.Stub();
    const Rendered warm = Render(*stub, scene);
    ASSERT_TRUE(warm.status.ok());
    EXPECT_EQ(warm.result.metadata().method(), v1::WDF) << warm.result.metadata().reason();
    EXPECT_EQ(warm.result.metadata().cache().tiers(0), "disk");
    EXPECT_EQ(warm.pixels, by_wdf);
  }
  fs::remove_all(dir);
}

TEST(Service, RaysWdfAndCacheStatsRpcs) {
  testing::TestServer server;
  auto stub = server.Stub();
  v1::RaysRequest rays;
  *rays.mutable_scene() = SceneFromJson(kGratingScene);
  rays.set_count(5000);
  rays.set_batch_size(1000);
  grpc::ClientContext ctx;
  auto reader = stub->RenderRays(&ctx, rays);
  v1::RaysResponse r;
  int batches = 0;
  long long n = 0;
  double power = 0;
  v1::RenderMetadata head;
  while (reader->Read(&r)) {
    if (r.has_metadata()) head = r.metadata();
    if (r.has_batch()) {
      ++batches;
      n += r.batch().x_size();
      for (double w : r.batch().weight()) power += w;
      EXPECT_EQ(r.batch().x_size(), r.batch().weight_size());
    }
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_GE(batches, 5);
  // The budget by part (issue 18): the render the rays are checked
  // against, and the rays' binning against it, measured; their sum is the
  // estimate.
  ASSERT_EQ(head.plan().error_budget_size(), 2) << head.DebugString();
  EXPECT_EQ(head.plan().error_budget(0).part(), "method and sampling");
  EXPECT_FALSE(head.plan().error_budget(0).measured());
  EXPECT_EQ(head.plan().error_budget(1).part(), "rays");
  EXPECT_TRUE(head.plan().error_budget(1).measured());
  EXPECT_DOUBLE_EQ(head.plan().error_budget(1).estimate(), head.binned_error());
  EXPECT_GT(head.binned_error(), 0);
  EXPECT_DOUBLE_EQ(head.plan().error_budget_total(), head.estimated_error());
  EXPECT_NEAR(static_cast<double>(n), 5000, 10);
  // Ray power per metre of y = the open area of the grating: half of 0.2 mm.
  EXPECT_NEAR(power, 0.1e-3, 0.02e-3);

  v1::WdfRequest wdf;
  *wdf.mutable_scene() = SceneFromJson(kGratingScene);
  wdf.set_samples(256);
  v1::WdfResponse w;
  grpc::ClientContext c2;
  ASSERT_TRUE(stub->ComputeWdf(&c2, wdf, &w).ok());
  EXPECT_EQ(w.samples_x(), 256);
  EXPECT_EQ(w.values().size(), static_cast<std::size_t>(w.samples_x()) * w.samples_u() * 4);
  wdf.set_picture(true);
  grpc::ClientContext c3;
  ASSERT_TRUE(stub->ComputeWdf(&c3, wdf, &w).ok());
  EXPECT_EQ(w.png().substr(1, 3), "PNG");

  // The 4D WDF of a 2D grating (issue 17): its four axes, the floats of
  // every (x, y, u, v) cell, or the paper's tiles; bad counts named.
  v1::WdfRequest four;
  *four.mutable_scene() = SceneFromJson(
      R"({"grating": {"circularAperture": {"diameter": 100e-6}}, "distance": 0.02,
          "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 16, "pixelsY": 16}})");
  four.set_four_d(true);
  four.set_samples(12);
  four.set_samples_y(10);
  v1::WdfResponse w4;
  grpc::ClientContext c3a;
  ASSERT_TRUE(stub->ComputeWdf(&c3a, four, &w4).ok());
  EXPECT_EQ(w4.samples_x(), 12);
  EXPECT_EQ(w4.samples_y(), 10);
  EXPECT_EQ(w4.samples_u(), 12);
  EXPECT_EQ(w4.samples_v(), 10);
  EXPECT_NEAR(w4.x_pitch() * 12, 100e-6, 1e-12);
  EXPECT_GT(w4.v_pitch(), 0);
  EXPECT_EQ(w4.values().size(), std::size_t{12} * 10 * 12 * 10 * 4);
  four.set_picture(true);
  grpc::ClientContext c3b;
  ASSERT_TRUE(stub->ComputeWdf(&c3b, four, &w4).ok());
  EXPECT_EQ(w4.png().substr(1, 3), "PNG");
  // The default fits a reply as floats (24^4); more is refused before it is made.
  four.set_picture(false);
  four.set_samples(0);
  four.set_samples_y(0);
  grpc::ClientContext c3d;
  ASSERT_TRUE(stub->ComputeWdf(&c3d, four, &w4).ok());
  EXPECT_EQ(w4.samples_x(), 24);
  EXPECT_EQ(w4.samples_y(), 24);
  four.set_samples(40);
  grpc::ClientContext c3e;
  const grpc::Status big = stub->ComputeWdf(&c3e, four, &w4);
  EXPECT_EQ(big.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(big.error_message().find("3.5 MiB"), std::string::npos) << big.error_message();
  four.set_samples_y(-1);
  grpc::ClientContext c3c;
  const grpc::Status bad = stub->ComputeWdf(&c3c, four, &w4);
  EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bad.error_message().find("samplesY"), std::string::npos) << bad.error_message();

  grpc::ClientContext c4;
  v1::CacheStats stats;
  ASSERT_TRUE(stub->GetCacheStats(&c4, v1::CacheStatsRequest(), &stats).ok());
  ASSERT_GE(stats.tiers_size(), 1);
  EXPECT_EQ(stats.tiers(0).name(), "memory");

  // A WDF render fills the memory tier; ClearCache empties it.
  ASSERT_TRUE(Render(*stub, SceneFromJson(kGratingScene)).status.ok());
  grpc::ClientContext c5;
  ASSERT_TRUE(stub->GetCacheStats(&c5, v1::CacheStatsRequest(), &stats).ok());
  EXPECT_GT(stats.tiers(0).entries(), 0);
  EXPECT_GT(stats.tiers(0).bytes(), 0);
  grpc::ClientContext c6;
  v1::ClearCacheRequest clear;
  clear.set_memory(true);
  ASSERT_TRUE(stub->ClearCache(&c6, clear, &stats).ok());
  EXPECT_EQ(stats.tiers(0).entries(), 0);
  EXPECT_EQ(stats.tiers(0).bytes(), 0);
  grpc::ClientContext c7;
  v1::ServerInfo info;
  ASSERT_TRUE(stub->GetServerInfo(&c7, v1::CacheStatsRequest(), &info).ok());
  EXPECT_EQ(info.version(), FRINGE_VERSION);
}

// GetServerInfo says what the server holds to: its limits as configured,
// every method and output, the cache's tiers (an unusable disk tier off,
// with why), auth and TLS.
TEST(Service, ServerInfoReportsTheLimitsMethodsTiersAndAccess) {
  server::ServiceConfig config;
  config.limits.max_pixels = 12345;
  config.limits.max_wavelengths = 7;
  config.limits.max_grating_samples = 4096;
  config.limits.max_wdf_bytes = 1 << 28;
  config.limits.max_window_samples = 1 << 18;
  config.max_rays = 999;
  config.max_concurrent_renders = 3;
  config.threads = 2;
  config.cache.memory_bytes = 1 << 22;
  config.cache.disk.dir = "/proc/nope";
  config.tls = true;  // (as main sets them from --tls-cert and --http-listen)
  config.http = true;
  testing::TestServer server(config);
  auto stub = server.Stub();
  grpc::ClientContext ctx;
  v1::ServerInfo info;
  ASSERT_TRUE(stub->GetServerInfo(&ctx, v1::CacheStatsRequest(), &info).ok());
  EXPECT_EQ(info.limits().max_pixels(), 12345);
  EXPECT_EQ(info.limits().max_wavelengths(), 7);
  EXPECT_EQ(info.limits().max_grating_samples(), 4096);
  EXPECT_EQ(info.limits().max_wdf_bytes(), 1 << 28);
  EXPECT_EQ(info.limits().max_window_samples(), 1 << 18);
  EXPECT_EQ(info.limits().max_rays(), 999);
  EXPECT_EQ(info.limits().max_concurrent_renders(), 3);
  EXPECT_EQ(info.limits().max_message_bytes(), 4 << 20);
  EXPECT_EQ(info.threads_per_render(), 2);
  ASSERT_EQ(info.methods_size(), v1::Method_descriptor()->value_count());
  EXPECT_EQ(info.methods(0), v1::AUTO);
  EXPECT_EQ(std::vector<std::string>(info.outputs().begin(), info.outputs().end()),
            (std::vector<std::string>{"INTENSITY", "RGB", "SPECTRAL"}));
  ASSERT_EQ(info.cache_tiers_size(), 2);
  EXPECT_EQ(info.cache_tiers(0).name(), "memory");
  EXPECT_EQ(info.cache_tiers(0).capacity_bytes(), 1 << 22);
  EXPECT_TRUE(info.cache_tiers(0).available());
  EXPECT_EQ(info.cache_tiers(1).name(), "disk");
  EXPECT_FALSE(info.cache_tiers(1).available());
  EXPECT_NE(info.cache_tiers(1).problem().find("/proc/nope"), std::string::npos);
  EXPECT_TRUE(info.tls());
  EXPECT_TRUE(info.http());
  EXPECT_FALSE(info.auth_required());  // (with tokens: Tokens.GrpcNeedsTheToken...)
  // The scene is still rendered, from memory.
  const Rendered r = Render(*stub, SceneFromJson(kGratingScene));
  EXPECT_TRUE(r.status.ok()) << r.status.error_message();
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Every example scene parses, renders without NaN or Inf, and its intensity
// is never below -1e-6 of its peak (the paper's Section 4.2 claim, and no
// negative value clamped away).
TEST(Examples, EveryExampleRendersFiniteAndNonNegative) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FRINGE_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    v1::Scene proto;
    ASSERT_EQ(v1::ParseJson(text.str(), &proto), "") << entry.path();
    auto scene = server::SceneFromProto(proto);
    ASSERT_TRUE(scene.ok()) << entry.path() << ": " << scene.status();
    auto plan = PlanScene(*scene);
    ASSERT_TRUE(plan.ok()) << entry.path() << ": " << plan.status();
    auto img = RenderScene(*scene);
    ASSERT_TRUE(img.ok()) << entry.path() << ": " << img.status();
    // Its plan (issue 18): the same regime; the same method unless a check
    // the plan names changed it; the render's estimate within the plan's
    // budget, or a warning says otherwise.
    const RenderDiagnostics& planned = plan->diagnostics;
    EXPECT_EQ(planned.fresnel_number, img->diagnostics.fresnel_number) << entry.path();
    EXPECT_EQ(planned.max_angle, img->diagnostics.max_angle) << entry.path();
    if (planned.method != img->diagnostics.method) {
      EXPECT_FALSE(plan->checks.empty()) << entry.path();
    }
    if (img->diagnostics.warnings.empty()) {
      EXPECT_LE(img->diagnostics.estimated_error, plan->error_budget_total * (1 + 1e-9))
          << entry.path();
    }
    float peak = 0, low = 0;
    for (float v : img->pixels) {
      ASSERT_TRUE(std::isfinite(v)) << entry.path();
      peak = std::max(peak, v);
      low = std::min(low, v);
    }
    EXPECT_GT(peak, 0) << entry.path();
    if (scene->output != OutputKind::kRgb) {  // linear sRGB may leave the gamut
      EXPECT_GE(low, -1e-6 * peak) << entry.path();
    }
    EXPECT_FALSE(img->diagnostics.reason.empty()) << entry.path();
    // An example warns only where it means to show that regime, and its
    // description says so ("Warns: CODE"; four had warned UNDERSAMPLED of
    // themselves, the Talbot one NON_PARAXIAL); none outgrows its window.
    EXPECT_FALSE(proto.description().empty()) << entry.path();
    for (const Warning& w : img->diagnostics.warnings) {
      EXPECT_NE(w.code, WarningCode::kWrapped) << entry.path() << ": " << w.message;
      const std::string marker = std::string("Warns: ") + WarningCodeName(w.code);
      EXPECT_NE(proto.description().find(marker), std::string::npos)
          << entry.path() << " warns " << WarningCodeName(w.code) << " (" << w.message
          << ") without \"" << marker << "\" in its description";
    }
    ++count;
  }
  EXPECT_GE(count, 10);
}

}  // namespace
}  // namespace fringe
