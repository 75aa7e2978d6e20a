// The dispatcher and what every solver shares.
#include "fringe/wave/propagation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/scene/transmittance.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::HasWarning;

TEST(Propagate, DispatchesEveryWaveSolverAndRefusesTheOthers) {
  const Field1D input =
      SampleX(**MakeTransmittance(Slit{20e-6}), Grid1D::Centered(64, 0.5e-6), 500e-9);
  const Grid1D sensor = Grid1D::Symmetric(32, 2e-6);
  for (Method m : {Method::kFresnel, Method::kAngularSpectrum, Method::kRayleighSommerfeld,
                   Method::kFraunhofer}) {
    auto r = Propagate(m, input, 1e-3, 500e-9, sensor);
    ASSERT_TRUE(r.ok()) << MethodName(m) << ": " << r.status();
    EXPECT_EQ(r->field.grid, sensor);
  }
  for (Method m : {Method::kAuto, Method::kWdf}) {
    const Status s = Propagate(m, input, 1e-3, 500e-9, sensor).status();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find(MethodName(m)), std::string::npos);
  }
  EXPECT_STREQ(MethodName(Method::kAngularSpectrum), "ANGULAR_SPECTRUM");
  EXPECT_STREQ(WarningCodeName(WarningCode::kEvanescentDropped), "EVANESCENT_DROPPED");
}

TEST(Propagate, FraunhoferIsUnitaryOnItsDftGrid) {
  const Field1D input =
      SampleX(**MakeTransmittance(DoubleSlit{3e-6, 11e-6}), Grid1D::Centered(64, 0.5e-6), 500e-9);
  const double z = 0.1, lambda = 500e-9;
  const Grid1D sensor = Grid1D::Centered(64, lambda * z / (64 * 0.5e-6));
  auto r = Propagate(Method::kFraunhofer, input, z, lambda, sensor);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->field.Power() / input.Power(), 1.0, 1e-10);
}

TEST(Propagate, UndersampledInputIsReportedByEverySolver) {
  // 4 um samples carry sin(theta) <= 0.0625; a sensor 5 mm off axis at 10 mm needs 0.45.
  const Field1D input =
      SampleX(**MakeTransmittance(Slit{40e-6}), Grid1D::Centered(16, 4e-6), 500e-9);
  const Grid1D sensor{64, 1e-5, 5e-3};
  for (Method m : {Method::kFresnel, Method::kAngularSpectrum, Method::kRayleighSommerfeld,
                   Method::kFraunhofer}) {
    auto r = Propagate(m, input, 10e-3, 500e-9, sensor);
    ASSERT_TRUE(r.ok()) << MethodName(m);
    EXPECT_TRUE(HasWarning(r->warnings, WarningCode::kUndersampled)) << MethodName(m);
    for (const Complex& v : r->field.values)
      EXPECT_TRUE(std::isfinite(v.real()) && std::isfinite(v.imag()));
  }
}

}  // namespace
}  // namespace fringe
