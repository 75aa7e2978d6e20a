// FRESNEL against the Fresnel-integral closed form of a slit and a
// rectangular aperture (the paper's Figure 8: 0.5 mm at N = 0.2, 2, 20),
// its choice of form, and Parseval.
#include "fringe/wave/fresnel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/scene/transmittance.h"
#include "fringe/wave/angular_spectrum.h"
#include "fringe/wave/closed_forms.h"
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
  ASSERT_TRUE(r.ok()) << r.status();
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

// 2D: a 0.5 mm x 0.3 mm rectangle against the closed-form product of slits,
// at the paper's three Fresnel numbers (of the 0.5 mm side).
struct RectCase {
  double z;
  Field2D input;
  Grid2D sensor;
  std::vector<double> exact;
};

RectCase MakeRectCase(double fresnel_number) {
  const double w = kWidth, h = 0.3e-3;
  RectCase c;
  c.z = w * w / (4 * kLambda * fresnel_number);
  const double span = 1.3 * w + 4 * kLambda * c.z / w;
  c.sensor = Grid2D{Grid1D::Symmetric(160, span / 160), Grid1D::Symmetric(128, span / 160)};
  const double reach = 0.5 * (span + w), sine = reach / std::hypot(reach, c.z);
  const double pitch = std::min(kLambda / (4 * sine), w / 100);
  const Grid2D in{Grid1D::Centered(static_cast<int>(w / pitch) + 8, pitch),
                  Grid1D::Centered(static_cast<int>(h / pitch) + 8, pitch)};
  c.input = (*MakeTransmittance(RectAperture{w, h}))->Sample(in, kLambda);
  for (int j = 0; j < c.sensor.y.n; ++j) {
    for (int i = 0; i < c.sensor.x.n; ++i) {
      c.exact.push_back(
          RectFresnelIntensity(w, h, kLambda, c.z, c.sensor.x.at(i), c.sensor.y.at(j)));
    }
  }
  return c;
}

std::vector<double> Intensity2D(const Field2D& f) {
  std::vector<double> out;
  for (const Complex& v : f.values) out.push_back(std::norm(v));
  return out;
}

TEST_P(FresnelNumbers, RectApertureIn2DWithinHalfAPercent) {
  const RectCase c = MakeRectCase(GetParam());
  auto r = PropagateFresnel(c.input, c.z, kLambda, c.sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(HasWarning(r->warnings, WarningCode::kUndersampled));
  EXPECT_LT(RelativeL2(Intensity2D(r->field), c.exact), 5e-3) << r->sampling.form;
}

TEST(AngularSpectrum2D, RectApertureWithinOnePercentAtLowFresnelNumbers) {
  for (double n : {0.2, 2.0}) {
    const RectCase c = MakeRectCase(n);
    auto r = PropagateAngularSpectrum(c.input, c.z, kLambda, c.sensor);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LT(RelativeL2(Intensity2D(r->field), c.exact), 1e-2) << "N = " << n;
  }
}

// In 2D only the transfer function needs the padded window: where that is
// over the limit, the impulse response (none) gives the same field (it had
// been refused).
TEST(Fresnel, TwoDimensionalTakesTheImpulseResponseWhereTheWindowDoesNotFit) {
  const Grid1D axis = Grid1D::Symmetric(64, 1e-6);
  Field2D input({axis, axis});
  for (int iy = 0; iy < axis.n; ++iy)
    for (int ix = 0; ix < axis.n; ++ix)
      input.at(ix, iy) = std::exp(-(std::pow(axis.at(ix), 2) + std::pow(axis.at(iy), 2)) / 1e-10);
  const Grid1D s = Grid1D::Symmetric(40, 4e-6);
  const Grid2D sensor{s, s};
  auto wide = PropagateFresnel(input, 1e-3, kLambda, sensor);
  ASSERT_TRUE(wide.ok()) << wide.status();
  auto tight = PropagateFresnel(input, 1e-3, kLambda, sensor, {.max_window_samples = 1 << 12});
  ASSERT_TRUE(tight.ok()) << tight.status();
  EXPECT_EQ(tight->sampling.form, "impulse response (chirp-z)");
  auto intensity = [](const Field2D& f) {
    std::vector<double> out;
    for (const Complex& v : f.values) out.push_back(std::norm(v));
    return out;
  };
  EXPECT_LT(RelativeL2(intensity(tight->field), intensity(wide->field)), 1e-3);
  // Asked for by name, the transfer function is refused, naming the limit.
  auto forced = PropagateFresnel(
      input, 1e-3, kLambda, sensor,
      {.max_window_samples = 1 << 12, .fresnel_form = FresnelForm::kTransferFunction});
  ASSERT_FALSE(forced.ok());
  EXPECT_EQ(forced.status().code(), StatusCode::kResourceExhausted);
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
  EXPECT_GT(r->sampling.paraxial_error_estimate, 0.01);
  // A ladder's comparison render (check_paraxial false) skips the check and
  // its warning: the same field, the phase bound still said.
  auto quiet = PropagateFresnel(input, 4 * kLambda, kLambda, Grid1D::Symmetric(64, kLambda / 4),
                                {.check_paraxial = false});
  ASSERT_TRUE(quiet.ok());
  EXPECT_FALSE(HasWarning(quiet->warnings, WarningCode::kNonParaxial));
  EXPECT_EQ(quiet->sampling.paraxial_error_estimate, 0);
  EXPECT_EQ(quiet->sampling.paraxial_phase_error, r->sampling.paraxial_phase_error);
  ASSERT_EQ(quiet->field.values.size(), r->field.values.size());
  for (std::size_t i = 0; i < r->field.values.size(); ++i)
    EXPECT_EQ(quiet->field.values[i], r->field.values[i]) << i;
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
