// Ray batches from the WDF: weights are power, binning reproduces the
// projected intensity, sampling is seeded.
#include "fringe/phase_space/rays.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "fringe/phase_space/wdf.h"
#include "fringe/planning/sampling.h"
#include "fringe/scene/transmittance.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::RelativeL2;

struct Case {
  Field1D field;
  PhaseSpace2D w;
  double z = 1e-3, lambda = 500e-9;
};

Case MakeCase() {
  Case c;
  const double pitch = 0.5e-6;
  const Grid1D g = Grid1D::Centered(NextFftSize(WdfSamplesForShear(pitch, c.lambda, c.z)), pitch);
  c.field = BandLimitForWdf(SampleX(**MakeTransmittance(DoubleSlit{10e-6, 30e-6}), g, c.lambda));
  c.w = Wdf(c.field);
  return c;
}

// The projection averaged over each pixel (what binning measures).
std::vector<double> PixelAverages(const Case& c, const Grid1D& sensor, int sub) {
  const Grid1D fine{sensor.n * sub, sensor.pitch / sub,
                    sensor.origin - 0.5 * sensor.pitch + 0.5 * sensor.pitch / sub};
  const ShearableWdf s = ShearableWdf::Prepare(c.w);
  auto p = s.Project(c.z, c.lambda, 0, fine);
  EXPECT_TRUE(p.ok());
  std::vector<double> out(static_cast<std::size_t>(sensor.n), 0.0);
  for (int j = 0; j < fine.n; ++j)
    out[static_cast<std::size_t>(j / sub)] += p->intensity[static_cast<std::size_t>(j)] / sub;
  return out;
}

TEST(Rays, WeightsArePower) {
  const Case c = MakeCase();
  auto rays = SampleRays(c.w, c.lambda, 0);
  ASSERT_TRUE(rays.ok()) << rays.status();
  const double total = std::accumulate(rays->weight.begin(), rays->weight.end(), 0.0);
  EXPECT_NEAR(total / c.field.Power(), 1.0,
              1e-6);  // less only the evanescent and sub-floor samples
  EXPECT_TRUE(
      std::any_of(rays->weight.begin(), rays->weight.end(), [](double v) { return v < 0; }));
  for (std::size_t i = 0; i < rays->size(); ++i) {
    EXPECT_LT(std::abs(rays->dir_x[i]), 1.0);
    EXPECT_EQ(rays->y[i], 0.0);
    EXPECT_EQ(rays->wavelength[i], c.lambda);
  }
}

TEST(Rays, BinningReproducesTheProjectedIntensity) {
  // Each ray lands whole in one pixel while the projection interpolates
  // band-limited: they agree to about 3 % with pixels of 10 WDF pitches and
  // to about 1 % at 40 (measured: 3.2 %, 3.2 %, 0.96 %, 0.66 % at 10, 20, 40, 80).
  const Case c = MakeCase();
  auto rays = SampleRays(c.w, c.lambda, 0);
  ASSERT_TRUE(rays.ok());
  const Grid1D fine = Grid1D::Symmetric(40, 5e-6), coarse = Grid1D::Symmetric(10, 20e-6);
  EXPECT_LT(RelativeL2(BinRays(*rays, c.z, fine), PixelAverages(c, fine, 16)), 4e-2);
  EXPECT_LT(RelativeL2(BinRays(*rays, c.z, coarse), PixelAverages(c, coarse, 16)), 1.5e-2);
}

TEST(Rays, SampledRaysAreSeededAndConverge) {
  const Case c = MakeCase();
  auto a = SampleRays(c.w, c.lambda, 0, {.count = 200000, .seed = 7});
  auto b = SampleRays(c.w, c.lambda, 0, {.count = 200000, .seed = 7});
  auto other = SampleRays(c.w, c.lambda, 0, {.count = 200000, .seed = 8});
  ASSERT_TRUE(a.ok() && b.ok() && other.ok());
  EXPECT_EQ(a->x, b->x);
  EXPECT_EQ(a->weight, b->weight);
  EXPECT_NE(a->x, other->x);
  const Grid1D sensor = Grid1D::Symmetric(20, 10e-6);
  auto all = SampleRays(c.w, c.lambda, 0);
  ASSERT_TRUE(all.ok());
  // Signed weights cancel: 2e5 rays leave a few percent of statistical noise.
  EXPECT_LT(RelativeL2(BinRays(*a, c.z, sensor), BinRays(*all, c.z, sensor)), 0.1);
}

TEST(Rays, RefusesBadRequests) {
  const Case c = MakeCase();
  EXPECT_EQ(SampleRays(c.w, -1, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(SampleRays(c.w, c.lambda, 0, {.count = -5}).status().code(),
            StatusCode::kInvalidArgument);
  // Every sample evanescent: no rays.
  auto none = SampleRays(c.w, c.lambda, 3 / c.lambda);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->size(), 0u);
}

}  // namespace
}  // namespace fringe
