// FRAUNHOFER: slit zeros at lambda z / w, the Airy zero at 1.22 lambda z / D,
// Young's fringes at lambda z / s, and its far-field warning.
#include "fringe/wave/fraunhofer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/scene/transmittance.h"
#include "fringe/wave/closed_forms.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::HasWarning;
using testing::Intensity;
using testing::RefineExtremum;

constexpr double kLambda = 500e-9;

// Index of the smallest value in [lo, hi].
int ArgMin(const std::vector<double>& v, int lo, int hi) {
  int best = lo;
  for (int i = lo; i <= hi; ++i) {
    if (v[static_cast<std::size_t>(i)] < v[static_cast<std::size_t>(best)]) best = i;
  }
  return best;
}

TEST(Fraunhofer, SlitZerosAtMultiplesOfLambdaZOverW) {
  const double w = 20e-6, z = 0.5;  // N = 4e-4
  const Field1D input =
      SampleX(**MakeTransmittance(Slit{w}), Grid1D::Centered(64, 0.5e-6), kLambda);
  const Grid1D sensor = Grid1D::Symmetric(4001, 10e-6);  // +-20 mm
  auto r = PropagateFraunhofer(input, z, kLambda, sensor);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(HasWarning(r->warnings, WarningCode::kOutsideFarField));
  const std::vector<double> i = Intensity(r->field);
  const double peak = i[2000], zero = kLambda * z / w;    // 12.5 mm
  EXPECT_NEAR(peak, w * w / (kLambda * z), 1e-6 * peak);  // I(0) = w^2 / (lambda z)
  for (int m : {1, -1}) {
    const int guess = 2000 + static_cast<int>(m * zero / sensor.pitch);
    const int at = ArgMin(i, guess - 50, guess + 50);
    EXPECT_NEAR(RefineExtremum(i, at, sensor), m * zero, 1e-3 * zero);
    EXPECT_LT(i[static_cast<std::size_t>(at)], 1e-4 * peak);
  }
}

TEST(Fraunhofer, AiryFirstZero) {
  const double d = 40e-6, z = 1.0;
  auto disk = MakeTransmittance(CircularAperture{d});
  const Grid1D g = Grid1D::Centered(96, 0.5e-6);
  const Field2D input = (*disk)->Sample({g, g}, kLambda);
  const Grid2D sensor{Grid1D::Symmetric(801, 50e-6),
                      Grid1D::Symmetric(1, 50e-6)};  // a line through the centre
  auto r = PropagateFraunhofer(input, z, kLambda, sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  std::vector<double> i;
  for (int k = 0; k < sensor.x.n; ++k) i.push_back(std::norm(r->field.at(k, 0)));
  const double zero = AiryFirstZero(d, kLambda, z);  // 15.25 mm
  const int guess = 400 + static_cast<int>(zero / sensor.x.pitch);
  const int at = ArgMin(i, guess - 20, guess + 20);
  EXPECT_NEAR(RefineExtremum(i, at, sensor.x), zero, 2e-3 * zero);
  EXPECT_LT(i[static_cast<std::size_t>(at)], 1e-4 * i[400]);
}

TEST(Fraunhofer, YoungFringeSpacing) {
  const double s = 100e-6, z = 2.0;
  const Field1D input =
      SampleX(**MakeTransmittance(DoubleSlit{5e-6, s}), Grid1D::Centered(256, 0.5e-6), kLambda);
  const Grid1D sensor = Grid1D::Symmetric(5001, 10e-6);  // +-25 mm
  auto r = PropagateFraunhofer(input, z, kLambda, sensor);
  ASSERT_TRUE(r.ok());
  const std::vector<double> i = Intensity(r->field);
  // Maxima near the centre, one fringe apart.
  const double spacing = kLambda * z / s;  // 10 mm
  std::vector<double> maxima;
  for (int k = 1; k + 1 < sensor.n; ++k) {
    if (i[k] > i[k - 1] && i[k] >= i[k + 1] && i[k] > 0.5 * i[2500])
      maxima.push_back(RefineExtremum(i, k, sensor));
  }
  ASSERT_GE(maxima.size(), 3u);
  for (std::size_t k = 1; k < maxima.size(); ++k)
    EXPECT_NEAR(maxima[k] - maxima[k - 1], spacing, 2e-3 * spacing);
}

TEST(Fraunhofer, WarnsWhenTheFresnelNumberIsNotSmall) {
  const double w = 0.5e-3;
  const Field1D input = SampleX(**MakeTransmittance(Slit{w}), Grid1D::Centered(600, 1e-6), kLambda);
  auto r = PropagateFraunhofer(input, w * w / (4 * kLambda * 2.0), kLambda,
                               Grid1D::Symmetric(256, 4e-6));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(HasWarning(r->warnings, WarningCode::kOutsideFarField));
}

}  // namespace
}  // namespace fringe
