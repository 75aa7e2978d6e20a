#include "fringe/scene/illumination.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include "fringe/phase_space/wdf.h"
#include "fringe/scene/transmittance.h"
#include "fringe/wave/propagation.h"
#include "fringe/wave/special_functions.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Illumination, PlaneWaveTiltIsALinearPhase) {
  const Grid2D g{Grid1D::Centered(16, 1e-6), Grid1D::Centered(8, 1e-6)};
  const Field2D u = IncidentField(PlaneWave{0.1, -0.05}, 500e-9, g);
  for (int iy = 0; iy < 8; ++iy) {
    for (int ix = 0; ix < 16; ++ix) {
      const double phase =
          2 * kPi * (g.x.at(ix) * std::sin(0.1) - g.y.at(iy) * std::sin(0.05)) / 500e-9;
      EXPECT_NEAR(std::abs(u.at(ix, iy) - std::polar(1.0, phase)), 0.0, 1e-12);
    }
  }
}

TEST(Illumination, PointSourceHasUnitIntensityAtTheCentreAndCurvature1OverD) {
  const double d = 5e-3, lambda = 500e-9;
  const Grid1D gx = Grid1D::Centered(65, 1e-6);
  const Field2D u = IncidentField(PointSource{0, 0, d}, lambda, Grid2D{gx, gx});
  EXPECT_NEAR(std::norm(u.at(32, 32)), 1.0, 1e-15);
  // Paraxially the phase is pi x^2 / (lambda d).
  const double x = gx.at(64);
  EXPECT_NEAR(std::arg(u.at(64, 32)), std::remainder(kPi * x * x / (lambda * d), 2 * kPi), 1e-3);
  const Field1D line = IncidentField(PointSource{0, 0, d}, lambda, gx);
  EXPECT_NEAR(std::norm(line[32]), 1.0, 1e-15);
  EXPECT_NEAR(std::norm(line[64]), d / std::hypot(x, d), 1e-12);  // cylindrical falloff
}

TEST(Illumination, GaussianBeamWidensAsItPropagates) {
  const double w0 = 20e-6, lambda = 500e-9, zr = kPi * w0 * w0 / lambda, z = zr;
  const Grid1D g = Grid1D::Centered(401, 0.5e-6);
  const Field1D u = IncidentField(GaussianBeam{w0, z}, lambda, g);
  // |U|^2 = exp(-2 x^2 / w(z)^2), w(zr) = sqrt(2) w0.
  const double w = std::sqrt(2.0) * w0;
  for (int i : {200, 240, 280})
    EXPECT_NEAR(std::norm(u[i]), std::exp(-2 * std::pow(g.at(i) / w, 2)), 1e-12);
}

TEST(GaussLegendre, IntegratesPolynomialsOfDegree2nMinus1Exactly) {
  for (int n : {1, 2, 5, 12}) {
    const QuadratureRule q = GaussLegendre01(n);
    ASSERT_EQ(q.nodes.size(), static_cast<std::size_t>(n));
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += q.weights[i] * std::pow(q.nodes[i], degree);
      EXPECT_NEAR(sum, 1.0 / (degree + 1), 1e-14) << "n " << n << " degree " << degree;
    }
    // Not exact beyond: x^(2n) misses (by 1e-10 at n = 5, round-off beyond).
    if (n > 5) continue;
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += q.weights[i] * std::pow(q.nodes[i], 2 * n);
    EXPECT_GT(std::abs(sum - 1.0 / (2 * n + 1)), 1e-12) << "n " << n;
  }
}

// The rule's coherence sum w cos(k x) at a lag, against 2 J1(v) / v.
double RuleCoherence(const std::vector<CoherentSource>& parts, const ExtendedSource& s,
                     double lambda, double lag, double direction) {
  double mu = 0;
  for (const CoherentSource& c : parts) {
    const auto& p = std::get<PointSource>(c.source);
    const double along = p.x * std::cos(direction) + p.y * std::sin(direction);
    mu += c.weight * std::cos(2 * kPi * along * lag / (lambda * s.distance));
  }
  return mu;
}

// An extended source is a Gaussian rule over the disk that reproduces its
// coherence (van Cittert-Zernike) at every lag the grating spans, within the
// tolerance it was asked for, and says its error.
TEST(Illumination, ExtendedSourceRuleReproducesTheDiskCoherence) {
  const ExtendedSource disk{1e-3, 0.1};
  const double lambda = 500e-9, max_lag = 400e-6;  // v_max = 8 pi
  for (int dims : {1, 2}) {
    for (double tolerance : {1e-2, 1e-5}) {
      auto rule = SampleSource(disk, {.dimensions = dims,
                                      .wavelength = lambda,
                                      .max_lag = max_lag,
                                      .tolerance = tolerance,
                                      .max_points = 100000});
      ASSERT_TRUE(rule.ok()) << rule.status();
      EXPECT_LE(rule->error, tolerance);
      EXPECT_GT(rule->error, 0.0);
      double total = 0, mx = 0, my = 0;
      for (const CoherentSource& c : rule->parts) {
        const auto& p = std::get<PointSource>(c.source);
        EXPECT_LE(std::hypot(p.x, p.y), 0.5e-3);
        EXPECT_DOUBLE_EQ(p.distance, 0.1);
        if (dims == 1) {
          EXPECT_EQ(p.y, 0.0);
        }
        total += c.weight;
        mx += c.weight * p.x;
        my += c.weight * p.y;
      }
      EXPECT_NEAR(total, 1.0, 1e-12);
      EXPECT_NEAR(mx, 0.0, 1e-12);
      EXPECT_NEAR(my, 0.0, 1e-12);
      // At lags the rule was not checked at, and (2D) in other directions.
      for (double lag : {0.1234 * max_lag, 0.5551 * max_lag, 0.9137 * max_lag}) {
        for (double direction : {0.0, 0.3, 1.1}) {
          if (dims == 1 && direction != 0) continue;
          EXPECT_NEAR(RuleCoherence(rule->parts, disk, lambda, lag, direction),
                      DiskCoherence(disk, lambda, lag), 1.5 * tolerance)
              << "dims " << dims << " lag " << lag << " direction " << direction;
        }
      }
      // Few points: 1D about 0.7 v_max + 3 (v_max = 25); the rings it
      // replaces took 2.5 v^2.
      EXPECT_LE(rule->parts.size(), dims == 1 ? 30u : 1000u) << tolerance;
    }
  }
  // A point-sized disk takes the smallest rule (one line source, two
  // points); a coherent source is itself.
  for (int dims : {1, 2}) {
    auto tiny = SampleSource(ExtendedSource{1e-9, 0.1},
                             {.dimensions = dims, .wavelength = lambda, .max_lag = max_lag});
    ASSERT_TRUE(tiny.ok());
    EXPECT_EQ(tiny->parts.size(), static_cast<std::size_t>(dims));
  }
  auto coherent = SampleSource(PlaneWave{}, {.wavelength = lambda, .max_lag = max_lag});
  ASSERT_TRUE(coherent.ok());
  EXPECT_EQ(coherent->parts.size(), 1u);
  EXPECT_EQ(coherent->error, 0.0);
  Status s =
      SampleSource(disk, {.wavelength = lambda, .max_lag = max_lag, .max_points = 20}).status();
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(s.message().find("source.extendedSource needs more than 20"), std::string::npos) << s;
  // A v_max past int (a 1 mm disk 1 um away: v = 1.3e10) is refused at once.
  s = SampleSource(ExtendedSource{1e-3, 1e-6}, {.wavelength = lambda, .max_lag = 2e-3}).status();
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted) << s;
}

// One WDF for a whole extended source (its lags weighed by
// LineSourceCoherence) models the mutual intensity across the grating as
// the centre line source's J times the coherence. Against the exact one,
// sum over line sources of U_s(x1) U_s*(x2) (cylindrical waves, SampleSource's
// 1D rule taken far past its tolerance), the largest difference over pairs
// of grating points is within LineSourceCoherencePathError, and that
// estimate is not more than 20x the difference.
TEST(Illumination, TheCoherencePathsErrorBoundsTheExactMutualIntensity) {
  const double lambda = 550e-9, k = 2 * kPi / lambda;
  struct Case {
    double diameter, half;
  };
  for (const Case c : {Case{30e-3, 60e-6}, Case{140e-3, 60e-6}, Case{45e-3, 510e-6}}) {
    const ExtendedSource disk{c.diameter, 0.2};
    auto rule = SampleSource(disk, {.dimensions = 1,
                                    .wavelength = lambda,
                                    .max_lag = 2 * c.half,
                                    .tolerance = 1e-9,
                                    .max_points = 20000});
    ASSERT_TRUE(rule.ok()) << rule.status();
    const int pairs = 33;
    const double step = 2 * c.half / (pairs - 1);
    const std::vector<double> mu = LineSourceCoherence(disk, lambda, step, pairs);
    auto wave = [&](double xs, double x) {  // IncidentField's line source
      const double r0 = std::hypot(xs, disk.distance), r = std::hypot(x - xs, disk.distance);
      return std::polar(std::sqrt(r0 / r), k * (r - r0));
    };
    double worst = 0;
    for (int i = 0; i < pairs; ++i) {
      for (int j = 0; j < pairs; ++j) {
        const double x1 = -c.half + i * step, x2 = -c.half + j * step;
        Complex exact(0);
        for (const CoherentSource& p : rule->parts) {
          const double xs = std::get<PointSource>(p.source).x;
          exact += p.weight * wave(xs, x1) * std::conj(wave(xs, x2));
        }
        const Complex model =
            wave(0, x1) * std::conj(wave(0, x2)) * mu[static_cast<std::size_t>(std::abs(i - j))];
        worst = std::max(worst, std::abs(exact - model));
      }
    }
    const double estimate = LineSourceCoherencePathError(disk, lambda, c.half);
    EXPECT_GE(estimate, worst) << "disk " << c.diameter << ", grating half-width " << c.half;
    EXPECT_LE(estimate, 20 * worst) << "disk " << c.diameter << ", grating half-width " << c.half;
  }
}

TEST(Illumination, ValidationNamesTheField) {
  Status s = ValidateSource(PointSource{0, 0, 0});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("source.pointSource.distance"), std::string::npos) << s;
  s = ValidateSource(PlaneWave{2.0, 0});
  EXPECT_NE(s.message().find("source.planeWave.angleX"), std::string::npos) << s;
  s = ValidateSource(GaussianBeam{0, 0});
  EXPECT_NE(s.message().find("source.gaussianBeam.waist"), std::string::npos) << s;
  s = SampleSource(ExtendedSource{-1, 1}, {.wavelength = 5e-7, .max_lag = 1e-4}).status();
  EXPECT_NE(s.message().find("source.extendedSource.diameter"), std::string::npos) << s;
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// Van Cittert-Zernike: Young's fringes behind two slits lit by an incoherent
// uniform disk of diameter D at distance L have visibility 2 J1(v) / v
// (signed: past v = 3.83 the fringes invert), v = pi D s / (lambda L) (the
// disk's projection on x is what the 1D scene sees). To 0.5 %, at v from
// 0.5 to 5; the old rings of points were 1.3-1.9 % over it.
TEST(PartialCoherence, YoungVisibilityFollowsVanCittertZernike) {
  const double lambda = 500e-9, s = 100e-6, w = 4e-6, big_l = 0.1, z = 1.0;
  auto slits = MakeTransmittance(DoubleSlit{w, s});
  ASSERT_TRUE(slits.ok());
  const Grid1D grid = Grid1D::Centered(256, 0.5e-6);
  const Field1D t = SampleX(**slits, grid, lambda);
  const Grid1D sensor = Grid1D::Symmetric(801, 12.5e-6);  // +-5 mm: 1 fringe = 5 mm
  // The single slit's envelope half a fringe (2.5 mm) off axis.
  const double e =
      std::pow(std::sin(kPi * w * 2.5e-3 / (lambda * z)) / (kPi * w * 2.5e-3 / (lambda * z)), 2);
  for (double v : {0.5, 2.0, 3.5, 5.0}) {
    const double d = v * lambda * big_l / (kPi * s);
    auto r = PropagateIntensity(Method::kFresnel, t, ExtendedSource{d, big_l}, z, lambda, sensor,
                                grid.n * grid.pitch, {.tolerance = 0.01});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LE(r->source_error, 1e-3);
    EXPECT_LE(r->coherent_components, 8) << "v " << v;
    // Fringe maximum on axis, minimum half a fringe away (over the envelope).
    const double imax = r->values[400], imin = r->values[400 + 200] / e;
    EXPECT_NEAR((imax - imin) / (imax + imin), 2 * std::cyl_bessel_j(1.0, v) / v, 5e-3)
        << "v = " << v;
  }
  // A point source keeps full visibility.
  auto point =
      PropagateIntensity(Method::kFresnel, t, PointSource{0, 0, big_l}, z, lambda, sensor, 1e-4);
  ASSERT_TRUE(point.ok());
  EXPECT_EQ(point->coherent_components, 1);
  EXPECT_GT((point->values[400] - point->values[600]) / (point->values[400] + point->values[600]),
            0.98);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

TEST(PartialCoherence, TwoDimensionalSumIsSymmetricAndNonNegative) {
  // A centred disk source behind a centred rectangle: the 2D incoherent sum
  // over its points must give a mirror-symmetric, non-negative pattern.
  const double lambda = 500e-9, big_l = 0.1, z = 0.05;
  const Grid1D gx = Grid1D::Centered(64, 1e-6), gy = Grid1D::Centered(8, 1e-6);
  const Field2D t2 = (*MakeTransmittance(RectAperture{20e-6, 8e-6}))->Sample({gx, gy}, lambda);
  const Grid2D sensor{Grid1D::Symmetric(41, 100e-6), Grid1D::Symmetric(1, 100e-6)};
  auto r = PropagateIntensity(Method::kFresnel, t2, ExtendedSource{0.5e-3, big_l}, z, lambda,
                              sensor, 2 * std::hypot(32e-6, 4e-6));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->coherent_components, 1);
  EXPECT_EQ(r->values.size(), 41u);
  double total = 0;
  for (double v : r->values) {
    EXPECT_GE(v, 0.0);
    total += v;
  }
  EXPECT_GT(total, 0.0);
  // Symmetric source, symmetric aperture: a symmetric pattern.
  // (To what a centred grid of even size aliases differently on each side.)
  for (int i = 0; i < 20; ++i) EXPECT_NEAR(r->values[i], r->values[40 - i], 1e-6 * r->values[20]);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// The paper's Figure 7: the rotating beam's 4D WDF carries orbital angular
// momentum, L = sum (x v - y u) W dx dy du dv, and its two lobes turn with
// propagation. A beam and its mirror image turn opposite ways.
double AngularMomentum(const PhaseSpace4D& w) {
  double l = 0;
  for (int iy = 0; iy < w.xy.y.n; ++iy)
    for (int ix = 0; ix < w.xy.x.n; ++ix)
      for (int kv = 0; kv < w.uv.y.n; ++kv)
        for (int ku = 0; ku < w.uv.x.n; ++ku)
          l += (w.xy.x.at(ix) * w.uv.y.at(kv) - w.xy.y.at(iy) * w.uv.x.at(ku)) *
               w.at(ix, iy, ku, kv);
  return l * w.xy.x.pitch * w.xy.y.pitch * w.uv.x.pitch * w.uv.y.pitch;
}

TEST(RotatingBeam, CarriesAngularMomentumWithASignFromItsHandedness) {
  const double lambda = 500e-9, w0 = 6e-6, zr = std::numbers::pi * w0 * w0 / lambda;
  const Grid1D g = Grid1D::Centered(32, 1.25e-6);
  const Field2D beam = IncidentField(RotatingBeam{w0, zr}, lambda, {g, g});
  Field2D mirror = beam;
  for (Complex& v : mirror.values) v = std::conj(v);
  auto wb = Wdf4D(beam, 64 << 20), wm = Wdf4D(mirror, 64 << 20);
  ASSERT_TRUE(wb.ok() && wm.ok());
  const double lb = AngularMomentum(*wb), lm = AngularMomentum(*wm);
  // Per unit power, L = sum_l P_l l / (2 pi): LG(0,2) holds 2/3 of the
  // power, so L / P = 2 / (3 pi).
  EXPECT_NEAR(lb / beam.Power(), 2 / (3 * std::numbers::pi), 0.02 * 2 / (3 * std::numbers::pi));
  EXPECT_NEAR(lb, -lm, 1e-4 * std::abs(lb));  // the mirror turns the other way
  // A plain Gaussian beam carries none.
  auto wg = Wdf4D(IncidentField(GaussianBeam{w0, zr}, lambda, {g, g}), 64 << 20);
  ASSERT_TRUE(wg.ok());
  EXPECT_NEAR(AngularMomentum(*wg), 0.0, 1e-6 * std::abs(lb));
}

TEST(RotatingBeam, LobesTurnWithTheGouyPhase) {
  // At the waist the lobes lie along x; a Rayleigh range later the relative
  // Gouy phase 2 psi = pi/2 has turned them by 45 degrees.
  const double lambda = 500e-9, w0 = 6e-6, zr = std::numbers::pi * w0 * w0 / lambda;
  const Grid1D g = Grid1D::Symmetric(81, 0.25e-6);
  auto lobe_angle = [&](double z) {
    const Field2D u = IncidentField(RotatingBeam{w0, z}, lambda, {g, g});
    double sxx = 0, sxy = 0, syy = 0;  // second moments of the intensity
    for (int iy = 0; iy < g.n; ++iy)
      for (int ix = 0; ix < g.n; ++ix) {
        const double i = std::norm(u.at(ix, iy)), x = g.at(ix), y = g.at(iy);
        sxx += i * x * x;
        sxy += i * x * y;
        syy += i * y * y;
      }
    return 0.5 * std::atan2(2 * sxy, sxx - syy);
  };
  EXPECT_NEAR(lobe_angle(0), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(lobe_angle(zr)), std::numbers::pi / 4, 1e-6);
}

}  // namespace
}  // namespace fringe
