// Issue 16 item 2: an unbounded periodic grating (width 0) is rendered
// exactly through its diffraction orders by every method, Talbot images
// included, on a sensor of any width.
#include "fringe/wave/periodic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fringe/render/render.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLambda = 550e-9, kPeriod = 20e-6;

SceneDesc Unbounded(GratingDesc g, double z, Method m, double width = 100e-6, int pixels = 200) {
  SceneDesc s;
  s.grating = std::move(g);
  s.distance = z;
  s.method = m;
  s.sensor = {.width = width, .pixels_x = pixels};
  s.spectrum = WavelengthList{{kLambda}, {}};
  return s;
}

std::vector<double> Line(const SceneDesc& s) {
  auto img = RenderScene(s);
  EXPECT_TRUE(img.ok()) << img.status();
  if (!img.ok()) return {};
  return {img->pixels.begin(), img->pixels.end()};
}

double Position(const SceneDesc& s, int j) {
  return Grid1D::Symmetric(s.sensor.pixels_x, s.sensor.width / s.sensor.pixels_x).at(j);
}

// t = (1 + cos(2 pi x / P)) / 2 has three orders, 1/4, 1/2, 1/4: under a
// plane wave tilted by theta, U = sum c_k exp(2 pi i u_k x + i phi_k(z)),
// u_k = sin(theta) / lambda + k / P, phi_k = 2 pi z sqrt(1/lambda^2 - u_k^2)
// exactly and -pi lambda z u_k^2 paraxially.
TEST(Periodic, ASinusoidalGratingMatchesItsThreeOrdersExactlyAndParaxially) {
  for (double angle : {0.0, 0.05}) {
    for (double z : {0.3e-3, 2.1e-3, 0.05}) {
      const double u0 = std::sin(angle) / kLambda;
      auto closed = [&](double x, bool exact) {
        std::complex<double> u(0);
        for (int k = -1; k <= 1; ++k) {
          const double uk = u0 + k / kPeriod;
          const double phi = exact ? 2 * kPi * z * std::sqrt(1 / (kLambda * kLambda) - uk * uk)
                                   : -kPi * kLambda * z * uk * uk;
          u += (k == 0 ? 0.5 : 0.25) * std::polar(1.0, 2 * kPi * uk * x + phi);
        }
        return std::norm(u);
      };
      for (Method m : {Method::kAngularSpectrum, Method::kRayleighSommerfeld, Method::kFresnel}) {
        SceneDesc s = Unbounded(
            AmplitudeGrating{.period = kPeriod, .profile = AmplitudeProfile::kSinusoidal}, z, m);
        s.source = PlaneWave{angle, 0};
        const std::vector<double> got = Line(s);
        ASSERT_EQ(got.size(), 200u);
        double worst = 0;
        for (int j = 0; j < 200; ++j) {
          worst = std::max(worst, std::abs(got[static_cast<std::size_t>(j)] -
                                           closed(Position(s, j), m != Method::kFresnel)));
        }
        EXPECT_LT(worst, 1e-5) << MethodName(m) << " z " << z << " angle " << angle;
      }
    }
  }
}

// Talbot: the paraxial self-image repeats every z_T = 2 P^2 / lambda and
// at z_T / 2 it is shifted by half a period; FRESNEL and the WDF with the
// paraxial ray map (the WDF's discrete orders sheared) agree to rounding.
TEST(Periodic, TalbotImagesRepeatAndTheWdfsOrdersAgreeWithFresnel) {
  const double zt = 2 * kPeriod * kPeriod / kLambda;
  const AmplitudeGrating binary{.period = kPeriod, .duty_cycle = 0.4};
  const std::vector<double> at = Line(Unbounded(binary, zt, Method::kFresnel));
  const std::vector<double> twice = Line(Unbounded(binary, 2 * zt, Method::kFresnel));
  ASSERT_EQ(at.size(), twice.size());
  for (std::size_t j = 0; j < at.size(); ++j) EXPECT_NEAR(at[j], twice[j], 1e-6) << j;
  // Half a Talbot length: the image shifted by P / 2 (40 pixels of 0.5 um
  // is 20 um; 20 pixels, 10 um).
  const std::vector<double> half = Line(Unbounded(binary, zt / 2, Method::kFresnel));
  for (std::size_t j = 0; j + 20 < at.size(); ++j) EXPECT_NEAR(half[j + 20], at[j], 1e-6) << j;
  // The self-image is |t|^2 band-limited to the propagating orders: open
  // in the middle of a slit, dark between slits.
  EXPECT_GT(at[100], 0.9);   // x = 0.25 um, inside the open 8 um
  EXPECT_LT(at[120], 0.05);  // x = 10.25 um, between slits
  SceneDesc wdf = Unbounded(binary, 0.7 * zt, Method::kWdf);
  SceneDesc fresnel = wdf;
  fresnel.method = Method::kFresnel;
  auto w = RenderScene(wdf);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->diagnostics.method, Method::kWdf);
  // The WDF with the paraxial map is FRESNEL: rendered through RenderLine
  // (RenderScene uses the exact map), checked on the core call.
  const PeriodicLine paraxial = *RenderPeriodicLine(**MakeTransmittance(binary), 0, kLambda,
                                                    0.7 * zt, Grid1D::Symmetric(200, 0.5e-6),
                                                    Method::kWdf, RayMapping::kParaxial, 1 << 15);
  const std::vector<double> f = Line(fresnel);
  // (The image holds float32.)
  for (std::size_t j = 0; j < f.size(); ++j) EXPECT_NEAR(paraxial.intensity[j], f[j], 1e-6) << j;
}

// Every method says how far it is from the exact sum: a binary grating's
// high orders leave the paraxial Talbot image 35 % off at z_T, and FRESNEL
// and the WDF say so (NON_PARAXIAL); AUTO takes the exact sum.
TEST(Periodic, EveryMethodSaysHowWrongItIsAndAutoIsExact) {
  const double zt = 2 * kPeriod * kPeriod / kLambda;
  const AmplitudeGrating binary{.period = kPeriod};
  auto exact = RenderScene(Unbounded(binary, zt, Method::kAngularSpectrum));
  ASSERT_TRUE(exact.ok()) << exact.status();
  auto automatic = RenderScene(Unbounded(binary, zt, Method::kAuto));
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  EXPECT_EQ(automatic->diagnostics.method, Method::kAngularSpectrum);
  EXPECT_NE(automatic->diagnostics.reason.find("unbounded periodic"), std::string::npos);
  EXPECT_LT(automatic->diagnostics.estimated_error, 1e-3);
  EXPECT_EQ(automatic->pixels, exact->pixels);
  for (Method m : {Method::kFresnel, Method::kWdf}) {
    auto r = RenderScene(Unbounded(binary, zt, m));
    ASSERT_TRUE(r.ok()) << r.status();
    const double off = RelativeL2(r->pixels, exact->pixels);
    EXPECT_GT(off, 0.1) << MethodName(m);
    // The estimate is that measured difference (plus the aliasing).
    EXPECT_NEAR(r->diagnostics.estimated_error, off, 1e-3) << MethodName(m);
    EXPECT_TRUE(HasWarning(r->diagnostics.warnings, WarningCode::kNonParaxial)) << MethodName(m);
  }
  // Far from grazing (a 200 um period, orders within 0.1 rad), FRESNEL
  // meets the tolerance and says so.
  auto gentle = RenderScene(
      Unbounded(AmplitudeGrating{.period = 200e-6, .profile = AmplitudeProfile::kSinusoidal}, 5e-3,
                Method::kFresnel));
  ASSERT_TRUE(gentle.ok());
  EXPECT_LT(gentle->diagnostics.estimated_error, 0.01);
  EXPECT_FALSE(HasWarning(gentle->diagnostics.warnings, WarningCode::kNonParaxial));
}

// Any sensor width: a 20 mm line sensor is the 100 um one repeated (the
// intensity's period), and the mean over a period is the propagating
// orders' power (Parseval): a pi phase grating's, all but what goes
// evanescent.
TEST(Periodic, ASensorOfAnyWidthAndParseval) {
  const PhaseGrating pi{.period = kPeriod, .phase_depth = kPi, .design_wavelength = kLambda};
  SceneDesc wide = Unbounded(pi, 1e-3, Method::kAuto, 20e-3, 16000);  // 1.25 um pixels
  const std::vector<double> w = Line(wide);
  ASSERT_EQ(w.size(), 16000u);
  // 16 pixels a period: j and j + 16 are a period apart.
  for (std::size_t j = 0; j + 16 < w.size(); j += 997) EXPECT_NEAR(w[j], w[j + 16], 1e-7) << j;
  // The mean of 200 point samples over one period is the DC term exactly
  // (the intensity's harmonics reach 2 x 36 < 200).
  const std::vector<double> one = Line(Unbounded(pi, 1e-3, Method::kAuto, kPeriod, 200));
  double mean = 0;
  for (double v : one) mean += v / 200;
  // |c_k|^2 of a binary pi grating: 0 at k = 0 and even k, 4 / (pi k)^2 at
  // odd k; the propagating |k| < P / lambda = 36.4.
  double power = 0;
  for (int k = 1; k <= 36; k += 2) power += 2 * 4 / (kPi * kPi * k * k);
  EXPECT_NEAR(mean, power, 1e-4);
}

// On an area sensor: a 1D unbounded grating is one line render repeated
// down the rows; one bounded along y is a product of line renders (the
// unbounded axis by its orders), its rows the line times the y factor.
TEST(Periodic, AreaSensorsAndAGratingBoundedAlongY) {
  SceneDesc s = Unbounded(AmplitudeGrating{.period = kPeriod}, 1e-3, Method::kAuto);
  const std::vector<double> line = Line(s);
  s.sensor = {.width = 100e-6, .height = 40e-6, .pixels_x = 200, .pixels_y = 8};
  auto area = RenderScene(s);
  ASSERT_TRUE(area.ok()) << area.status();
  EXPECT_EQ(area->diagnostics.dimension, Dimension::k1D);
  for (int row = 0; row < 8; ++row) {
    for (int j = 0; j < 200; j += 7) {
      EXPECT_NEAR(area->pixels[static_cast<std::size_t>(row * 200 + j)],
                  line[static_cast<std::size_t>(j)], 1e-6);
    }
  }
  s.grating = AmplitudeGrating{.period = kPeriod, .height = 30e-6};
  // AUTO: the binary grating's paraxial product is off (its high orders),
  // so the exact render order by order.
  auto automatic = RenderScene(s);
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  EXPECT_EQ(automatic->diagnostics.method, Method::kAngularSpectrum);
  EXPECT_NE(automatic->diagnostics.reason.find("over the tolerance"), std::string::npos)
      << automatic->diagnostics.reason;
  s.method = Method::kFresnel;
  auto product = RenderScene(s);
  ASSERT_TRUE(product.ok()) << product.status();
  EXPECT_EQ(product->diagnostics.dimension, Dimension::kSeparable);
  EXPECT_EQ(product->diagnostics.method, Method::kFresnel);
  // Each row is proportional to the FRESNEL line (the y factor's value).
  SceneDesc fresnel_line = Unbounded(AmplitudeGrating{.period = kPeriod}, 1e-3, Method::kFresnel);
  const std::vector<double> fl = Line(fresnel_line);
  const double scale = product->pixels[4 * 200 + 100] / fl[100];
  EXPECT_GT(scale, 0.1);
  for (int j = 0; j < 200; j += 7) {
    EXPECT_NEAR(product->pixels[static_cast<std::size_t>(4 * 200 + j)],
                scale * fl[static_cast<std::size_t>(j)], 1e-5);
  }
}

double RelL2(const std::vector<float>& a, const std::vector<float>& b) {
  double d = 0, n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    d += (a[i] - b[i]) * static_cast<double>(a[i] - b[i]);
    n += b[i] * static_cast<double>(b[i]);
  }
  return a.size() == b.size() && n > 0 ? std::sqrt(d / n) : 1e9;
}

std::vector<float> Pixels(const SceneDesc& s, RenderDiagnostics* d = nullptr) {
  auto img = RenderScene(s);
  EXPECT_TRUE(img.ok()) << img.status();
  if (!img.ok()) return {};
  if (d != nullptr) *d = img->diagnostics;
  return img->pixels;
}

// Bounded along the other axis, exactly: each order of the periodic factor
// carries the bounded factor as a line propagated at the order's effective
// wavelength 1 / sqrt(1/lambda^2 - u_k^2) (RenderPeriodicStrip). Checked
// against FRESNEL's product where both hold (small angles), against each
// other (angular spectrum and Rayleigh-Sommerfeld, two independent exact
// line solvers) where the product does not, and, for a strip much wider
// than the sensor, against the 1D exact line render.
TEST(Periodic, AStripBoundedAlongOneAxisIsRenderedExactlyOrderByOrder) {
  SceneDesc s = Unbounded(
      AmplitudeGrating{.period = 50e-6, .profile = AmplitudeProfile::kSinusoidal, .height = 100e-6},
      2e-3, Method::kFresnel);
  s.sensor = {.width = 200e-6, .height = 200e-6, .pixels_x = 48, .pixels_y = 48};
  const std::vector<float> fresnel = Pixels(s);
  s.method = Method::kAngularSpectrum;
  RenderDiagnostics d;
  const std::vector<float> strip = Pixels(s, &d);
  EXPECT_EQ(d.method, Method::kAngularSpectrum);
  EXPECT_EQ(d.dimension, Dimension::kSeparable);
  EXPECT_LT(RelL2(strip, fresnel), 3e-3);
  EXPECT_GT(d.estimated_error, 0);
  EXPECT_LT(d.estimated_error, s.tolerance);

  // A binary 4 um grating 40 um high at 0.3 mm: orders to 60 degrees.
  SceneDesc steep = Unbounded(AmplitudeGrating{.period = 4e-6, .height = 40e-6}, 0.3e-3,
                              Method::kAngularSpectrum);
  steep.sensor = {.width = 100e-6, .height = 100e-6, .pixels_x = 64, .pixels_y = 64};
  const std::vector<float> as = Pixels(steep);
  steep.method = Method::kRayleighSommerfeld;
  const std::vector<float> rs = Pixels(steep);
  steep.method = Method::kFresnel;
  const std::vector<float> product = Pixels(steep);
  EXPECT_LT(RelL2(as, rs), 1e-3);
  EXPECT_GT(RelL2(product, as), 3e-2);
  steep.method = Method::kAuto;
  RenderDiagnostics automatic;
  const std::vector<float> chosen = Pixels(steep, &automatic);
  // AUTO does not return the product its estimate puts 0.33 off.
  EXPECT_EQ(automatic.method, Method::kAngularSpectrum);
  EXPECT_LT(RelL2(chosen, as), 3e-3);
  EXPECT_LT(automatic.estimated_error, steep.tolerance);

  // 3 mm high on a 20 um high sensor at 1 mm: the rows are the 1D exact
  // render (the strip's edges are 1.5 mm off).
  SceneDesc tall = Unbounded(AmplitudeGrating{.period = kPeriod, .height = 3e-3}, 1e-3,
                             Method::kAngularSpectrum);
  tall.sensor = {.width = 100e-6, .height = 20e-6, .pixels_x = 200, .pixels_y = 4};
  const std::vector<float> rows = Pixels(tall);
  const std::vector<double> line =
      Line(Unbounded(AmplitudeGrating{.period = kPeriod}, 1e-3, Method::kAngularSpectrum));
  ASSERT_EQ(rows.size(), 800u);
  ASSERT_EQ(line.size(), 200u);
  const std::vector<float> row(rows.begin() + 400, rows.begin() + 600);
  EXPECT_LT(RelL2(row, std::vector<float>(line.begin(), line.end())), 5e-3);

  // Periodic along y instead: the same image transposed.
  SceneDesc turned = steep;
  turned.method = Method::kAngularSpectrum;
  turned.grating = AmplitudeGrating{.period = 4e-6, .width = 40e-6, .orientation = Orientation::kY};
  const std::vector<float> t = Pixels(turned);
  ASSERT_EQ(t.size(), as.size());
  std::vector<float> back(t.size());
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) back[static_cast<std::size_t>(x * 64 + y)] = t[y * 64 + x];
  EXPECT_LT(RelL2(back, as), 1e-5);

  // A period of a whole number of wavelengths (2.5 um at 500 nm): order 5
  // grazes (round-off had left it an effective wavelength of 32 m, refused).
  SceneDesc grazing = steep;
  grazing.method = Method::kAngularSpectrum;
  grazing.grating = AmplitudeGrating{.period = 2.5e-6, .height = 40e-6};
  grazing.spectrum = WavelengthList{{500e-9}, {}};
  RenderDiagnostics graze;
  const std::vector<float> g = Pixels(grazing, &graze);
  ASSERT_EQ(g.size(), 64u * 64u);
  for (float v : g) ASSERT_TRUE(std::isfinite(v) && v >= 0);
  // The grazing order never reaches the sensor (it runs along the grating):
  // the steepest light is order 4's, sin = 0.8, tilted further by the
  // strip's own spread along y (regime.h).
  EXPECT_GT(graze.max_angle, std::asin(0.8));
  EXPECT_LT(graze.max_angle, 1.4);

  // Other sources are not rendered this way.
  steep.method = Method::kAngularSpectrum;
  steep.source = PointSource{0, 0, 0.1};
  EXPECT_EQ(RenderScene(steep).status().code(), StatusCode::kUnimplemented);
}

TEST(Periodic, RefusesWhatItCannotRender) {
  const AmplitudeGrating g{.period = kPeriod};
  auto far = RenderScene(Unbounded(g, 1.0, Method::kFraunhofer));
  EXPECT_EQ(far.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(far.status().message().find("FRAUNHOFER"), std::string::npos) << far.status();
  SceneDesc point = Unbounded(g, 1e-3, Method::kAuto);
  point.source = PointSource{0, 0, 0.1};
  auto p = RenderScene(point);
  EXPECT_EQ(p.status().code(), StatusCode::kUnimplemented);
  EXPECT_NE(p.status().message().find("plane wave"), std::string::npos) << p.status();
  // A period far beyond the sampling limit is refused by name.
  auto huge = RenderScene(Unbounded(AmplitudeGrating{.period = 20e-3}, 1.0, Method::kAuto));
  EXPECT_EQ(huge.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(huge.status().message().find("max-grating-samples"), std::string::npos)
      << huge.status();
}

// The orders prepared once (a sweep) give RenderPeriodicLine's planes,
// summed onto a prepared sensor by one chirp-z as by the sum per pixel.
TEST(Periodic, PreparedOrdersMatchRenderingEachPlane) {
  auto t = MakeTransmittance(AmplitudeGrating{.period = kPeriod});
  ASSERT_TRUE(t.ok());
  const Grid1D sensor = Grid1D::Symmetric(300, 0.37e-6);
  const double sine = std::sin(0.01);
  for (const Method m : {Method::kAngularSpectrum, Method::kFresnel}) {
    auto onto = PeriodicOrders::Prepare(**t, sine, kLambda, 0.1e-3, m, 1 << 15, &sensor);
    auto bare = PeriodicOrders::Prepare(**t, sine, kLambda, 0.1e-3, m, 1 << 15);
    ASSERT_TRUE(onto.ok() && bare.ok());
    for (const double z : {0.1e-3, 0.7e-3, 1.4545e-3}) {
      auto a = onto->Line(z, sensor, RayMapping::kExact);
      auto b = bare->Line(z, sensor, RayMapping::kExact);
      auto c = RenderPeriodicLine(**t, sine, kLambda, z, sensor, m, RayMapping::kExact, 1 << 15);
      ASSERT_TRUE(a.ok() && b.ok() && c.ok());
      double d = 0, n = 0, e = 0;
      for (int j = 0; j < sensor.n; ++j) {
        d += std::pow(a->intensity[j] - b->intensity[j], 2);
        e += std::pow(b->intensity[j] - c->intensity[j], 2);
        n += std::pow(b->intensity[j], 2);
      }
      EXPECT_LT(std::sqrt(d / n), 1e-12) << MethodName(m) << " at " << z;
      // (RenderPeriodicLine counts the exact methods' decaying orders at
      // its own distance, fewer than at the nearest.)
      EXPECT_LT(std::sqrt(e / n), 1e-9) << MethodName(m) << " at " << z;
    }
    EXPECT_EQ(onto->Line(0.05e-3, sensor, RayMapping::kExact).status().code(),
              StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace fringe
