// How a 2D render finds its sampling and gets past its method's limits: a
// method asked for by name sampled as AUTO's choice is (the ladder), AUTO's
// way out of a FRESNEL result its own check flags or an exact solver over
// its window, and windows that would wrap values onto the sensor refused.
#include <gtest/gtest.h>

#include <string>

#include "fringe/base/relative_l2.h"
#include "fringe/render/render.h"
#include "fringe/wave/propagation.h"

namespace fringe {
namespace {

// A 0.3 mm disk at 5 mm on a 1.5 mm sensor: N = 8.2, the sensor's edge at
// 10 degrees, FRESNEL's own landing check over the tolerance from 32 pixels.
SceneDesc DiskAt5mm(int pixels, double sensor = 1.5e-3) {
  SceneDesc s;
  s.grating = CircularAperture{0.3e-3};
  s.distance = 5e-3;
  s.sensor = {sensor, sensor, pixels, pixels, false};
  s.spectrum = WavelengthList{{550e-9}, {}};
  return s;
}

StatusOr<RenderedImage> Render(SceneDesc s, Method m, long long max_window_samples,
                               double sampling_factor = 1) {
  s.method = m;
  s.sampling_factor = sampling_factor;
  RenderOptions o;
  o.limits.max_window_samples = max_window_samples;
  return RenderScene(s, o);
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The rule's grid carries the WDF's doubled band: ANGULAR_SPECTRUM asked for
// by name had been refused on it (on a 1.5 mm sensor a 5832^2 window over a
// 2^24 limit; here a window holding the sensor over 2^19) where half of it
// meets the tolerance.
TEST(RenderLadder, AMethodAskedForByNameIsSampledAsAutosChoice) {
  const SceneDesc s = DiskAt5mm(12, 0.75e-3);
  const long long limit = 1LL << 19;
  // A samplingFactor the scene gives is taken as given.
  StatusOr<RenderedImage> as_given = Render(s, Method::kAngularSpectrum, limit, 1.0000001);
  ASSERT_FALSE(as_given.ok());
  EXPECT_EQ(as_given.status().code(), StatusCode::kResourceExhausted);

  StatusOr<RenderedImage> as = Render(s, Method::kAngularSpectrum, limit);
  ASSERT_TRUE(as.ok()) << as.status();
  StatusOr<RenderedImage> fresnel = Render(s, Method::kFresnel, limit);
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  const RenderDiagnostics& d = as->diagnostics;
  EXPECT_EQ(d.method, Method::kAngularSpectrum);
  EXPECT_TRUE(Contains(d.reason, "sampled as AUTO would")) << d.reason;
  EXPECT_LT(d.grating_samples_x, 0.6 * fresnel->diagnostics.grating_samples_x) << d.reason;
  EXPECT_LE(d.estimated_error, s.tolerance);
  // Another exact solver, by the same ladder, agrees.
  StatusOr<RenderedImage> rs = Render(s, Method::kRayleighSommerfeld, limit);
  ASSERT_TRUE(rs.ok()) << rs.status();
  EXPECT_LT(RelativeL2(as->pixels, rs->pixels), s.tolerance);
}

// AUTO had returned FRESNEL with an estimate of 0.0068 beside FRESNEL's own
// NON_PARAXIAL warning of 0.0107 over the tolerance 0.01 (the estimate now
// reports the larger), for a grating that is not separable.
TEST(RenderLadder, AutoDoesNotReturnAFresnelResultItsOwnCheckFlags) {
  const SceneDesc s = DiskAt5mm(32);
  StatusOr<RenderedImage> fresnel = Render(s, Method::kFresnel, 1LL << 26);
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  EXPECT_TRUE(HasWarning(fresnel->diagnostics.warnings, WarningCode::kNonParaxial));
  EXPECT_GT(fresnel->diagnostics.estimated_error, s.tolerance);

  StatusOr<RenderedImage> automatic = Render(s, Method::kAuto, 1LL << 26);
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  const RenderDiagnostics& d = automatic->diagnostics;
  EXPECT_EQ(d.method, Method::kAngularSpectrum) << d.reason;
  EXPECT_TRUE(Contains(d.reason, "landing check")) << d.reason;
  EXPECT_LE(d.estimated_error, s.tolerance);
  EXPECT_FALSE(HasWarning(d.warnings, WarningCode::kNonParaxial));
}

// On a few pixels FRESNEL's slopes say little: its estimate had been 0.0099
// (0.0148 off, 8 x 8 pixels on a 1.8 mm sensor) and AUTO had returned it.
// Now exact spot checks reach the sensor's edge, and AUTO goes exact (the
// direct sum: no window for 64 pixels).
TEST(RenderLadder, OnAFewPixelsFresnelsEstimateHoldsAndAutoGoesExact) {
  const SceneDesc s = DiskAt5mm(8, 1.8e-3);
  StatusOr<RenderedImage> automatic = Render(s, Method::kAuto, 1LL << 26);
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  const RenderDiagnostics& d = automatic->diagnostics;
  EXPECT_EQ(d.method, Method::kRayleighSommerfeld) << d.reason;
  EXPECT_LE(d.estimated_error, s.tolerance);
  StatusOr<RenderedImage> fresnel = Render(s, Method::kFresnel, 1LL << 26);
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  const double error = RelativeL2(fresnel->pixels, automatic->pixels);
  EXPECT_GT(error, s.tolerance);
  EXPECT_GE(fresnel->diagnostics.estimated_error, 0.8 * error);
  EXPECT_TRUE(HasWarning(fresnel->diagnostics.warnings, WarningCode::kNonParaxial));
}

// Where the ladder cannot refine (the window limit), its estimate is at
// least what its last check saw: it had kept the solver's 1e-3 beside a
// change of 0.011 (0.0048 off), and the reason had not said it stopped.
TEST(RenderLadder, AnUnconvergedLadderReportsWhatItsCheckSaw) {
  SceneDesc s = DiskAt5mm(12, 0.75e-3);
  s.tolerance = 1e-4;
  StatusOr<RenderedImage> as = Render(s, Method::kAngularSpectrum, 1LL << 19);
  ASSERT_TRUE(as.ok()) << as.status();
  const RenderDiagnostics& d = as->diagnostics;
  EXPECT_GT(d.estimated_error, 2e-3) << d.error_basis;
  EXPECT_TRUE(Contains(d.reason, "stopped at samplingFactor")) << d.reason;
  bool said = false;
  for (const Warning& w : d.warnings) said |= Contains(w.message, "had not converged");
  EXPECT_TRUE(said);
}

// Where the exact solver is over its window limit even at half the sampling,
// AUTO had failed; it now renders FRESNEL (without the padded window it
// does not need) and says what to change.
TEST(RenderLadder, AutoPastTheExactSolversLimitRendersFresnelAndSaysWhatToChange) {
  const SceneDesc s = DiskAt5mm(32);
  StatusOr<RenderedImage> automatic = Render(s, Method::kAuto, 1LL << 20);
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  const RenderDiagnostics& d = automatic->diagnostics;
  EXPECT_EQ(d.method, Method::kFresnel) << d.reason;
  EXPECT_GT(d.estimated_error, s.tolerance);
  bool named = false;
  for (const Warning& w : d.warnings) {
    named |= w.code == WarningCode::kNonParaxial && Contains(w.message, "sensor.width") &&
             Contains(w.message, "--max-window-samples");
  }
  EXPECT_TRUE(named) << d.reason;
}

// A window too small to hold the sensor had wrapped values onto it: at a
// 2^21 limit ANGULAR_SPECTRUM came back 2.7x off, estimated 1e-3, beside a
// WRAPPED warning. Now refused, naming the limit.
TEST(RenderLadder, AWindowThatWouldWrapOntoTheSensorIsRefused) {
  StatusOr<RenderedImage> as =
      Render(DiskAt5mm(64), Method::kAngularSpectrum, 1LL << 21, 1.0000001);
  ASSERT_FALSE(as.ok());
  EXPECT_EQ(as.status().code(), StatusCode::kResourceExhausted);
  EXPECT_TRUE(Contains(as.status().message(), "max-window-samples")) << as.status();
}

}  // namespace
}  // namespace fringe
