// Paraxial first-order systems: ray matrices, the Collins integral, and the
// WDF carried through them (lens focus, GRIN fractional Fourier transforms).
#include "fringe/wave/ray_matrix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/render/line_render.h"
#include "fringe/render/render.h"
#include "fringe/scene/transmittance.h"
#include "solver_test_util.h"
#include "test_util.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

double Det(const RayMatrix& m) { return m.a * m.d - m.b * m.c; }

// |U|^2 of a slit of width w at a Fourier plane of scale lambda b:
// w^2 / (lambda b) sinc^2(w x / (lambda b)).
double SlitFourierIntensity(double w, double lambda, double b, double x) {
  const double v = kPi * w * x / (lambda * b);
  const double sinc = v == 0 ? 1.0 : std::sin(v) / v;
  return w * w / (lambda * b) * sinc * sinc;
}

TEST(RayMatrix, ComposesElementsInOrder) {
  const RayMatrix z = Then(FreeSpaceMatrix(1e-3), FreeSpaceMatrix(2e-3));
  EXPECT_DOUBLE_EQ(z.b, 3e-3);
  // A lens then its focal length: the Fourier plane (a = 0, b = f, c = -1/f).
  const RayMatrix fourier = Then(ThinLensMatrix(0.1), FreeSpaceMatrix(0.1));
  EXPECT_NEAR(fourier.a, 0, 1e-15);
  EXPECT_DOUBLE_EQ(fourier.b, 0.1);
  EXPECT_DOUBLE_EQ(fourier.c, -10);
  // A full GRIN pitch is the identity; a quarter pitch a Fourier transform.
  const RayMatrix full = GrinMatrix(2e-3, 2e-3), quarter = GrinMatrix(0.5e-3, 2e-3);
  EXPECT_NEAR(full.a, 1, 1e-12);
  EXPECT_NEAR(full.b, 0, 1e-15);
  EXPECT_NEAR(quarter.a, 0, 1e-12);
  EXPECT_NEAR(quarter.b, 2e-3 / (2 * kPi), 1e-15);
  for (const RayMatrix& m : {z, fourier, full, quarter}) EXPECT_NEAR(Det(m), 1, 1e-12);
  auto system = SystemMatrix({PropagateElement{1e-3}, LensElement{0.1}}, 0.1);
  ASSERT_TRUE(system.ok());
  EXPECT_NEAR(system->a, 1 - 0.1 / 0.1, 1e-12);
  EXPECT_NEAR(system->b, 1e-3 + 0.1 * (1 - 1e-3 / 0.1), 1e-12);
}

TEST(RayMatrix, BadElementsNameTheField) {
  const Status lens = SystemMatrix({PropagateElement{1e-3}, LensElement{0}}, 0.1).status();
  EXPECT_EQ(lens.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(lens.message().find("elements[1].lens.focalLength"), std::string::npos) << lens;
  const Status gap = SystemMatrix({PropagateElement{-1}}, 0.1).status();
  EXPECT_NE(gap.message().find("elements[0].propagate.distance must be >= 0"), std::string::npos)
      << gap;
  const Status grin = SystemMatrix({GrinElement{1e-3, 0}}, 0.1).status();
  EXPECT_NE(grin.message().find("elements[0].grin.pitch"), std::string::npos) << grin;
  const Status nan = SystemMatrix({}, std::nan("")).status();
  EXPECT_NE(nan.message().find("distance"), std::string::npos) << nan;
}

TEST(Collins, FreeSpaceIsFresnel) {
  const double lambda = 500e-9, z = 5e-3, w = 100e-6;
  const Field1D slit =
      SampleX(**MakeTransmittance(Slit{w}), Grid1D::Centered(2048, 0.25e-6), lambda);
  const Grid1D sensor = Grid1D::Symmetric(301, 1e-6);
  auto collins = PropagateCollins(slit, FreeSpaceMatrix(z), lambda, sensor);
  auto fresnel = Propagate(Method::kFresnel, slit, z, lambda, sensor);
  ASSERT_TRUE(collins.ok() && fresnel.ok());
  std::vector<double> a, b;
  for (int j = 0; j < sensor.n; ++j) {
    a.push_back(std::norm(collins->field[j]));
    b.push_back(std::norm(fresnel->field[j]));
  }
  EXPECT_LT(testing::RelativeL2(a, b), 1e-6);
}

TEST(Collins, AnImagePlaneMagnifies) {
  // a = -2, b = 0: U'(x) = U(-x / 2) / sqrt(2) up to a phase.
  const double lambda = 500e-9;
  const Field1D g = testing::SampleAt(Grid1D::Centered(512, 0.5e-6), [](double x) {
    return std::exp(-x * x / (2 * 20e-6 * 20e-6)) * (1 + x / 50e-6);
  });
  const Grid1D sensor = Grid1D::Symmetric(101, 2e-6);
  auto r = PropagateCollins(g, RayMatrix{-2, 0, 0.1, -0.5}, lambda, sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  for (int j = 0; j < sensor.n; ++j) {
    const double x = -sensor.at(j) / 2;
    const double want = std::exp(-x * x / (2 * 20e-6 * 20e-6)) * (1 + x / 50e-6);
    EXPECT_NEAR(std::abs(r->field[j]), std::abs(want) / std::sqrt(2.0), 1e-9) << j;
  }
}

// A slit at the front focal plane... at the lens: the back focal plane holds
// its Fourier transform, for the WDF (rows sheared: the system turns phase
// space by 90 degrees) and for FRESNEL (Collins).
TEST(SystemRender, LensFocusIsTheSlitsFourierTransform) {
  const double lambda = 500e-9, f = 50e-3, w = 200e-6;
  LineScene scene{.grating = Slit{w},
                  .elements = {LensElement{f}},
                  .spectrum = Spectrum{{lambda}, {1.0}},
                  .distance = f,
                  .sensor = Grid1D::Symmetric(401, 1e-6)};
  std::vector<double> want;
  for (int j = 0; j < scene.sensor.n; ++j)
    want.push_back(SlitFourierIntensity(w, lambda, f, scene.sensor.at(j)));
  for (Method m : {Method::kWdf, Method::kFresnel, Method::kAuto}) {
    scene.method = m;
    auto r = RenderLine(scene);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LT(testing::RelativeL2(r->intensity, want), 5e-3) << MethodName(m);
    EXPECT_GE(r->most_negative, -1e-6) << MethodName(m);
  }
  scene.method = Method::kAuto;
  EXPECT_EQ(RenderLine(scene)->choice.method, Method::kFresnel);
  scene.method = Method::kAngularSpectrum;
  const Status refused = RenderLine(scene).status();
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("method"), std::string::npos);
}

TEST(SystemRender, PropagateLensPropagateChainsLikeOneSystem) {
  // 20 mm, a 25 mm lens, then 30 mm: the WDF through the system's ray
  // matrix and the Collins integral of the same system agree.
  const double lambda = 600e-9;
  LineScene scene{.grating = DoubleSlit{30e-6, 150e-6},
                  .elements = {PropagateElement{20e-3}, LensElement{25e-3}},
                  .spectrum = Spectrum{{lambda}, {1.0}},
                  .distance = 30e-3,
                  .sensor = Grid1D::Symmetric(301, 2e-6),
                  .method = Method::kWdf};
  auto wdf = RenderLine(scene);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  scene.method = Method::kFresnel;
  auto collins = RenderLine(scene);
  ASSERT_TRUE(collins.ok()) << collins.status();
  EXPECT_LT(testing::RelativeL2(wdf->intensity, collins->intensity), 1e-3);
  EXPECT_GE(wdf->most_negative, -1e-6);
}

// The paper's non-negativity claim along rotated directions: a GRIN medium
// of length L turns phase space by 2 pi L / pitch (a fractional Fourier
// transform). At every turn the WDF's projection matches the wave field's
// |FrFT|^2 and stays >= -1e-6 of its peak.
TEST(SystemRender, GrinFractionalFourierProjectionsAreNonNegative) {
  const double lambda = 500e-9, pitch = 2e-3;
  LineScene scene{.grating = AmplitudeGrating{.period = 10e-6, .duty_cycle = 0.5, .width = 100e-6},
                  .spectrum = Spectrum{{lambda}, {1.0}},
                  .distance = 1e-9,
                  .sensor = Grid1D::Symmetric(481, 0.5e-6)};
  for (int k = 1; k <= 7; ++k) {
    scene.elements = {GrinElement{pitch * k / 16.0, pitch}};
    scene.method = Method::kWdf;
    auto wdf = RenderLine(scene);
    ASSERT_TRUE(wdf.ok()) << wdf.status();
    scene.method = Method::kFresnel;
    auto wave = RenderLine(scene);
    ASSERT_TRUE(wave.ok()) << wave.status();
    EXPECT_LT(testing::RelativeL2(wdf->intensity, wave->intensity), 1e-2) << "turn " << k << "/16";
    EXPECT_GE(wdf->most_negative, -1e-6) << "turn " << k << "/16";
    EXPECT_FALSE(testing::HasWarning(wdf->warnings, WarningCode::kNegativeIntensity));
  }
  // A quarter pitch is the Fourier transform at scale lambda pitch / (2 pi).
  LineScene slit = scene;
  slit.grating = Slit{40e-6};
  slit.elements = {GrinElement{pitch / 4, pitch}};
  slit.method = Method::kWdf;
  auto r = RenderLine(slit);
  ASSERT_TRUE(r.ok()) << r.status();
  std::vector<double> want;
  for (int j = 0; j < slit.sensor.n; ++j)
    want.push_back(SlitFourierIntensity(40e-6, lambda, pitch / (2 * kPi), slit.sensor.at(j)));
  EXPECT_LT(testing::RelativeL2(r->intensity, want), 1e-3);
}

// A disk is not separable: behind a lens it goes by the 2D Collins
// integral, rows then columns. At the focus it is the Airy pattern,
// (pi R^2 / (lambda f))^2 (2 J1(v) / v)^2, v = 2 pi R r / (lambda f); AUTO
// takes FRESNEL and says so; the exact solvers are refused (the WDF's
// low-rank way through the lens: SystemRender.TheLowRankWdfGoesThroughElements).
TEST(SystemRender, ADiskAtALensFocusIsTheAiryPattern) {
  const double lambda = 500e-9, f = 0.1, diameter = 1e-3, radius = diameter / 2;
  SceneDesc s;
  s.grating = CircularAperture{diameter};
  s.elements = {LensElement{f}};
  s.spectrum = WavelengthList{{lambda}, {}};
  s.distance = f;
  s.sensor = {.width = 300e-6, .height = 300e-6, .pixels_x = 96, .pixels_y = 96};
  std::vector<double> airy;
  for (int row = 0; row < s.sensor.pixels_y; ++row) {
    for (int col = 0; col < s.sensor.pixels_x; ++col) {
      const double x = (col - 0.5 * (s.sensor.pixels_x - 1)) * s.sensor.width / s.sensor.pixels_x;
      const double y = (0.5 * (s.sensor.pixels_y - 1) - row) * s.sensor.height / s.sensor.pixels_y;
      const double v = 2 * kPi * radius * std::hypot(x, y) / (lambda * f);
      const double peak = kPi * radius * radius / (lambda * f);
      const double jinc = v < 1e-12 ? 1.0 : 2 * std::cyl_bessel_j(1.0, v) / v;
      airy.push_back(peak * peak * jinc * jinc);
    }
  }
  for (Method m : {Method::kAuto, Method::kFresnel}) {
    s.method = m;
    auto r = RenderScene(s);
    ASSERT_TRUE(r.ok()) << MethodName(m) << ": " << r.status();
    const std::vector<double> got(r->pixels.begin(), r->pixels.end());
    EXPECT_LT(testing::RelativeL2(got, airy), 3e-3) << MethodName(m);
    EXPECT_EQ(r->diagnostics.method, Method::kFresnel);
    EXPECT_EQ(r->diagnostics.dimension, Dimension::k2D);
    EXPECT_NE(r->diagnostics.reason.find("rows"), std::string::npos) << r->diagnostics.reason;
    EXPECT_GT(r->diagnostics.estimated_error, 0);
    EXPECT_LT(r->diagnostics.estimated_error, s.tolerance);
  }
  s.method = Method::kAngularSpectrum;
  const Status refused = RenderScene(s).status();
  EXPECT_EQ(refused.code(), StatusCode::kUnimplemented);
  EXPECT_NE(refused.message().find("use AUTO or FRESNEL"), std::string::npos) << refused;
}

// Issue 17: a grating that is not separable goes by the low-rank WDF
// through elements too: the system as its free-space equivalent (the field
// times a thin lens of power (1 - a) / b, then free space over |b|,
// conjugated where b < 0), each pair's cross-WDF projected as without
// elements. Checked against FRESNEL's 2D Collins integral at twice the
// sampling: a lens's focus (the Airy disk), b < 0 under a tilt (a
// defocused, inverted image: the walks reversed with the conjugation), a
// diverging lens (a = 2: t's band must reach the sensor from a grating
// twice as wide, 4.5 % off without it). Under an extended source AUTO
// weighs the WDF against FRESNEL and takes it. An image (b = 0) is refused.
TEST(SystemRender, TheLowRankWdfGoesThroughElements) {
  struct Case {
    const char* name;
    double diameter;
    SourceDesc source;
    std::vector<ElementDesc> elements;
    double distance, width;
  };
  const std::vector<Case> cases = {
      {"focus", 1e-3, PlaneWave{}, {LensElement{0.1}}, 0.1, 0.3e-3},
      {"b < 0, tilted",
       0.5e-3,
       PlaneWave{0.003, -0.002},
       {PropagateElement{0.1}, LensElement{0.05}},
       0.2,
       2e-3},
      {"diverging", 0.5e-3, PlaneWave{}, {LensElement{-0.05}}, 0.05, 0.5e-3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SceneDesc s;
    s.grating = CircularAperture{c.diameter};
    s.source = c.source;
    s.elements = c.elements;
    s.distance = c.distance;
    s.spectrum = WavelengthList{{550e-9}, {}};
    s.sensor = {.width = c.width, .height = c.width, .pixels_x = 32, .pixels_y = 32};
    s.method = Method::kFresnel;
    s.sampling_factor = 2;
    auto reference = RenderScene(s);
    ASSERT_TRUE(reference.ok()) << reference.status();
    s.method = Method::kWdf;
    s.sampling_factor = 1;
    auto r = RenderScene(s);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->diagnostics.method, Method::kWdf);
    EXPECT_EQ(r->diagnostics.dimension, Dimension::kLowRank);
    EXPECT_NE(r->diagnostics.reason.find("free-space equivalent"), std::string::npos)
        << r->diagnostics.reason;
    const double error = testing::RelativeL2(
        std::vector<double>(r->pixels.begin(), r->pixels.end()),
        std::vector<double>(reference->pixels.begin(), reference->pixels.end()));
    EXPECT_LT(error, 4e-3);
    EXPECT_GT(r->diagnostics.estimated_error, 0);
    EXPECT_LT(r->diagnostics.estimated_error, s.tolerance);
    EXPECT_TRUE(r->diagnostics.warnings.empty());
  }
  SceneDesc s;
  s.grating = CircularAperture{1e-3};
  s.source = ExtendedSource{1e-3, 0.5};
  s.elements = {LensElement{0.1}};
  s.distance = 0.12;
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.sensor = {.width = 0.6e-3, .height = 0.6e-3, .pixels_x = 32, .pixels_y = 32};
  auto automatic = RenderScene(s);
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  EXPECT_EQ(automatic->diagnostics.method, Method::kWdf) << automatic->diagnostics.reason;
  EXPECT_NE(automatic->diagnostics.reason.find("FRESNEL"), std::string::npos);
  s.method = Method::kFresnel;
  auto fresnel = RenderScene(s);
  ASSERT_TRUE(fresnel.ok());
  EXPECT_LT(
      testing::RelativeL2(std::vector<double>(automatic->pixels.begin(), automatic->pixels.end()),
                          std::vector<double>(fresnel->pixels.begin(), fresnel->pixels.end())),
      1e-3);
  // 0.3 mm past a 2f-2f image the equivalent lens is steep (a 2200 x 1000
  // field to factor): AUTO prices that making against FRESNEL before it
  // makes anything (it had made it, 21 s at 0.1 mm, then taken FRESNEL).
  s.grating = Pinholes{20e-6, {{100e-6, 50e-6}, {-60e-6, 0}}};
  s.elements = {PropagateElement{0.1}, LensElement{0.05}};
  s.distance = 0.1003;
  s.sensor = {.width = 400e-6, .height = 400e-6, .pixels_x = 32, .pixels_y = 32};
  s.method = Method::kAuto;
  MemoryWdfStore store;
  auto near_image = RenderScene(s, {.store = &store});
  ASSERT_TRUE(near_image.ok()) << near_image.status();
  EXPECT_EQ(near_image->diagnostics.method, Method::kFresnel);
  EXPECT_NE(near_image->diagnostics.reason.find("predicted to cost more"), std::string::npos)
      << near_image->diagnostics.reason;
  EXPECT_EQ(store.size(), 0u);
  s.grating = CircularAperture{1e-3};
  s.source = PlaneWave{};
  s.elements = {PropagateElement{0.15}, LensElement{0.05}};
  s.distance = 0.075;  // 3f, f, 1.5f: an image
  s.method = Method::kWdf;
  const Status image = RenderScene(s).status();
  EXPECT_EQ(image.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(image.message().find("use FRESNEL"), std::string::npos) << image;
}

// Rows then columns is the 1D integral's product for a separable field, to
// rounding, through an imaging-free system (b != 0) and an image (b = 0).
TEST(Collins, A2DFieldGoesRowByRowThenColumnByColumn) {
  const double lambda = 600e-9;
  const Grid1D gx = Grid1D::Centered(200, 1e-6), gy = Grid1D::Centered(120, 1.5e-6);
  auto a = [](double x) { return std::exp(-x * x / (2 * 30e-6 * 30e-6)) * (1 + x / 80e-6); };
  auto b = [](double y) { return Complex(std::cos(y / 20e-6), std::sin(y / 35e-6)); };
  Field2D g(Grid2D{gx, gy});
  for (int iy = 0; iy < gy.n; ++iy)
    for (int ix = 0; ix < gx.n; ++ix) g.at(ix, iy) = a(gx.at(ix)) * b(gy.at(iy));
  const Grid2D sensor{Grid1D::Symmetric(41, 3e-6), Grid1D::Symmetric(31, 4e-6)};
  for (const RayMatrix& m :
       {Then(ThinLensMatrix(20e-3), FreeSpaceMatrix(15e-3)), RayMatrix{-2, 0, 0.1, -0.5}}) {
    auto two_d = PropagateCollins(g, m, lambda, sensor);
    ASSERT_TRUE(two_d.ok()) << two_d.status();
    auto fx = PropagateCollins(testing::SampleAt(gx, a), m, lambda, sensor.x);
    Field1D line_y(gy);
    for (int iy = 0; iy < gy.n; ++iy) line_y[iy] = b(gy.at(iy));
    auto fy = PropagateCollins(line_y, m, lambda, sensor.y);
    ASSERT_TRUE(fx.ok() && fy.ok());
    double worst = 0, peak = 0;
    for (int iy = 0; iy < sensor.y.n; ++iy) {
      for (int ix = 0; ix < sensor.x.n; ++ix) {
        const Complex want = fx->field[ix] * fy->field[iy];
        worst = std::max(worst, std::abs(two_d->field.at(ix, iy) - want));
        peak = std::max(peak, std::abs(want));
      }
    }
    EXPECT_LT(worst, 1e-12 * peak) << m.b;
    EXPECT_NE(two_d->sampling.form.find("rows then columns"), std::string::npos);
  }
}

// An image (b = 0, here up to the rounding of 3f, f, 1.5f: -2.8e-17 m) is
// geometric: two pinholes land inverted at half size, 1 / a^2 = 4 times as
// bright, the power through them all on the sensor and none elsewhere (the
// interpolant's periodic window had laid a ghost pinhole at (-109, 199) um
// holding a quarter more power; the grid had been sized for a chirp of
// 1e15 samples and refused).
TEST(SystemRender, AnImageIsGeometricWithoutGhosts) {
  const double f = 0.05;
  SceneDesc s;
  s.grating = Pinholes{20e-6, {{100e-6, 50e-6}, {-60e-6, 0}}};
  s.elements = {PropagateElement{3 * f}, LensElement{f}};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 1.5 * f;
  s.sensor = {
      .width = 400e-6, .height = 400e-6, .pixels_x = 100, .pixels_y = 100, .integrate = true};
  auto m = SystemMatrix(s.elements, s.distance);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->b, 0.0);
  EXPECT_NEAR(m->a, -0.5, 1e-12);
  auto r = RenderScene(s);
  ASSERT_TRUE(r.ok()) << r.status();
  const double pitch = s.sensor.width / s.sensor.pixels_x;
  double power = 0, peak = 0, stray = 0;
  for (int row = 0; row < 100; ++row) {
    for (int col = 0; col < 100; ++col) {
      const double x = (col - 49.5) * pitch, y = (49.5 - row) * pitch;
      const double v = r->pixels[static_cast<std::size_t>(row) * 100 + col];
      power += v * pitch * pitch;
      peak = std::max(peak, v);
      if (std::hypot(x + 50e-6, y + 25e-6) > 20e-6 && std::hypot(x - 30e-6, y) > 20e-6)
        stray = std::max(stray, v);
    }
  }
  const double through = 2 * kPi * 10e-6 * 10e-6;
  EXPECT_NEAR(power, through, 0.02 * through);
  EXPECT_NEAR(peak, 4.0, 0.2);
  EXPECT_LT(stray, 0.01 * peak);
}

// Near an image (here 1 mm past a 3f, f, 1.5f image: b = -2 mm) the sampled
// Collins integral repeats at the sensor every lambda |b| / pitch: the grid
// must make that period hold where the light lands, and past half of it
// the sensor is dark, not copies. With a pitch set by the pixels alone
// three pinholes had been 43x off their converged image on a 2 mm sensor,
// silently (a slit, by a line render, likewise).
TEST(SystemRender, NearAnImageTheLightIsNotCopiedOverTheSensor) {
  SceneDesc s;
  s.elements = {PropagateElement{0.15}, LensElement{0.05}};
  s.distance = 0.076;
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.method = Method::kFresnel;
  SceneDesc line = s;
  s.grating = Pinholes{60e-6, {{-150e-6, 0}, {150e-6, 0}, {150e-6, 200e-6}}};
  s.sensor = {.width = 2e-3, .height = 2e-3, .pixels_x = 32, .pixels_y = 32};
  line.grating = Slit{60e-6};
  line.sensor = {.width = 2e-3, .pixels_x = 256};
  for (SceneDesc scene : {s, line}) {
    SCOPED_TRACE(scene.sensor.pixels_y);
    auto coarse = RenderScene(scene);
    scene.sampling_factor = 4;
    auto fine = RenderScene(scene);
    ASSERT_TRUE(coarse.ok() && fine.ok()) << coarse.status() << fine.status();
    const double error =
        testing::RelativeL2(std::vector<double>(coarse->pixels.begin(), coarse->pixels.end()),
                            std::vector<double>(fine->pixels.begin(), fine->pixels.end()));
    EXPECT_LT(error, s.tolerance);
    EXPECT_TRUE(coarse->diagnostics.warnings.empty())
        << coarse->diagnostics.warnings.front().message;
  }
  // An image distance typed to 6 digits (b = -2e-8 m) is still an image,
  // not a Collins integral asking for 1.3e7 samples (as it had with the
  // anti-ghost band taken before the image test).
  s.elements = {PropagateElement{0.12}, LensElement{0.05}};
  for (const double z : {0.0857143, 0.12 * 0.05 / 0.07}) {
    s.distance = z;
    auto typed = RenderScene(s);
    ASSERT_TRUE(typed.ok()) << z << ": " << typed.status();
    EXPECT_LT(typed->diagnostics.grating_samples_x, 1000);
  }
}

// The system's estimate holds along both axes, also for a grating without a
// transposed description: pinholes 0.4 mm off axis behind a 1 mm lens are
// as far from paraxial along y as along x (along y it had been 6.1e-4 with
// no warning, against 0.095 along x).
TEST(SystemRender, TheEstimateSeesBothAxes) {
  SceneDesc s;
  s.elements = {LensElement{1e-3}};
  s.spectrum = WavelengthList{{550e-9}, {}};
  s.distance = 1e-3;
  s.sensor = {.width = 100e-6, .height = 100e-6, .pixels_x = 16, .pixels_y = 16};
  std::vector<double> estimates;
  for (const std::vector<Point2>& centres : {std::vector<Point2>{{-400e-6, 0}, {400e-6, 0}},
                                             std::vector<Point2>{{0, -400e-6}, {0, 400e-6}}}) {
    s.grating = Pinholes{20e-6, centres};
    auto r = RenderScene(s);
    ASSERT_TRUE(r.ok()) << r.status();
    estimates.push_back(r->diagnostics.estimated_error);
    EXPECT_TRUE(HasWarning(r->diagnostics.warnings, WarningCode::kNonParaxial));
  }
  EXPECT_GT(estimates[0], 0.01);
  EXPECT_NEAR(estimates[1], estimates[0], 1e-12);
}

}  // namespace
}  // namespace fringe
