// The checks that keep an estimate honest where the a-priori bounds and a
// two-grid ladder are not (issue 18's battery, tests/core/battery_test.cc,
// found each of these silently over the tolerance):
// - FRESNEL's result against an exact sum on every pixel where that is
//   cheap (fresnel.cc): a phase grating's overlapping orders under a point
//   source;
// - a product of line renders against the exact 2D sum (render.cc,
//   CheckProductIn2D): a crossed grating under a point source;
// - a line render's ladder also against 3/4 of its sampling
//   (auto_sampling.h, LadderChecks::offset): a tilted binary phase grating
//   whose edges fall alike on the grids of samplingFactor 1 and 1/2;
// - a product's lines on that ladder too (render.cc, ProductLine): a
//   square by FRESNEL asked for 1e-4, 1.43e-4 off its closed form;
// - a 2D FRESNEL render's sampling against half of it (render.cc,
//   RenderLargeSensor): Young's pinholes, 0.0032 off under 4.1e-4.
#include <gtest/gtest.h>

#include <string>

#include "fringe/base/relative_l2.h"
#include "fringe/render/render.h"
#include "fringe/wave/closed_forms.h"

namespace fringe {
namespace {

RenderedImage Rendered(SceneDesc s, Method m, double sampling_factor = 1, bool given = false) {
  s.method = m;
  s.sampling_factor = sampling_factor;
  s.sampling_factor_given = given;
  RenderOptions o;
  o.threads = 1;
  StatusOr<RenderedImage> r = RenderScene(s, o);
  EXPECT_TRUE(r.ok()) << MethodName(m) << ": " << r.status();
  return r.ok() ? *std::move(r) : RenderedImage{};
}

bool HasCode(const RenderDiagnostics& d, WarningCode code) {
  for (const Warning& w : d.warnings) {
    if (w.code == code) return true;
  }
  return false;
}

// Honest: within the tolerance, or an estimate reaching the error, or a
// warning that gives the figure.
void ExpectHonest(const RenderedImage& img, const RenderedImage& exact, double tolerance,
                  const std::string& what) {
  const RenderDiagnostics& d = img.diagnostics;
  const double error = RelativeL2(img.pixels, exact.pixels);
  if (error <= tolerance) return;
  EXPECT_TRUE(d.estimated_error >= error || HasCode(d, WarningCode::kNonParaxial) ||
              HasCode(d, WarningCode::kOverTolerance))
      << what << ": " << MethodName(d.method) << " is " << error << " off, estimated "
      << d.estimated_error << " (" << d.error_basis << "), unwarned";
}

// AUTO's 2D direct sum on a one-pixel sensor 0.5 mm behind a 50 um disk
// (its choice FRESNEL, the sum cheaper than its transform) is exact scalar
// theory: its estimate and basis say so, not FRESNEL's paraxial 0.0045,
// and still bound its error against a finer sum.
TEST(EstimateChecks, AutosDirectSumReportsNoParaxialError) {
  SceneDesc s;
  s.grating = CircularAperture{50e-6};
  s.distance = 0.5e-3;
  s.sensor = {100e-6, 100e-6, 1, 1, false};
  const RenderedImage img = Rendered(s, Method::kAuto);
  const RenderDiagnostics& d = img.diagnostics;
  ASSERT_EQ(d.method, Method::kRayleighSommerfeld) << d.reason;
  EXPECT_EQ(d.error_basis.find("Fresnel phase error"), std::string::npos) << d.error_basis;
  EXPECT_NE(d.error_basis.find("the direct sum is exact scalar theory"), std::string::npos)
      << d.error_basis;
  EXPECT_LT(d.estimated_error, 0.0045);
  ExpectHonest(img, Rendered(s, Method::kRayleighSommerfeld, 4, true), 0, "the direct sum");
}

// A binary phase grating of 13 periods, 0.87 mm behind it, under a point
// source 10.8 mm before it (N = 2.4): its orders overlap, and their Fresnel
// phase errors, k z s^4 / 8 for an order's sine s, are in no bound of the
// aperture's; FRESNEL had been 0.063 off under an estimate of 0.0098.
SceneDesc OverlappingOrders() {
  SceneDesc s;
  s.grating = PhaseGrating{.period = 5.22e-6, .phase_depth = 2.6, .width = 67.9e-6};
  s.source = PointSource{0, 0, 10.8e-3};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 0.871e-3;
  s.sensor = {135.8e-6, 0, 74, 1, false};
  return s;
}

TEST(EstimateChecks, FresnelIsMeasuredOnEveryPixelWhereThatIsCheap) {
  const SceneDesc s = OverlappingOrders();
  const RenderedImage exact = Rendered(s, Method::kRayleighSommerfeld, 4, true);
  const RenderedImage fresnel = Rendered(s, Method::kFresnel);
  const double error = RelativeL2(fresnel.pixels, exact.pixels);
  EXPECT_GT(error, s.tolerance);  // (the case: FRESNEL does not serve here)
  // Its own check measured it (the same input summed exactly): the
  // estimate reaches the error within the sampling's part, and it warns.
  EXPECT_GE(fresnel.diagnostics.estimated_error, 0.8 * error) << fresnel.diagnostics.error_basis;
  EXPECT_TRUE(HasCode(fresnel.diagnostics, WarningCode::kNonParaxial));
  // AUTO, which had taken FRESNEL, goes exact.
  const RenderedImage automatic = Rendered(s, Method::kAuto);
  EXPECT_NE(automatic.diagnostics.method, Method::kFresnel) << automatic.diagnostics.reason;
  EXPECT_LT(RelativeL2(automatic.pixels, exact.pixels), s.tolerance)
      << automatic.diagnostics.reason;
}

// A crossed amplitude grating (3 periods each way) under a point source at
// N = 0.042 on 20 x 20 pixels: separable, so two FRESNEL lines multiplied,
// each line's own check 0.0034 off the exact line, the product 0.012 off
// the exact 2D sum (the 2D kernel's cross term).
SceneDesc CrossedGratingUnderAPointSource() {
  SceneDesc s;
  s.grating = AmplitudeGrating{
      .period = 6.73e-6, .width = 20.2e-6, .height = 20.2e-6, .orientation = Orientation::kXY};
  s.source = PointSource{0, 0, 40.1e-3};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 4.435e-3;
  s.sensor = {0.6715e-3, 0.6715e-3, 20, 20, false};
  return s;
}

TEST(EstimateChecks, AProductOfLinesIsMeasuredAgainstTheExact2DSum) {
  const SceneDesc s = CrossedGratingUnderAPointSource();
  const RenderedImage exact = Rendered(s, Method::kRayleighSommerfeld, 2, true);
  const RenderedImage fresnel = Rendered(s, Method::kFresnel);
  ASSERT_EQ(fresnel.diagnostics.dimension, Dimension::kSeparable);
  const double error = RelativeL2(fresnel.pixels, exact.pixels);
  EXPECT_GE(fresnel.diagnostics.estimated_error, 0.8 * error) << fresnel.diagnostics.error_basis;
  EXPECT_NE(fresnel.diagnostics.error_basis.find("exact 2D sum"), std::string::npos)
      << fresnel.diagnostics.error_basis << "\nestimate " << fresnel.diagnostics.estimated_error
      << ", error " << error;
  ExpectHonest(fresnel, exact, s.tolerance, "FRESNEL by name");
  // AUTO goes exact: the 2D check warns NON_PARAXIAL where its figure is
  // over the tolerance, whether or not the lines' summed estimate is larger.
  const RenderedImage automatic = Rendered(s, Method::kAuto);
  EXPECT_NE(automatic.diagnostics.method, Method::kFresnel) << automatic.diagnostics.reason;
  ExpectHonest(automatic, exact, s.tolerance, "AUTO");
}

// A binary phase grating (11 periods of 7.84 um, 2.55 rad) under a plane
// wave tilted 0.142 rad, 9.9 cm away (N = 0.034) on a sensor seeing +-0.048
// rad: the sensor sees its dark even orders, and the exact solver's
// samplingFactors 1 and 1/2 had agreed to 8e-4 while both were 0.03 off.
SceneDesc TiltedBinaryPhaseGrating() {
  SceneDesc s;
  s.grating = PhaseGrating{.period = 7.84e-6, .phase_depth = 2.547, .width = 86.25e-6};
  s.source = PlaneWave{.angle_x = 0.14175};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 98.83e-3;
  s.sensor = {9.421e-3, 0, 148, 1, false};
  return s;
}

TEST(EstimateChecks, ALineRendersLadderIsCheckedOnAnOffsetGrid) {
  const SceneDesc s = TiltedBinaryPhaseGrating();
  const RenderedImage exact = Rendered(s, Method::kRayleighSommerfeld, 16, true);
  for (const Method m : {Method::kAuto, Method::kRayleighSommerfeld}) {
    const RenderedImage img = Rendered(s, m);
    ExpectHonest(img, exact, s.tolerance, MethodName(m));
    EXPECT_NE(img.diagnostics.reason.find("against 3/4 of it"), std::string::npos)
        << img.diagnostics.reason;
  }
}

// A 1 mm square 10 cm away (N = 4.5) by FRESNEL under a tolerance of 1e-4:
// two line renders multiplied, each now checked by the line ladder; the
// rule's sampling alone had been 1.43e-4 off the Fresnel integrals on a
// 2048^2 sensor, with nothing said. Its estimate bounds the error.
TEST(EstimateChecks, AProductsLinesAreSampledByTheLadder) {
  SceneDesc s;
  s.grating = RectAperture{1e-3, 1e-3};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 0.1;
  s.sensor = {4e-3, 4e-3, 256, 256, false};
  s.tolerance = 1e-4;
  const RenderedImage fresnel = Rendered(s, Method::kFresnel);
  ASSERT_EQ(fresnel.diagnostics.dimension, Dimension::kSeparable);
  std::vector<double> closed;
  for (int iy = 0; iy < 256; ++iy) {
    for (int ix = 0; ix < 256; ++ix) {
      const double x = -2e-3 + (ix + 0.5) * 4e-3 / 256, y = 2e-3 - (iy + 0.5) * 4e-3 / 256;
      closed.push_back(RectFresnelIntensity(1e-3, 1e-3, 550e-9, 0.1, x, y));
    }
  }
  const double error = RelativeL2(fresnel.pixels, closed);
  EXPECT_LE(error, s.tolerance) << fresnel.diagnostics.reason;
  // Each line held to half the tolerance, their errors summed (the larger
  // of the two had been kept).
  EXPECT_GE(fresnel.diagnostics.estimated_error, error)
      << fresnel.diagnostics.error_basis << "\nestimate " << fresnel.diagnostics.estimated_error
      << ", error " << error;
  EXPECT_NE(fresnel.diagnostics.error_basis.find("the sum of its lines'"), std::string::npos)
      << fresnel.diagnostics.error_basis;
  EXPECT_NE(fresnel.diagnostics.reason.find("a product's line"), std::string::npos)
      << fresnel.diagnostics.reason;
}

// Young's pinholes (20 um, 60 um apart) 5 mm away on 96 x 96 pixels, by
// FRESNEL in 2D (t not separable, so no line ladder): the rule's sampling
// is 0.0032 off a render at four times it, where the a-priori estimate had
// said 4.1e-4. The check against half the sampling now says 0.0036.
TEST(EstimateChecks, A2DFresnelRendersSamplingIsChecked) {
  SceneDesc s;
  s.grating = Pinholes{20e-6, {{-30e-6, 0}, {30e-6, 0}}};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 5e-3;
  s.sensor = {400e-6, 400e-6, 96, 96, false};
  const RenderedImage fine = Rendered(s, Method::kFresnel, 4, true);
  for (const Method m : {Method::kFresnel, Method::kAuto}) {
    const RenderedImage img = Rendered(s, m);
    ASSERT_EQ(img.diagnostics.method, Method::kFresnel) << img.diagnostics.reason;
    ASSERT_EQ(img.diagnostics.dimension, Dimension::k2D);
    const double error = RelativeL2(img.pixels, fine.pixels);
    EXPECT_GT(error, 1e-3);  // (the sampling's own error is there to be seen)
    EXPECT_GE(img.diagnostics.estimated_error, error) << img.diagnostics.error_basis;
    EXPECT_NE(img.diagnostics.reason.find("a 2D FRESNEL render, so its sampling is checked"),
              std::string::npos)
        << img.diagnostics.reason;
  }
}

}  // namespace
}  // namespace fringe
