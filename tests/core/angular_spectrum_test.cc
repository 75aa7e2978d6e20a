// ANGULAR_SPECTRUM: exact scalar propagation. Against Fresnel where Fresnel
// holds, against the exact on-axis circular-aperture result where it does
// not, grating orders past 20 degrees, Talbot self-images at the exact
// distance, evanescent orders reported, Parseval.
#include "fringe/wave/angular_spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "fringe/scene/transmittance.h"
#include "fringe/wave/closed_forms.h"
#include "fringe/wave/fresnel.h"
#include "fringe/wave/rayleigh_sommerfeld.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::HasWarning;
using testing::Intensity;
using testing::RelativeL2;

TEST(AngularSpectrum, SlitMatchesFresnelWhereFresnelHolds) {
  const double lambda = 550e-9, w = 0.5e-3;
  for (double n : {0.2, 2.0}) {
    const double z = w * w / (4 * lambda * n);
    const double span = 1.5 * w + 6 * lambda * z / w;
    const Grid1D sensor = Grid1D::Symmetric(1024, span / 1024);
    const double reach = 0.5 * (span + w),
                 pitch = std::min(lambda * std::hypot(reach, z) / (4 * reach), w / 100);
    const Field1D input = SampleX(**MakeTransmittance(Slit{w}),
                                  Grid1D::Centered(static_cast<int>(w / pitch) + 8, pitch), lambda);
    auto r = PropagateAngularSpectrum(input, z, lambda, sensor);
    ASSERT_TRUE(r.ok()) << r.status();
    std::vector<double> exact;
    for (int j = 0; j < sensor.n; ++j)
      exact.push_back(SlitFresnelIntensity(-w / 2, w / 2, lambda, z, sensor.at(j)));
    EXPECT_LT(RelativeL2(Intensity(r->field), exact), 1e-2) << "N = " << n;
    EXPECT_FALSE(HasWarning(r->warnings, WarningCode::kWrapped));
  }
}

// A sensor narrower than the light's spread: a 100 um slit at 5 cm (N =
// 0.09) seen by a 100 um, 512-pixel sensor. Each point gathers directions
// within about 1 / sqrt(lambda z) of its ray's; a passband cut at the rays'
// own (sin(theta) 0.002, the main lobe 0.0055 wide) had left the angular
// spectrum 4.5 % off the direct sum, and 19 % on a grid twice as fine.
TEST(AngularSpectrum, ANarrowSensorInTheFarFieldGetsTheLightOfItsFresnelZones) {
  const double lambda = 550e-9, w = 100e-6, z = 0.05;
  const Grid1D sensor = Grid1D::Symmetric(512, 100e-6 / 512);
  for (double pitch : {2e-6, 1e-6}) {
    const Field1D input = SampleX(**MakeTransmittance(Slit{w}),
                                  Grid1D::Centered(static_cast<int>(w / pitch) + 8, pitch), lambda);
    auto as = PropagateAngularSpectrum(input, z, lambda, sensor);
    auto rs = PropagateRayleighSommerfeld(input, z, lambda, sensor);
    ASSERT_TRUE(as.ok() && rs.ok());
    EXPECT_LT(RelativeL2(Intensity(as->field), Intensity(rs->field)), 2e-3) << "pitch " << pitch;
  }
}

TEST(AngularSpectrum, AgreesWithRayleighSommerfeldAtHighFresnelNumber) {
  // N = 20: both exact, so they agree with each other (Fresnel departs ~1 %).
  const double lambda = 550e-9, w = 0.5e-3, z = w * w / (4 * lambda * 20);
  const Grid1D sensor = Grid1D::Symmetric(512, 0.8e-3 / 512);
  const Field1D input = SampleX(**MakeTransmittance(Slit{w}), Grid1D::Centered(520, 1e-6), lambda);
  auto as = PropagateAngularSpectrum(input, z, lambda, sensor);
  auto rs = PropagateRayleighSommerfeld(input, z, lambda, sensor);
  ASSERT_TRUE(as.ok() && rs.ok());
  EXPECT_LT(RelativeL2(Intensity(as->field), Intensity(rs->field)), 1e-2);
}

TEST(AngularSpectrum, CircularApertureOnAxisIsExactWhereFresnelIsNot) {
  // a = 20 lambda at z = 40 lambda: N = 10, where Fresnel's 4 sin^2(pi N / 2)
  // is far from the exact |1 - (z/R) exp(ik(R - z))|^2.
  const double lambda = 500e-9, a = 10e-6, z = 20e-6;
  const double exact = CircularOnAxisExact(a, lambda, z),
               fresnel = CircularOnAxisFresnel(a, lambda, z);
  ASSERT_GT(std::abs(exact - fresnel), 0.5);
  const Grid1D g = Grid1D::Centered(656, lambda / 16);  // covers the 20 um disk
  const Field2D input = (*MakeTransmittance(CircularAperture{2 * a}))->Sample({g, g}, lambda);
  const Grid2D on_axis{Grid1D::Symmetric(1, lambda / 16), Grid1D::Symmetric(1, lambda / 16)};
  auto as = PropagateAngularSpectrum(input, z, lambda, on_axis);
  auto rs = PropagateRayleighSommerfeld(input, z, lambda, on_axis);
  auto fr = PropagateFresnel(input, z, lambda, on_axis);
  ASSERT_TRUE(as.ok() && rs.ok() && fr.ok());
  EXPECT_NEAR(std::norm(as->field.at(0, 0)), exact, 0.01 * std::max(exact, 1.0));
  EXPECT_NEAR(std::norm(rs->field.at(0, 0)), exact, 0.01 * std::max(exact, 1.0));
  EXPECT_NEAR(std::norm(fr->field.at(0, 0)), fresnel, 0.05);
  EXPECT_GT(std::abs(std::norm(fr->field.at(0, 0)) - exact), 0.3);
  EXPECT_TRUE(HasWarning(fr->warnings, WarningCode::kNonParaxial));
}

TEST(AngularSpectrum, GratingOrdersPastTwentyDegrees) {
  // d = 2 lambda: orders at sin(theta) = 0.25, 0.5, 0.75 (14.5, 30, 48.6 degrees).
  const double lambda = 500e-9, d = 2e-6, z = 50e-3;
  // 50 % duty: no even orders, so order 3 stands clear of neighbours' tails.
  AmplitudeGrating g{.period = d, .duty_cycle = 0.5, .width = 80e-6};
  const Field1D input = SampleX(**MakeTransmittance(g), Grid1D::Centered(336, 0.25e-6), lambda);
  const Grid1D sensor = Grid1D::Symmetric(7001, 20e-6);
  auto r = PropagateAngularSpectrum(input, z, lambda, sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(HasWarning(r->warnings, WarningCode::kBandLimited));
  const std::vector<double> i = Intensity(r->field);
  for (int m : {1, 3}) {
    const double sine = m * lambda / d, x = z * sine / std::sqrt(1 - sine * sine);
    const double xp = testing::PeakNear(i, sensor, x, 60);
    EXPECT_NEAR(xp / std::hypot(xp, z), sine, 2e-3) << "order " << m;
  }
}

TEST(AngularSpectrum, TalbotSelfImageAtTheExactDistance) {
  // A sinusoidal grating (orders 0, +-1) images itself exactly at
  // lambda / (1 - sqrt(1 - lambda^2/d^2)); at d = 2 lambda that is 1.6 %
  // short of the paraxial 2 d^2 / lambda, where the image is visibly off.
  const double lambda = 500e-9, d = 1e-6;
  AmplitudeGrating g{.period = d, .profile = AmplitudeProfile::kSinusoidal, .width = 400e-6};
  const Grid1D in = Grid1D::Centered(8000, d / 20);
  const Field1D input = SampleX(**MakeTransmittance(g), in, lambda);
  const Grid1D centre = Grid1D::Centered(200, d / 20);  // 10 periods on the input's own grid
  std::vector<double> original;
  for (int j = 0; j < centre.n; ++j)
    original.push_back(std::norm(input[static_cast<int>(in.NearestIndex(centre.at(j)))]));
  auto error_at = [&](double z) {
    auto r = PropagateAngularSpectrum(input, z, lambda, centre);
    EXPECT_TRUE(r.ok());
    return RelativeL2(Intensity(r->field), original);
  };
  const double exact = error_at(TalbotDistanceExact(d, lambda)),
               paraxial = error_at(TalbotDistanceParaxial(d, lambda));
  EXPECT_LT(exact, 1e-3);
  EXPECT_GT(paraxial, 10 * exact);
}

TEST(AngularSpectrum, ReportsEvanescentOrdersOfASubWavelengthGrating) {
  // d = 0.8 lambda: every order but the zeroth is evanescent.
  const double lambda = 500e-9, d = 400e-9;
  AmplitudeGrating g{.period = d, .duty_cycle = 0.5, .width = 40e-6};
  const Field1D input = SampleX(**MakeTransmittance(g), Grid1D::Centered(1024, d / 16), lambda);
  auto r = PropagateAngularSpectrum(input, 10e-6, lambda, Grid1D::Symmetric(256, d / 16));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(HasWarning(r->warnings, WarningCode::kEvanescentDropped));
  // The reported share is the input's spectral power at |u| >= 1/lambda ...
  const AngularSpectrum1D spectrum = SpectrumOf(input, 4);
  double total = 0, beyond = 0;
  for (int k = 0; k < spectrum.grid.n; ++k) {
    total += std::norm(spectrum[k]);
    if (std::abs(spectrum.grid.at(k)) >= 1 / lambda) beyond += std::norm(spectrum[k]);
  }
  EXPECT_NEAR(r->sampling.evanescent_fraction, beyond / total, 1e-2);
  // ... which for a 50 % grating is about half: order 0 holds |1/2|^2 of a mean |t|^2 of 1/2.
  EXPECT_NEAR(r->sampling.evanescent_fraction, 0.5, 0.05);
  EXPECT_LT(std::abs(r->field[128]), 0.6);  // the zero order's amplitude, 1/2, remains
}

TEST(AngularSpectrum, ConservesPowerWithNothingDropped) {
  const double lambda = 500e-9;
  const Grid1D g = Grid1D::Centered(256, 0.5e-6);
  Field1D input(g);
  for (int i = 0; i < g.n; ++i) input[i] = std::exp(-std::pow(g.at(i) / 10e-6, 2));
  // A sensor on the input's grid that catches all the light: Parseval.
  auto r = PropagateAngularSpectrum(input, 100e-6, lambda, Grid1D::Centered(512, 0.5e-6));
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->sampling.band_limited_fraction, 1e-12);
  EXPECT_NEAR(r->field.Power() / input.Power(), 1.0, 1e-10);
}

// A line prepared for many distances (a sweep): its planes equal single
// propagations, whether the sensor lies on every 4th window sample (the
// folded spectrum: one inverse FFT of a quarter the window) or 1e-5 pitch
// off them (a chirp-z onto the sensor), and whether each plane's phase is
// taken afresh or stepped from the last one's.
TEST(AngularSpectrum, APreparedLineMatchesSinglePropagationsAtEveryPlane) {
  const double lambda = 500e-9, pitch = 0.25e-6;
  const Grid1D g{400, pitch, -200 * pitch + 0.5 * pitch};
  Field1D input(g);
  for (int i = 0; i < g.n; ++i) input[i] = std::abs(g.at(i)) < 30e-6 ? 1.0 : 0.0;
  const double z0 = 20e-6, dz = 15e-6;
  // 4 window samples a pixel, the first on a window sample (folded) or not.
  const Grid1D on{120, 4 * pitch, g.at(40)}, off{120, 4 * pitch, g.at(40) + 1e-5 * pitch};
  auto folded = AngularSpectrumLine::Prepare(input, z0, z0 + 9 * dz, lambda, on);
  auto chirped = AngularSpectrumLine::Prepare(input, z0, z0 + 9 * dz, lambda, off);
  ASSERT_TRUE(folded.ok() && chirped.ok());
  ASSERT_EQ(folded->window_samples(), chirped->window_samples());
  const std::vector<Complex> step = folded->StepFactors(dz);
  AngularSpectrumLine::Steps steps(*folded, z0, dz, step);
  for (int k = 0; k < 10; ++k) {
    const double z = z0 + k * dz;
    auto single = PropagateAngularSpectrum(input, z, lambda, on);
    auto a = folded->At(z), b = chirped->At(z);
    auto stepped = steps.Next();
    ASSERT_TRUE(single.ok() && a.ok() && b.ok() && stepped.ok());
    // The fold against the chirp-z on one window (1e-5 pitch apart): a
    // sample's shift by one window pitch had given 1e-2.
    EXPECT_LT(RelativeL2(Intensity(a->field), Intensity(b->field)), 1e-4) << "plane " << k;
    // (A single propagation's window is its own plane's, narrower.)
    EXPECT_LT(RelativeL2(Intensity(a->field), Intensity(single->field)), 2e-3) << "plane " << k;
    EXPECT_LT(RelativeL2(Intensity(stepped->field), Intensity(a->field)), 1e-12) << "plane " << k;
  }
  // Outside the prepared range: refused.
  EXPECT_EQ(folded->At(z0 + 10 * dz).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(folded->At(0.5 * z0).status().code(), StatusCode::kInvalidArgument);
}

// A line prepared for tilts and wavelengths (a sweep in angle or
// wavelength): the grating's field at normal incidence, each plane its
// transfer function at the tilted directions and the carrier on the
// sensor, equals a single propagation of the tilted field, field and all
// (a grid that resolves the tilts: at 0.1 um the band reaches 5 / um, past
// 1/lambda + sine/lambda), folded or not. Where the tilt moves the spectrum
// by a whole number of bins the two are the same sums (1e-14 to 2e-12);
// else they sample the spectrum a fraction of a bin apart (measured up to
// 7e-6, and 8e-7 of the power in the evanescent share).
TEST(AngularSpectrum, ATiltedLineMatchesPropagatingTheTiltedField) {
  const double lambda = 500e-9, pitch = 0.1e-6;
  const Grid1D g{1000, pitch, -500 * pitch + 0.5 * pitch};
  Field1D input(g);
  for (int i = 0; i < g.n; ++i) input[i] = std::abs(g.at(i)) < 30e-6 ? 1.0 : 0.0;
  const Grid1D on{300, 4 * pitch, g.at(100)}, off{300, 4 * pitch, g.at(100) + 1e-5 * pitch};
  for (const Grid1D& sensor : {on, off}) {
    for (double z : {20e-6, 80e-6}) {
      auto line = AngularSpectrumLine::Prepare(input, z, z, lambda, sensor, {}, false,
                                               {-0.2, 0.3, 700e-9});
      ASSERT_TRUE(line.ok()) << line.status().message();
      for (const auto& [sine, wavelength, bound] :
           {std::tuple{-0.2, lambda, 1e-11}, std::tuple{0.0, lambda, 1e-11},
            std::tuple{0.3, lambda, 1e-11}, std::tuple{0.123, lambda, 1e-4},
            std::tuple{0.1, 550e-9, 1e-4}, std::tuple{-0.2, 700e-9, 1e-4}}) {
        Field1D tilted = input;
        for (int i = 0; i < g.n; ++i) {
          tilted[i] *= std::polar(1.0, 2 * std::numbers::pi * sine * g.at(i) / wavelength);
        }
        auto single = PropagateAngularSpectrum(tilted, z, wavelength, sensor);
        auto mine = line->At(z, sine, wavelength);
        ASSERT_TRUE(single.ok() && mine.ok());
        // (Without the carrier the field differs by O(1).)
        double diff = 0, norm = 0;
        for (int j = 0; j < sensor.n; ++j) {
          diff += std::norm(mine->field[j] - single->field[j]);
          norm += std::norm(single->field[j]);
        }
        EXPECT_LT(std::sqrt(diff / norm), bound)
            << "z " << z << ", sine " << sine << ", lambda " << wavelength;
        // (The dropped powers too: the same bins, or bins half apart.)
        const double power_bound = bound < 1e-6 ? 1e-9 : 1e-5;
        EXPECT_NEAR(mine->sampling.evanescent_fraction, single->sampling.evanescent_fraction,
                    power_bound);
        EXPECT_NEAR(mine->sampling.band_limited_fraction, single->sampling.band_limited_fraction,
                    power_bound);
      }
      EXPECT_EQ(line->At(z, 0.31).status().code(), StatusCode::kInvalidArgument);
      EXPECT_EQ(line->At(z, 0.0, 750e-9).status().code(), StatusCode::kInvalidArgument);
    }
  }
}

}  // namespace
}  // namespace fringe
