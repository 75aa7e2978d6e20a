// Cell-averaged (box pre-filtered) sampling of 1D profiles: exact on hard
// edges, Gauss-Legendre-exact on smooth parts.
#include "fringe/scene/profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
double Sinc(double x) { return x == 0 ? 1.0 : std::sin(kPi * x) / (kPi * x); }

TEST(SampleProfile, BandLimitedSamplesCarryTheIntervalsOwnSpectrumInBand) {
  // An interval [-3.3, 4.1] um on a 1 um grid: the samples' DFT below half
  // Nyquist is the interval's Fourier transform within 2e-3 (cell averages
  // were off by sinc(pi u p), 10 % at the band's edge, plus what folds back
  // past Nyquist), their area its width within what the 64-sample grid crops
  // of the ringing, and they vanish far from it.
  const double lo = -3.3e-6, hi = 4.1e-6;
  const auto p = MakeIntervalsProfile({{lo, hi}});
  const Grid1D g = Grid1D::Centered(64, 1e-6);
  const Field1D f = SampleProfile(*p, g, 550e-9);
  double worst = 0;
  for (double u = 0; u < 1 / (4 * g.pitch); u += 1 / (64 * g.pitch)) {
    Complex dft = 0;
    for (int i = 0; i < g.n; ++i) dft += f[i] * std::polar(g.pitch, -2 * kPi * u * g.at(i));
    const Complex exact =
        u == 0 ? Complex(hi - lo)
               : (std::polar(1.0, -2 * kPi * u * hi) - std::polar(1.0, -2 * kPi * u * lo)) /
                     Complex(0, -2 * kPi * u);
    worst = std::max(worst, std::abs(dft - exact) / (hi - lo));
  }
  EXPECT_LT(worst, 2e-3);
  double area = 0;
  for (const Complex& v : f.values) area += v.real() * g.pitch;
  EXPECT_NEAR(area, hi - lo, 1e-3 * (hi - lo));
  EXPECT_LT(std::abs(f[0]), 0.02);
}

TEST(SampleProfile, SinusoidalGratingAveragesToTheSincWeightedCosine) {
  // Cell average of (1 + cos(2 pi x / d)) / 2 is 1/2 + cos(2 pi x_i / d) sinc(p / d) / 2.
  const AmplitudeGrating grating{.period = 7.3e-6, .profile = AmplitudeProfile::kSinusoidal};
  const auto p = MakeAmplitudeGratingProfile(grating, kUnbounded);
  const Grid1D g = Grid1D::Centered(200, 0.9e-6);
  const Field1D f = SampleProfile(*p, g, 550e-9);
  for (int i = 0; i < g.n; ++i) {
    const double exact =
        0.5 + 0.5 * std::cos(2 * kPi * g.at(i) / grating.period) * Sinc(g.pitch / grating.period);
    EXPECT_NEAR(f[i].real(), exact, 1e-13) << i;
  }
}

TEST(SampleProfile, BlazedGratingAtFullTurnIsOnePureOrder) {
  // phi = 2 pi frac(x / d) makes t = exp(i 2 pi x / d) exactly: its cell
  // average is that tone times sinc(p / d), with no other orders.
  const PhaseGrating grating{.period = 8e-6,
                             .profile = PhaseProfile::kBlazed,
                             .phase_depth = 2 * kPi,
                             .design_wavelength = 600e-9};
  const auto p = MakePhaseGratingProfile(grating, kUnbounded);
  const Grid1D g = Grid1D::Centered(64, 0.5e-6);  // exactly 4 periods
  const Field1D f = SampleProfile(*p, g, 600e-9);
  for (int i = 0; i < g.n; ++i) {
    const Complex exact =
        std::polar(Sinc(g.pitch / grating.period), 2 * kPi * g.at(i) / grating.period);
    EXPECT_NEAR(std::abs(f[i] - exact), 0.0, 1e-13) << i;
  }
}

TEST(SampleProfile, BinaryPhaseGratingDispersesThroughItsRelief) {
  // Relief for a pi step at 500 nm: the zero order (the mean over a period)
  // vanishes there and is |1 + i| / 2 at 1000 nm, where the step is pi / 2.
  const PhaseGrating grating{.period = 10e-6,
                             .profile = PhaseProfile::kBinary,
                             .relief_depth = 500e-9,
                             .refractive_index = 1.5};
  const auto p = MakePhaseGratingProfile(grating, kUnbounded);
  EXPECT_TRUE(p->DependsOnWavelength());
  const Grid1D g = Grid1D::Centered(100, 0.1e-6);  // one period
  for (auto [lambda, expected] : {std::pair{500e-9, 0.0}, std::pair{1000e-9, std::sqrt(0.5)}}) {
    const Field1D f = SampleProfile(*p, g, lambda);
    Complex mean = 0;
    for (const Complex& v : f.values) mean += v / double(g.n);
    EXPECT_NEAR(std::abs(mean), expected, 1e-12) << lambda;
  }
}

TEST(SampleProfile, WindowLimitsAGrating) {
  const AmplitudeGrating grating{.period = 4e-6, .duty_cycle = 0.5};
  const auto p = MakeAmplitudeGratingProfile(grating, 10e-6);
  EXPECT_DOUBLE_EQ(p->HalfWidth(), 10e-6);
  const Grid1D g = Grid1D::Centered(100, 0.5e-6);
  const Field1D f = SampleProfile(*p, g, 550e-9);
  double area = 0, outside = 0;
  for (int i = 0; i < g.n; ++i) {
    if (std::abs(g.at(i)) > 13e-6) outside = std::max(outside, std::abs(f[i]));
    area += f[i].real() * g.pitch;
  }
  EXPECT_LT(outside, 0.05);                // past the window only ringing
  EXPECT_NEAR(area, 10e-6, 1e-4 * 10e-6);  // 5 periods open half the time
}

}  // namespace
}  // namespace fringe
