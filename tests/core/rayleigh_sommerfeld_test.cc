// RAYLEIGH_SOMMERFELD: exact paths, the off-axis reference.
#include "fringe/wave/rayleigh_sommerfeld.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/scene/transmittance.h"
#include "fringe/wave/closed_forms.h"
#include "fringe/wave/fresnel.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::HasWarning;
using testing::Intensity;

TEST(RayleighSommerfeld, CircularApertureOnAxisAcrossFresnelNumbers) {
  const double lambda = 500e-9, a = 8e-6;
  const Grid1D g = Grid1D::Centered(272, lambda / 8);  // covers the 16 um disk
  const Field2D input = (*MakeTransmittance(CircularAperture{2 * a}))->Sample({g, g}, lambda);
  const Grid2D on_axis{Grid1D::Symmetric(1, 1e-7), Grid1D::Symmetric(1, 1e-7)};
  for (double z : {12e-6, 30e-6, 90e-6}) {
    auto r = PropagateRayleighSommerfeld(input, z, lambda, on_axis);
    ASSERT_TRUE(r.ok());
    const double exact = CircularOnAxisExact(a, lambda, z);
    EXPECT_NEAR(std::norm(r->field.at(0, 0)), exact, 0.01 * std::max(1.0, exact)) << "z = " << z;
  }
}

TEST(RayleighSommerfeld, GratingOrdersAtTheExactAnglesWhereFresnelMisplacesThem) {
  const double lambda = 500e-9, d = 2e-6, z = 50e-3;
  // 50 % duty: no even orders, so order 3 stands clear of neighbours' tails.
  AmplitudeGrating g{.period = d, .duty_cycle = 0.5, .width = 80e-6};
  const Field1D input = SampleX(**MakeTransmittance(g), Grid1D::Centered(336, 0.25e-6), lambda);
  const Grid1D sensor = Grid1D::Symmetric(7001, 20e-6);
  auto rs = PropagateRayleighSommerfeld(input, z, lambda, sensor);
  auto fr = PropagateFresnel(input, z, lambda, sensor);
  ASSERT_TRUE(rs.ok() && fr.ok());
  const std::vector<double> i = Intensity(rs->field), f = Intensity(fr->field);
  auto peak_near = [&](const std::vector<double>& v, double x) {
    return testing::PeakNear(v, sensor, x, 60);
  };

  for (int m : {1, 3}) {
    const double sine = m * lambda / d;
    const double xp = peak_near(i, z * sine / std::sqrt(1 - sine * sine));
    EXPECT_NEAR(xp / std::hypot(xp, z), sine, 2e-3) << "order " << m;
  }
  // Fresnel (paraxial) puts order 3 at z m lambda / d: 19 mm short of the truth.
  EXPECT_NEAR(peak_near(f, z * 3 * lambda / d), z * 3 * lambda / d, 0.5e-3);
  EXPECT_TRUE(HasWarning(fr->warnings, WarningCode::kNonParaxial));
}

TEST(RayleighSommerfeld, RefusesBeyondItsTermLimit) {
  const Field2D input(Grid2D{Grid1D::Centered(64, 1e-6), Grid1D::Centered(64, 1e-6)});
  Field2D ones = input;
  for (Complex& v : ones.values) v = 1;
  const Grid2D sensor{Grid1D::Centered(64, 1e-6), Grid1D::Centered(64, 1e-6)};
  auto r = PropagateRayleighSommerfeld(ones, 1e-3, 500e-9, sensor, {.max_direct_terms = 1000});
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
}

}  // namespace
}  // namespace fringe
