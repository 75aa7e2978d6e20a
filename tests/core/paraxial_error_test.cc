// FRESNEL judged by its own result (paraxial_error.h, fresnel.cc): the
// estimate against the measured distance from exact theory, AUTO keeping or
// replacing FRESNEL on it, and the samplingFactor convergence knob.
#include "fringe/planning/paraxial_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fringe/phase_space/scene_wdf.h"
#include "fringe/render/render.h"
#include "fringe/scene/spectrum.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/fresnel.h"
#include "fringe/wave/rayleigh_sommerfeld.h"
#include "solver_test_util.h"
#include "test_util.h"

namespace fringe {
namespace {

std::vector<double> Intensity(const Field1D& f) {
  std::vector<double> out;
  for (const Complex& v : f.values) out.push_back(std::norm(v));
  return out;
}

TEST(ParaxialLandingError, IsTheDisplacementTimesTheSlopeOverTheNorm) {
  // I = x on [0, L] (slope 1): every pixel is displaced by z (tan - sin) of
  // its own ray, so the estimate is || delta || / || x ||.
  const Grid1D x{101, 1e-6, 0.0};
  std::vector<double> ramp;
  double num = 0, den = 0;
  const double z = 200e-6;
  for (int i = 0; i < x.n; ++i) {
    ramp.push_back(x.at(i));
    const double a = x.at(i), s = a / std::hypot(a, z);
    const double delta = z * (s / std::sqrt(1 - s * s) - s);
    num += delta * delta;
    den += x.at(i) * x.at(i);
  }
  EXPECT_NEAR(ParaxialLandingError(ramp, x, 0.0, z), std::sqrt(num / den), 1e-9);
  // A flat pattern cannot be displaced.
  EXPECT_EQ(ParaxialLandingError(std::vector<double>(101, 1.0), x, 5e-6, z), 0.0);
}

TEST(ParaxialErrorEstimate, BoundsTheMeasuredFresnelErrorWithinAFactor) {
  // Slits across Fresnel numbers 2-10, a grating whose orders reach 4
  // degrees, and a slit's beam tilted by 3 and 6 degrees (where Fresnel's
  // error is mostly the tilted beam's defocus, not its landing): past half a
  // radian of phase bound, the estimate FRESNEL reports is at least 0.8x and
  // at most 15x the measured distance from RAYLEIGH_SOMMERFELD on the same
  // samples.
  struct Case {
    GratingDesc grating;
    double z, width, lambda;
    double tilt_sine = 0;
  };
  const Case cases[] = {
      {Slit{100e-6}, 100e-6 * 100e-6 / (4 * 550e-9 * 2), 160e-6, 550e-9},
      {Slit{100e-6}, 100e-6 * 100e-6 / (4 * 550e-9 * 5), 160e-6, 550e-9},
      {Slit{100e-6}, 100e-6 * 100e-6 / (4 * 550e-9 * 10), 160e-6, 550e-9},
      {AmplitudeGrating{.period = 10e-6, .width = 100e-6}, 20e-3, 3.2e-3, 600e-9},
      {Slit{200e-6}, 5e-3, 1.2e-3, 550e-9, 0.055},
      {Slit{200e-6}, 5e-3, 1.2e-3, 550e-9, 0.1},
  };
  for (const Case& c : cases) {
    auto t = MakeTransmittance(c.grating);
    ASSERT_TRUE(t.ok());
    const Grid1D grid = Grid1D::Centered(4096, 0.1e-6);
    Field1D input = SampleX(**t, grid, c.lambda);
    for (int i = 0; i < grid.n; ++i) {
      input[i] *= std::polar(1.0, 2 * std::numbers::pi * c.tilt_sine * grid.at(i) / c.lambda);
    }
    const Grid1D sensor = Grid1D::Symmetric(512, c.width / 512);
    auto fr = PropagateFresnel(input, c.z, c.lambda, sensor);
    auto rs = PropagateRayleighSommerfeld(input, c.z, c.lambda, sensor);
    ASSERT_TRUE(fr.ok() && rs.ok());
    const double measured = testing::RelativeL2(Intensity(fr->field), Intensity(rs->field));
    const double estimate = fr->sampling.paraxial_error_estimate;
    if (fr->sampling.paraxial_phase_error <= 0.5) {
      // Within half a radian of phase error nothing is estimated: the bound
      // itself is the guarantee.
      EXPECT_EQ(estimate, 0.0);
      EXPECT_LT(measured, 0.01) << "z " << c.z;
      continue;
    }
    EXPECT_GE(estimate, 0.8 * measured) << "z " << c.z;
    EXPECT_LE(estimate, 15 * measured) << "z " << c.z;
    EXPECT_EQ(HasWarning(fr->warnings, WarningCode::kNonParaxial), estimate > 0.01);
  }
}

SceneDesc WhiteLightGrating(OutputKind output) {
  SceneDesc s;
  s.grating = AmplitudeGrating{.period = 10e-6, .width = 100e-6};
  s.distance = 20e-3;
  s.sensor = {.width = 3.2e-3, .pixels_x = 800};
  s.spectrum = Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30};
  s.output = output;
  return s;
}

TEST(ParaxialErrorEstimate, AutoJudgesTheSpectralSumWhereOnlyTheSumIsOutput) {
  // White light on a 10 um grating at 20 mm: each wavelength's FRESNEL plane
  // is 0.8-2.4 % off exact theory, but their sum only 0.2 %. AUTO keeps a
  // paraxial method for INTENSITY (the achromatic WDF, cheaper than
  // FRESNEL with its own check; within the 1 % tolerance of the exact
  // render); the planes of SPECTRAL, each judged alone, not by FRESNEL.
  SceneDesc s = WhiteLightGrating(OutputKind::kIntensity);
  s.method = Method::kRayleighSommerfeld;
  auto exact = RenderScene(s);
  s.method = Method::kAuto;
  auto auto_sum = RenderScene(s);
  ASSERT_TRUE(exact.ok() && auto_sum.ok()) << auto_sum.status();
  EXPECT_TRUE(auto_sum->diagnostics.method == Method::kFresnel ||
              auto_sum->diagnostics.method == Method::kWdf)
      << auto_sum->diagnostics.reason;
  EXPECT_FALSE(HasWarning(auto_sum->diagnostics.warnings, WarningCode::kNonParaxial));
  EXPECT_LT(RelativeL2(auto_sum->pixels, exact->pixels), s.tolerance);
  // FRESNEL by name judges the sum too: no NON_PARAXIAL, within the tolerance.
  s.method = Method::kFresnel;
  auto fresnel_sum = RenderScene(s);
  ASSERT_TRUE(fresnel_sum.ok()) << fresnel_sum.status();
  EXPECT_FALSE(HasWarning(fresnel_sum->diagnostics.warnings, WarningCode::kNonParaxial));
  EXPECT_LT(RelativeL2(fresnel_sum->pixels, exact->pixels), s.tolerance);

  SceneDesc spectral = WhiteLightGrating(OutputKind::kSpectral);
  auto planes = RenderScene(spectral);
  ASSERT_TRUE(planes.ok()) << planes.status();
  EXPECT_NE(planes->diagnostics.method, Method::kFresnel) << planes->diagnostics.reason;
}

// The bench's pi phase grating: first orders at 3.2 degrees, paraxial by
// phase and direction (estimate 2.7e-3), but its beams land 0.42 um short of
// exact theory with steep Fresnel edges: FRESNEL is 2.8 % off.
SceneDesc PiPhaseGrating() {
  SceneDesc s;
  s.grating = PhaseGrating{.period = 10e-6, .phase_depth = std::numbers::pi, .width = 200e-6};
  s.distance = 5e-3;
  s.sensor = {.width = 1.2e-3, .pixels_x = 400};
  s.spectrum = WavelengthList{{550e-9}, {}};
  return s;
}

double Predicted(const SceneDesc& s, bool sum_is_output) {
  auto t = MakeTransmittance(s.grating);
  auto spectrum = MakeSpectrum(*s.spectrum);
  const double tilt = std::sin(std::get<PlaneWave>(s.source).angle_x);
  return PredictedGratingLandingError(
      (*t)->XProfile(), (*t)->PeriodX(), (*t)->HalfWidthX(), tilt, *spectrum, sum_is_output,
      Grid1D::Symmetric(s.sensor.pixels_x, s.sensor.width / s.sensor.pixels_x), s.distance);
}

// FRESNEL's own check (ParaxialLandingError) on its rendered intensity.
double CheckOnTheRender(SceneDesc s) {
  s.method = Method::kFresnel;
  auto r = RenderScene(s);
  EXPECT_TRUE(r.ok()) << r.status();
  if (!r.ok()) return 0;
  auto t = MakeTransmittance(s.grating);
  return ParaxialLandingError(
      std::vector<double>(r->pixels.begin(), r->pixels.end()),
      Grid1D::Symmetric(s.sensor.pixels_x, s.sensor.width / s.sensor.pixels_x), (*t)->HalfWidthX(),
      s.distance);
}

TEST(PredictedGratingLandingError, TracksTheCheckOnTheRenderWithinAFactorOfTwo) {
  // Predicted from the orders before any render, against FRESNEL's check on
  // its result, where the beams part before the sensor: the pi grating
  // (flagged), tilted 1.5 degrees (flagged), the white-light grating's sum
  // (kept) and an amplitude grating of 400 um at 30 mm (flagged).
  std::vector<SceneDesc> cases(4, PiPhaseGrating());
  cases[1].source = PlaneWave{0.026, 0};
  cases[2] = WhiteLightGrating(OutputKind::kIntensity);
  cases[3].grating = AmplitudeGrating{.period = 10e-6, .width = 400e-6};
  cases[3].distance = 30e-3;
  cases[3].sensor = {.width = 6e-3, .pixels_x = 1200};
  const bool flagged[] = {true, true, false, true};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double predicted = Predicted(cases[i], true);
    const double check = CheckOnTheRender(cases[i]);
    EXPECT_GE(predicted, 0.5 * check) << "case " << i;
    EXPECT_LE(predicted, 2.0 * check) << "case " << i;
    EXPECT_EQ(predicted > 0.01, flagged[i]) << "case " << i << ": " << predicted;
  }
  // Beams that still overlap on the sensor (a 20 um grating 200 um wide at
  // 5 mm: orders 137 um apart) interfere, which the prediction leaves out:
  // it comes out below the check (8e-3 against 2e-2), so there FRESNEL is
  // tried and its own check decides.
  SceneDesc overlapping = PiPhaseGrating();
  overlapping.grating = AmplitudeGrating{.period = 20e-6, .width = 200e-6};
  EXPECT_LT(Predicted(overlapping, true), CheckOnTheRender(overlapping));
  // Each white-light plane on its own is flagged (0.8-2.4 % off): the
  // largest plane's prediction, not the sum's.
  EXPECT_GT(Predicted(WhiteLightGrating(OutputKind::kSpectral), false), 0.01);
}

TEST(PredictedGratingLandingError, IsNotMadeWhereItDoesNotApply) {
  SceneDesc one_period = PiPhaseGrating();
  one_period.grating = PhaseGrating{.period = 10e-6, .phase_depth = 3.14159, .width = 15e-6};
  EXPECT_TRUE(std::isnan(Predicted(one_period, true)));
  // Orders past the 32nd land on the sensor: a 1 mm period.
  SceneDesc coarse = PiPhaseGrating();
  coarse.grating = PhaseGrating{.period = 1e-3, .phase_depth = 3.14159, .width = 10e-3};
  EXPECT_TRUE(std::isnan(Predicted(coarse, true)));
}

TEST(PredictedGratingLandingError, SendsAutoStraightToTheExactSolver) {
  SceneDesc s = PiPhaseGrating();
  auto automatic = RenderScene(s);
  s.method = Method::kRayleighSommerfeld;
  auto exact = RenderScene(s);
  ASSERT_TRUE(automatic.ok() && exact.ok()) << automatic.status();
  const RenderDiagnostics& d = automatic->diagnostics;
  EXPECT_TRUE(d.method == Method::kAngularSpectrum || d.method == Method::kRayleighSommerfeld)
      << d.reason;
  EXPECT_NE(d.reason.find("predicted from them"), std::string::npos) << d.reason;
  EXPECT_EQ(d.reason.find("flagged it"), std::string::npos) << d.reason;  // FRESNEL not tried
  EXPECT_LT(RelativeL2(automatic->pixels, exact->pixels), s.tolerance);
}

TEST(SamplingFactor, RefinesTheGratingGridAndConverges) {
  // A double slit by FRESNEL: samplingFactor 2 and 4 take 2x and 4x the
  // samples of the rule, and the distance to the finest render falls as the
  // grid refines; the scene's WDF takes the same grid.
  SceneDesc s;
  s.grating = DoubleSlit{10e-6, 50e-6};
  s.distance = 5e-3;
  s.sensor = {.width = 0.8e-3, .pixels_x = 400};
  s.method = Method::kFresnel;
  std::vector<RenderedImage> images;
  for (double f : {0.5, 1.0, 2.0, 8.0}) {
    s.sampling_factor = f;
    auto img = RenderScene(s);
    ASSERT_TRUE(img.ok()) << img.status();
    images.push_back(*img);
  }
  const double pitch1 = images[1].diagnostics.grating_pitch_x;
  EXPECT_NEAR(images[2].diagnostics.grating_pitch_x, pitch1 / 2, 1e-9 * pitch1);
  EXPECT_NEAR(images[3].diagnostics.grating_pitch_x, pitch1 / 8, 1e-9 * pitch1);
  const double e_half = RelativeL2(images[0].pixels, images[3].pixels);
  const double e_one = RelativeL2(images[1].pixels, images[3].pixels);
  const double e_two = RelativeL2(images[2].pixels, images[3].pixels);
  EXPECT_LT(e_one, e_half);
  EXPECT_LT(e_two, e_one);
  EXPECT_LT(e_two, 0.02);

  // The scene's WDF (ComputeWdf, rays) follows it too.
  s.sampling_factor = 1;
  auto w1 = ComputeSceneWdf(s, 0);
  s.sampling_factor = 2;
  auto w2 = ComputeSceneWdf(s, 0);
  ASSERT_TRUE(w1.ok() && w2.ok());
  EXPECT_NEAR(w2->wdf.x.pitch, w1->wdf.x.pitch / 2, 1e-9 * w1->wdf.x.pitch);

  s.sampling_factor = 20;
  EXPECT_STATUS_CODE(RenderScene(s).status(), StatusCode::kInvalidArgument);
  s.sampling_factor = std::nan("");
  EXPECT_STATUS_CODE(RenderScene(s).status(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe
