// Sweeps (render/sweep.h): the Talbot carpet against the grating and the
// unbounded grating's exact orders, every plane against a single render of
// it, one method chosen by the worst plane, and bad ranges refused naming
// the field.
#include "fringe/render/sweep.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numeric>

#include "fringe/base/relative_l2.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/planning/plan.h"

namespace fringe {
namespace {

constexpr double kPeriod = 20e-6, kLambda = 550e-9;
const double kTalbot = 2 * kPeriod * kPeriod / kLambda;  // z_T = 2 p^2 / lambda

// A binary grating (width 0: unbounded) seen on a 100 um line sensor.
SceneDesc Grating(double width) {
  SceneDesc s;
  AmplitudeGrating g;
  g.period = kPeriod;
  g.width = width;
  s.grating = g;
  s.spectrum = WavelengthList{{kLambda}, {}};
  s.distance = kTalbot;
  s.sensor.width = 100e-6;
  s.sensor.pixels_x = 200;
  return s;
}

// 32 planes z_T (i + 1) / 32: plane 15 is z_T / 2, plane 31 is z_T.
SweepAxis Carpet() { return {SweepParameter::kDistance, kTalbot / 32, kTalbot, 32}; }

struct Swept {
  SweepChoice choice;
  std::vector<RenderedImage> planes;
  std::vector<double> values;
  SweepResult result;
};

Swept Sweep(const SceneDesc& s, const SweepAxis& a, const RenderOptions& o = {}) {
  Swept out;
  StatusOr<SweepResult> r = RenderSweep(s, a, o,
                                        {[&](const SweepChoice& c) {
                                           out.choice = c;
                                           return true;
                                         },
                                         [&](int i, double v, RenderedImage&& img) {
                                           EXPECT_EQ(i, static_cast<int>(out.planes.size()));
                                           out.values.push_back(v);
                                           out.planes.push_back(std::move(img));
                                           return true;
                                         }});
  EXPECT_TRUE(r.ok()) << r.status().message();
  if (r.ok()) out.result = *r;
  return out;
}

// Pearson's correlation of a plane with the grating's transmittance at the
// sensor's pixels (binary: open within a quarter period of a multiple of it).
double CorrelationWithGrating(const RenderedImage& img, const SceneDesc& s) {
  const int n = img.width;
  std::vector<double> t(n), v(img.pixels.begin(), img.pixels.end());
  const double pitch = s.sensor.width / n;
  for (int i = 0; i < n; ++i) {
    const double x = -0.5 * s.sensor.width + (i + 0.5) * pitch;
    const double phase = x / kPeriod - std::floor(x / kPeriod + 0.5);  // in [-1/2, 1/2)
    t[i] = std::abs(phase) < 0.25 ? 1 : 0;
  }
  auto centred = [](std::vector<double> a) {
    const double mean = std::accumulate(a.begin(), a.end(), 0.0) / a.size();
    for (double& x : a) x -= mean;
    return a;
  };
  const std::vector<double> a = centred(t), b = centred(v);
  const double ab = std::inner_product(a.begin(), a.end(), b.begin(), 0.0),
               aa = std::inner_product(a.begin(), a.end(), a.begin(), 0.0),
               bb = std::inner_product(b.begin(), b.end(), b.begin(), 0.0);
  return ab / std::sqrt(aa * bb);
}

TEST(Sweep, TalbotCarpetSelfImagesAtZtAndShiftsByHalfAPeriodAtHalfOfIt) {
  const SceneDesc bounded = Grating(1e-3);
  const Swept carpet = Sweep(bounded, Carpet());
  ASSERT_EQ(carpet.planes.size(), 32u);
  EXPECT_TRUE(carpet.choice.shared) << carpet.choice.reason;
  EXPECT_EQ(carpet.choice.method, Method::kAngularSpectrum);
  EXPECT_NEAR(carpet.values[15], kTalbot / 2, 1e-15);
  EXPECT_NEAR(carpet.values[31], kTalbot, 1e-15);
  EXPECT_GT(CorrelationWithGrating(carpet.planes[31], bounded), 0.9);
  EXPECT_LT(CorrelationWithGrating(carpet.planes[15], bounded), -0.9);
  // Against the exact carpet, the unbounded grating's orders (swept plane
  // by plane, each its own render): the same self-images. They are not the
  // same light: the bounded grating's steep orders walk off its 1 mm width
  // (at z_T, sin = 0.5 crosses 0.84 mm), a finite-aperture difference that
  // shrinks with the width (measured worst over the planes: 0.14 at 1 mm,
  // 0.07 at 2 mm), where the sweep itself is within 0.1 % of single renders
  // of each plane (the next test).
  const Swept exact = Sweep(Grating(0), Carpet());
  ASSERT_EQ(exact.planes.size(), 32u);
  EXPECT_TRUE(exact.choice.shared) << exact.choice.reason;  // its orders, once
  EXPECT_GT(CorrelationWithGrating(exact.planes[31], bounded), 0.9);
  EXPECT_LT(CorrelationWithGrating(exact.planes[15], bounded), -0.9);
  double worst = 0;
  for (int i = 0; i < 32; ++i) {
    worst = std::max(worst, RelativeL2(carpet.planes[i].pixels, exact.planes[i].pixels));
  }
  EXPECT_LT(worst, 0.2);
  // Each plane reports the regime and an estimate bounding that difference.
  for (const RenderedImage& p : carpet.planes) {
    EXPECT_EQ(p.diagnostics.method, Method::kAngularSpectrum);
    EXPECT_GT(p.diagnostics.fresnel_number, 0);
    EXPECT_GT(p.diagnostics.estimated_error, 0);
    EXPECT_LE(p.diagnostics.estimated_error, bounded.tolerance);
  }
  EXPECT_EQ(carpet.result.checked_planes, (std::vector<int>{0, 31}));
  EXPECT_GE(carpet.result.check_difference, 0);
  EXPECT_LT(carpet.result.check_difference, bounded.tolerance);
}

// Every plane within the tolerance of a single render of that plane.
TEST(Sweep, EveryPlaneIsWithinTheToleranceOfASingleRenderOfIt) {
  SceneDesc s = Grating(0.4e-3);
  s.sensor.width = 0.6e-3;  // past the grating's edges: their diffraction too
  s.sensor.pixels_x = 300;
  const SweepAxis axis{SweepParameter::kDistance, 0.2e-3, 3e-3, 12};
  const Swept carpet = Sweep(s, axis);
  ASSERT_EQ(carpet.planes.size(), 12u);
  ASSERT_TRUE(carpet.choice.shared);
  for (int i = 0; i < 12; ++i) {
    SceneDesc one = SweepPlaneScene(s, axis, i);
    EXPECT_DOUBLE_EQ(one.distance, carpet.values[i]);
    StatusOr<RenderedImage> single = RenderScene(one);
    ASSERT_TRUE(single.ok()) << single.status().message();
    const double d = RelativeL2(carpet.planes[i].pixels, single->pixels);
    EXPECT_LT(d, s.tolerance) << "plane " << i;
    // Its estimate bounds the difference from the single render.
    EXPECT_GE(carpet.planes[i].diagnostics.estimated_error + single->diagnostics.estimated_error, d)
        << "plane " << i;
  }
}

// The shared angular spectrum is kept in the store: a second sweep of the
// same geometry takes it from there, with the same planes.
TEST(Sweep, TheSharedSpectrumIsCachedAcrossSweeps) {
  const SceneDesc s = Grating(1e-3);
  MemoryWdfStore store;
  RenderOptions o;
  o.store = &store;
  const Swept first = Sweep(s, Carpet(), o), second = Sweep(s, Carpet(), o);
  ASSERT_EQ(first.planes.size(), 32u);
  ASSERT_EQ(second.planes.size(), 32u);
  EXPECT_EQ(first.planes[0].diagnostics.store_uses, (std::vector<StoreTier>{StoreTier::kComputed}));
  EXPECT_EQ(second.planes[0].diagnostics.store_uses, (std::vector<StoreTier>{StoreTier::kMemory}));
  for (int i = 0; i < 32; ++i) EXPECT_EQ(first.planes[i].pixels, second.planes[i].pixels) << i;
}

// A line swept in the plane wave's angle shares the grating's spectrum
// (each plane its transfer function at the tilted directions); where the
// checks put that over the tolerance (steep tilts on this grid), each plane
// is its own render. Other parameters go plane by plane.
TEST(Sweep, AngleWavelengthAndSourceSweepsRenderEachPlanesScene) {
  SceneDesc s = Grating(0.3e-3);
  s.distance = 2e-3;
  s.sensor.width = 0.5e-3;
  const SweepAxis angle{SweepParameter::kAngleX, 0, 0.02, 3};
  const Swept tilted = Sweep(s, angle);
  ASSERT_EQ(tilted.planes.size(), 3u);
  EXPECT_TRUE(tilted.choice.shared) << tilted.choice.reason;
  EXPECT_EQ(tilted.result.checked_planes, (std::vector<int>{0, 2}));
  for (int i = 0; i < 3; ++i) {
    SceneDesc one = SweepPlaneScene(s, angle, i);
    EXPECT_DOUBLE_EQ(std::get<PlaneWave>(one.source).angle_x, 0.01 * i);
    one.method = tilted.choice.method;
    StatusOr<RenderedImage> single = RenderScene(one);
    ASSERT_TRUE(single.ok());
    // (Measured 0.21-0.24 %: the shared grid is laid on the sensor's points.)
    const double difference = RelativeL2(tilted.planes[i].pixels, single->pixels);
    EXPECT_LT(difference, s.tolerance) << "plane " << i;
    EXPECT_GE(tilted.planes[i].diagnostics.estimated_error, difference) << "plane " << i;
  }
  // The tilt moves the pattern: the planes differ.
  EXPECT_GT(RelativeL2(tilted.planes[2].pixels, tilted.planes[0].pixels), 0.1);
  // Steep tilts: the shared planes' check is over the tolerance (measured
  // 1.2 % at 0.2 rad), so each plane is its own scene's render, and the
  // reason says why.
  const SweepAxis steep{SweepParameter::kAngleX, 0.1, 0.2, 2};
  const Swept own = Sweep(s, steep);
  ASSERT_EQ(own.planes.size(), 2u);
  EXPECT_FALSE(own.result.choice.shared);
  // (The receiver is told the plan that makes the planes, before the first.)
  EXPECT_FALSE(own.choice.shared);
  EXPECT_NE(own.choice.reason.find("over the tolerance"), std::string::npos);
  EXPECT_NE(own.result.choice.reason.find("over the tolerance"), std::string::npos)
      << own.result.choice.reason;
  for (int i = 0; i < 2; ++i) {
    SceneDesc one = SweepPlaneScene(s, steep, i);
    one.method = own.result.choice.method;
    StatusOr<RenderedImage> single = RenderScene(one);
    ASSERT_TRUE(single.ok());
    EXPECT_EQ(own.planes[i].pixels, single->pixels) << "plane " << i;
  }
  // In wavelength (an amplitude grating's spectrum is the same at every
  // wavelength): shared too, each plane at its own wavelength within the
  // tolerance of its single render (measured 0.30-0.41 %).
  const SweepAxis colours{SweepParameter::kWavelength, 450e-9, 650e-9, 3};
  const Swept spectral = Sweep(s, colours);
  ASSERT_EQ(spectral.planes.size(), 3u);
  EXPECT_TRUE(spectral.choice.shared) << spectral.choice.reason;
  EXPECT_EQ(spectral.planes[1].wavelengths, (std::vector<double>{550e-9}));
  for (int i = 0; i < 3; ++i) {
    StatusOr<RenderedImage> single = RenderScene(SweepPlaneScene(s, colours, i));
    ASSERT_TRUE(single.ok());
    const double difference = RelativeL2(spectral.planes[i].pixels, single->pixels);
    EXPECT_LT(difference, s.tolerance) << "plane " << i;
    EXPECT_GE(spectral.planes[i].diagnostics.estimated_error, difference) << "plane " << i;
  }
  // A longer wavelength spreads the grating's orders: the planes differ.
  EXPECT_GT(RelativeL2(spectral.planes[2].pixels, spectral.planes[0].pixels), 0.1);
  // A point source's position: each plane the render of its scene, the
  // pattern moving opposite to the source (by z / d of its shift).
  SceneDesc point = s;
  point.source = PointSource{0, 0, 0.05};
  const SweepAxis across{SweepParameter::kSourceX, -1e-3, 1e-3, 3};
  const Swept moved = Sweep(point, across);
  ASSERT_EQ(moved.planes.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    SceneDesc one = SweepPlaneScene(point, across, i);
    EXPECT_DOUBLE_EQ(std::get<PointSource>(one.source).x, -1e-3 + 1e-3 * i);
    one.method = moved.choice.method;
    StatusOr<RenderedImage> single = RenderScene(one);
    ASSERT_TRUE(single.ok());
    EXPECT_EQ(moved.planes[i].pixels, single->pixels) << "plane " << i;
  }
  // The centroid moves by -z/d * 2 mm = -80 um across the sweep (the pattern
  // within the sensor's 500 um).
  auto centroid = [&](const RenderedImage& img) {
    double m = 0, w = 0;
    for (int j = 0; j < img.width; ++j) {
      const double x = -0.5 * s.sensor.width + (j + 0.5) * s.sensor.width / img.width;
      m += x * img.pixels[j];
      w += img.pixels[j];
    }
    return m / w;
  };
  EXPECT_NEAR(centroid(moved.planes[2]) - centroid(moved.planes[0]), -2e-3 * 2e-3 / 0.05, 10e-6);
}

// WDF by name, swept in distance or in the plane wave's angle: one WDF of
// the grating's field (its columns every plane's rays use) serves every
// plane, each a shear and a projection; each plane within the tolerance of
// the WDF's single render of it (measured 0.09-0.26 %), its estimate
// bounding that; kept in the store for the next sweep.
TEST(Sweep, OneWdfServesEveryPlaneOfAWdfSweep) {
  SceneDesc s = Grating(0.3e-3);
  s.distance = 3e-3;
  s.sensor.width = 0.5e-3;
  s.method = Method::kWdf;
  for (const SweepAxis& axis : {SweepAxis{SweepParameter::kDistance, 2e-3, 4e-3, 3},
                                SweepAxis{SweepParameter::kAngleX, 0, 0.02, 3}}) {
    MemoryWdfStore store;
    RenderOptions o;
    o.store = &store;
    const Swept swept = Sweep(s, axis, o);
    ASSERT_EQ(swept.planes.size(), 3u);
    EXPECT_TRUE(swept.choice.shared) << swept.choice.reason;
    EXPECT_EQ(swept.choice.method, Method::kWdf);
    EXPECT_NE(swept.choice.reuse.find("WDF made once"), std::string::npos) << swept.choice.reuse;
    for (int i = 0; i < 3; ++i) {
      const RenderedImage& plane = swept.planes[static_cast<std::size_t>(i)];
      EXPECT_EQ(plane.diagnostics.method, Method::kWdf);
      EXPECT_EQ(plane.diagnostics.store_uses, (std::vector<StoreTier>{StoreTier::kComputed}));
      StatusOr<RenderedImage> single = RenderScene(SweepPlaneScene(s, axis, i));
      ASSERT_TRUE(single.ok()) << single.status().message();
      const double difference = RelativeL2(plane.pixels, single->pixels);
      EXPECT_LT(difference, s.tolerance) << "plane " << i;
      EXPECT_GE(plane.diagnostics.estimated_error, difference) << "plane " << i;
    }
    // The next sweep of this geometry: the WDF from the store, the same planes.
    const Swept again = Sweep(s, axis, o);
    ASSERT_EQ(again.planes.size(), 3u);
    EXPECT_EQ(again.planes[0].diagnostics.store_uses, (std::vector<StoreTier>{StoreTier::kMemory}));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(again.planes[i].pixels, swept.planes[i].pixels) << i;
  }
}

TEST(Sweep, AutoTakesTheMostExactMethodAnyPlaneNeeds) {
  // A 2D aperture: near planes need an exact solver, far ones would take
  // FRESNEL or FRAUNHOFER.
  SceneDesc s;
  s.grating = RectAperture{0.2e-3, 0.2e-3};
  s.sensor = {0.6e-3, 0.6e-3, 24, 24, false};
  const SweepAxis axis{SweepParameter::kDistance, 0.5e-3, 0.5, 5};
  StatusOr<SweepChoice> c = PlanSweep(s, axis, {});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_FALSE(c->shared);
  // What AUTO would take for each plane alone (its plan): the far planes a
  // paraxial method, the near ones an exact solver; the sweep takes the latter.
  int worst = -1, best = 9;
  for (int i = 0; i < axis.count; ++i) {
    StatusOr<RenderPlan> one = PlanScene(SweepPlaneScene(s, axis, i));
    ASSERT_TRUE(one.ok());
    const Method m = one->diagnostics.method;
    const int rank = m == Method::kFraunhofer ? 0 : m == Method::kFresnel ? 2 : 3;
    worst = std::max(worst, rank);
    best = std::min(best, rank);
  }
  EXPECT_EQ(worst, 3);
  EXPECT_LT(best, 3) << "every plane alone takes an exact solver: the test shows nothing";
  EXPECT_TRUE(c->method == Method::kAngularSpectrum || c->method == Method::kRayleighSommerfeld)
      << c->reason;
  EXPECT_NE(c->reason.find("the worst plane decides"), std::string::npos) << c->reason;
}

TEST(Sweep, BadRangesAreRefusedNamingTheField) {
  const SceneDesc s = Grating(1e-3);
  const RenderLimits limits;
  auto message = [&](const SceneDesc& scene, SweepAxis a) {
    const Status st = ValidateSweep(scene, a, limits);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    return st.message();
  };
  EXPECT_EQ(message(s, {SweepParameter::kDistance, 1e-3, 2e-3, 0}),
            "axis.count must be 1..4096, got 0");
  EXPECT_EQ(message(s, {SweepParameter::kDistance, 1e-3, 2e-3, 5000}),
            "axis.count must be 1..4096, got 5000");
  EXPECT_EQ(message(s, {SweepParameter::kDistance, std::nan(""), 2e-3, 4}),
            "axis.first must be a finite number, got nan");
  EXPECT_EQ(message(s, {SweepParameter::kDistance, 2e-3, 1e-3, 4}),
            "axis.last must be >= axis.first (a sweep runs upward), got 0.001 < 0.002");
  EXPECT_EQ(message(s, {SweepParameter::kDistance, 2e-3, 2e-3, 4}),
            "axis.last must be > axis.first for 4 planes (the range 0.002..0.002 is empty)");
  EXPECT_NE(message(s, {SweepParameter::kDistance, 0, 2e-3, 4})
                .find("sweep plane 0 (distance = 0 m): distance"),
            std::string::npos);
  EXPECT_NE(message(s, {SweepParameter::kSourceX, 0, 1e-3, 4}).find("source must be a pointSource"),
            std::string::npos);
  // RGB needs visible wavelengths.
  SceneDesc rgb = s;
  rgb.output = OutputKind::kRgb;
  EXPECT_NE(message(rgb, {SweepParameter::kWavelength, 300e-9, 700e-9, 5})
                .find("an RGB sweep of the wavelength needs each plane's wavelength visible"),
            std::string::npos);
  EXPECT_TRUE(ValidateSweep(rgb, {SweepParameter::kWavelength, 400e-9, 700e-9, 5}, limits).ok());
  // A single plane needs no range.
  EXPECT_TRUE(ValidateSweep(s, {SweepParameter::kDistance, 1e-3, 1e-3, 1}, limits).ok());
  // The render refuses the same before any work.
  int planes = 0;
  StatusOr<SweepResult> r = RenderSweep(s, {SweepParameter::kDistance, 2e-3, 1e-3, 4}, {},
                                        {nullptr, [&](int, double, RenderedImage&&) {
                                           ++planes;
                                           return true;
                                         }});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(planes, 0);
}

TEST(Sweep, StopsWhenCancelledOrItsReceiverSaysSo) {
  const SceneDesc s = Grating(1e-3);
  int planes = 0;
  StatusOr<SweepResult> r = RenderSweep(
      s, Carpet(), {}, {nullptr, [&](int, double, RenderedImage&&) { return ++planes < 3; }});
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(planes, 3);
  std::atomic<bool> cancel{true};
  RenderOptions o;
  o.cancel = &cancel;
  planes = 0;
  r = RenderSweep(s, Carpet(), o, {nullptr, [&](int, double, RenderedImage&&) {
                                     ++planes;
                                     return true;
                                   }});
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(planes, 0);
}

}  // namespace
}  // namespace fringe
