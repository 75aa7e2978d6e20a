// The discrete WDF against the laws it must keep and the closed forms it must
// reproduce (PHYSICS.md "Phase space"). Tolerances are near round-off: these
// identities are exact for band-limited signals, and the signals here are
// sampled at least twice as finely as their band (so HalfBandEnergyOutside is
// below 1e-20).
#include "fringe/phase_space/wdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fringe/scene/transmittance.h"
#include "test_util.h"

namespace fringe {
namespace {

using testing::MaxAbs;
using testing::SampleAt;
constexpr double kPi = std::numbers::pi;

// Closed-form WDF of exp(-x^2 / (2 s^2)): 2 sqrt(pi) s exp(-x^2/s^2) exp(-4 pi^2 s^2 u^2).
double GaussianWdf(double x, double u, double s) {
  return 2 * std::sqrt(kPi) * s * std::exp(-x * x / (s * s)) *
         std::exp(-4 * kPi * kPi * s * s * u * u);
}

Field1D Gaussian(const Grid1D& g, double s, double x0 = 0, double u0 = 0, double chirp = 0) {
  return SampleAt(g, [&](double x) {
    const double d = x - x0;
    return std::exp(-d * d / (2 * s * s)) * std::polar(1.0, 2 * kPi * u0 * x + kPi * chirp * x * x);
  });
}

TEST(Wdf, GaussianMatchesClosedForm) {
  const Grid1D g = Grid1D::Centered(256, 1e-6);
  const double s = 8e-6;
  const Field1D f = Gaussian(g, s);
  ASSERT_LT(HalfBandEnergyOutside(f), 1e-20);
  const PhaseSpace2D w = Wdf(f);
  double err = 0, peak = 0;
  for (int ix = 0; ix < g.n; ++ix) {
    for (int ku = 0; ku < w.u.n; ++ku) {
      const double exact = GaussianWdf(g.at(ix), w.u.at(ku), s);
      err = std::max(err, std::abs(w.at(ix, ku) - exact));
      peak = std::max(peak, exact);
    }
  }
  EXPECT_LT(err / peak, 1e-12);
}

TEST(WdfBand, IsTheSquareWdfOnAFinerUAxisAndKeepsItsMarginal) {
  // A hard-edged slit (so every lag matters), 96 samples.
  const Grid1D g = Grid1D::Centered(96, 1e-6);
  const Field1D f = SampleAt(g, [](double x) { return std::abs(x) < 30e-6 ? 1.0 : 0.0; });
  const PhaseSpace2D square = Wdf(f);
  // Lags padded to the field's own size: the square WDF, bit for bit.
  auto same = WdfBand(f, {.lag_size = 96, .first = 0, .count = 96});
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_EQ(same->u, square.u);
  EXPECT_EQ(same->values, square.values);
  // Padded 3x, a band of columns: u pitch a third, and every third column
  // the square WDF's (the padding adds exact samples between, no smoothing).
  const int m = 288, first = 60, count = 150;
  auto fine = WdfBand(f, {.lag_size = m, .first = first, .count = count});
  ASSERT_TRUE(fine.ok()) << fine.status();
  EXPECT_DOUBLE_EQ(fine->u.pitch, square.u.pitch / 3);
  EXPECT_DOUBLE_EQ(fine->u.at(0), (first - m / 2) * fine->u.pitch);
  double worst = 0, peak = 0;
  for (int ix = 0; ix < g.n; ++ix) {
    for (int j = 0; j < count; ++j) {
      peak = std::max(peak, std::abs(fine->at(ix, j)));
      if ((first + j) % 3 != 0) continue;
      const int k = (first + j) / 3;  // the square axis' column at the same u
      worst = std::max(worst, std::abs(fine->at(ix, j) - square.at(ix, k)));
    }
  }
  EXPECT_LT(worst, 1e-12 * peak);
  // Over the whole padded axis, sum_u W du = |f(x)|^2 still.
  auto all = WdfBand(f, {.lag_size = m, .first = 0, .count = m});
  ASSERT_TRUE(all.ok());
  const std::vector<double> marginal = all->IntegrateOverU();
  for (int ix = 0; ix < g.n; ++ix) EXPECT_NEAR(marginal[ix], std::norm(f[ix]), 1e-12) << ix;
}

// W[n, k] = 2 dx sum_m f[n+m] f*[n-m] exp(-i 2 pi m (k - M/2) / M), directly.
double DirectWdf(const Field1D& f, int n, int k, int lag_size) {
  Complex sum = 0;
  for (int m = -n; m <= n; ++m) {
    if (n + m >= f.grid.n || n - m < 0 || n - m >= f.grid.n) continue;
    const double turns = static_cast<double>(m) * (k - lag_size / 2) / lag_size;
    sum += f[n + m] * std::conj(f[n - m]) * std::polar(1.0, -2 * kPi * turns);
  }
  return 2 * f.grid.pitch * sum.real();
}

// Far from the grating the shear needs lag_size ~ lambda z / (2 dx^2) bins for
// a few columns of a short kernel: those are evaluated by a chirp-z (no FFT of
// lag_size), and they are the same exact DTFT samples.
TEST(WdfBand, FarFieldColumnsByChirpZAreTheDirectSum) {
  const Grid1D g = Grid1D::Centered(41, 1e-6);
  const Field1D f = SampleAt(
      g, [](double x) { return std::abs(x) < 15e-6 ? std::polar(1.0, 3e9 * x * x) : Complex(0); });
  const int m = 1 << 16, first = m / 2 - 90, count = 200;
  auto band = WdfBand(f, {.lag_size = m, .first = first, .count = count});
  ASSERT_TRUE(band.ok()) << band.status();
  double worst = 0, peak = 0;
  for (int ix = 0; ix < g.n; ++ix) {
    for (int j = 0; j < count; ++j) {
      const double direct = DirectWdf(f, ix, first + j, m);
      peak = std::max(peak, std::abs(direct));
      worst = std::max(worst, std::abs(band->at(ix, j) - direct));
    }
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(worst, 1e-11 * peak);
}

// Partial coherence as lag weights (Eq 13): mu(s) = cos(2 pi u0 s) is two
// mutually incoherent plane waves at +-u0, so the weighted WDF is the two
// copies of the coherent one shifted by +-u0, exactly, on both the FFT and
// the chirp-z evaluation.
TEST(WdfBand, LagWeightsOfACosineSplitTheWdfIntoTwoShiftedCopies) {
  const Grid1D g = Grid1D::Centered(48, 1e-6);
  const Field1D f = SampleAt(g, [](double x) { return std::abs(x) < 18e-6 ? 1.0 : 0.0; });
  for (int m : {144, 1 << 15}) {
    const int shift = m == 144 ? 7 : 40;  // u0 in columns
    std::vector<double> mu(g.n / 2 + 1);
    for (std::size_t i = 0; i < mu.size(); ++i)
      mu[i] = std::cos(2 * kPi * shift * static_cast<double>(i) / m);  // s = 2 i dx
    const int first = m / 2 - 60, count = 120;
    auto coherent = WdfBand(f, {.lag_size = m, .first = first - shift, .count = count + 2 * shift});
    auto partial = WdfBand(f, {.lag_size = m, .first = first, .count = count}, {.lag_weights = mu});
    ASSERT_TRUE(coherent.ok() && partial.ok());
    double worst = 0, peak = 0;
    for (int ix = 0; ix < g.n; ++ix) {
      for (int j = 0; j < count; ++j) {
        const double expected = 0.5 * (coherent->at(ix, j) + coherent->at(ix, j + 2 * shift));
        peak = std::max(peak, std::abs(expected));
        worst = std::max(worst, std::abs(partial->at(ix, j) - expected));
      }
    }
    EXPECT_LT(worst, 1e-11 * peak) << "lag_size " << m;
  }
  // The periodic boundary has no lag weights.
  const std::vector<double> one{1.0};
  EXPECT_EQ(WdfBand(f, {.lag_size = g.n, .first = 0, .count = g.n},
                    {.boundary = WdfBoundary::kPeriodic, .lag_weights = one})
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

TEST(WdfBand, RefusesColumnsOutsideItsLags) {
  const Field1D f(Grid1D::Centered(32, 1e-6));
  EXPECT_EQ(WdfBand(f, {.lag_size = 16, .first = 0, .count = 16}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WdfBand(f, {.lag_size = 64, .first = 60, .count = 8}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      WdfBand(f, {.lag_size = 64, .first = 0, .count = 8}, {.boundary = WdfBoundary::kPeriodic})
          .status()
          .code(),
      StatusCode::kInvalidArgument);
}

TEST(Wdf, FrequencyGridCoversHalfTheNyquistBand) {
  const Grid1D g = Grid1D::Centered(128, 2e-6);
  const Grid1D u = WdfFrequencyGrid(g);
  EXPECT_EQ(u.n, 128);
  EXPECT_DOUBLE_EQ(u.pitch, 1.0 / (2 * 128 * 2e-6));
  EXPECT_DOUBLE_EQ(u.at(0), -1.0 / (4 * 2e-6));
  EXPECT_DOUBLE_EQ(u.at(64), 0.0);
}

TEST(Wdf, PositionMarginalIsIntensityForAnySignal) {
  // Hard-edged, complex, not band-limited: the x marginal is still exact.
  auto slits = MakeTransmittance(DoubleSlit{10e-6, 31e-6});
  ASSERT_TRUE(slits.ok());
  const Grid1D g = Grid1D::Centered(200, 0.7e-6);
  Field1D f = SampleX(**slits, g, 550e-9);
  for (int i = 0; i < g.n; ++i) f[i] *= std::polar(1.0, 0.3 * i);
  const std::vector<double> m = Wdf(f).IntegrateOverU();
  for (int i = 0; i < g.n; ++i)
    EXPECT_NEAR(m[static_cast<std::size_t>(i)], std::norm(f[i]), 1e-13) << i;
}

TEST(Wdf, FrequencyMarginalIsSpectrumWhenBandLimited) {
  const Grid1D g = Grid1D::Centered(256, 1e-6);
  const Field1D f = Gaussian(g, 6e-6, 10e-6, 3e4, 2e8);
  ASSERT_LT(HalfBandEnergyOutside(f), 1e-20);
  const PhaseSpace2D w = Wdf(f);
  const AngularSpectrum1D t = SpectrumOf(f, 2);  // same u step as the WDF
  ASSERT_DOUBLE_EQ(t.grid.pitch, w.u.pitch);
  const std::vector<double> m = w.IntegrateOverX();
  double peak = 0;
  for (int k = 0; k < t.grid.n; ++k) peak = std::max(peak, std::norm(t[k]));
  for (int k = 0; k < w.u.n; ++k) {
    const int j = k + g.n / 2;  // the spectrum's sample at u_k
    ASSERT_DOUBLE_EQ(t.grid.at(j), w.u.at(k));
    EXPECT_NEAR(m[static_cast<std::size_t>(k)], std::norm(t[j]), 1e-12 * peak) << k;
  }
}

TEST(Wdf, FrequencyMarginalIsFoldedSpectrumForHardEdges) {
  // Not band-limited: the lag steps by two samples, so the marginal is
  // |T(u)|^2 + |T(u + 1/(2 dx))|^2 exactly. This is the alias a too-coarse
  // grid produces, and HalfBandEnergyOutside reports its size.
  auto slit = MakeTransmittance(Slit{9.3e-6});
  ASSERT_TRUE(slit.ok());
  const Grid1D g = Grid1D::Centered(128, 1e-6);
  const Field1D f = SampleX(**slit, g, 550e-9);
  EXPECT_GT(HalfBandEnergyOutside(f), 1e-3);
  const std::vector<double> m = Wdf(f).IntegrateOverX();
  const AngularSpectrum1D t = SpectrumOf(f, 2);
  const int n2 = t.grid.n;
  for (int k = 0; k < g.n; ++k) {
    const int j = k + g.n / 2, folded = (j + g.n) % n2;
    EXPECT_NEAR(m[static_cast<std::size_t>(k)], std::norm(t[j]) + std::norm(t[folded]),
                1e-12 * 1e-10)
        << k;
  }
}

TEST(Wdf, MoyalIdentity) {
  const Grid1D g = Grid1D::Centered(256, 1e-6);
  const Field1D f1 = Gaussian(g, 7e-6, -5e-6, 2e4);
  const Field1D f2 = Gaussian(g, 9e-6, 8e-6, -1e4, 1e8);
  const PhaseSpace2D w1 = Wdf(f1), w2 = Wdf(f2);
  double lhs = 0;
  for (std::size_t i = 0; i < w1.values.size(); ++i) lhs += w1.values[i] * w2.values[i];
  lhs *= g.pitch * w1.u.pitch;
  Complex inner = 0;
  for (int i = 0; i < g.n; ++i) inner += f1[i] * std::conj(f2[i]);
  const double rhs = std::norm(inner * g.pitch);
  EXPECT_NEAR(lhs / rhs, 1.0, 1e-10);
}

TEST(Wdf, AutoWdfIsTheRealCrossWdf) {
  const Grid1D g = Grid1D::Centered(64, 1e-6);
  const Field1D f = Gaussian(g, 5e-6, 3e-6, 4e4, -3e8);
  const PhaseSpace2D w = Wdf(f);
  auto c = CrossWdf(f, f);
  ASSERT_TRUE(c.ok());
  const double peak = MaxAbs(w.values);
  for (std::size_t i = 0; i < w.values.size(); ++i) {
    EXPECT_NEAR(c->values[i].imag(), 0.0, 1e-13 * peak);
    EXPECT_NEAR(c->values[i].real(), w.values[i], 1e-13 * peak);
  }
}

TEST(Wdf, CrossWdfIsHermitianInItsArguments) {
  const Grid1D g = Grid1D::Centered(48, 1e-6);
  const Field1D f = Gaussian(g, 4e-6, 3e-6, 4e4), h = Gaussian(g, 6e-6, -2e-6, -2e4);
  auto fh = CrossWdf(f, h), hf = CrossWdf(h, f);
  ASSERT_TRUE(fh.ok() && hf.ok());
  for (std::size_t i = 0; i < fh->values.size(); ++i) {
    EXPECT_NEAR(std::abs(fh->values[i] - std::conj(hf->values[i])), 0.0, 1e-18);
  }
}

TEST(Wdf, CrossWdfRejectsDifferentGrids) {
  const Field1D a(Grid1D::Centered(16, 1e-6)), b(Grid1D::Centered(32, 1e-6));
  EXPECT_STATUS_CODE(CrossWdf(a, b).status(), StatusCode::kInvalidArgument);
}

TEST(Wdf, TiltedPlaneWaveIsALineAtSinThetaOverLambda) {
  // A wide Gaussian beam tilted by theta: W = W_gauss(x, u - sin(theta)/lambda),
  // a line at u0 = sin(theta)/lambda that sharpens as the beam widens.
  const double lambda = 500e-9, theta = 0.05;
  const double u0 = std::sin(theta) / lambda;     // 1e5 /m, off the u grid
  const Grid1D g = Grid1D::Centered(1024, 1e-6);  // +-12 sigma: no truncation
  const double s = 40e-6;
  const PhaseSpace2D w = Wdf(Gaussian(g, s, 0, u0));
  double err = 0, peak = 0;
  for (int ix = 0; ix < g.n; ++ix) {
    for (int ku = 0; ku < w.u.n; ++ku) {
      const double exact = GaussianWdf(g.at(ix), w.u.at(ku) - u0, s);
      err = std::max(err, std::abs(w.at(ix, ku) - exact));
      peak = std::max(peak, exact);
    }
  }
  EXPECT_LT(err / peak, 1e-11);
  // Every row inside the beam peaks at the u sample nearest u0.
  const int expected = static_cast<int>(w.u.NearestIndex(u0));
  for (int ix = g.n / 2 - 60; ix <= g.n / 2 + 60; ++ix) {
    int best = 0;
    for (int ku = 1; ku < w.u.n; ++ku) {
      if (w.at(ix, ku) > w.at(ix, best)) best = ku;
    }
    EXPECT_EQ(best, expected) << "row " << ix;
  }
}

TEST(Wdf, ParaxialPointSourceIsTheLineUEqualsXOverLambdaD) {
  // A paraxial spherical wave from distance d, exp(i pi x^2 / (lambda d)),
  // windowed by a Gaussian: W = W_gauss(x, u - x / (lambda d)) exactly.
  const double lambda = 500e-9, d = 5e-3;
  const Grid1D g = Grid1D::Centered(512, 1e-6);
  const double s = 20e-6, chirp = 1 / (lambda * d);
  const Field1D f = Gaussian(g, s, 0, 0, chirp);
  ASSERT_LT(HalfBandEnergyOutside(f), 1e-20);
  const PhaseSpace2D w = Wdf(f);
  double err = 0, peak = 0;
  for (int ix = 0; ix < g.n; ++ix) {
    const double x = g.at(ix);
    double mass = 0, moment = 0;
    for (int ku = 0; ku < w.u.n; ++ku) {
      const double exact = GaussianWdf(x, w.u.at(ku) - x / (lambda * d), s);
      err = std::max(err, std::abs(w.at(ix, ku) - exact));
      peak = std::max(peak, exact);
      mass += w.at(ix, ku);
      moment += w.at(ix, ku) * w.u.at(ku);
    }
    if (std::abs(x) < 2.5 * s) {
      // The line itself: the local frequency of each row is x / (lambda d).
      EXPECT_NEAR(moment / mass, x / (lambda * d), 1e-9 / (4 * g.pitch)) << "x = " << x;
    }
  }
  EXPECT_LT(err / peak, 1e-11);
}

TEST(Wdf, PeriodicBoundaryGivesAnExactDeltaForAPeriodicPlaneWave) {
  const Grid1D g = Grid1D::Centered(64, 1e-6);
  const double u0 = 5.0 / g.extent();  // exactly periodic on the grid
  const Field1D f = SampleAt(g, [&](double x) { return std::polar(1.0, 2 * kPi * u0 * x); });
  const PhaseSpace2D w = Wdf(f, {.boundary = WdfBoundary::kPeriodic});
  const int k0 = static_cast<int>(w.u.NearestIndex(u0));
  ASSERT_NEAR(w.u.at(k0), u0, 1e-9);
  for (int ix = 0; ix < g.n; ++ix) {
    for (int ku = 0; ku < w.u.n; ++ku) {
      EXPECT_NEAR(w.at(ix, ku) * w.u.pitch, ku == k0 ? 1.0 : 0.0, 1e-12) << ix << "," << ku;
    }
  }
}

TEST(Wdf, UndersampledSignalIsFlaggedAndAliases) {
  // A tilted wave beyond 1/(4 dx) but below Nyquist: the DFT is fine, the WDF
  // folds it to u0 - 1/(2 dx). The diagnostic must say so.
  const Grid1D g = Grid1D::Centered(256, 1e-6);
  const double u0 = 0.35 / g.pitch;  // beyond the WDF's 0.25 / dx
  const Field1D f = Gaussian(g, 20e-6, 0, u0);
  EXPECT_GT(HalfBandEnergyOutside(f), 0.99);
  const PhaseSpace2D w = Wdf(f);
  int best = 0;
  for (int ku = 1; ku < w.u.n; ++ku) {
    if (w.at(g.n / 2, ku) > w.at(g.n / 2, best)) best = ku;
  }
  EXPECT_NEAR(w.u.at(best), u0 - 1 / (2 * g.pitch), 2 * w.u.pitch);
}

TEST(Wdf, ThreadsGiveIdenticalResults) {
  const Grid1D g = Grid1D::Centered(255, 1e-6);  // odd: the last row has no pair
  const Field1D f = Gaussian(g, 10e-6, 2e-6, 3e4, 1e8);
  const PhaseSpace2D one = Wdf(f, {.threads = 1});
  const PhaseSpace2D four = Wdf(f, {.threads = 4});
  EXPECT_EQ(one.values, four.values);
}

TEST(Wdf4D, MarginalsOfASmallNonSeparableAperture) {
  auto disk = MakeTransmittance(CircularAperture{9e-6});
  ASSERT_TRUE(disk.ok());
  const Grid1D g = Grid1D::Centered(12, 1e-6);
  const Field2D t = (*disk)->Sample({g, g}, 550e-9);
  auto w = Wdf4D(t, 64 << 20);
  ASSERT_TRUE(w.ok()) << w.status();
  const double du = w->uv.x.pitch * w->uv.y.pitch;
  double peak = 0;
  for (const Complex& v : t.values) peak = std::max(peak, std::norm(v));
  for (int iy = 0; iy < g.n; ++iy) {
    for (int ix = 0; ix < g.n; ++ix) {
      double s = 0;
      for (int kv = 0; kv < w->uv.y.n; ++kv)
        for (int ku = 0; ku < w->uv.x.n; ++ku) s += w->at(ix, iy, ku, kv);
      // (The 4D array is single precision: a sum of 144 floats.)
      EXPECT_NEAR(s * du, std::norm(t.at(ix, iy)), 1e-6 * peak);
    }
  }
}

TEST(Wdf4D, RefusesBeyondItsByteLimit) {
  const Field2D t(Grid2D{Grid1D::Centered(64, 1e-6), Grid1D::Centered(64, 1e-6)});
  const StatusOr<PhaseSpace4D> w = Wdf4D(t, 1 << 20);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(w.status().message().find("separable"), std::string::npos) << w.status();
}

}  // namespace
}  // namespace fringe
