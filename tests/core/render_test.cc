// Whole scenes: the dimension chosen, the image layout, the contract's
// normalisation and outputs, validation, progress and cancellation.
#include "fringe/render/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "fringe/phase_space/wdf_store.h"
#include "fringe/wave/closed_forms.h"
#include "scene_test_util.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::Scene;

float At(const RenderedImage& img, int col, int row, int c = 0) {
  return img.pixels[(static_cast<std::size_t>(row) * img.width + col) * img.channels + c];
}

// `s` by the WDF, expected on the low-rank path, and by `reference`: the
// WDF's render and its relative L2 distance from the reference's (-1 where
// either failed, already reported).
struct LowRankCheck {
  RenderedImage wdf;
  double error = -1;
};
LowRankCheck LowRankAgainst(SceneDesc s, Method reference, const std::string& what) {
  LowRankCheck out;
  s.method = Method::kWdf;
  auto wdf = RenderScene(s);
  EXPECT_TRUE(wdf.ok()) << what << ": " << wdf.status();
  s.method = reference;
  auto exact = RenderScene(s);
  EXPECT_TRUE(exact.ok()) << what << ": " << exact.status();
  if (!wdf.ok() || !exact.ok()) return out;
  EXPECT_EQ(wdf->diagnostics.dimension, Dimension::kLowRank) << what;
  out.error = testing::RelativeL2(std::vector<double>(wdf->pixels.begin(), wdf->pixels.end()),
                                  std::vector<double>(exact->pixels.begin(), exact->pixels.end()));
  out.wdf = *std::move(wdf);
  return out;
}

TEST(RenderScene, OneDimensionalGratingIsOneLineRenderCopiedDownTheRows) {
  SceneDesc s =
      Scene(Slit{100e-6}, 0.02, {.width = 1e-3, .height = 0.5e-3, .pixels_x = 128, .pixels_y = 8});
  auto img = RenderScene(s);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->diagnostics.dimension, Dimension::k1D);
  EXPECT_EQ(img->width, 128);
  EXPECT_EQ(img->height, 8);
  auto line = RenderLine({.grating = Slit{100e-6},
                          .spectrum = Spectrum{{550e-9}, {1.0}},
                          .distance = 0.02,
                          .sensor = Grid1D::Symmetric(128, 1e-3 / 128)});
  ASSERT_TRUE(line.ok());
  for (int row = 0; row < 8; ++row)
    for (int col = 0; col < 128; ++col)
      EXPECT_NEAR(At(*img, col, row), line->intensity[static_cast<std::size_t>(col)], 1e-5);
  // Lines parallel to x (orientation Y) render along y: constant along each row.
  SceneDesc t = Scene(
      AmplitudeGrating{
          .period = 50e-6, .width = 0, .height = 400e-6, .orientation = Orientation::kY},
      0.01, {.width = 0.2e-3, .height = 0.6e-3, .pixels_x = 4, .pixels_y = 64});
  auto rows = RenderScene(t);
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_EQ(rows->diagnostics.dimension, Dimension::k1D);
  double spread = 0;
  for (int row = 0; row < 64; ++row) {
    for (int col = 1; col < 4; ++col) EXPECT_FLOAT_EQ(At(*rows, col, row), At(*rows, 0, row));
    spread = std::max<double>(spread, std::abs(At(*rows, 0, row) - At(*rows, 0, 32)));
  }
  EXPECT_GT(spread, 0.1);  // it does vary down the columns
}

TEST(RenderScene, SeparableApertureIsAProductAndMatchesTheFresnelClosedForm) {
  const double w = 200e-6, h = 120e-6, z = 0.02, lambda = 550e-9;
  SceneDesc s = Scene(RectAperture{w, h}, z,
                      {.width = 0.6e-3, .height = 0.4e-3, .pixels_x = 60, .pixels_y = 40});
  s.method = Method::kFresnel;
  auto img = RenderScene(s);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->diagnostics.dimension, Dimension::kSeparable);
  std::vector<double> got, want;
  for (int row = 0; row < 40; ++row) {
    const double y = (19.5 - row) * 0.4e-3 / 40;  // row 0 at the top
    for (int col = 0; col < 60; ++col) {
      const double x = (col - 29.5) * 0.6e-3 / 60;
      got.push_back(At(*img, col, row));
      want.push_back(RectFresnelIntensity(w, h, lambda, z, x, y));
    }
  }
  EXPECT_LT(testing::RelativeL2(got, want), 1e-2);
}

TEST(RenderScene, AutoOnASeparableApertureSaysWhyItChoseTheMethod) {
  // The two line renders are asked for AUTO's method; the reason reported is
  // AUTO's, not the lines' "as requested".
  SceneDesc s = Scene(RectAperture{0.5e-3, 0.5e-3}, 0.05,
                      {.width = 2e-3, .height = 2e-3, .pixels_x = 64, .pixels_y = 64});
  auto img = RenderScene(s);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->diagnostics.dimension, Dimension::kSeparable);
  EXPECT_EQ(img->diagnostics.method, Method::kFresnel);
  EXPECT_EQ(img->diagnostics.reason.find("as requested"), std::string::npos)
      << img->diagnostics.reason;
  EXPECT_NE(img->diagnostics.reason.find("paraxial"), std::string::npos) << img->diagnostics.reason;
}

TEST(RenderScene, CircularApertureByLowRankWdfAgreesWithTheWaveSolver) {
  const double d = 300e-6, z = 0.05, lambda = 550e-9;
  SceneDesc s = Scene(CircularAperture{d}, z,
                      {.width = 0.5e-3, .height = 0.5e-3, .pixels_x = 41, .pixels_y = 41});
  const LowRankCheck check = LowRankAgainst(s, Method::kFresnel, "disk");
  EXPECT_GT(check.wdf.diagnostics.rank, 1);
  EXPECT_GE(check.error, 0);
  EXPECT_LT(check.error, 2e-2);
  s.method = Method::kFresnel;
  auto wave = RenderScene(s);
  ASSERT_TRUE(wave.ok()) << wave.status();
  EXPECT_EQ(wave->diagnostics.dimension, Dimension::k2D);
  const double on_axis = CircularOnAxisFresnel(d / 2, lambda, z);
  EXPECT_NEAR(At(*wave, 20, 20), on_axis, 1e-2 * on_axis);
  EXPECT_GE(check.wdf.diagnostics.most_negative, -1e-6);
}

TEST(RenderScene, RgbOfWhiteLightAtTheGratingIsWhiteAndSpectralHoldsEachWavelength) {
  SceneDesc s = Scene(Slit{200e-6}, 1e-6, {.width = 40e-6, .pixels_x = 5});
  s.spectrum = Illuminant{IlluminantName::kD65, 380e-9, 780e-9, 30};
  s.method = Method::kFresnel;
  s.output = OutputKind::kRgb;
  auto rgb = RenderScene(s);
  ASSERT_TRUE(rgb.ok()) << rgb.status();
  ASSERT_EQ(rgb->channels, 3);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(At(*rgb, 2, 0, c), 1.0, 2e-2) << c;
  s.output = OutputKind::kSpectral;
  auto spectral = RenderScene(s);
  ASSERT_TRUE(spectral.ok());
  EXPECT_EQ(spectral->channels, 30);
  EXPECT_EQ(spectral->channel_names.size(), 30u);
  for (int c = 0; c < 30; ++c) EXPECT_NEAR(At(*spectral, 2, 0, c), 1.0, 2e-2) << c;
}

TEST(RenderScene, BadScenesNameTheFieldAndTheLimit) {
  SceneDesc s = Scene(Slit{100e-6}, 0.02, {.width = 1e-3, .pixels_x = 0});
  Status st = RenderScene(s).status();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "sensor.pixelsX must be 1..16384, got 0");
  s.sensor = {.width = 1e-3, .height = 1e-3, .pixels_x = 4096, .pixels_y = 4096};
  RenderOptions small;
  small.limits.max_pixels = 1 << 20;
  st = RenderScene(s, small).status();
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("max-pixels"), std::string::npos) << st;
  s.sensor = {.width = 1e-3, .pixels_x = 16};
  s.distance = -1;
  EXPECT_EQ(RenderScene(s).status().code(), StatusCode::kInvalidArgument);
  s.distance = 0.02;
  s.tolerance = 0;
  EXPECT_NE(RenderScene(s).status().message().find("tolerance"), std::string::npos);
  s.tolerance = 0.01;
  s.spectrum = Band{400e-9, 700e-9, 300};
  small.limits.max_wavelengths = 64;
  st = RenderScene(s, small).status();
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("max-wavelengths"), std::string::npos) << st;
}

TEST(RenderScene, ReportsProgressAndStopsWhenCancelled) {
  SceneDesc s = Scene(CircularAperture{200e-6}, 0.05,
                      {.width = 0.4e-3, .height = 0.4e-3, .pixels_x = 16, .pixels_y = 16});
  s.spectrum = Band{500e-9, 600e-9, 4};
  s.method = Method::kFresnel;
  // One pass, its sampling given: a render's progress runs 0..1 per pass
  // (the ladder's passes are made one bar by PassProgress, plan_test).
  s.sampling_factor_given = true;
  std::vector<double> fractions;
  RenderOptions o;
  o.progress = [&](const std::string&, double f) { fractions.push_back(f); };
  ASSERT_TRUE(RenderScene(s, o).ok());
  ASSERT_GE(fractions.size(), 4u);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  std::atomic<bool> cancel{false};
  o.cancel = &cancel;
  o.progress = [&](const std::string&, double f) {
    if (f > 0.2) cancel = true;
  };
  EXPECT_EQ(RenderScene(s, o).status().code(), StatusCode::kCancelled);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

TEST(RenderScene, AutoRendersFewerWavelengthsOnlyWhenInterpolationMeetsTheTolerance) {
  // A Gaussian beam through a wide slit: its width changes smoothly with
  // lambda, so AUTO renders 11 of 30 wavelengths and matches the full render.
  SceneDesc s;
  s.grating = Slit{2e-3};
  s.source = GaussianBeam{100e-6, 0};
  s.distance = 0.05;
  s.sensor = {.width = 1e-3, .pixels_x = 64};
  s.spectrum = Illuminant{IlluminantName::kD65, 380e-9, 780e-9, 30};
  s.output = OutputKind::kSpectral;
  auto thin = RenderScene(s);
  ASSERT_TRUE(thin.ok()) << thin.status();
  EXPECT_LT(thin->diagnostics.wavelengths_rendered, 30);
  EXPECT_NE(thin->diagnostics.wavelength_reason.find("interpolated"), std::string::npos);
  s.method = thin->diagnostics.method;
  auto full = RenderScene(s);
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(full->diagnostics.wavelengths_rendered, 30);
  EXPECT_LT(testing::RelativeL2(std::vector<double>(thin->pixels.begin(), thin->pixels.end()),
                                std::vector<double>(full->pixels.begin(), full->pixels.end())),
            s.tolerance);
  // Grating orders that move by more than their width between wavelengths:
  // interpolation would smear them, so every wavelength is rendered.
  s.method = Method::kAuto;
  s.grating = AmplitudeGrating{.period = 10e-6, .width = 0.5e-3};
  s.source = PlaneWave{};
  s.distance = 0.05;
  s.sensor = {.width = 8e-3, .pixels_x = 1024};
  auto orders = RenderScene(s);
  ASSERT_TRUE(orders.ok()) << orders.status();
  EXPECT_EQ(orders->diagnostics.wavelengths_rendered, 30);
  EXPECT_GT(orders->diagnostics.wavelength_interpolation_error, 0.5 * s.tolerance);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Van Cittert-Zernike in 2D (issue 16 item 4): two pinholes lit by an
// incoherent disk, by the 2D solver summing the disk's Gauss-Legendre x
// trapezoid rule; Young's visibility follows 2 J1(v) / v (signed), v =
// pi D s / (lambda L), to 0.5 %, and the estimate carries the rule's part.
// By FRESNEL in 2D, and by the WDF on the low-rank path (each of the
// disk's points factored with the pinholes, its intensity weighed).
TEST(Render, TwoPinholesUnderADiskFollowVanCittertZernikeIn2D) {
  const double lambda = 500e-9, s = 100e-6, big_l = 0.1, z = 0.2, hole = 4e-6;
  for (const Method method : {Method::kFresnel, Method::kWdf})
    for (double v : {1.5, 3.0, 5.0}) {
      SceneDesc scene;
      scene.grating = Pinholes{hole, {{-0.5 * s, 0}, {0.5 * s, 0}}};
      scene.source = ExtendedSource{v * lambda * big_l / (std::numbers::pi * s), big_l};
      scene.spectrum = WavelengthList{{lambda}, {}};
      scene.distance = z;
      scene.method = method;
      scene.sensor = {.width = 1.01e-3, .height = 10e-6, .pixels_x = 101, .pixels_y = 1};
      auto r = RenderScene(scene);
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_EQ(r->diagnostics.dimension,
                method == Method::kWdf ? Dimension::kLowRank : Dimension::k2D);
      EXPECT_GT(r->diagnostics.coherent_components, 1);
      EXPECT_NE(r->diagnostics.error_basis.find("extended source's rule"), std::string::npos)
          << r->diagnostics.error_basis;
      // Pixel 50 on axis (a maximum), pixel 0 half a fringe (0.5 mm) off,
      // over the pinhole's Airy envelope there.
      const double x = 0.5e-3, a = std::numbers::pi * hole * x / (lambda * z);
      const double envelope = std::pow(2 * std::cyl_bessel_j(1.0, a) / a, 2);
      const double imax = r->pixels[50], imin = r->pixels[0] / envelope;
      EXPECT_NEAR((imax - imin) / (imax + imin), 2 * std::cyl_bessel_j(1.0, v) / v, 5e-3)
          << MethodName(method) << " v " << v;
    }
}

// Issue 17: a non-separable grating by the WDF under every coherent source
// of the contract (the source's field factored with the grating's), against
// FRESNEL in 2D; the rotating beam (paper's Figure 7) included.
TEST(Render, ALowRankWdfTakesEverySource) {
  SceneDesc s = Scene(CircularAperture{200e-6}, 0.02,
                      {.width = 0.6e-3, .height = 0.6e-3, .pixels_x = 32, .pixels_y = 32});
  const std::vector<SourceDesc> sources = {PointSource{30e-6, -20e-6, 0.05},
                                           GaussianBeam{80e-6, 0.01}, RotatingBeam{60e-6, 0}};
  for (const SourceDesc& source : sources) {
    s.source = source;
    const std::string what = "source " + std::to_string(source.index());
    const LowRankCheck check = LowRankAgainst(s, Method::kFresnel, what);
    EXPECT_GT(check.wdf.diagnostics.rank, 1) << what;
    EXPECT_GE(check.error, 0) << what;
    EXPECT_LT(check.error, s.tolerance) << what;
    EXPECT_LE(check.wdf.diagnostics.estimated_error, s.tolerance) << what;
    EXPECT_GE(check.wdf.diagnostics.most_negative, -1e-4) << what;
  }
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Issue 16 item 5 in 2D: a WDF asked for by name on a non-separable scene
// (the low-rank path, paraxial cross-WDFs) carries an estimate that bounds
// its error, and warns NON_PARAXIAL over the tolerance. Wide-angle pinholes
// (1 um holes 2 um apart, 10 um away: 65 degrees at the sensor's edge) had
// been 13.9 % off the exact solver under an estimate of 0, silently.
TEST(Render, ARequestedLowRankWdfSaysWhatItCostsInError) {
  SceneDesc s;
  s.grating = Pinholes{1e-6, {{-1e-6, 0}, {1e-6, 0}}};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 10e-6;
  s.sensor = {.width = 40e-6, .height = 40e-6, .pixels_x = 48, .pixels_y = 48};
  s.method = Method::kWdf;
  auto wdf = RenderScene(s);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  EXPECT_EQ(wdf->diagnostics.dimension, Dimension::kLowRank);
  s.method = Method::kRayleighSommerfeld;
  auto exact = RenderScene(s);
  ASSERT_TRUE(exact.ok()) << exact.status();
  std::vector<double> a(wdf->pixels.begin(), wdf->pixels.end()),
      b(exact->pixels.begin(), exact->pixels.end());
  const double error = testing::RelativeL2(a, b);
  EXPECT_GT(error, s.tolerance);
  EXPECT_GE(wdf->diagnostics.estimated_error, error);
  EXPECT_GT(wdf->diagnostics.max_angle, 1.0);
  EXPECT_TRUE(testing::HasWarning(wdf->diagnostics.warnings, WarningCode::kNonParaxial));
}

// Issue 17: a disk's low-rank factoring counts only the light the WDF
// carries. Its edge's spectrum past the WDF's band had been counted and
// then filtered off the factors: a 0.3 mm disk at 2 cm on a 3 mm sensor
// (288^2 samples) was cut at the rank limit, 64, reporting an estimate of
// 3 % (over its tolerance, with a warning) where it was 2e-4 from
// ANGULAR_SPECTRUM. Now it is rank 40, its estimate within the tolerance
// and above its distance from FRESNEL (the same paraxial model; the
// exact solvers take seconds on this window).
TEST(Render, ALowRankDiskIsFactoredWithinTheWdfsBand) {
  SceneDesc s = Scene(CircularAperture{0.3e-3}, 0.02,
                      {.width = 3e-3, .height = 3e-3, .pixels_x = 32, .pixels_y = 32});
  const LowRankCheck check = LowRankAgainst(s, Method::kFresnel, "disk");
  EXPECT_LT(check.wdf.diagnostics.rank, 64);
  EXPECT_LE(check.wdf.diagnostics.estimated_error, s.tolerance);
  EXPECT_GE(check.wdf.diagnostics.estimated_error, check.error);
  EXPECT_GT(check.error, 0);
}

// Issue 17: a LOW_RANK render seen before finds its factors and slices in
// the store (a cache hit pays the sums only), identical to the digit; a new
// distance or source is a new entry, and without a store nothing is kept.
TEST(Render, ALowRankSceneSeenBeforeFindsItsFactoringInTheStore) {
  SceneDesc s = Scene(CircularAperture{0.3e-3}, 0.02,
                      {.width = 1e-3, .height = 1e-3, .pixels_x = 24, .pixels_y = 24});
  s.method = Method::kWdf;
  MemoryWdfStore store;
  auto render = [&](const SceneDesc& scene) {
    auto r = RenderScene(scene, {.store = &store});
    EXPECT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->diagnostics.dimension, Dimension::kLowRank);
    return *std::move(r);
  };
  const RenderedImage cold = render(s), hit = render(s);
  EXPECT_EQ(cold.diagnostics.store_uses, std::vector<StoreTier>{StoreTier::kComputed});
  EXPECT_EQ(hit.diagnostics.store_uses, std::vector<StoreTier>{StoreTier::kMemory});
  EXPECT_EQ(cold.pixels, hit.pixels);
  EXPECT_EQ(cold.diagnostics.rank, hit.diagnostics.rank);
  EXPECT_EQ(cold.diagnostics.estimated_error, hit.diagnostics.estimated_error);
  SceneDesc farther = s;
  farther.distance = 0.03;
  EXPECT_EQ(render(farther).diagnostics.store_uses, std::vector<StoreTier>{StoreTier::kComputed});
  SceneDesc extended = s;
  extended.source = ExtendedSource{1e-3, 0.5};  // its points walks of one factoring
  const RenderedImage first = render(extended), again = render(extended);
  EXPECT_EQ(first.diagnostics.store_uses, std::vector<StoreTier>{StoreTier::kComputed});
  EXPECT_EQ(again.diagnostics.store_uses, std::vector<StoreTier>{StoreTier::kMemory});
  EXPECT_EQ(first.pixels, again.pixels);
  EXPECT_NE(first.pixels, cold.pixels);
  EXPECT_EQ(store.size(), 3u);
  auto alone = RenderScene(s);
  ASSERT_TRUE(alone.ok());
  EXPECT_TRUE(alone->diagnostics.store_uses.empty());
  EXPECT_EQ(alone->pixels, cold.pixels);
}

// Issue 17: AUTO's rank-aware choice for a non-separable t. Under an
// extended source FRESNEL pays a 2D transform per source point, the
// low-rank WDF one factoring for all of them: AUTO predicts both and takes
// the WDF (within the tolerance of FRESNEL's render), its factoring kept
// for the render (in the caller's store, or one of the render's own). A
// plane wave takes FRESNEL cold, and the WDF once its factoring is in the
// store.
TEST(Render, AutoWeighsTheLowRankWdfAgainstFresnelByPredictedWork) {
  SceneDesc s = Scene(CircularAperture{0.3e-3}, 0.02,
                      {.width = 1e-3, .height = 1e-3, .pixels_x = 32, .pixels_y = 32});
  s.source = ExtendedSource{1e-3, 0.5};
  MemoryWdfStore store;
  auto render = [](const SceneDesc& scene, PreparedWdfStore* where) {
    auto r = RenderScene(scene, {.store = where});
    EXPECT_TRUE(r.ok()) << r.status();
    return *std::move(r);
  };
  SceneDesc by_fresnel = s;
  by_fresnel.method = Method::kFresnel;
  const RenderedImage fresnel = render(by_fresnel, nullptr);
  for (PreparedWdfStore* where :
       {static_cast<PreparedWdfStore*>(nullptr), static_cast<PreparedWdfStore*>(&store)}) {
    const RenderedImage with = render(s, where);
    EXPECT_EQ(with.diagnostics.method, Method::kWdf) << with.diagnostics.reason;
    EXPECT_EQ(with.diagnostics.dimension, Dimension::kLowRank);
    EXPECT_NE(with.diagnostics.reason.find("predicted"), std::string::npos);
    // Prepared by the forecast, found by the render: one computation,
    // reported once (a store of the render's own is not reported).
    EXPECT_EQ(with.diagnostics.store_uses, where == nullptr
                                               ? std::vector<StoreTier>{}
                                               : std::vector<StoreTier>{StoreTier::kComputed});
    EXPECT_LE(with.diagnostics.estimated_error, s.tolerance);
    EXPECT_LT(
        testing::RelativeL2(std::vector<double>(with.pixels.begin(), with.pixels.end()),
                            std::vector<double>(fresnel.pixels.begin(), fresnel.pixels.end())),
        s.tolerance);
  }
  SceneDesc plane = s;
  plane.source = PlaneWave{};
  EXPECT_EQ(render(plane, &store).diagnostics.method, Method::kFresnel);
  SceneDesc by_wdf = plane;
  by_wdf.method = Method::kWdf;
  render(by_wdf, &store);
  const RenderedImage warm = render(plane, &store);
  EXPECT_EQ(warm.diagnostics.method, Method::kWdf) << warm.diagnostics.reason;
  EXPECT_EQ(warm.diagnostics.store_uses, std::vector<StoreTier>{StoreTier::kMemory});
}

// Issue 17: the paper's 2D scenes by the WDF on the low-rank path, as
// shipped in examples/ (fig5-young-pinholes-paraxial, fig7-rotating-beam,
// fig10-coded-aperture-colour at one of its wavelengths) on 40 x 40 pixels
// of the same sensors, within their tolerance of an exact solver, with an
// estimate within it and no NON_PARAXIAL. (The wide-angle fig5 warns: the
// test above.)
TEST(Render, ThePapersTwoDimensionalScenesByTheWdfMeetTheirTolerance) {
  struct Case {
    const char* name;
    SceneDesc scene;
    Method exact;
  };
  std::vector<Case> cases;
  {
    SceneDesc s = Scene(Pinholes{20e-6, {{-50e-6, 0}, {50e-6, 0}}}, 0.5,
                        {.width = 0.01, .height = 0.01, .pixels_x = 40, .pixels_y = 40});
    cases.push_back({"fig5 paraxial", s, Method::kRayleighSommerfeld});
  }
  {
    SceneDesc s = Scene(CircularAperture{2e-3}, 0.1,
                        {.width = 1.5e-3, .height = 1.5e-3, .pixels_x = 40, .pixels_y = 40});
    s.source = RotatingBeam{200e-6, 0};
    s.spectrum = WavelengthList{{633e-9}, {}};
    cases.push_back({"fig7", s, Method::kAngularSpectrum});
  }
  {
    SceneDesc s =
        Scene(CodedAperture{.pattern = CodedPattern::kMura, .cell_size = 40e-6, .cells = 13}, 0.05,
              {.width = 3e-3, .height = 3e-3, .pixels_x = 40, .pixels_y = 40});
    cases.push_back({"fig10 coded aperture", s, Method::kAngularSpectrum});
  }
  for (const Case& c : cases) {
    const LowRankCheck check = LowRankAgainst(c.scene, c.exact, c.name);
    EXPECT_GE(check.error, 0) << c.name;
    EXPECT_LT(check.error, c.scene.tolerance) << c.name;
    EXPECT_LE(check.wdf.diagnostics.estimated_error, c.scene.tolerance) << c.name;
    EXPECT_FALSE(testing::HasWarning(check.wdf.diagnostics.warnings, WarningCode::kNonParaxial))
        << c.name;
  }
}

}  // namespace
}  // namespace fringe
