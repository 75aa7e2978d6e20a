// FRESNEL against the Fresnel-integral closed form of a slit and a
// rectangular aperture (the paper's Figure 8: 0.5 mm at N = 0.2, 2, 20),
// its choice of form, and Parseval.
#include "fringe/fresnel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/closed_forms.h"
#include "fringe/transmittance.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::HasWarning;
using testing::Intensity;
using testing::RelativeL2;

constexpr double kLambda = 550e-9, kWidth = 0.5e-3;

// A slit problem at Fresnel number n: the input resolves every direction
// that reaches the sensor, and the sensor spans the pattern.
struct SlitCase {
  double z;
  Field1D input;
  Grid1D sensor;
  std::vector<double> exact;
};

SlitCase MakeSlitCase(double fresnel_number, int sensor_n = 1024) {
  SlitCase c;
  c.z = kWidth * kWidth / (4 * kLambda * fresnel_number);
  const double span = 1.5 * kWidth + 6 * kLambda * c.z / kWidth;
  c.sensor = Grid1D::Symmetric(sensor_n, span / sensor_n);
  const double reach = 0.5 * (span + kWidth);
  const double sine = reach / std::hypot(reach, c.z);
  const double pitch = std::min(kLambda / (4 * sine), kWidth / 100);
  auto slit = MakeTransmittance(Slit{kWidth});
  c.input = SampleX(**slit, Grid1D::Centered(static_cast<int>(kWidth / pitch) + 8, pitch), kLambda);
  for (int j = 0; j < c.sensor.n; ++j) {
    c.exact.push_back(SlitFresnelIntensity(-kWidth / 2, kWidth / 2, kLambda, c.z, c.sensor.at(j)));
  }
  return c;
}

class FresnelNumbers : public ::testing::TestWithParam<double> {};

TEST_P(FresnelNumbers, SlitMatchesFresnelIntegralsWithinHalfAPercent) {
  const SlitCase c = MakeSlitCase(GetParam());
  auto r = PropagateFresnel(c.input, c.z, kLambda, c.sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(HasWarning(r->warnings, WarningCode::kUndersampled));
  EXPECT_NEAR(r->sampling.fresnel_number, GetParam(), 0.1 * GetParam());
  EXPECT_LT(RelativeL2(Intensity(r->field), c.exact), 5e-3) << r->sampling.form;
}

INSTANTIATE_TEST_SUITE_P(PaperFigure8, FresnelNumbers, ::testing::Values(0.2, 2.0, 20.0));

TEST(Fresnel, PicksTheFormBySampling) {
  // Fine sampling at long z: the impulse response (pitch < lambda z / L).
  const SlitCase far = MakeSlitCase(0.2);
  auto rf = PropagateFresnel(far.input, far.z, kLambda, far.sensor);
  ASSERT_TRUE(rf.ok());
  EXPECT_EQ(rf->sampling.form, "impulse response (chirp-z)");
  EXPECT_LT(far.input.grid.pitch, rf->sampling.critical_pitch);
  // Coarser sampling at short z (N = 20) and a sensor over the aperture:
  // pitch >= lambda z / L, so the transfer function; where both forms are
  // valid (lambda z / L <= pitch <= lambda z / D) they agree.
  const double z = kWidth * kWidth / (4 * kLambda * 20);
  const Field1D input =
      SampleX(**MakeTransmittance(Slit{kWidth}), Grid1D::Centered(160, 3.2e-6), kLambda);
  const Grid1D sensor = Grid1D::Symmetric(400, 1e-6);
  auto rn = PropagateFresnel(input, z, kLambda, sensor);
  auto ir =
      PropagateFresnel(input, z, kLambda, sensor, {.fresnel_form = FresnelForm::kImpulseResponse});
  ASSERT_TRUE(rn.ok() && ir.ok());
  EXPECT_EQ(rn->sampling.form, "transfer function");
  EXPECT_GE(input.grid.pitch, rn->sampling.critical_pitch);
  EXPECT_FALSE(HasWarning(rn->warnings, WarningCode::kUndersampled));
  EXPECT_FALSE(HasWarning(ir->warnings, WarningCode::kUndersampled));
  EXPECT_LT(RelativeL2(Intensity(rn->field), Intensity(ir->field)), 3e-3);
}

TEST(Fresnel, TheWrongFormIsFlaggedNotSilent) {
  // Forcing the transfer function at long distance aliases its chirp: the
  // result is far off, and the warning says so.
  const SlitCase far = MakeSlitCase(0.2);
  auto r = PropagateFresnel(far.input, far.z, kLambda, far.sensor,
                            {.fresnel_form = FresnelForm::kTransferFunction});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(HasWarning(r->warnings, WarningCode::kUndersampled));
  EXPECT_GT(RelativeL2(Intensity(r->field), far.exact), 0.05);
}

TEST(Fresnel, ImpulseResponseConservesPowerOnItsDftGrid) {
  // Sensor pitch lambda z / (n dx) with n samples makes the direct sum a
  // unitary DFT: Parseval holds to round-off.
  const SlitCase c = MakeSlitCase(0.2);
  const Grid1D& in = c.input.grid;
  const Grid1D sensor = Grid1D::Centered(in.n, kLambda * c.z / (in.n * in.pitch));
  auto r = PropagateFresnel(c.input, c.z, kLambda, sensor,
                            {.fresnel_form = FresnelForm::kImpulseResponse});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->field.Power() / c.input.Power(), 1.0, 1e-10);
}

TEST(Fresnel, TransferFunctionConservesPowerOnItsWindow) {
  // Sensor = the whole window on the input's grid: |H| = 1 makes it unitary.
  const Grid1D g = Grid1D::Centered(256, 0.5e-6);
  Field1D input(g);
  for (int i = 0; i < g.n; ++i) input[i] = std::exp(-std::pow(g.at(i) / 10e-6, 2));
  auto r = PropagateFresnel(input, 100e-6, 500e-9, Grid1D::Centered(512, 0.5e-6));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->sampling.form, "transfer function");
  ASSERT_EQ(r->sampling.window_x, 512);
  EXPECT_NEAR(r->field.Power() / input.Power(), 1.0, 1e-10);
}

TEST(Fresnel, RectApertureIn2DIsTheProductOfSlits) {
  // 2D at N = 2 on a 0.5 mm x 0.3 mm aperture against the closed form.
  const double w = kWidth, h = 0.3e-3, z = w * w / (4 * kLambda * 2.0);
  const double pitch = 4e-6;
  auto rect = MakeTransmittance(RectAperture{w, h});
  const Grid2D in{Grid1D::Centered(136, pitch), Grid1D::Centered(84, pitch)};
  const Field2D input = (*rect)->Sample(in, kLambda);
  const Grid2D sensor{Grid1D::Symmetric(160, 5e-6), Grid1D::Symmetric(120, 5e-6)};
  auto r = PropagateFresnel(input, z, kLambda, sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  std::vector<double> got, exact;
  for (int j = 0; j < sensor.y.n; ++j) {
    for (int i = 0; i < sensor.x.n; ++i) {
      got.push_back(std::norm(r->field.at(i, j)));
      exact.push_back(RectFresnelIntensity(w, h, kLambda, z, sensor.x.at(i), sensor.y.at(j)));
    }
  }
  EXPECT_LT(RelativeL2(got, exact), 5e-3) << r->sampling.form;
}

TEST(Fresnel, WarnsOutsideTheParaxialRegion) {
  // A 5-wavelength slit at 4 wavelengths' distance: the Fresnel phase error
  // is large and must be reported.
  auto slit = MakeTransmittance(Slit{10 * kLambda});
  const Field1D input = SampleX(**slit, Grid1D::Centered(64, kLambda / 4), kLambda);
  auto r = PropagateFresnel(input, 4 * kLambda, kLambda, Grid1D::Symmetric(64, kLambda / 4));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(HasWarning(r->warnings, WarningCode::kNonParaxial));
  EXPECT_GT(r->sampling.paraxial_phase_error, 0.5);
}

TEST(Fresnel, RejectsBadRequests) {
  const Field1D input(Grid1D::Centered(16, 1e-6));
  EXPECT_EQ(PropagateFresnel(input, 0, kLambda, Grid1D::Centered(8, 1e-6)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      PropagateFresnel(input, std::nan(""), kLambda, Grid1D::Centered(8, 1e-6)).status().code(),
      StatusCode::kInvalidArgument);
  EXPECT_EQ(PropagateFresnel(input, 1e-3, -1, Grid1D::Centered(8, 1e-6)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(PropagateFresnel(input, 1e-3, kLambda, Grid1D::Centered(0, 1e-6)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      PropagateFresnel(input, 1e-3, kLambda, Grid1D::Centered(8, 1e-6), {.max_window_samples = 8})
          .status()
          .code(),
      StatusCode::kResourceExhausted);
}

}  // namespace
}  // namespace fringe
