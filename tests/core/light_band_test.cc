// A WDF's band narrowed to where the light lands (light_band.h): the
// estimate of the light left out against the exact solver, and the render's
// memory as its sensor widens.
#include "fringe/planning/light_band.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fringe/phase_space/wdf.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/line_render.h"
#include "fringe/scene/transmittance.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::RelativeL2;

constexpr double kLambda = 550e-9;

LineScene Scene(GratingDesc g, double z, double sensor_width) {
  return {.grating = std::move(g),
          .spectrum = Spectrum{{kLambda}, {1.0}},
          .distance = z,
          .sensor = Grid1D::Symmetric(512, sensor_width / 512)};
}

std::vector<double> Exact(LineScene s) {
  s.method = Method::kRayleighSommerfeld;
  s.sampling_factor = 2;
  auto r = RenderLine(s);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? r->intensity : std::vector<double>{};
}

// The WDF of the field band-limited to `band` (1/m), projected by exact rays:
// its error against the exact solver beside LandingLight's estimate of the
// light beyond `band`, which should bound it without overstating it 3x.
void ExpectEstimateBoundsTheLightLeftOut(GratingDesc g, double z, double sensor_width,
                                         double band) {
  const LineScene scene = Scene(g, z, sensor_width);
  auto t = MakeTransmittance(g);
  ASSERT_TRUE(t.ok());
  const double half = (*t)->HalfWidthX();
  // The directions that reach the sensor's edge, as the grid rule takes them.
  auto reach = ChooseRenderGrid(half, scene.sensor, z, 0, kLambda, kLambda, LineBandFloor(**t),
                                false, 1 << 15, 1);
  auto narrow = ChooseWdfGrid(half, band, 1 << 15);
  ASSERT_TRUE(reach.ok() && narrow.ok());
  const LandingLight light(SampleX(**t, *reach, kLambda), half, z, kLambda, 0, scene.sensor,
                           RayMapping::kExact);
  auto w = WdfBand(BandLimitForWdf(SampleX(**t, *narrow, kLambda)),
                   ChooseWdfColumns(*narrow, z, scene.sensor.first(), scene.sensor.last(), kLambda,
                                    kLambda, 0, 0, true));
  ASSERT_TRUE(w.ok()) << w.status();
  auto p = ShearableWdf::Prepare(*w).Project(z, kLambda, 0, scene.sensor);
  ASSERT_TRUE(p.ok()) << p.status();
  const double measured = RelativeL2(p->intensity, Exact(scene));
  const double estimate = light.ErrorOutside(band);
  EXPECT_GT(measured, 3e-4) << "the band should leave light out";
  EXPECT_GE(estimate, measured) << "band " << band;
  EXPECT_LT(estimate, 3 * measured) << "band " << band;
}

// A 100 um slit at 5 mm on a 10 mm sensor (45 degrees at its edge): its
// sinc^2 tail, 1/8 and 1/16 of the band the sensor's edge needs.
TEST(LightBand, TheEstimateBoundsTheLightASlitLeavesOut) {
  ExpectEstimateBoundsTheLightLeftOut(Slit{100e-6}, 5e-3, 10e-3, 2.4e5);
  ExpectEstimateBoundsTheLightLeftOut(Slit{100e-6}, 5e-3, 10e-3, 1.2e5);
}

// Young's slits (two 10 um slits 50 um apart), where the left-out light
// interferes with the kept light near the band's edge.
TEST(LightBand, TheEstimateBoundsTheLightYoungsSlitsLeaveOut) {
  ExpectEstimateBoundsTheLightLeftOut(DoubleSlit{10e-6, 50e-6}, 5e-3, 10e-3, 4.8e5);
}

// The render by WDF: the band narrowed where the tolerance allows, the
// estimate (which now counts the light left out) above the true error, and
// the memory set by the light rather than the sensor: 10x the sensor's
// width at the same pixel count takes no more than 2x the phase space (it
// had taken 70x: 3.7 MB and 265 MB).
TEST(LightBand, AWdfRenderSizesItsBandByTheLightNotTheSensor) {
  std::size_t bytes[2] = {0, 0};
  int k = 0;
  for (double width : {1e-3, 10e-3}) {
    LineScene s = Scene(Slit{100e-6}, 5e-3, width);
    s.method = Method::kWdf;
    auto r = RenderLine(s);
    ASSERT_TRUE(r.ok()) << r.status();
    const double error = RelativeL2(r->intensity, Exact(s));
    EXPECT_LE(error, r->choice.estimated_error) << "sensor " << width;
    EXPECT_LE(r->choice.estimated_error, s.tolerance) << "sensor " << width;
    bytes[k++] = r->wdf_bytes;
    if (width == 10e-3) {
      EXPECT_NE(r->choice.reason.find("band of directions"), std::string::npos) << r->choice.reason;
      EXPECT_NE(r->choice.error_basis.find("light beyond its band"), std::string::npos);
    }
  }
  EXPECT_LE(bytes[1], 2 * bytes[0]) << bytes[0] << " then " << bytes[1];
  EXPECT_LT(bytes[1], 4u << 20);
}

// A tighter tolerance keeps more of the band: less error, more cells.
TEST(LightBand, ATighterToleranceKeepsMoreDirections) {
  LineScene s = Scene(Slit{100e-6}, 5e-3, 10e-3);
  s.method = Method::kWdf;
  auto loose = RenderLine(s);
  s.tolerance = 5e-3;
  auto tight = RenderLine(s);
  ASSERT_TRUE(loose.ok() && tight.ok());
  const std::vector<double> exact = Exact(s);
  EXPECT_GT(tight->wdf_bytes, loose->wdf_bytes);
  const double error = RelativeL2(tight->intensity, exact);
  EXPECT_LT(error, RelativeL2(loose->intensity, exact));
  EXPECT_LE(error, tight->choice.estimated_error);
  EXPECT_LE(tight->choice.estimated_error, s.tolerance);
}

// samplingFactor scales the narrowed band like every grid (AUTO's
// convergence check at half the sampling must see a coarser band): twice
// the factor, half the pitch, a smaller error, and still said and counted.
TEST(LightBand, TheNarrowedBandScalesWithTheSamplingFactor) {
  LineScene s = Scene(Slit{100e-6}, 5e-3, 10e-3);
  s.method = Method::kWdf;
  auto one = RenderLine(s);
  s.sampling_factor = 2;
  auto two = RenderLine(s);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_NEAR(two->grating_grid.pitch, 0.5 * one->grating_grid.pitch,
              1e-3 * one->grating_grid.pitch);
  const std::vector<double> exact = Exact(s);
  EXPECT_LT(RelativeL2(two->intensity, exact), RelativeL2(one->intensity, exact));
  for (const LineRender* r : {&*one, &*two}) {
    EXPECT_NE(r->choice.reason.find("band of directions"), std::string::npos) << r->choice.reason;
    EXPECT_GE(r->choice.estimated_error, RelativeL2(r->intensity, exact));
  }
}

}  // namespace
}  // namespace fringe
