// The scene's regime (regime.h): one Fresnel number and one largest angle,
// from the light that reaches the sensor, whatever the method.
#include "fringe/planning/regime.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fringe/render/render.h"
#include "scene_test_util.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::Scene;

double SineOfSlopes(double tx, double ty) {
  return std::sqrt((tx * tx + ty * ty) / (1 + tx * tx + ty * ty));
}

// Figure 8 far (a 0.5 mm square at 0.5 m) had been N = 0.227 by FRESNEL and
// 0.275 by ANGULAR_SPECTRUM, each from its own support.
TEST(Regime, EveryMethodReportsTheSameFresnelNumberAndAngle) {
  const SceneDesc base = Scene(RectAperture{0.5e-3, 0.5e-3}, 0.5, {2e-3, 2e-3, 24, 24, false});
  const double n = 0.5e-3 * 0.5e-3 / (4 * 550e-9 * 0.5);
  // The steepest ray: from the aperture's corner to the sensor's far corner,
  // 1.25 mm over 0.5 m along each axis.
  const double angle = std::asin(SineOfSlopes(1.25e-3 / 0.5, 1.25e-3 / 0.5));
  for (Method m : {Method::kAuto, Method::kFresnel, Method::kAngularSpectrum, Method::kWdf,
                   Method::kRayleighSommerfeld, Method::kFraunhofer}) {
    SceneDesc s = base;
    s.method = m;
    auto img = RenderScene(s);
    ASSERT_TRUE(img.ok()) << MethodName(m) << ": " << img.status();
    EXPECT_NEAR(img->diagnostics.fresnel_number, n, 1e-12 * n) << MethodName(m);
    EXPECT_NEAR(img->diagnostics.max_angle, angle, 1e-12) << MethodName(m);
  }
}

// A beam narrower than its aperture sets the Fresnel number, AUTO's
// paraxial estimate and the grid: a 100 um Gaussian beam in a 4 mm disk at
// 2 cm had been estimated over the disk's 2 mm radius (2.9, so
// ANGULAR_SPECTRUM), and sampled over it (5 mm: 19683^2 samples, refused),
// where the light is a fifth of a millimetre wide.
TEST(Regime, ABeamNarrowerThanItsApertureSetsTheFresnelNumber) {
  SceneDesc s = Scene(CircularAperture{4e-3}, 2e-2, {0.6e-3, 0.6e-3, 16, 16, false});
  s.source = GaussianBeam{100e-6, 0};
  auto fresnel = RenderScene(s);
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  EXPECT_NEAR(fresnel->diagnostics.fresnel_number, 100e-6 * 100e-6 / (550e-9 * 2e-2), 1e-9);
  EXPECT_TRUE(fresnel->diagnostics.warnings.empty())
      << fresnel->diagnostics.warnings.front().message;
  EXPECT_EQ(fresnel->diagnostics.method, Method::kFresnel) << fresnel->diagnostics.reason;
  s.method = Method::kAngularSpectrum;
  auto exact = RenderScene(s);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_EQ(exact->diagnostics.fresnel_number, fresnel->diagnostics.fresnel_number);
  const double error =
      testing::RelativeL2(std::vector<double>(fresnel->pixels.begin(), fresnel->pixels.end()),
                          std::vector<double>(exact->pixels.begin(), exact->pixels.end()));
  EXPECT_LT(error, s.tolerance);

  // The rotating beam's light reaches 1.627 beam radii (1/e^2 of its peak).
  s.source = RotatingBeam{100e-6, 0};
  s.method = Method::kFresnel;
  auto rotating = RenderScene(s);
  ASSERT_TRUE(rotating.ok()) << rotating.status();
  const double half = 1.627 * 100e-6;
  EXPECT_NEAR(rotating->diagnostics.fresnel_number, half * half / (550e-9 * 2e-2), 1e-9);
}

// Behind elements N is the system's, |a| D^2 / (4 lambda |b|): at a focus the
// far field (a = 0), at an image geometric optics (b = 0).
TEST(Regime, BehindElementsTheFresnelNumberIsTheSystems) {
  SceneDesc focus = Scene(CircularAperture{1e-3}, 0.1, {0.2e-3, 0.2e-3, 16, 16, false});
  focus.elements = {LensElement{0.1}};
  auto at_focus = RenderScene(focus);
  ASSERT_TRUE(at_focus.ok()) << at_focus.status();
  EXPECT_LT(at_focus->diagnostics.fresnel_number, 1e-9);

  SceneDesc image = Scene(CircularAperture{1e-3}, 0.2, {2e-3, 2e-3, 16, 16, false});
  image.elements = {PropagateElement{0.2}, LensElement{0.1}};
  auto at_image = RenderScene(image);
  ASSERT_TRUE(at_image.ok()) << at_image.status();
  EXPECT_TRUE(std::isinf(at_image->diagnostics.fresnel_number));
}

TEST(Regime, AnUnboundedGratingsAngleIsItsSteepestOrder) {
  AxisLight x;
  x.half_width = std::numeric_limits<double>::infinity();
  x.period = 2.1e-6;  // at 500 nm: orders at sines k / 4.2, the steepest k = 4
  AxisLight y;
  y.half_width = std::numeric_limits<double>::infinity();  // uniform, normal incidence
  const Regime r = RegimeOf(x, y, 500e-9, 500e-9, FreeSpaceMatrix(1e-3));
  EXPECT_NEAR(r.fresnel_number, 2.1e-6 * 2.1e-6 / (4 * 500e-9 * 1e-3), 1e-12);
  EXPECT_NEAR(r.max_angle, std::asin(4 / 4.2), 1e-9);
  x.period = 3e-6;  // k = 6 would graze (sin = 1): the steepest is k = 5, sin = 5 / 6
  EXPECT_NEAR(RegimeOf(x, y, 500e-9, 500e-9, FreeSpaceMatrix(1e-3)).max_angle, std::asin(5.0 / 6.0),
              1e-9);
}

}  // namespace
}  // namespace fringe
