// Issue 17: rays drawn from a 2D field's 4D WDF (rays_4d.h) keep the WDF's
// laws: over every direction their power is the field's (the marginal), a
// draw's weights sum to the power that reaches the sensor to within a few
// shares, a seed repeats its draw whatever the threads, and what the
// streamed table would take is refused over its limit, by name.
#include "fringe/phase_space/rays_4d.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/phase_space/wdf.h"
#include "test_util.h"

namespace fringe {
namespace {

// Two Gaussian spots side by side (not a product of line factors), the
// second's phase tilted, band-limited to the WDF's half band.
Field2D TwoSpots() {
  Field2D f(Grid2D{Grid1D::Centered(24, 1e-6), Grid1D::Centered(16, 1e-6)});
  for (int iy = 0; iy < f.grid.y.n; ++iy) {
    for (int ix = 0; ix < f.grid.x.n; ++ix) {
      const double x = f.grid.x.at(ix), y = f.grid.y.at(iy), r = 1.5e-6;
      const double a = std::exp(-((x + 4e-6) * (x + 4e-6) + y * y) / (2 * r * r));
      const double b = std::exp(-((x - 4e-6) * (x - 4e-6) + (y - 1e-6) * (y - 1e-6)) / (2 * r * r));
      f.at(ix, iy) = a + 0.7 * b * std::polar(1.0, x / 3e-6);
    }
  }
  BandLimitForWdf2D(&f);
  return f;
}

double Power(const Field2D& f) {
  double p = 0;
  for (const Complex& v : f.values) p += std::norm(v);
  return p * f.grid.x.pitch * f.grid.y.pitch;
}

TEST(RaySampler4D, OverEveryDirectionItsPowerIsTheFields) {
  const Field2D f = TwoSpots();
  // A sensor wide enough to catch every propagating direction at 20 um.
  const Grid1D wide = Grid1D::Symmetric(64, 2e-6);
  auto s = RaySampler4D::Make(f, 500e-9, 20e-6, wide, wide, 1e9, 2);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_NEAR(s->total(), Power(f), 1e-9 * Power(f));
  EXPECT_GT(s->total_abs(), 1.2 * s->total());  // the cross terms are signed
}

TEST(RaySampler4D, ADrawIsItsSeedsWhateverTheThreads) {
  const Field2D f = TwoSpots();
  const Grid1D sensor = Grid1D::Symmetric(12, 3e-6);
  auto one = RaySampler4D::Make(f, 500e-9, 50e-6, sensor, sensor, 1e9, 1);
  auto two = RaySampler4D::Make(f, 500e-9, 50e-6, sensor, sensor, 1e9, 2);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_LT(one->total(), Power(f));  // only what reaches the sensor
  auto draw = [](const RaySampler4D& s, std::uint64_t seed) {
    RayBatch all;
    EXPECT_TRUE(s.Draw(30000, seed, 1.0, [&](RayBatch&& b) {
                   all.Append(b);
                   return true;
                 }).ok());
    return all;
  };
  const RayBatch a = draw(*one, 7), b = draw(*two, 7), c = draw(*one, 8);
  EXPECT_NEAR(static_cast<double>(a.size()), 30000, 2);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.dir_y, b.dir_y);
  EXPECT_EQ(a.weight, b.weight);
  EXPECT_NE(a.x, c.x);
  double sum = 0;
  for (double w : a.weight) sum += w;
  // Each bucket (a pixel's positive or negative part) gets its count to
  // within a ray: their 2 x 16 x 16 roundings add as a random walk.
  const double share = one->total_abs() / 30000;
  EXPECT_NEAR(sum, one->total(), std::sqrt(2.0 * 16 * 16) * share);
  // Stopped by its receiver: CANCELLED, nothing after.
  int pieces = 0;
  const Status stopped = one->Draw(30000, 7, 1.0, [&](RayBatch&&) { return ++pieces < 2; });
  EXPECT_EQ(stopped.code(), StatusCode::kCancelled);
  EXPECT_EQ(pieces, 2);
}

TEST(RaySampler4D, RefusesWhatItCannotStreamByName) {
  const Field2D f = TwoSpots();
  const Grid1D sensor = Grid1D::Symmetric(64, 1e-6);
  auto big = RaySampler4D::Make(f, 500e-9, 1e-3, sensor, sensor, 1e6);
  EXPECT_EQ(big.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(big.status().message().find("max-wdf-bytes"), std::string::npos) << big.status();
  EXPECT_EQ(RaySampler4D::Make(f, -1, 1e-3, sensor, sensor, 1e9).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(RaySampler4D::Make(f, 500e-9, 0, sensor, sensor, 1e9).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe
