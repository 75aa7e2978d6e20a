// Issue 16 item 3: a scene's rays keep SCENE.md's contract. Binned on the
// scene's sensor (weights landing in a pixel after straight travel, over its
// area), they give the scene's render (pixel averages) within the tolerance,
// at the density the planner chose, on six kinds of scene; a count asked for
// is honoured exactly; a tolerance the server's max-rays cannot meet is
// refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>
#include <thread>

#include "fringe/phase_space/rays.h"
#include "fringe/phase_space/scene_wdf.h"
#include "fringe/render/render.h"

namespace fringe {
namespace {

struct RayCase {
  std::string name;
  SceneDesc scene;
};

SceneDesc Line(GratingDesc g, double z, double width, int pixels) {
  SceneDesc s;
  s.grating = std::move(g);
  s.distance = z;
  s.sensor = {.width = width, .pixels_x = pixels};
  s.spectrum = WavelengthList{{550e-9}, {}};
  return s;
}

std::vector<RayCase> Cases() {
  std::vector<RayCase> out;
  out.push_back({"slit", Line(Slit{60e-6}, 0.01, 0.4e-3, 40)});
  out.push_back({"double slit", Line(DoubleSlit{10e-6, 40e-6}, 5e-3, 0.3e-3, 60)});
  SceneDesc grating = Line(AmplitudeGrating{.period = 20e-6, .width = 0.2e-3}, 0.02, 1e-3, 100);
  grating.spectrum = WavelengthList{{500e-9, 600e-9}, {}};
  out.push_back({"grating, two wavelengths", grating});
  SceneDesc rect = Line(RectAperture{60e-6, 40e-6}, 0.01, 0.4e-3, 16);
  rect.sensor = {.width = 0.4e-3, .height = 0.4e-3, .pixels_x = 16, .pixels_y = 16};
  rect.method = Method::kFresnel;
  rect.tolerance = 0.02;
  out.push_back({"separable 2D", rect});
  SceneDesc disk = Line(DoubleSlit{10e-6, 40e-6}, 0.02, 0.8e-3, 80);
  disk.source = ExtendedSource{.diameter = 2e-3, .distance = 0.2};
  out.push_back({"extended source", disk});
  SceneDesc tilted = Line(Slit{60e-6}, 0.01, 0.6e-3, 60);
  tilted.source = PlaneWave{.angle_x = 0.02};
  out.push_back({"tilted beam", tilted});
  return out;
}

std::vector<double> Binned(const RayBatch& rays, const SceneDesc& s) {
  const Grid1D sx = Grid1D::Symmetric(s.sensor.pixels_x, s.sensor.width / s.sensor.pixels_x);
  if (s.sensor.pixels_y == 1) return BinRays(rays, s.distance, sx);
  const Grid1D sy = Grid1D::Symmetric(s.sensor.pixels_y, s.sensor.height / s.sensor.pixels_y);
  return BinRays2D(rays, s.distance, sx, sy);
}

TEST(SceneRays, BinnedAtTheChosenDensityTheyMeetTheToleranceOnSixScenes) {
  for (const RayCase& c : Cases()) {
    SCOPED_TRACE(c.name);
    auto plan = PlanSceneRays(c.scene, {.seed = 3}, 1 << 24);
    ASSERT_TRUE(plan.ok()) << plan.status();
    auto rays = SceneRays(c.scene, {.seed = 3}, 1 << 24);
    ASSERT_TRUE(rays.ok()) << rays.status();
    ASSERT_EQ(static_cast<std::int64_t>(rays->size()), plan->rays);
    SceneDesc averaged = c.scene;
    averaged.sensor.integrate = true;
    auto render = RenderScene(averaged);
    ASSERT_TRUE(render.ok()) << render.status();
    // A 1D scene's rays are per metre of y of the grating (dirY = 0): the
    // render's line is theirs times the source's spread along y.
    std::vector<double> want(render->pixels.begin(), render->pixels.end());
    if (c.scene.sensor.pixels_y == 1) {
      const double spread =
          FreeAxisFactor(c.scene.source, 550e-9, c.scene.distance, Grid1D{1, 1, 0}).front();
      for (double& v : want) v /= spread;
    }
    const double error = RelativeL2(Binned(*rays, c.scene), want);
    EXPECT_LT(error, c.scene.tolerance) << rays->size() << " rays";
    // The plan measured what a user measures, and says so.
    EXPECT_NEAR(plan->binned_error, error, 1e-6);  // (its reference sums float32 planes)
    EXPECT_NE(plan->error_basis.find("measured"), std::string::npos) << plan->error_basis;
    EXPECT_TRUE(plan->warnings.empty()) << plan->warnings.front().message;
    // Far fewer than independent draws by |W| would need, pixels kappa^2 /
    // tolerance^2 with kappa = sum |w| / |sum w| (the cost of W's negative
    // parts): stratified draws miss by ~1 / n, not 1 / sqrt(n).
    double abs_sum = 0, sum = 0;
    for (double w : rays->weight) abs_sum += std::abs(w), sum += w;
    ASSERT_GT(sum, 0);
    const double kappa = abs_sum / sum;
    const double pixels = static_cast<double>(c.scene.sensor.pixels_x) * c.scene.sensor.pixels_y;
    EXPECT_LT(static_cast<double>(rays->size()),
              0.1 * pixels * kappa * kappa / (c.scene.tolerance * c.scene.tolerance))
        << "kappa " << kappa;
  }
}

TEST(SceneRays, ACountIsHonouredAndItsMissIsMeasured) {
  const SceneDesc s = Cases().front().scene;
  for (std::int64_t count : {1000, 12345}) {
    auto plan = PlanSceneRays(s, {.count = count}, 1 << 24);
    ASSERT_TRUE(plan.ok()) << plan.status();
    auto rays = SceneRays(s, {.count = count}, 1 << 24);
    ASSERT_TRUE(rays.ok()) << rays.status();
    EXPECT_EQ(static_cast<std::int64_t>(rays->size()), count);
    EXPECT_GT(plan->binned_error, 0);
  }
  // Too few for the tolerance: said, with the count that would serve.
  auto few = PlanSceneRays(s, {.count = 200}, 1 << 24);
  ASSERT_TRUE(few.ok());
  ASSERT_FALSE(few->warnings.empty());
  EXPECT_EQ(few->warnings.front().code, WarningCode::kUndersampled);
  EXPECT_NE(few->warnings.front().message.find("ask for about"), std::string::npos);
  // Seeded: one seed, one batch, whatever the batch size it is streamed in.
  auto a = SceneRays(s, {.count = 5000, .seed = 7}, 1 << 24);
  auto b = SceneRays(s, {.count = 5000, .seed = 7}, 1 << 24);
  auto other = SceneRays(s, {.count = 5000, .seed = 8}, 1 << 24);
  ASSERT_TRUE(a.ok() && b.ok() && other.ok());
  EXPECT_EQ(a->x, b->x);
  EXPECT_NE(a->x, other->x);
  auto plan = PlanSceneRays(s, {.count = 5000, .seed = 7}, 1 << 24);
  ASSERT_TRUE(plan.ok());
  RayBatch pieces;
  ASSERT_TRUE(EmitRays(*plan, 777, [&](const RayBatch& piece) {
                EXPECT_LE(piece.size(), 777u);
                pieces.Append(piece);
                return true;
              }).ok());
  EXPECT_EQ(pieces.x, a->x);
  EXPECT_EQ(pieces.weight, a->weight);
  // A receiver that stops ends the stream.
  EXPECT_EQ(EmitRays(*plan, 100, [](const RayBatch&) { return false; }).code(),
            StatusCode::kCancelled);
}

// A 100 um slit at 5 mm on a 10 mm sensor: the directions reaching the
// sensor's edge span 45 degrees, where the slit's light is 1e-5 of its peak.
// Its rays' WDF keeps the band where the light lands (it had needed 1.1 GB
// for 800 samples by 55310 directions, and was refused), and binned they
// still give the render within the tolerance.
TEST(SceneRays, ASensorFarWiderThanTheLightKeepsOnlyTheLightsBand) {
  const SceneDesc s = Line(Slit{100e-6}, 5e-3, 10e-3, 512);
  auto plan = PlanSceneRays(s, {.seed = 5}, 1 << 24);
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::size_t cells = 0;
  for (const auto& st : plan->streams) cells += st->wx.values.size();
  EXPECT_LT(static_cast<double>(cells) * sizeof(double), 16e6);
  EXPECT_NE(plan->error_basis.find("narrowed"), std::string::npos) << plan->error_basis;
  auto rays = SceneRays(s, {.seed = 5}, 1 << 24);
  ASSERT_TRUE(rays.ok()) << rays.status();
  SceneDesc averaged = s;
  averaged.sensor.integrate = true;
  averaged.method = Method::kRayleighSommerfeld;
  auto render = RenderScene(averaged);
  ASSERT_TRUE(render.ok()) << render.status();
  const double spread = FreeAxisFactor(s.source, 550e-9, s.distance, Grid1D{1, 1, 0}).front();
  std::vector<double> want(render->pixels.begin(), render->pixels.end());
  for (double& v : want) v /= spread;
  EXPECT_LT(RelativeL2(Binned(*rays, s), want), s.tolerance) << rays->size() << " rays";
}

// A 2 um square at 1 mm sends light past 45 degrees along both axes: pairs
// of propagating x and y rays can be evanescent together. They are left
// out (never NaN landings), and the plan counts what it streams.
TEST(SceneRays, WideAngle2DPairsStayPropagating) {
  SceneDesc s = Line(RectAperture{2e-6, 2e-6}, 1e-3, 10e-3, 16);
  s.sensor = {.width = 10e-3, .height = 10e-3, .pixels_x = 16, .pixels_y = 16};
  s.method = Method::kFresnel;
  auto plan = PlanSceneRays(s, {.count = 20000}, 1 << 24);
  ASSERT_TRUE(plan.ok()) << plan.status();
  auto rays = SceneRays(s, {.count = 20000}, 1 << 24);
  ASSERT_TRUE(rays.ok()) << rays.status();
  EXPECT_EQ(static_cast<std::int64_t>(rays->size()), plan->rays);
  EXPECT_LT(rays->size(), 20000u) << "no pair was evanescent: the scene tests nothing";
  for (std::size_t i = 0; i < rays->size(); ++i) {
    ASSERT_LT(rays->dir_x[i] * rays->dir_x[i] + rays->dir_y[i] * rays->dir_y[i], 1.0) << i;
  }
  EXPECT_GE(plan->binned_error, 0);
}

// Where the scene's own render fails (an exact 2D solver over a server's
// window limit), the rays still come, their count unchecked and said to be.
TEST(SceneRays, AnUncheckedCountSaysSo) {
  SceneDesc s = Line(RectAperture{60e-6, 40e-6}, 0.01, 0.4e-3, 16);
  s.sensor = {.width = 0.4e-3, .height = 0.4e-3, .pixels_x = 16, .pixels_y = 16};
  s.method = Method::kAngularSpectrum;
  RenderLimits small;
  small.max_window_samples = 1024;
  RenderOptions o;
  o.limits = small;
  ASSERT_EQ(RenderScene(s, o).status().code(), StatusCode::kResourceExhausted);
  auto plan = PlanSceneRays(s, {}, 1 << 24, small);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_LT(plan->binned_error, 0);
  ASSERT_FALSE(plan->warnings.empty());
  EXPECT_EQ(plan->warnings.front().code, WarningCode::kUndersampled);
  EXPECT_NE(plan->warnings.front().message.find("not checked"), std::string::npos)
      << plan->warnings.front().message;
  EXPECT_GT(plan->rays, 0);
}

TEST(SceneRays, RefusesWhatItCannotSample) {
  const SceneDesc s = Cases().front().scene;
  const Status over = PlanSceneRays(s, {}, 1000, {}, 1e-3).status();
  EXPECT_EQ(over.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(over.message().find("max-rays"), std::string::npos) << over;
  EXPECT_EQ(PlanSceneRays(s, {.count = 2000}, 1000).status().code(),
            StatusCode::kResourceExhausted);
  EXPECT_EQ(PlanSceneRays(s, {.count = -1}, 1000).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(PlanSceneRays(s, {}, 1000, {}, 1.5).status().code(), StatusCode::kInvalidArgument);
  SceneDesc pinholes = s;
  pinholes.grating = Pinholes{5e-6, {{0, 0}, {20e-6, 0}}};
  pinholes.sensor = {.width = 0.4e-3, .height = 0.4e-3, .pixels_x = 8, .pixels_y = 8};
  const Status four_d = PlanSceneRays(pinholes, {}, 1 << 20, {.max_wdf_bytes = 1 << 20}).status();
  EXPECT_EQ(four_d.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(four_d.message().find("4D WDF"), std::string::npos) << four_d;
  EXPECT_NE(four_d.message().find("max-wdf-bytes"), std::string::npos) << four_d;
  SceneDesc line = pinholes;
  line.sensor.pixels_y = 1;
  const Status strip = PlanSceneRays(line, {}, 1 << 20).status();
  EXPECT_EQ(strip.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(strip.message().find("sensor.pixelsY must be >= 2"), std::string::npos) << strip;
  pinholes.grating = Slit{20e-6};
  pinholes.source = RotatingBeam{.waist = 30e-6};
  EXPECT_EQ(PlanSceneRays(pinholes, {}, 1 << 20).status().code(), StatusCode::kUnimplemented);
}

// Issue 17: a 2D grating that is not separable (Young's pinholes), or a
// separable one under a source that is not a plane wave (a rotating beam),
// draws its rays from its 4D WDF: binned on the sensor they give an
// independent exact render (ANGULAR_SPECTRUM, pixel averages) within the
// tolerance, at the density the planner chose; some weigh negative (the
// WDF's cross terms between the pinholes). (Draws, seeds and threads:
// rays_4d_test.cc.)
TEST(SceneRays, A2DSceneThatIsNotAProductDrawsFromIts4DWdf) {
  SceneDesc pinholes;
  pinholes.grating = Pinholes{5e-6, {{-8e-6, 0}, {8e-6, 0}}};
  pinholes.distance = 4e-3;
  pinholes.sensor = {.width = 0.4e-3, .height = 0.4e-3, .pixels_x = 8, .pixels_y = 8};
  pinholes.spectrum = WavelengthList{{550e-9}, {}};
  pinholes.tolerance = 0.02;
  SceneDesc beam = pinholes;
  beam.grating = RectAperture{60e-6, 60e-6};
  beam.source = RotatingBeam{.waist = 20e-6};
  beam.distance = 0.01;
  beam.sensor.width = beam.sensor.height = 0.6e-3;
  for (const SceneDesc& s : {pinholes, beam}) {
    SCOPED_TRACE(s.source.index());
    auto plan = PlanSceneRays(s, {.seed = 5}, 1 << 24);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_LE(plan->binned_error, s.tolerance);
    EXPECT_TRUE(plan->warnings.empty()) << plan->warnings.front().message;
    RayBatch rays;
    ASSERT_TRUE(EmitRays(*plan, 1 << 16, [&](const RayBatch& b) {
                  rays.Append(b);
                  return true;
                }).ok());
    EXPECT_NEAR(static_cast<double>(rays.size()), static_cast<double>(plan->rays), 2);
    SceneDesc exact = s;
    exact.method = Method::kAngularSpectrum;
    exact.sensor.integrate = true;
    auto render = RenderScene(exact);
    ASSERT_TRUE(render.ok()) << render.status();
    const std::vector<double> want(render->pixels.begin(), render->pixels.end());
    EXPECT_LT(RelativeL2(Binned(rays, s), want), s.tolerance) << rays.size() << " rays";
    if (s.source.index() == 0) {
      EXPECT_LT(*std::min_element(rays.weight.begin(), rays.weight.end()), 0.0);
    }
  }
}

// Planning may take seconds (the doublings' draws, a 4D stream's
// weighing): a cancel flag stops it with CANCELLED, for line and 4D scenes,
// whether set before it starts or while it draws (a thread sets it once the
// plan has been running for 20 ms; that plan, left alone, takes about 1 s).
TEST(SceneRays, PlanningStopsWhenCancelled) {
  SceneDesc disk;
  disk.grating = CircularAperture{0.1e-3};
  disk.distance = 0.02;
  disk.sensor = {.width = 1e-3, .height = 1e-3, .pixels_x = 16, .pixels_y = 16};
  disk.spectrum = WavelengthList{{550e-9}, {}};
  for (const SceneDesc& s : {Line(Slit{60e-6}, 0.01, 0.4e-3, 40), disk}) {
    SCOPED_TRACE(s.sensor.pixels_y);
    std::atomic<bool> cancel{true};
    EXPECT_EQ(PlanSceneRays(s, {.cancel = &cancel}, 1 << 24).status().code(),
              StatusCode::kCancelled);
  }
  std::atomic<bool> cancel{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    cancel = true;
  });
  const Status stopped = PlanSceneRays(disk, {.cancel = &cancel}, 1 << 24).status();
  stopper.join();
  EXPECT_EQ(stopped.code(), StatusCode::kCancelled) << stopped;
  cancel = false;
  EXPECT_TRUE(
      PlanSceneRays(Line(Slit{60e-6}, 0.01, 0.4e-3, 40), {.cancel = &cancel}, 1 << 24).ok());
}

}  // namespace
}  // namespace fringe
