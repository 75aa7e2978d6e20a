// One-dimensional scenes rendered by the WDF against FRESNEL (the paper's
// scenes in 1D), with dispersion and the errors a line render refuses with.
#include "fringe/render/line_render.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>

#include "fringe/scene/illumination.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/closed_forms.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::RelativeL2;

// The same scene by the WDF (paraxial rays, to compare with Fresnel) and by FRESNEL.
void ExpectWdfMatchesFresnel(LineScene scene, double tolerance, bool achromatic) {
  scene.method = Method::kWdf;
  scene.mapping = RayMapping::kParaxial;
  auto wdf = RenderLine(scene);
  scene.method = Method::kFresnel;
  auto fresnel = RenderLine(scene);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  EXPECT_EQ(wdf->achromatic_wdf, achromatic);
  EXPECT_LT(RelativeL2(wdf->intensity, fresnel->intensity), tolerance);
  EXPECT_GT(wdf->most_negative, -1e-6);
  // The prepared window holds every column that reaches the sensor.
  EXPECT_FALSE(testing::HasWarning(wdf->warnings, WarningCode::kWrapped));
}

TEST(LineRender, YoungsSlitsMatchFresnel) {
  ExpectWdfMatchesFresnel({.grating = DoubleSlit{10e-6, 50e-6},
                           .distance = 5e-3,
                           .sensor = Grid1D::Symmetric(400, 2e-6)},
                          1e-2, true);
}

TEST(LineRender, TiltedAmplitudeGratingMatchesFresnel) {
  ExpectWdfMatchesFresnel(
      {.grating = AmplitudeGrating{.period = 8e-6, .duty_cycle = 0.5, .width = 80e-6},
       .source = PlaneWave{0.02, 0},
       .distance = 3e-3,
       .sensor = Grid1D::Symmetric(400, 2e-6)},
      1e-2, true);
}

TEST(LineRender, PhaseGratingMatchesFresnelAcrossWavelengths) {
  // The relief's phase changes with the wavelength: one WDF per wavelength.
  LineScene scene{.grating = PhaseGrating{.period = 8e-6,
                                          .profile = PhaseProfile::kBinary,
                                          .relief_depth = 550e-9,
                                          .refractive_index = 1.5,
                                          .width = 80e-6},
                  .distance = 3e-3,
                  .sensor = Grid1D::Symmetric(400, 2e-6)};
  scene.spectrum = *MakeSpectrum(Band{450e-9, 650e-9, 3});
  ExpectWdfMatchesFresnel(scene, 1e-2, false);
}

TEST(LineRender, TalbotImageOfABinaryGratingMatchesFresnel) {
  const double d = 10e-6, lambda = 500e-9;
  LineScene scene{.grating = AmplitudeGrating{.period = d, .duty_cycle = 0.5, .width = 200e-6},
                  .spectrum = Spectrum{{lambda}, {1.0}},
                  .distance = 2 * d * d / lambda,
                  .sensor = Grid1D::Symmetric(200, 0.25e-6)};
  ExpectWdfMatchesFresnel(scene, 2e-2, true);
}

TEST(LineRender, TheWdfOfAWideSensorIsSizedByTheGratingNotTheSensor) {
  // A 50 um slit at 0.5 m onto a 40 mm sensor: the square WDF of the shear
  // rule had needed 2.1e10 bytes. Phase space where the light is: x over
  // the slit's samples, u over the directions that reach the sensor.
  const double width = 50e-6, lambda = 550e-9, z = 0.5;
  LineScene scene{.grating = Slit{width},
                  .spectrum = Spectrum{{lambda}, {1.0}},
                  .distance = z,
                  .sensor = Grid1D::Symmetric(1024, 40e-3 / 1024),
                  .method = Method::kWdf,
                  .mapping = RayMapping::kParaxial};
  auto wdf = RenderLine(scene);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  EXPECT_LT(wdf->wdf_bytes, std::size_t{64} << 20);
  std::vector<double> closed(scene.sensor.n);
  for (int j = 0; j < scene.sensor.n; ++j)
    closed[j] = SlitFresnelIntensity(-0.5 * width, 0.5 * width, lambda, z, scene.sensor.at(j));
  EXPECT_LT(RelativeL2(wdf->intensity, closed), 1e-2);
  EXPECT_GT(wdf->most_negative, -1e-6);
  EXPECT_FALSE(testing::HasWarning(wdf->warnings, WarningCode::kUndersampled));
}

// A WDF asked for by name whose band is over max-wdf-bytes is made and
// projected a block of rows at a time (ProjectInRowBlocks): the same image as
// the band held whole, within the limit, and within the tolerance of the
// exact solver where the WDF is. The white-light grating (one achromatic WDF,
// every wavelength in one pass over its blocks) and a double slit under a
// disk (the coherence on the lags, a WDF per wavelength).
TEST(LineRender, AWdfOverItsMemoryLimitIsMadeInBlocksOfRowsAndStaysExact) {
  std::vector<double> lambdas, weights;
  for (int i = 0; i < 6; ++i) {
    lambdas.push_back(450e-9 + 40e-9 * i);
    weights.push_back(1.0 / 6);
  }
  const LineScene white{
      .grating = AmplitudeGrating{.period = 10e-6, .duty_cycle = 0.5, .width = 1e-3},
      .spectrum = Spectrum{lambdas, weights},
      .distance = 20e-3,
      .sensor = Grid1D::Symmetric(400, 3.2e-3 / 400),
      .method = Method::kWdf};
  const LineScene extended{.grating = DoubleSlit{20e-6, 400e-6},
                           .source = ExtendedSource{2e-3, 1.0},
                           .spectrum = Spectrum{{550e-9}, {1.0}},
                           .distance = 5e-3,
                           .sensor = Grid1D::Symmetric(301, 1.5e-3 / 301),
                           .method = Method::kWdf};
  for (const LineScene& scene : {white, extended}) {
    auto held = RenderLine(scene);
    ASSERT_TRUE(held.ok()) << held.status();
    EXPECT_EQ(held->wdf_rows_per_block, 0);
    // A limit 0.9 of what holding the band needs (a block may hold a quarter).
    std::vector<double> done;
    const LineRenderOptions small{
        .max_wdf_bytes = static_cast<long long>(0.9 * held->wdf_band_bytes),
        .progress = [&](double share) { done.push_back(share); }};
    auto blocks = RenderLine(scene, small);
    ASSERT_TRUE(blocks.ok()) << blocks.status();
    // Progress after each block, rising to 1.
    ASSERT_GE(done.size(), 2u);
    EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
    EXPECT_DOUBLE_EQ(done.back(), 1.0);
    EXPECT_GT(blocks->wdf_rows_per_block, 0);
    EXPECT_LT(blocks->wdf_rows_per_block, held->grating_grid.n);
    EXPECT_LE(blocks->wdf_bytes, static_cast<std::size_t>(small.max_wdf_bytes));
    std::string rows_said(" ");
    rows_said += std::to_string(blocks->wdf_rows_per_block);
    rows_said += " rows at a time";
    EXPECT_NE(blocks->choice.reason.find(rows_said), std::string::npos) << blocks->choice.reason;
    EXPECT_LT(RelativeL2(blocks->intensity, held->intensity), 1e-6);
    ASSERT_EQ(blocks->spectral.size(), held->spectral.size());
    for (std::size_t i = 0; i < held->spectral.size(); ++i)
      EXPECT_LT(RelativeL2(blocks->spectral[i], held->spectral[i]), 1e-6) << i;
    EXPECT_DOUBLE_EQ(blocks->choice.estimated_error, held->choice.estimated_error);
    LineScene exact_scene = scene;
    exact_scene.method = Method::kAngularSpectrum;
    auto exact = RenderLine(exact_scene);
    ASSERT_TRUE(exact.ok()) << exact.status();
    EXPECT_LT(RelativeL2(blocks->intensity, exact->intensity), scene.tolerance);
    // AUTO over the same limit takes FRESNEL, not a streamed WDF; a limit
    // below one block of 128 rows is refused naming it.
    LineScene automatic = scene;
    automatic.method = Method::kAuto;
    auto chosen = RenderLine(automatic, small);
    ASSERT_TRUE(chosen.ok()) << chosen.status();
    EXPECT_EQ(chosen->wdf_rows_per_block, 0);
    auto refused = RenderLine(scene, {.max_wdf_bytes = 100000});
    EXPECT_EQ(refused.status().code(), StatusCode::kResourceExhausted);
    EXPECT_NE(refused.status().message().find("max-wdf-bytes"), std::string::npos);
  }
}

TEST(LineRender, ARequestedWdfSaysWhatItCostsInError) {
  // Gratings whose higher orders reach a sensor edge at 45 degrees: the WDF
  // asked for by name reports the regime and an estimate that bounds its
  // error against the exact solver, and NON_PARAXIAL whenever that estimate
  // is over the tolerance (paraxial rays land z (tan - sin) off: 3.7-11 %).
  for (const double period : {4e-6, 8e-6}) {
    LineScene scene{
        .grating = AmplitudeGrating{.period = period, .duty_cycle = 0.5, .width = 40e-6},
        .spectrum = Spectrum{{550e-9}, {1.0}},
        .distance = 1e-3,
        .sensor = Grid1D::Symmetric(400, 5e-6),
        .method = Method::kAngularSpectrum};
    auto exact = RenderLine(scene);
    ASSERT_TRUE(exact.ok()) << exact.status();
    for (const RayMapping mapping : {RayMapping::kParaxial, RayMapping::kExact}) {
      scene.method = Method::kWdf;
      scene.mapping = mapping;
      auto wdf = RenderLine(scene);
      ASSERT_TRUE(wdf.ok()) << wdf.status();
      const std::string what =
          std::to_string(period) + (mapping == RayMapping::kExact ? " exact" : " paraxial");
      EXPECT_NEAR(wdf->choice.fresnel_number, 20e-6 * 20e-6 / (550e-9 * 1e-3), 1e-9) << what;
      EXPECT_GT(wdf->choice.max_direction_sine, 0.7) << what;
      const double error = RelativeL2(wdf->intensity, exact->intensity);
      EXPECT_GE(wdf->choice.estimated_error, error) << what << ": " << wdf->choice.error_basis;
      const bool warned =
          std::any_of(wdf->warnings.begin(), wdf->warnings.end(), [](const Warning& w) {
            return w.code == WarningCode::kNonParaxial &&
                   w.message.find("the WDF's estimated error") != std::string::npos;
          });
      EXPECT_EQ(warned, wdf->choice.estimated_error > scene.tolerance) << what;
      if (mapping == RayMapping::kParaxial) {
        EXPECT_GT(error, scene.tolerance) << what;  // so the warning is owed
        EXPECT_TRUE(warned) << what;
      } else {
        EXPECT_LT(error, scene.tolerance) << what;
      }
    }
  }
}

TEST(LineRender, TheTalbotExampleHoldsItsWindow) {
  // examples/talbot-binary-grating.json: a 20 um grating at its Talbot
  // distance on a 100 um sensor, by the WDF with the exact ray map. Its
  // band-limited samples ring into the guard cells, which the window had
  // not held (WRAPPED); the self-image matches the angular spectrum.
  const double d = 20e-6, lambda = 550e-9;
  LineScene scene{.grating = AmplitudeGrating{.period = d, .duty_cycle = 0.5, .width = 200e-6},
                  .spectrum = Spectrum{{lambda}, {1.0}},
                  .distance = 1.4545e-3,
                  .sensor = Grid1D::Symmetric(200, 0.5e-6),
                  .method = Method::kWdf};
  auto wdf = RenderLine(scene);
  scene.method = Method::kAngularSpectrum;
  auto exact = RenderLine(scene);
  ASSERT_TRUE(wdf.ok() && exact.ok()) << wdf.status();
  // (NON_PARAXIAL only notes that exact and paraxial rays land 2.7 um apart
  // here, more than a pixel, and that this render took the exact ones.)
  for (WarningCode c :
       {WarningCode::kWrapped, WarningCode::kUndersampled, WarningCode::kNegativeIntensity}) {
    EXPECT_FALSE(testing::HasWarning(wdf->warnings, c)) << WarningCodeName(c);
  }
  EXPECT_LT(RelativeL2(wdf->intensity, exact->intensity), 1e-2);
}

TEST(LineRender, PointSourceMatchesFresnel) {
  ExpectWdfMatchesFresnel({.grating = DoubleSlit{10e-6, 50e-6},
                           .source = PointSource{0, 0, 20e-3},
                           .distance = 5e-3,
                           .sensor = Grid1D::Symmetric(400, 2e-6)},
                          1e-2, true);  // the shear fast path: the grating's own WDF
}

TEST(LineRender, WhiteLightPutsRedOrdersFartherOut) {
  LineScene scene{.grating = AmplitudeGrating{.period = 10e-6, .duty_cycle = 0.5, .width = 100e-6},
                  .distance = 20e-3,
                  .sensor = Grid1D::Symmetric(1601, 2e-6)};
  scene.spectrum = *MakeSpectrum(Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 16});
  auto r = RenderLine(scene);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->rgb.size(), 1601u);
  auto at = [&](double x) {
    return r->rgb[static_cast<std::size_t>(scene.sensor.NearestIndex(x))];
  };
  const LinearRGB blue = at(20e-3 * std::tan(std::asin(450e-9 / 10e-6)));
  const LinearRGB red = at(20e-3 * std::tan(std::asin(650e-9 / 10e-6)));
  EXPECT_GT(blue.b, blue.r);
  EXPECT_GT(red.r, red.b);
}

TEST(LineRender, PhaseGratingZeroOrderColourFollowsItsRelief) {
  // A binary relief of a half wave at 550 nm suppresses green in the zero
  // order (magenta); a half wave at 450 nm suppresses blue (yellow).
  auto zero_order = [](double depth_for) {
    LineScene scene{
        .grating = PhaseGrating{.period = 10e-6,
                                .profile = PhaseProfile::kBinary,
                                .relief_depth = depth_for,
                                .refractive_index = 1.5,
                                .width = 200e-6},
        .distance = 50e-3,
        .sensor = Grid1D::Symmetric(41, 5e-6),
        .method = Method::kAuto};  // a per-wavelength WDF would be the costly choice here
    scene.spectrum = *MakeSpectrum(Illuminant{IlluminantName::kE, 400e-9, 700e-9, 16});
    auto r = RenderLine(scene);
    EXPECT_TRUE(r.ok()) << r.status();
    return r->rgb[20];
  };
  const LinearRGB magenta = zero_order(550e-9), yellow = zero_order(450e-9);
  EXPECT_LT(magenta.g, magenta.r);
  EXPECT_LT(magenta.g, magenta.b);
  EXPECT_LT(yellow.b, yellow.g);
  EXPECT_LT(yellow.b, yellow.r);
}

// AUTO's pick, and its result against an exact reference (the angular
// spectrum, or Rayleigh-Sommerfeld where that is asked for).
// expected kAngularSpectrum means an exact solver: RenderLine takes the
// direct sum (RAYLEIGH_SOMMERFELD) instead when it is a few million terms.
bool Is(Method got, Method expected) {
  return got == expected ||
         (expected == Method::kAngularSpectrum && got == Method::kRayleighSommerfeld);
}

void ExpectAutoMeetsTolerance(LineScene scene, Method expected, Method reference) {
  scene.method = Method::kAuto;
  auto choice = ChooseLineMethod(scene);
  ASSERT_TRUE(choice.ok()) << choice.status();
  EXPECT_TRUE(Is(choice->method, expected)) << choice->reason;
  EXPECT_FALSE(choice->reason.empty());
  EXPECT_LE(choice->estimated_error, scene.tolerance);
  auto got = RenderLine(scene);
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_TRUE(Is(got->choice.method, expected)) << got->choice.reason;
  scene.method = reference;
  auto exact = RenderLine(scene);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_LT(RelativeL2(got->intensity, exact->intensity), scene.tolerance) << choice->reason;
}

TEST(LineRenderAuto, FarFieldTakesFraunhofer) {
  ExpectAutoMeetsTolerance({.grating = Slit{20e-6},
                            .distance = 0.5,
                            .sensor = Grid1D::Symmetric(400, 50e-6),
                            .tolerance = 0.01},
                           Method::kFraunhofer, Method::kAngularSpectrum);
}

TEST(LineRenderAuto, FresnelRegimeTakesFresnel) {
  ExpectAutoMeetsTolerance({.grating = DoubleSlit{10e-6, 50e-6},
                            .distance = 5e-3,
                            .sensor = Grid1D::Symmetric(400, 2e-6),
                            .tolerance = 0.01},
                           Method::kFresnel, Method::kAngularSpectrum);
}

TEST(LineRenderAuto, ManyWavelengthsOnAnAmplitudeGratingTakeTheWdf) {
  LineScene scene{.grating = AmplitudeGrating{.period = 8e-6, .duty_cycle = 0.5, .width = 80e-6},
                  .distance = 3e-3,
                  .sensor = Grid1D::Symmetric(400, 2e-6),
                  .tolerance = 0.01};
  scene.spectrum = *MakeSpectrum(Band{450e-9, 650e-9, 8});
  ExpectAutoMeetsTolerance(scene, Method::kWdf, Method::kAngularSpectrum);
}

TEST(LineRenderAuto, SteepOrdersTakeTheExactSolver) {
  // d = 2 lambda: orders at 30 degrees reach the sensor; paraxial methods
  // would misplace them.
  ExpectAutoMeetsTolerance(
      {.grating = AmplitudeGrating{.period = 1e-6, .duty_cycle = 0.5, .width = 40e-6},
       .spectrum = Spectrum{{500e-9}, {1.0}},
       .distance = 100e-6,
       .sensor = Grid1D::Symmetric(400, 0.5e-6),
       .tolerance = 0.02},
      Method::kAngularSpectrum, Method::kAngularSpectrum);  // AUTO takes the direct sum here
}

TEST(LineRenderAuto, SubWavelengthPeriodTakesTheExactSolverAndReportsEvanescence) {
  LineScene scene{.grating = AmplitudeGrating{.period = 400e-9, .duty_cycle = 0.5, .width = 20e-6},
                  .spectrum = Spectrum{{500e-9}, {1.0}},
                  .distance = 1e-3,
                  .sensor = Grid1D::Symmetric(200, 1e-6),
                  .method = Method::kAuto};
  auto r = RenderLine(scene);
  ASSERT_TRUE(r.ok()) << r.status();
  // An exact solver: the direct sum when it is a few million terms.
  EXPECT_TRUE(r->choice.method == Method::kAngularSpectrum ||
              r->choice.method == Method::kRayleighSommerfeld);
  EXPECT_NE(r->choice.reason.find("period"), std::string::npos);
  EXPECT_TRUE(testing::HasWarning(r->warnings, WarningCode::kEvanescentDropped));
}

TEST(LineRender, RefusesWhatItCannotRender) {
  const Grid1D sensor = Grid1D::Symmetric(16, 1e-6);
  EXPECT_EQ(RenderLine({.grating = CircularAperture{10e-6}, .distance = 1e-3, .sensor = sensor})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(RenderLine({.grating = Slit{10e-6},
                        .source = ExtendedSource{-1e-3, 0.1},
                        .distance = 1e-3,
                        .sensor = sensor})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  // An unbounded grating renders under a plane wave (periodic_test.cc);
  // under a point source its field is not periodic: refused, naming width.
  const Status unbounded = RenderLine({.grating = AmplitudeGrating{.period = 1e-6},
                                       .source = PointSource{0, 0, 0.1},
                                       .distance = 1e-3,
                                       .sensor = sensor})
                               .status();
  EXPECT_EQ(unbounded.code(), StatusCode::kUnimplemented);
  EXPECT_NE(unbounded.message().find("width"), std::string::npos);
  EXPECT_EQ(RenderLine({.grating = Slit{10e-6}, .distance = 0, .sensor = sensor}).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

TEST(LineRender, PointSourceThroughALensFocusesAtTheImageDistance) {
  // The paper's Figure 3: a point source 20 mm before a 10 mm lens images at
  // 1 / (1/f - 1/d) = 20 mm (a line source and a cylindrical lens in 1D).
  // The WDF (of the field after source, slit and lens) matches FRESNEL, and
  // the 1 mm aperture's focus is far brighter than the light 5 mm before it.
  const double d = 20e-3, f = 10e-3, image = 1 / (1 / f - 1 / d);
  LineScene scene{.grating = Slit{1e-3},
                  .source = PointSource{0, 0, d},
                  .elements = {LensElement{f}},
                  .spectrum = Spectrum{{550e-9}, {1.0}},
                  .distance = image,
                  .sensor = Grid1D::Symmetric(201, 1e-6),
                  .mapping = RayMapping::kParaxial};
  auto wdf = RenderLine(scene);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  scene.method = Method::kFresnel;
  auto fresnel = RenderLine(scene);
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  EXPECT_LT(testing::RelativeL2(wdf->intensity, fresnel->intensity), 2e-2);
  scene.distance = image - 5e-3;
  auto before = RenderLine(scene);
  ASSERT_TRUE(before.ok());
  EXPECT_GT(fresnel->intensity[100], 5 * before->intensity[100]);
  // The focal spot's first zeros at lambda z / D = 11 um.
  EXPECT_LT(fresnel->intensity[100 + 11], 0.05 * fresnel->intensity[100]);
  EXPECT_LT(wdf->intensity[100 + 11], 0.05 * wdf->intensity[100]);
}

TEST(LineRender, ReportsWhereExactAndParaxialRaysDiffer) {
  // d = 2 lambda: the first orders leave at 30 degrees; at 0.2 mm exact and
  // paraxial rays land 15 um apart, 30 pixels.
  LineScene scene{.grating = AmplitudeGrating{.period = 1e-6, .duty_cycle = 0.5, .width = 40e-6},
                  .spectrum = Spectrum{{500e-9}, {1.0}},
                  .distance = 0.2e-3,
                  .sensor = Grid1D::Symmetric(400, 0.5e-6),
                  .method = Method::kWdf,
                  .mapping = RayMapping::kParaxial};
  auto r = RenderLine(scene);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->mapping_shift, 10e-6);
  EXPECT_TRUE(testing::HasWarning(r->warnings, WarningCode::kNonParaxial));
}

// Van Cittert-Zernike through the WDF: an incoherent disk's coherence
// 2 J1(v) / v weighs the lags of one WDF per wavelength (Eq 13: the WDF
// convolved along u by the source), and Young's fringe visibility follows it
// (signed), v = pi D s / (lambda L), to 0.5 %, near the source (point
// sources' curvature) and far from it (plane waves); FRESNEL sums the
// source's Gauss-Chebyshev points to the same law. The estimate carries the
// source's part. (The old rings of points were 1.3-1.9 % over the law.)
TEST(LineRender, ExtendedSourceBlursYoungsFringesAsVanCittertZernikeSays) {
  const double lambda = 500e-9, s = 100e-6, w = 4e-6, z = 0.2;
  const double x_half = 0.5e-3;  // half a fringe, lambda z / (2 s)
  const double e = std::pow(std::sin(std::numbers::pi * w * x_half / (lambda * z)) /
                                (std::numbers::pi * w * x_half / (lambda * z)),
                            2);  // the single slit's envelope there
  for (double big_l : {0.1, 2.0}) {
    for (double v : {1.0, 3.0, 5.0}) {
      const double d = v * lambda * big_l / (std::numbers::pi * s);
      for (Method method : {Method::kWdf, Method::kFresnel}) {
        LineScene scene{.grating = DoubleSlit{w, s},
                        .source = ExtendedSource{d, big_l},
                        .spectrum = Spectrum{{lambda}, {1.0}},
                        .distance = z,
                        .sensor = Grid1D::Symmetric(401, 2.5e-6),  // +-0.5 mm
                        .method = method,
                        .mapping = RayMapping::kParaxial};
        auto r = RenderLine(scene);
        ASSERT_TRUE(r.ok()) << r.status();
        const std::string what = std::string(MethodName(method)) + " L " + std::to_string(big_l) +
                                 " v " + std::to_string(v);
        if (method == Method::kWdf) {
          EXPECT_EQ(r->coherent_components, 1) << what;  // no sum over points
          EXPECT_NE(r->choice.reason.find("coherence 2 J1(v) / v weighs the WDF's lags"),
                    std::string::npos)
              << r->choice.reason;
        } else {
          EXPECT_GT(r->coherent_components, 1) << what;
          EXPECT_LE(r->coherent_components, 8) << what;
        }
        EXPECT_GT(r->source_error, 0.0) << what;
        EXPECT_LE(r->source_error, 1e-3) << what;
        EXPECT_GE(r->choice.estimated_error, r->source_error) << what;
        EXPECT_NE(r->choice.error_basis.find("source"), std::string::npos) << what;
        const double imax = r->intensity[200], imin = r->intensity[400] / e;
        EXPECT_NEAR((imax - imin) / (imax + imin), 2 * std::cyl_bessel_j(1.0, v) / v, 5e-3) << what;
        EXPECT_GE(r->most_negative, -1e-6) << what;
      }
    }
  }
}

// A wide source: a 30 mm disk at 0.2 m (4.3 degrees at its rim) behind
// Young's slits 0.1 mm apart. Its line sources tilt the centre's wave by
// their exact sin(theta) (LineSourceCoherence), and what that leaves out,
// their curvature and coma, costs the coherence 4.7e-5
// (LineSourceCoherencePathError; a bound by the rim's phase had said 0.15,
// and the WDF had summed 66 points): one component, within the exact
// solver's sum over the source's points, and an estimate that bounds the
// error without the walk-off of a tilted beam (it had said 2.45).
TEST(LineRender, AWideSourceWeighsTheWdfsLagsByItsExactDirections) {
  LineScene scene{.grating = DoubleSlit{20e-6, 100e-6},
                  .source = ExtendedSource{30e-3, 0.2},
                  .spectrum = Spectrum{{550e-9}, {1.0}},
                  .distance = 0.05,
                  .sensor = Grid1D::Symmetric(301, 1.3e-3 / 301),
                  .method = Method::kWdf};
  auto wdf = RenderLine(scene);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  EXPECT_EQ(wdf->coherent_components, 1) << wdf->choice.reason;
  scene.method = Method::kRayleighSommerfeld;
  scene.sampling_factor = 2;
  auto exact = RenderLine(scene);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_GT(exact->coherent_components, 50);
  const double error = RelativeL2(wdf->intensity, exact->intensity);
  EXPECT_LT(error, 2e-3);
  EXPECT_LT(wdf->source_error, 1e-4);
  EXPECT_GE(wdf->choice.estimated_error, error);
  EXPECT_LE(wdf->choice.estimated_error, scene.tolerance);
  // The coherence against a midpoint sum over the disk's chord (200 000
  // line sources at their exact directions), and its paraxial closed form
  // near the axis.
  const ExtendedSource wide{30e-3, 0.2}, narrow{1e-3, 0.2};
  const double lambda = 550e-9, step = 3e-6;
  const std::vector<double> mu = LineSourceCoherence(wide, lambda, step, 41);
  for (int m : {0, 1, 5, 20, 40}) {
    double sum = 0, weights = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double x = wide.diameter * (-0.5 + (i + 0.5) / n),
                   chord = std::sqrt(1 - 4 * x * x / (wide.diameter * wide.diameter));
      sum += chord *
             std::cos(2 * std::numbers::pi * m * step * x / std::hypot(x, wide.distance) / lambda);
      weights += chord;
    }
    EXPECT_NEAR(mu[static_cast<std::size_t>(m)], sum / weights, 1e-5) << "lag " << m * step;
  }
  const std::vector<double> near = LineSourceCoherence(narrow, lambda, 10e-6, 11);
  for (int m = 0; m < 11; ++m)
    EXPECT_NEAR(near[static_cast<std::size_t>(m)], DiskCoherence(narrow, lambda, 10e-6 * m), 1e-5);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Eq 7's point-source fast path: the grating's achromatic WDF sheared by the
// source's curvature (a lens of focal length -d) and shifted per point.
TEST(LineRender, PointSourcesShearOneAchromaticWdfAndMatchFresnel) {
  LineScene scene{.grating = DoubleSlit{20e-6, 100e-6},
                  .source = PointSource{0, 0, 0.2},
                  .spectrum = Spectrum{{500e-9, 600e-9}, {0.5, 0.5}},
                  .distance = 0.05,
                  .sensor = Grid1D::Symmetric(301, 4e-6),
                  .method = Method::kWdf,
                  .mapping = RayMapping::kParaxial};
  for (double x0 : {0.0, 2e-3}) {
    scene.source = PointSource{x0, 0, 0.2};
    auto wdf = RenderLine(scene);
    ASSERT_TRUE(wdf.ok()) << wdf.status();
    EXPECT_TRUE(wdf->achromatic_wdf) << "x0 " << x0;
    LineScene wave = scene;
    wave.method = Method::kFresnel;
    auto fresnel = RenderLine(wave);
    ASSERT_TRUE(fresnel.ok());
    EXPECT_LT(RelativeL2(wdf->intensity, fresnel->intensity), 5e-3) << "x0 " << x0;
    EXPECT_GE(wdf->most_negative, -1e-6);
  }
  // A near extended source: its coherence weighs the lags of one WDF per
  // wavelength (the point's curvature in the field).
  scene.source = ExtendedSource{1e-3, 0.2};
  auto wdf = RenderLine(scene);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  EXPECT_FALSE(wdf->achromatic_wdf);
  EXPECT_EQ(wdf->coherent_components, 1);
  scene.method = Method::kFresnel;
  auto fresnel = RenderLine(scene);
  ASSERT_TRUE(fresnel.ok());
  EXPECT_LT(RelativeL2(wdf->intensity, fresnel->intensity), 5e-3);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Issue 16 item 7: AUTO weighs the WDF at its warm cost where the store
// holds it. A 2 mm grating under a 4 mm disk at 1 m (32 Gauss-Chebyshev
// points for FRESNEL): cold, FRESNEL is predicted 5x cheaper than the
// coherence-weighted WDF; once a WDF render has filled the store, the warm
// WDF (its projection only) is predicted 2x cheaper than FRESNEL's points,
// and AUTO takes it from the store, equal to the WDF render and within the
// tolerance of FRESNEL.
// Issue 16 item 7 where FRESNEL cannot go: a 30 mm disk at 0.2 m behind
// Young's slits, whose points are tilted beams to 4.3 degrees (FRESNEL's
// estimate with their walk-off 2.5, over the tolerance). The WDF's exact
// rays with the source's coherence on its lags meet it, one WDF against
// ANGULAR_SPECTRUM's sum over 66 points: AUTO takes the WDF (it had taken
// ANGULAR_SPECTRUM, 4-6x slower on the bench's disks of 15-140 mm), and
// says why; the result is within its estimate of the exact solver's.
TEST(LineRenderAuto, AWideExtendedSourceTakesTheWdfsExactRays) {
  LineScene scene{.grating = DoubleSlit{20e-6, 100e-6},
                  .source = ExtendedSource{30e-3, 0.2},
                  .spectrum = Spectrum{{550e-9}, {1.0}},
                  .distance = 0.05,
                  .sensor = Grid1D::Symmetric(301, 1.3e-3 / 301)};
  auto c = ChooseLineMethod(scene);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->method, Method::kWdf) << c->reason;
  EXPECT_NE(c->reason.find("the WDF's exact rays"), std::string::npos) << c->reason;
  auto r = RenderLine(scene);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->choice.method, Method::kWdf);
  EXPECT_EQ(r->coherent_components, 1);
  scene.method = Method::kRayleighSommerfeld;
  scene.sampling_factor = 2;
  auto exact = RenderLine(scene);
  ASSERT_TRUE(exact.ok()) << exact.status();
  const double error = RelativeL2(r->intensity, exact->intensity);
  EXPECT_LE(error, r->choice.estimated_error);
  EXPECT_LE(r->choice.estimated_error, scene.tolerance);
  // Where that WDF is over max-wdf-bytes, AUTO does not fall back to
  // FRESNEL (its estimate is what sent AUTO to the WDF) but to the exact
  // solver, and says so.
  scene.method = Method::kAuto;
  scene.sampling_factor = 1;
  auto small = RenderLine(scene, {.max_wdf_bytes = 1 << 16});
  ASSERT_TRUE(small.ok()) << small.status();
  EXPECT_EQ(small->choice.method, Method::kAngularSpectrum) << small->choice.reason;
  EXPECT_NE(small->choice.reason.find("over the tolerance"), std::string::npos)
      << small->choice.reason;
  EXPECT_LT(RelativeL2(small->intensity, exact->intensity), scene.tolerance);
}

TEST(LineRenderAuto, AnExtendedSourceTakesTheWdfTheStoreHolds) {
  LineScene scene{.grating = AmplitudeGrating{.period = 50e-6, .duty_cycle = 0.5, .width = 2e-3},
                  .source = ExtendedSource{4e-3, 1.0},
                  .spectrum = Spectrum{{500e-9}, {1.0}},
                  .distance = 0.5,
                  .sensor = Grid1D::Symmetric(1024, 8e-6)};
  MemoryWdfStore store;
  auto cold = RenderLine(scene, {.store = &store});
  ASSERT_TRUE(cold.ok()) << cold.status();
  EXPECT_EQ(cold->choice.method, Method::kFresnel) << cold->choice.reason;
  EXPECT_GT(cold->coherent_components, 10);
  EXPECT_EQ(store.size(), 0u);
  LineScene by_wdf = scene;
  by_wdf.method = Method::kWdf;
  auto wdf = RenderLine(by_wdf, {.store = &store});
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  ASSERT_EQ(store.size(), 1u);
  auto warm = RenderLine(scene, {.store = &store});
  ASSERT_TRUE(warm.ok()) << warm.status();
  EXPECT_EQ(warm->choice.method, Method::kWdf) << warm->choice.reason;
  EXPECT_NE(warm->choice.reason.find("cached"), std::string::npos) << warm->choice.reason;
  ASSERT_EQ(warm->store_uses.size(), 1u);
  EXPECT_EQ(warm->store_uses[0], StoreTier::kMemory);
  EXPECT_EQ(warm->intensity, wdf->intensity);
  EXPECT_LT(RelativeL2(warm->intensity, cold->intensity), scene.tolerance);
  // Another source is another WDF: not held, so FRESNEL again.
  scene.source = ExtendedSource{3e-3, 1.0};
  auto other = RenderLine(scene, {.store = &store});
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->choice.method, Method::kFresnel) << other->choice.reason;
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Renders `scene` into `shared`, then the same grating at `second_z`: a
// memory hit of the one WDF stored, equal to a cold render there (with a
// cache of its own). Returns the second render.
LineRender ExpectAHitAtANewDistance(LineScene scene, double second_z, MemoryWdfStore* shared) {
  auto first = RenderLine(scene, {.store = shared});
  EXPECT_TRUE(first.ok()) << first.status();
  if (!first.ok()) return {};
  EXPECT_EQ(first->store_uses, std::vector<StoreTier>{StoreTier::kComputed})
      << first->choice.reason;
  scene.distance = second_z;  // a second user, another distance
  auto second = RenderLine(scene, {.store = shared});
  EXPECT_TRUE(second.ok()) << second.status();
  if (!second.ok()) return {};
  EXPECT_EQ(second->store_uses, std::vector<StoreTier>{StoreTier::kMemory})
      << second->choice.reason;
  EXPECT_EQ(shared->size(), 1u);
  MemoryWdfStore fresh;
  auto cold = RenderLine(scene, {.store = &fresh});
  EXPECT_TRUE(cold.ok()) << cold.status();
  if (cold.ok()) {
    EXPECT_EQ(cold->store_uses, std::vector<StoreTier>{StoreTier::kComputed});
    EXPECT_EQ(second->intensity, cold->intensity);
  }
  return *std::move(second);
}

// Several wavelengths, where shearing one achromatic WDF is cheaper than
// the paraxial slices (three here; at four the slices win at 8 cm).
TEST(LineRenderCache, AnAchromaticWdfAtANewDistanceIsACacheHit) {
  MemoryWdfStore shared;
  const LineRender second = ExpectAHitAtANewDistance(
      {.grating = AmplitudeGrating{.period = 20e-6, .duty_cycle = 0.5, .width = 0.2e-3},
       .spectrum = Spectrum{{450e-9, 525e-9, 600e-9}, {1.0 / 3, 1.0 / 3, 1.0 / 3}},
       .distance = 0.07,
       .sensor = Grid1D::Symmetric(400, 5e-6),
       .method = Method::kWdf},
      0.08, &shared);
  EXPECT_TRUE(second.achromatic_wdf);
}

// Issue 16 item 6: a cache keys WDF bands on a ladder (LadderWdfColumns), so
// the same grating at a new distance reuses the WDF a first render stored: a
// hit, not a recompute, and the same result as a cold render there. White
// light on a 20 um grating, 2 mm of sensor at 7 cm, then at 8 cm (the
// grating's own order sets the grid; the lags, about 1210 and 1380 bins,
// share the rung 1536).
// (One wavelength: several of a paraxial scene take the WDF's slices,
// cheaper than a hit and made per render, wdf_slice_test.cc.)
TEST(LineRenderCache, TheSameGratingAtANewDistanceIsACacheHit) {
  LineScene scene{.grating = AmplitudeGrating{.period = 20e-6, .duty_cycle = 0.5, .width = 0.2e-3},
                  .spectrum = Spectrum{{550e-9}, {1.0}},
                  .distance = 0.07,
                  .sensor = Grid1D::Symmetric(400, 5e-6),
                  .method = Method::kWdf};
  MemoryWdfStore shared;
  const LineRender second = ExpectAHitAtANewDistance(scene, 0.08, &shared);
  scene.distance = 0.08;
  // And the rung's extra lags and columns change nothing a render without
  // a cache (the needed band only) would show, to far below the tolerance.
  auto bare = RenderLine(scene);
  ASSERT_TRUE(bare.ok());
  // (1.5e-5 on one wavelength's plane; 4 wavelengths' mean had been below 1e-5.)
  EXPECT_LT(RelativeL2(second.intensity, bare->intensity), 5e-5);
  EXPECT_LE(second.wdf_bytes, 4 * bare->wdf_bytes);
  // Far enough that the lags need the next rung: computed anew.
  scene.distance = 0.2;
  auto far = RenderLine(scene, {.store = &shared});
  ASSERT_TRUE(far.ok());
  EXPECT_EQ(far->store_uses[0], StoreTier::kComputed);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// White light (30 wavelengths of D65) on a 10 um grating at 20 mm, its sum
// the output: FRESNEL's transforms cost a millisecond, but its own check of
// the result (exact sums on every pixel, since its estimate reaches a tenth
// of the tolerance) costs 40 times that. AUTO weighs the check, and takes
// the achromatic WDF (0.005 s; the render had taken FRESNEL, 0.2 s).
TEST(LineRender, AutoWeighsFresnelsOwnCheckAgainstTheWdf) {
  LineScene s;
  s.grating = AmplitudeGrating{.period = 10e-6, .width = 100e-6};
  s.distance = 20e-3;
  s.sensor = Grid1D::Symmetric(800, 3.2e-3 / 800);
  s.spectrum = *MakeSpectrum(Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30});
  s.sum_is_output = true;
  const StatusOr<MethodChoice> choice = ChooseLineMethod(s);
  ASSERT_TRUE(choice.ok()) << choice.status();
  const auto t = MakeTransmittance(s.grating);
  ASSERT_TRUE(t.ok());
  const PredictedCosts cost = PredictCosts(s, **t, nullptr, choice->estimated_error);
  const double transforms = cost.fresnel_s - cost.fresnel_check_s;
  EXPECT_GT(cost.fresnel_check_s, 10 * transforms);
  // The WDF is dearer than FRESNEL's transforms, cheaper than them with the check.
  EXPECT_GT(cost.wdf_cold_s, transforms);
  EXPECT_LT(cost.wdf_cold_s, cost.fresnel_s);
  EXPECT_EQ(choice->method, Method::kWdf) << choice->reason;
}

}  // namespace
}  // namespace fringe
