// Transport of a WDF through free space and its projection onto a sensor
// (paper Eqs 6, 8) against the wave solver, the marginal at z = 0, the exact
// ray mapping off axis (Figure 5), non-negativity and dispersion.
#include "fringe/phase_space/wdf_projection.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <vector>

#include "fringe/phase_space/wdf.h"
#include "fringe/planning/sampling.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/fresnel.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::HasWarning;
using testing::Intensity;
using testing::RelativeL2;

TEST(WdfProjection, AtTheGratingPlaneIsTheIntensity) {
  const Field1D f =
      SampleX(**MakeTransmittance(DoubleSlit{6e-6, 20e-6}), Grid1D::Centered(128, 0.5e-6), 500e-9);
  const PhaseSpace2D w = Wdf(f);
  const ShearableWdf s = ShearableWdf::Prepare(w);
  auto p = s.Project(0, 500e-9, 0, f.grid);
  ASSERT_TRUE(p.ok()) << p.status();
  for (int i = 0; i < f.grid.n; ++i)
    EXPECT_NEAR(p->intensity[static_cast<std::size_t>(i)], std::norm(f[i]), 1e-12);
}

// A slit sampled for the directions that reach the sensor, projected
// paraxially, against FRESNEL on the same samples.
void ExpectMatchesFresnel(double fresnel_number, double tolerance) {
  const double lambda = 550e-9, width = 100e-6, z = width * width / (4 * lambda * fresnel_number);
  const double span = 1.5 * width + 6 * lambda * z / width;
  const Grid1D sensor = Grid1D::Symmetric(512, span / 512);
  const double reach = 0.5 * (span + width), sine = reach / std::hypot(reach, z);
  auto slit = MakeTransmittance(Slit{width});
  const double pitch = lambda / (4 * 1.5 * sine);
  auto grid = ChooseWdfGrid((*slit)->HalfWidthX(), 1.5 * sine / lambda, 1 << 15, 8,
                            WdfSamplesForShear(pitch, lambda, z));
  ASSERT_TRUE(grid.ok());
  const Field1D f = BandLimitForWdf(SampleX(**slit, *grid, lambda));
  const ShearableWdf s = ShearableWdf::Prepare(Wdf(f));
  auto p = s.Project(z, lambda, 0, sensor, {.mapping = RayMapping::kParaxial});
  auto fr = PropagateFresnel(f, z, lambda, sensor);
  ASSERT_TRUE(p.ok() && fr.ok());
  EXPECT_LT(RelativeL2(p->intensity, Intensity(fr->field)), tolerance) << "N = " << fresnel_number;
  EXPECT_GT(p->most_negative, -1e-6) << "N = " << fresnel_number;
  EXPECT_FALSE(HasWarning(p->warnings, WarningCode::kUndersampled));
}

TEST(WdfProjection, CoarseUStepIsFlaggedAndGoesNegative) {
  // The grid of MatchesFresnel without the padding WdfSamplesForShear asks
  // for: the u step shears by ten pitches, the projection is off by percent,
  // negative in places, and says so.
  const double lambda = 550e-9, width = 100e-6, z = width * width / (4 * lambda * 2);
  const double span = 1.5 * width + 6 * lambda * z / width;
  const double reach = 0.5 * (span + width), sine = reach / std::hypot(reach, z);
  auto slit = MakeTransmittance(Slit{width});
  auto grid = ChooseWdfGrid((*slit)->HalfWidthX(), 1.5 * sine / lambda, 1 << 15);
  ASSERT_TRUE(grid.ok());
  const ShearableWdf s =
      ShearableWdf::Prepare(Wdf(BandLimitForWdf(SampleX(**slit, *grid, lambda))));
  auto p = s.Project(z, lambda, 0, Grid1D::Symmetric(512, span / 512),
                     {.mapping = RayMapping::kParaxial});
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(HasWarning(p->warnings, WarningCode::kUndersampled));
  EXPECT_TRUE(HasWarning(p->warnings, WarningCode::kNegativeIntensity));
  EXPECT_LT(p->most_negative, -1e-3);
}

// A sensor far wider than where the WDF's rays can land (a slit's band
// of 5e5 1/m lands within 1.4 mm at 5 mm; the sensor spans 10 mm): the
// projection's accumulator covers the landing only, and its periodic
// interpolant had put a copy of the slit's image a period away on each side
// (the light on the sensor 3x the slit's power). Points beyond the landing
// are dark (the peak is 1), and the power on the sensor is the slit's.
TEST(WdfProjection, ASensorWiderThanTheLandingSeesNoGhostImage) {
  const double lambda = 550e-9, width = 100e-6, z = 5e-3;
  auto slit = MakeTransmittance(Slit{width});
  auto grid = ChooseWdfGrid((*slit)->HalfWidthX(), 5e5, 1 << 15);
  ASSERT_TRUE(grid.ok());
  const Grid1D sensor = Grid1D::Symmetric(512, 10e-3 / 512);
  auto band = WdfBand(
      BandLimitForWdf(SampleX(**slit, *grid, lambda)),
      ChooseWdfColumns(*grid, z, sensor.first(), sensor.last(), lambda, lambda, 0, 0, false));
  ASSERT_TRUE(band.ok()) << band.status();
  const ShearableWdf s = ShearableWdf::Prepare(*band);
  auto p = s.Project(z, lambda, 0, sensor, {.mapping = RayMapping::kParaxial});
  ASSERT_TRUE(p.ok()) << p.status();
  const double reach = width / 2 + lambda * z * 5e5 + 2 * sensor.pitch;
  double power = 0;
  for (int j = 0; j < sensor.n; ++j) {
    const double v = p->intensity[static_cast<std::size_t>(j)];
    power += v * sensor.pitch;
    if (std::abs(sensor.at(j)) > reach) {
      EXPECT_LT(std::abs(v), 1e-9) << "at x = " << sensor.at(j);
    }
  }
  // Point samples 19.5 um apart on a 100 um image: its power within 3 %.
  EXPECT_NEAR(power / width, 1.0, 0.03);
}

TEST(WdfProjection, MatchesFresnelAtLowFresnelNumber) { ExpectMatchesFresnel(0.5, 1e-3); }
TEST(WdfProjection, MatchesFresnelAtFresnelNumberTwo) { ExpectMatchesFresnel(2, 1e-3); }
TEST(WdfProjection, MatchesFresnelAtFresnelNumberTwenty) { ExpectMatchesFresnel(20, 1e-3); }

TEST(WdfProjection, ExactMappingPlacesOffAxisOrdersWhereParaxialDoesNot) {
  // d = 2 lambda: order 1 leaves at 30 degrees. Exact rays land at
  // z tan(theta) = 115.5 um at z = 0.2 mm; paraxial ones at z lambda / d =
  // 100 um (the paper's Figure 5: the pattern translated off axis).
  const double lambda = 500e-9, d = 1e-6, z = 0.2e-3, pitch = 0.2e-6;
  AmplitudeGrating g{.period = d, .duty_cycle = 0.5, .width = 60e-6};
  auto grid =
      ChooseWdfGrid(30e-6, 1 / (4 * pitch), 1 << 15, 8, WdfSamplesForShear(pitch, lambda, z));
  ASSERT_TRUE(grid.ok());
  const Field1D f = BandLimitForWdf(SampleX(**MakeTransmittance(g), *grid, lambda));
  const ShearableWdf s = ShearableWdf::Prepare(Wdf(f));
  const Grid1D sensor = Grid1D::Symmetric(721, 0.5e-6);  // +-180 um
  auto exact = s.Project(z, lambda, 0, sensor, {.mapping = RayMapping::kExact});
  auto paraxial = s.Project(z, lambda, 0, sensor, {.mapping = RayMapping::kParaxial});
  ASSERT_TRUE(exact.ok() && paraxial.ok());
  EXPECT_FALSE(HasWarning(exact->warnings, WarningCode::kUndersampled));
  EXPECT_GT(exact->mapping_shift, 10e-6);
  // At N ~ 9 the order is a 60 um wide beam: its centroid, not a peak, marks it.
  auto centroid = [&](const std::vector<double>& v) {
    double m = 0, mx = 0;
    for (int k = 0; k < sensor.n; ++k) {
      if (sensor.at(k) < 65e-6) continue;
      m += v[static_cast<std::size_t>(k)];
      mx += v[static_cast<std::size_t>(k)] * sensor.at(k);
    }
    return mx / m;
  };
  const double sine = lambda / d, x_exact = z * sine / std::sqrt(1 - sine * sine);
  EXPECT_NEAR(centroid(exact->intensity), x_exact, 2e-6);
  EXPECT_NEAR(centroid(paraxial->intensity), z * sine, 2e-6);
  // The paraxial shear is linear and symplectic, so its projection is
  // non-negative (paper Section 4.2). The exact ray map is not linear: 30
  // degrees off axis it dips slightly below zero, and says so.
  EXPECT_GT(paraxial->most_negative, -1e-6);
  EXPECT_FALSE(HasWarning(paraxial->warnings, WarningCode::kNegativeIntensity));
  EXPECT_LT(exact->most_negative, -1e-6);
  EXPECT_GT(exact->most_negative, -1e-3);
  EXPECT_TRUE(HasWarning(exact->warnings, WarningCode::kNegativeIntensity));
}

TEST(WdfProjection, WhiteLightPutsRedOrdersFartherOut) {
  // The amplitude grating's (x, u) WDF is achromatic: one Prepare serves
  // every wavelength, and only the shear lambda z u disperses.
  const double d = 10e-6, z = 20e-3, pitch = 1.25e-6;
  AmplitudeGrating g{.period = d, .duty_cycle = 0.5, .width = 100e-6};
  auto grid =
      ChooseWdfGrid(50e-6, 1 / (4 * pitch), 1 << 15, 8, WdfSamplesForShear(pitch, 650e-9, z));
  ASSERT_TRUE(grid.ok());
  const Field1D f = BandLimitForWdf(SampleX(**MakeTransmittance(g), *grid, 550e-9));
  const Grid1D sensor = Grid1D::Symmetric(1601, 2e-6);  // +-1.6 mm
  const ShearableWdf s = ShearableWdf::Prepare(Wdf(f));
  auto first_order = [&](double lambda) {
    auto p = s.Project(z, lambda, 0, sensor);
    EXPECT_TRUE(p.ok());
    EXPECT_FALSE(HasWarning(p->warnings, WarningCode::kUndersampled));
    int best = 800 + 250;  // search x > 0.5 mm
    for (int k = 1050; k < 1601; ++k) {
      if (p->intensity[static_cast<std::size_t>(k)] > p->intensity[static_cast<std::size_t>(best)])
        best = k;
    }
    return sensor.at(best);
  };
  const double blue = first_order(450e-9), red = first_order(650e-9);
  EXPECT_NEAR(blue, z * std::tan(std::asin(450e-9 / d)), 20e-6);
  EXPECT_NEAR(red, z * std::tan(std::asin(650e-9 / d)), 20e-6);
  EXPECT_GT(red, blue + 0.3e-3);
}

TEST(WdfProjection, TiltedPlaneWaveIsAShiftAlongU) {
  // exp(i 2 pi u0 x) t(x) has W(x, u - u0): projecting W_t with u_offset = u0
  // equals projecting the tilted field's own WDF.
  const double lambda = 500e-9, angle = 0.05, u0 = std::sin(angle) / lambda, z = 2e-3;
  // 1024 samples: WdfSamplesForShear(0.5 um, 500 nm, 2 mm) = 1000.
  const Field1D t = BandLimitForWdf(
      SampleX(**MakeTransmittance(Slit{30e-6}), Grid1D::Centered(1024, 0.5e-6), lambda), 0.5);
  Field1D tilted = t;
  for (int i = 0; i < t.grid.n; ++i)
    tilted[i] *= std::polar(1.0, 2 * std::numbers::pi * u0 * t.grid.at(i));
  const Grid1D sensor = Grid1D::Symmetric(400, 1e-6);
  const double centre = z * std::tan(angle);
  const Grid1D shifted{sensor.n, sensor.pitch, sensor.origin + centre};
  const ShearableWdf a = ShearableWdf::Prepare(Wdf(t));
  const ShearableWdf b = ShearableWdf::Prepare(Wdf(tilted));
  auto pa = a.Project(z, lambda, u0, shifted), pb = b.Project(z, lambda, 0, shifted);
  ASSERT_TRUE(pa.ok() && pb.ok());
  EXPECT_LT(RelativeL2(pa->intensity, pb->intensity), 2e-3);
}

TEST(WdfProjection, ReportsEvanescentAndMissedPower) {
  // d = 0.8 lambda: every order but the zeroth is evanescent for exact rays.
  const double lambda = 500e-9;
  AmplitudeGrating g{.period = 400e-9, .duty_cycle = 0.5, .width = 20e-6};
  const Field1D f = SampleX(**MakeTransmittance(g), Grid1D::Centered(512, 50e-9), lambda);
  const ShearableWdf s = ShearableWdf::Prepare(Wdf(f));
  auto p = s.Project(10e-6, lambda, 0, Grid1D::Symmetric(200, 0.1e-6));
  ASSERT_TRUE(p.ok());
  EXPECT_GT(p->evanescent_fraction, 0.3);
  EXPECT_EQ(s.Project(-1, lambda, 0, Grid1D::Symmetric(2, 1e-6)).status().code(),
            StatusCode::kInvalidArgument);
}

// A band too large to hold is projected a block of rows at a time
// (ProjectInRowBlocks): blocks cross-faded over kRowTaper rows sum to the
// whole band's projection, for several requests at once (two wavelengths,
// a tilt, both ray maps), as the render's white light asks.
TEST(WdfProjection, ABandProjectedInBlocksOfRowsEqualsTheWholeBand) {
  const double lambda = 550e-9, z = 1e-3, sine = 0.1;
  AmplitudeGrating g{.period = 10e-6, .duty_cycle = 0.5, .width = 400e-6};
  const Field1D f =
      BandLimitForWdf(SampleX(**MakeTransmittance(g), Grid1D::Centered(1200, 0.5e-6), lambda));
  const Grid1D sensor{400, 1.2e-6, -240e-6};
  const WdfColumns band =
      ChooseWdfColumns(f.grid, z, sensor.first(), sensor.last(), 450e-9, 650e-9, 0, sine, true);
  const ShearableWdf whole = ShearableWdf::Prepare(*WdfBand(f, band));
  std::vector<ProjectionRequest> requests;
  for (RayMapping m : {RayMapping::kParaxial, RayMapping::kExact}) {
    for (double l : {450e-9, 650e-9}) {
      for (double u0 : {0.0, sine / l}) requests.push_back({z, l, u0, sensor, {m, 0}});
    }
  }
  // At most 250 rows a block: cores of 186, seven blocks of the 1200; at
  // most 212: cores of 148, the last one 16 rows (its crossing clipped).
  for (const int rows : {250, 212}) {
    const double bytes = ShearableWdf::RowBlockBytes(rows, band.count);
    ASSERT_EQ(ShearableWdf::RowsPerBlock(band.count, bytes), rows);
    std::vector<double> done;
    auto parts = ShearableWdf::ProjectInRowBlocks(
        f, band, {}, requests,
        {.max_bytes = bytes, .progress = [&](double share) { done.push_back(share); }});
    ASSERT_TRUE(parts.ok()) << parts.status();
    // Cores of rows - 2 kRowTaper: one progress call a block, the last at 1.
    const int core = rows - 2 * ShearableWdf::kRowTaper;
    ASSERT_EQ(done.size(), static_cast<std::size_t>((f.grid.n + core - 1) / core));
    EXPECT_DOUBLE_EQ(done.back(), 1.0);
    ASSERT_EQ(parts->size(), requests.size());
    for (std::size_t r = 0; r < requests.size(); ++r) {
      const ProjectionRequest& q = requests[r];
      auto one = whole.Project(q.z, q.wavelength, q.u_offset, q.sensor, q.options);
      ASSERT_TRUE(one.ok());
      const Projection& p = (*parts)[r];
      EXPECT_LT(RelativeL2(p.intensity, one->intensity), 1e-6) << r;
      EXPECT_NEAR(p.missed_fraction, one->missed_fraction, 1e-9) << r;
      EXPECT_NEAR(p.evanescent_fraction, one->evanescent_fraction, 1e-9) << r;
      EXPECT_DOUBLE_EQ(p.max_direction_sine, one->max_direction_sine) << r;
      EXPECT_NEAR(p.most_negative, one->most_negative, 1e-6) << r;
    }
  }
  const double bytes = ShearableWdf::RowBlockBytes(250, band.count);
  // Refusals: a block that cannot hold 6 kRowTaper rows, a cancelled render,
  // a bad distance.
  EXPECT_EQ(
      ShearableWdf::ProjectInRowBlocks(f, band, {}, requests, {.max_bytes = 1e5}).status().code(),
      StatusCode::kResourceExhausted);
  const std::atomic<bool> cancel{true};
  EXPECT_EQ(ShearableWdf::ProjectInRowBlocks(f, band, {}, requests,
                                             {.max_bytes = bytes, .cancel = &cancel})
                .status()
                .code(),
            StatusCode::kCancelled);
  EXPECT_EQ(ShearableWdf::ProjectInRowBlocks(f, band, {.boundary = WdfBoundary::kPeriodic},
                                             requests, {.max_bytes = bytes})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  requests.front().z = -1;
  EXPECT_EQ(
      ShearableWdf::ProjectInRowBlocks(f, band, {}, requests, {.max_bytes = bytes}).status().code(),
      StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe
