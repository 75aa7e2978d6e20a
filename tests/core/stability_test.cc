// Stability where methods fail (issue 6): for each failure regime the
// service either meets the tolerance or says clearly that it cannot (a
// warning in the diagnostics, or a refusal with a status naming the reason)
// - never NaN, never a hang, never silent garbage.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "fringe/render/render.h"
#include "fringe/wave/closed_forms.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

SceneDesc Line(GratingDesc g, double z, double width, int pixels, double lambda = 550e-9) {
  SceneDesc s;
  s.grating = std::move(g);
  s.distance = z;
  s.sensor = {.width = width, .pixels_x = pixels};
  s.spectrum = WavelengthList{{lambda}, {}};
  return s;
}

// The outcome of one extreme scene: a result with finite values (and no
// negative intensity), or a refusal whose code is one of the clear ones.
struct Outcome {
  StatusOr<RenderedImage> image = InternalError("unset");
  double seconds = 0;
};

Outcome Attempt(const SceneDesc& s) {
  const auto start = std::chrono::steady_clock::now();
  Outcome o;
  o.image = RenderScene(s);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

void ExpectResultOrClearRefusal(const Outcome& o, const std::string& what) {
  EXPECT_LT(o.seconds, 60) << what << ": planning must bound the work";
  if (!o.image.ok()) {
    const StatusCode c = o.image.status().code();
    EXPECT_TRUE(c == StatusCode::kInvalidArgument || c == StatusCode::kResourceExhausted ||
                c == StatusCode::kUnimplemented)
        << what << ": " << o.image.status();
    EXPECT_FALSE(o.image.status().message().empty()) << what;
    return;
  }
  float peak = 0, low = 0;
  for (float v : o.image->pixels) {
    ASSERT_TRUE(std::isfinite(v)) << what;
    peak = std::max(peak, v);
    low = std::min(low, v);
  }
  EXPECT_GE(low, -1e-6 * std::max(peak, 1e-30f)) << what;
}

bool Warned(const RenderedImage& img, WarningCode code) {
  return testing::HasWarning(img.diagnostics.warnings, code);
}

std::vector<double> Pixels(const RenderedImage& img) {
  return {img.pixels.begin(), img.pixels.end()};
}

TEST(Stability, GrazingOrdersAreExactOrWarned) {
  // Period 1.05 lambda: the first orders leave at 72 degrees.
  SceneDesc s = Line(AmplitudeGrating{.period = 1.05 * 550e-9, .width = 20e-6}, 20e-6, 120e-6, 480);
  const Outcome o = Attempt(s);
  ExpectResultOrClearRefusal(o, "grazing orders");
  ASSERT_TRUE(o.image.ok()) << o.image.status();
  const Method m = o.image->diagnostics.method;  // an exact solver
  EXPECT_TRUE(m == Method::kAngularSpectrum || m == Method::kRayleighSommerfeld)
      << o.image->diagnostics.reason;
  EXPECT_GT(o.image->diagnostics.max_angle, 1.0);  // rad: it knows how steep the light is
  // The two exact solvers agree (1.4e-2 apart here: AS's band limit near
  // the cutoff; AUTO takes the direct sum, which has none).
  s.method =
      m == Method::kRayleighSommerfeld ? Method::kAngularSpectrum : Method::kRayleighSommerfeld;
  const Outcome other = Attempt(s);
  ASSERT_TRUE(other.image.ok());
  EXPECT_LT(testing::RelativeL2(Pixels(*o.image), Pixels(*other.image)), 2e-2);
}

TEST(Stability, DistanceToZeroGivesTheApertureItself) {
  for (double z : {1e-6, 1e-9}) {
    SceneDesc s = Line(Slit{100e-6}, z, 200e-6, 200);
    const Outcome o = Attempt(s);
    ExpectResultOrClearRefusal(o, "z -> 0");
    if (!o.image.ok()) continue;
    // Inside the slit (away from the edges) the intensity is the unit plane wave.
    for (int i = 60; i < 140; ++i)
      EXPECT_NEAR(o.image->pixels[static_cast<std::size_t>(i)], 1.0, 0.1) << z;
    EXPECT_LT(o.image->pixels[5], 0.1);
  }
}

TEST(Stability, DistanceToInfinityIsTheFraunhoferPattern) {
  const double w = 50e-6, z = 100, lambda = 550e-9;
  SceneDesc s = Line(Slit{w}, z, 6, 301);  // +-3 m at 100 m
  const Outcome o = Attempt(s);
  ExpectResultOrClearRefusal(o, "z -> infinity");
  ASSERT_TRUE(o.image.ok()) << o.image.status();
  EXPECT_EQ(o.image->diagnostics.method, Method::kFraunhofer);
  std::vector<double> want;
  for (int i = 0; i < 301; ++i) {
    const double x = (i - 150) * 6.0 / 301;
    want.push_back(SlitFresnelIntensity(-w / 2, w / 2, lambda, z, x));
  }
  EXPECT_LT(testing::RelativeL2(Pixels(*o.image), want), 1e-2);
}

TEST(Stability, SubWavelengthPeriodsReportEvanescentOrders) {
  const Outcome o =
      Attempt(Line(AmplitudeGrating{.period = 300e-9, .width = 20e-6}, 5e-6, 40e-6, 200));
  ExpectResultOrClearRefusal(o, "sub-wavelength period");
  ASSERT_TRUE(o.image.ok());
  EXPECT_TRUE(Warned(*o.image, WarningCode::kEvanescentDropped));
}

TEST(Stability, ASensorTooCoarseForTheFringesSaysSo) {
  // Young's fringes lambda z / s = 27.5 um apart, sampled every 100 um.
  SceneDesc s = Line(DoubleSlit{10e-6, 1e-3}, 0.05, 10e-3, 100);
  const Outcome o = Attempt(s);
  ExpectResultOrClearRefusal(o, "coarse sensor");
  ASSERT_TRUE(o.image.ok());
  EXPECT_TRUE(Warned(*o.image, WarningCode::kUndersampled));
  // Integrating over the pixels is the remedy, and is then not flagged.
  s.sensor.integrate = true;
  const Outcome fixed = Attempt(s);
  ASSERT_TRUE(fixed.image.ok());
  EXPECT_FALSE(Warned(*fixed.image, WarningCode::kUndersampled));
}

TEST(Stability, TinyAndHugeSensorsAndApertures) {
  ExpectResultOrClearRefusal(Attempt(Line(Slit{100e-6}, 0.05, 1e-6, 16)), "a 1 um sensor");
  const Outcome wide = Attempt(Line(Slit{100e-6}, 0.05, 5.0, 4096));
  ExpectResultOrClearRefusal(wide, "a 5 m sensor");
  ASSERT_TRUE(wide.image.ok());
  EXPECT_LT(wide.seconds, 10);  // no futile FRESNEL window first (it took 31 s)
  // Not wrapped or band-limited away; but 4096 point samples over 5 m alias
  // the slit's far-field sidelobes, and it says so.
  EXPECT_FALSE(Warned(*wide.image, WarningCode::kWrapped));
  EXPECT_FALSE(Warned(*wide.image, WarningCode::kBandLimited));
  EXPECT_TRUE(Warned(*wide.image, WarningCode::kUndersampled));
  ExpectResultOrClearRefusal(Attempt(Line(Slit{1e-9}, 1e-3, 1e-3, 64)), "a 1 nm slit");
  const Outcome huge = Attempt(Line(Slit{1.0}, 1e-3, 1e-3, 64));
  ExpectResultOrClearRefusal(huge, "a 1 m slit at 1 mm");
  SceneDesc big;
  big.grating = RectAperture{0.5, 0.5};
  big.distance = 0.01;
  big.method = Method::kAngularSpectrum;
  big.sensor = {.width = 1e-3, .height = 1e-3, .pixels_x = 64, .pixels_y = 64};
  const Outcome o = Attempt(big);
  ExpectResultOrClearRefusal(o, "a 0.5 m aperture, exact in 2D");
  if (!o.image.ok()) {
    EXPECT_EQ(o.image.status().code(), StatusCode::kResourceExhausted);
  }
}

TEST(Stability, ExtremeWavelengthsRenderOrAreRefusedByName) {
  ExpectResultOrClearRefusal(Attempt(Line(Slit{10e-6}, 1e-3, 1e-3, 128, 10e-9)), "10 nm");
  ExpectResultOrClearRefusal(Attempt(Line(Slit{10e-3}, 1.0, 0.1, 128, 100e-6)), "100 um");
  const Outcome beyond = Attempt(Line(Slit{10e-6}, 1e-3, 1e-3, 128, 1e-3));
  ASSERT_FALSE(beyond.image.ok());
  EXPECT_EQ(beyond.image.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(beyond.image.status().message().find("wavelength"), std::string::npos);
}

TEST(Stability, HighFresnelNumbersStayAccurate) {
  // N = 100: a 1 mm slit at 4.5 mm.
  SceneDesc s = Line(Slit{1e-3}, 4.5e-3, 1.2e-3, 600);
  const Outcome o = Attempt(s);
  ExpectResultOrClearRefusal(o, "N = 100");
  ASSERT_TRUE(o.image.ok()) << o.image.status();
  s.method = Method::kAngularSpectrum;
  const Outcome ref = Attempt(s);
  ASSERT_TRUE(ref.image.ok());
  EXPECT_LT(testing::RelativeL2(Pixels(*o.image), Pixels(*ref.image)), s.tolerance)
      << o.image->diagnostics.reason;
}

TEST(Stability, ASensorSmallerThanTheNearFieldConvergesToTheClosedForm) {
  // One pixel on the axis of a 20 um disk at N = 1, 4, 10: the whole rim adds
  // coherently there, and the grid rule's own sampling was 1-2.5 % off the
  // exact closed form. AUTO's ladder meets it.
  for (double n : {1.0, 4.0, 10.0}) {
    const double a = 10e-6, lambda = 550e-9, z = a * a / (lambda * n);
    SceneDesc s;
    s.grating = CircularAperture{2 * a};
    s.distance = z;
    s.sensor = {.width = lambda / 16, .height = lambda / 16, .pixels_x = 1, .pixels_y = 1};
    s.spectrum = WavelengthList{{lambda}, {}};
    const Outcome o = Attempt(s);
    ExpectResultOrClearRefusal(o, "one pixel on a disk's axis");
    ASSERT_TRUE(o.image.ok());
    const double exact = CircularOnAxisExact(a, lambda, z);
    EXPECT_LT(std::abs(o.image->pixels[0] - exact) / exact, s.tolerance)
        << "N " << n << ": " << o.image->diagnostics.reason;
    // At N = 1 and 4 refined; at N = 10 the rule's render changed 3 % from
    // half of it, but the quarter showed the changes falling 8x per
    // doubling: the observed order accepts it (auto_sampling.h).
    const std::string& reason = o.image->diagnostics.reason;
    EXPECT_NE(reason.find(n < 10 ? "refined to samplingFactor" : "against a quarter"),
              std::string::npos)
        << reason;
    EXPECT_FALSE(Warned(*o.image, WarningCode::kUndersampled));
    if (n > 1) {  // exact theory, by the direct sum (cheaper than a window)
      EXPECT_EQ(o.image->diagnostics.method, Method::kRayleighSommerfeld);
    }
  }
}

}  // namespace
}  // namespace fringe
