// AUTO's sampling for the exact solvers (auto_sampling.h): the coarsest
// samplingFactor whose convergence check meets the tolerance, refined where
// it does not, and a warning where refining cannot get there.
#include "fringe/planning/auto_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "fringe/render/render.h"

namespace fringe {
namespace {

// The accuracy bench's 2D rectangle at Fresnel number 10: outside the
// paraxial region, so AUTO takes ANGULAR_SPECTRUM.
SceneDesc RectangleAtFresnelNumber10(double tolerance) {
  const double lambda = 550e-9, w = 60e-6, h = 40e-6, z = w * w / (4 * lambda * 10);
  const double span = 1.5 * w + 6 * lambda * z / h;
  SceneDesc s;
  s.grating = RectAperture{w, h};
  s.distance = z;
  s.sensor = {.width = span, .height = span, .pixels_x = 64, .pixels_y = 64};
  s.spectrum = WavelengthList{{lambda}, {}};
  s.tolerance = tolerance;
  return s;
}

StatusOr<RenderedImage> Render(SceneDesc s, Method m, double sampling) {
  s.method = m;
  s.sampling_factor = sampling;
  return RenderScene(s);
}

bool WarnedUndersampled(const RenderedImage& img) {
  for (const Warning& w : img.diagnostics.warnings) {
    if (w.code == WarningCode::kUndersampled) return true;
  }
  return false;
}

TEST(AutoSampling, AnExactSolverTakesHalfTheRuleWhereThatMeetsTheTolerance) {
  const SceneDesc s = RectangleAtFresnelNumber10(0.01);
  StatusOr<RenderedImage> automatic = RenderScene(s);
  StatusOr<RenderedImage> half = Render(s, Method::kAngularSpectrum, 0.5);
  StatusOr<RenderedImage> reference = Render(s, Method::kAngularSpectrum, 2);
  ASSERT_TRUE(automatic.ok() && half.ok() && reference.ok()) << automatic.status();
  const RenderDiagnostics& d = automatic->diagnostics;
  EXPECT_EQ(d.method, Method::kAngularSpectrum) << d.reason;
  EXPECT_EQ(d.grating_samples_x, half->diagnostics.grating_samples_x) << d.reason;
  EXPECT_NE(d.reason.find("coarsest sampling"), std::string::npos) << d.reason;
  const double error = RelativeL2(automatic->pixels, reference->pixels);
  EXPECT_LT(error, s.tolerance);
  // The reported estimate is the check's c / 3: within the tolerance, and
  // not below what was measured.
  EXPECT_LE(d.estimated_error, s.tolerance);
  EXPECT_GE(d.estimated_error, error);
}

TEST(AutoSampling, ATighterToleranceRefinesTheSampling) {
  // At 1e-3 half the rule does not pass (its check changed it by 3 %). The
  // rule itself changes it by 4e-3 from half: c / 3 fails, but the changes
  // fell 7x, so the observed order accepts the rule (1.25 c / (r - 1)).
  const SceneDesc s = RectangleAtFresnelNumber10(1e-3);
  StatusOr<RenderedImage> automatic = RenderScene(s);
  StatusOr<RenderedImage> rule = Render(s, Method::kAngularSpectrum, 1);
  StatusOr<RenderedImage> reference = Render(s, Method::kAngularSpectrum, 2);
  ASSERT_TRUE(automatic.ok() && rule.ok() && reference.ok()) << automatic.status();
  const RenderDiagnostics& d = automatic->diagnostics;
  EXPECT_EQ(d.grating_samples_x, rule->diagnostics.grating_samples_x) << d.reason;
  EXPECT_NE(d.reason.find("refined to samplingFactor 1"), std::string::npos) << d.reason;
  EXPECT_NE(d.error_basis.find("observed order"), std::string::npos) << d.error_basis;
  EXPECT_LE(d.estimated_error, s.tolerance);
  const double error = RelativeL2(automatic->pixels, reference->pixels);
  EXPECT_LE(error, s.tolerance);
  EXPECT_GE(d.estimated_error, error);
  // (This 64-pixel sensor aliases its finest fringes, UNDERSAMPLED for the
  // sensor; the ladder's own warning must not be there.)
  for (const Warning& w : d.warnings) {
    EXPECT_EQ(w.message.find("had not converged"), std::string::npos) << w.message;
  }
}

TEST(AutoSampling, TheLadderWarnsWhereItCannotConverge) {
  // A render whose check never passes (each render differs from the last by
  // more than 3x the tolerance): the ladder stops after its refinements and
  // says so.
  SceneDesc s = RectangleAtFresnelNumber10(0.01);
  RenderedImage a;
  a.pixels = {0, 1};
  int calls = 0;
  std::vector<std::pair<double, RenderRole>> asked;
  const RenderAt render = [&](const SceneDesc& at, RenderRole role) -> StatusOr<RenderedImage> {
    ++calls;
    asked.emplace_back(at.sampling_factor, role);
    RenderedImage img;
    img.pixels = {static_cast<float>(calls), 1};
    img.diagnostics.grating_samples_x = static_cast<int>(at.sampling_factor * 100);
    return img;
  };
  StatusOr<RenderedImage> r = ConvergeSampling(s, a, 2, "a test", render);
  ASSERT_TRUE(r.ok());
  // The check at half, then two doublings; no quarter: so large a change
  // could not pass at any order the ladder credits.
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r->diagnostics.grating_samples_x, 400);
  EXPECT_TRUE(WarnedUndersampled(*r));
  // The check is a comparison (its pixels alone are read, so the solver's
  // own checks may be skipped); each doubling a candidate it may return.
  ASSERT_EQ(asked.size(), 3u);
  EXPECT_EQ(asked[0], std::make_pair(0.5, RenderRole::kComparison));
  EXPECT_EQ(asked[1], std::make_pair(2.0, RenderRole::kCandidate));
  EXPECT_EQ(asked[2], std::make_pair(4.0, RenderRole::kCandidate));
}

// Renders converging geometrically to 1 on one pixel, by `ratio` per
// doubling: at samplingFactor f the value is 1 + e (f / s0)^-log2(ratio).
RenderAt Geometric(double ratio, double e, int* calls) {
  return [=](const SceneDesc& at, RenderRole) -> StatusOr<RenderedImage> {
    ++*calls;
    RenderedImage img;
    img.pixels = {static_cast<float>(1 + e * std::pow(ratio, -std::log2(at.sampling_factor)))};
    img.diagnostics.grating_samples_x = static_cast<int>(at.sampling_factor * 100);
    return img;
  };
}

// The ladder at samplingFactor 1 and a tolerance of 6e-3 over Geometric
// renders, counting them in `calls` (the first render included).
StatusOr<RenderedImage> LadderOverGeometric(double ratio, double e, int* calls) {
  const SceneDesc s = RectangleAtFresnelNumber10(6e-3);
  const RenderAt render = Geometric(ratio, e, calls);
  StatusOr<RenderedImage> a = render(s, RenderRole::kCandidate);
  if (!a.ok()) return a.status();
  return ConvergeSampling(s, *a, 2, "a test", render);
}

TEST(AutoSampling, AFastObservedOrderAcceptsWithoutADoubling) {
  // Error 4e-3 at f = 1, falling 8x per doubling: the change from half is
  // 2.8e-2, c / 3 = 9.3e-3 fails a tolerance of 6e-3, but the quarter shows
  // third order: 1.25 c / (r - 1) = 5.1e-3 (r = 7.8 in relative changes).
  int calls = 0;
  StatusOr<RenderedImage> r = LadderOverGeometric(8, 4e-3, &calls);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(calls, 3);  // the render, a half and a quarter: no doubling
  EXPECT_EQ(r->diagnostics.grating_samples_x, 100);
  EXPECT_NEAR(r->diagnostics.estimated_error, 5.1e-3, 1e-4);
  EXPECT_GE(r->diagnostics.estimated_error, 4e-3);  // not below the true error
  EXPECT_NE(r->diagnostics.error_basis.find("observed order 2.9"), std::string::npos)
      << r->diagnostics.error_basis;
}

TEST(AutoSampling, ASlowObservedOrderRefines) {
  // Falling only 2x per doubling (first order), the error is as large as
  // the change: no acceptance at f = 1 (2.8e-2 left), 2 or 4 (7e-3 left),
  // and the warning says it had not converged.
  int calls = 0;
  StatusOr<RenderedImage> r = LadderOverGeometric(2, 2.8e-2, &calls);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(calls, 5);  // the render, a half, a quarter, then two doublings
  EXPECT_EQ(r->diagnostics.grating_samples_x, 400);
  EXPECT_TRUE(WarnedUndersampled(*r));
}

TEST(AutoSampling, AFailedRefinementKeepsTheCoarserResult) {
  SceneDesc s = RectangleAtFresnelNumber10(0.01);
  RenderedImage a;
  a.pixels = {1, 0};
  int calls = 0;
  const RenderAt render = [&](const SceneDesc& at, RenderRole) -> StatusOr<RenderedImage> {
    ++calls;
    if (at.sampling_factor > s.sampling_factor) {
      return ResourceExhaustedError("grating grid over max-grating-samples");
    }
    RenderedImage img = a;
    img.pixels = {0, 1};  // the check at half disagrees
    return img;
  };
  StatusOr<RenderedImage> r = ConvergeSampling(s, a, 2, "a test", render);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(calls, 2);  // a half, and the failed doubling
  EXPECT_EQ(r->pixels, a.pixels);
  EXPECT_TRUE(WarnedUndersampled(*r));
}

}  // namespace
}  // namespace fringe
