// The WDF at a later plane (wdf_transport.h): over directions it is the
// intensity there (the paper's Figure 3b: free space shears phase space),
// against FRESNEL on the same field, near and far; z = 0 changes nothing;
// directions are kept; bad inputs are refused.
#include "fringe/phase_space/wdf_transport.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fringe/base/relative_l2.h"
#include "fringe/phase_space/scene_wdf.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/planning/sampling.h"
#include "fringe/render/render.h"
#include "fringe/wave/propagation.h"

namespace fringe {
namespace {

Field1D Slit(double width, int n, double extent) {
  Field1D f(Grid1D::Centered(n, extent / n));
  for (int i = 0; i < n; ++i) f[i] = std::abs(f.grid.at(i)) < width / 2 ? 1.0 : 0.0;
  return BandLimitForWdf(f);
}

TEST(WdfTransport, OverDirectionsItIsTheIntensityAtThatPlane) {
  const double lambda = 550e-9, width = 60e-6;
  const Field1D f = Slit(width, 160, 1.6 * width);
  for (const double z : {0.5e-3, 3e-3, 20e-3}) {
    const double span = width + 4 * lambda * z / width;
    const Grid1D out = Grid1D::Symmetric(300, span / 300);
    // The band of directions reaching `out`, at the u pitch the shear at z
    // needs (the square WDF's is too coarse past the near field: 6.8 % off
    // at 3 mm, 62 % at 2 cm).
    auto w = WdfBand(f, ChooseWdfColumns(f.grid, z, out.first() - out.pitch / 2,
                                         out.last() + out.pitch / 2, lambda, lambda, 0, 0, false));
    ASSERT_TRUE(w.ok()) << w.status();
    auto wz = FreeSpaceWdf(*w, lambda, z, out, false, 1e9, 1);
    ASSERT_TRUE(wz.ok()) << wz.status();
    EXPECT_EQ(wz->u.n, w->u.n);
    const std::vector<double> marginal = wz->IntegrateOverU();
    auto fresnel = Propagate(Method::kFresnel, f, z, lambda, out);
    ASSERT_TRUE(fresnel.ok()) << fresnel.status();
    std::vector<double> intensity;
    for (const Complex& v : fresnel->field.values) intensity.push_back(std::norm(v));
    EXPECT_LT(RelativeL2(marginal, intensity), 1e-6) << z;  // measured 1e-10 to 3e-9
  }
}

TEST(WdfTransport, AtZeroItIsTheWdfAndItKeepsDirections) {
  const Field1D f = Slit(40e-6, 96, 64e-6);
  const PhaseSpace2D w = Wdf(f);
  auto same = FreeSpaceWdf(w, 550e-9, 0, w.x, true, 1e9, 1);
  ASSERT_TRUE(same.ok());
  double worst = 0, peak = 0;
  for (std::size_t i = 0; i < w.values.size(); ++i) {
    worst = std::max(worst, std::abs(same->values[i] - w.values[i]));
    peak = std::max(peak, std::abs(w.values[i]));
  }
  EXPECT_LT(worst, 1e-9 * peak);
  // Free space keeps each direction's power: the frequency marginal over a
  // wide enough plane is unchanged.
  auto far = FreeSpaceWdf(w, 550e-9, 2e-3, Grid1D::Symmetric(2000, 0.5e-6), false, 1e9, 1);
  ASSERT_TRUE(far.ok());
  EXPECT_LT(RelativeL2(far->IntegrateOverX(), w.IntegrateOverX()), 1e-3);
}

TEST(WdfTransport, RefusesBadInputsNamingThem) {
  const PhaseSpace2D w = Wdf(Slit(40e-6, 32, 64e-6));
  EXPECT_NE(FreeSpaceWdf(w, 0, 1e-3, w.x, false, 1e9).status().message().find("wavelength"),
            std::string::npos);
  EXPECT_NE(FreeSpaceWdf(w, 5e-7, -1, w.x, false, 1e9).status().message().find("distance"),
            std::string::npos);
  auto big = FreeSpaceWdf(w, 5e-7, 1e-3, w.x, false, 100);
  EXPECT_EQ(big.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(big.status().message().find("max-wdf-bytes"), std::string::npos);
}

// A scene's WDF at its sensor (ComputeWdf's atSensor): x at the sensor's
// pixels, and over directions the scene's render there.
TEST(WdfTransport, AScenesWdfAtItsSensorIntegratesToItsRender) {
  SceneDesc s;
  s.grating = DoubleSlit{20e-6, 60e-6};
  s.distance = 0.01;
  s.sensor = {.width = 0.8e-3, .pixels_x = 160};
  s.spectrum = WavelengthList{{550e-9}, {}};
  auto w = ComputeSceneWdf(s, 0, {}, true);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_TRUE(w->at_sensor);
  ASSERT_EQ(w->wdf.x.n, 160);
  EXPECT_NEAR(w->wdf.x.pitch, 0.8e-3 / 160, 1e-15);
  s.method = Method::kAngularSpectrum;
  auto render = RenderScene(s);
  ASSERT_TRUE(render.ok()) << render.status();
  const std::vector<double> marginal = w->wdf.IntegrateOverU();
  const std::vector<double> row(render->pixels.begin(), render->pixels.begin() + 160);
  EXPECT_LT(RelativeL2(marginal, row), 5e-3);
}

// Behind a lens (the paper's Figure 3c), at its focus: over directions the
// WDF is the render there (FRESNEL, pixel averages), and a ray at x' in
// direction lambda u came from the grating's x = x' - f lambda u (the lens
// turns phase space: theta' = (x' - x) / f): traced back so, W's mass lies
// on the two slits (within a slit's width of their centres; a wrong sign or
// scale of u spreads it over the millimetre).
TEST(WdfTransport, BehindALensTheWdfIsTheGratingTurned) {
  const double f = 0.05, lambda = 550e-9, w = 20e-6, d = 60e-6;
  SceneDesc s;
  s.grating = DoubleSlit{w, d};
  s.elements = {LensElement{f}};
  s.distance = f;
  s.sensor = {.width = 1e-3, .pixels_x = 200};
  s.spectrum = WavelengthList{{lambda}, {}};
  auto wdf = ComputeSceneWdf(s, 0, {}, true);
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  EXPECT_TRUE(wdf->at_sensor);
  ASSERT_EQ(wdf->wdf.x.n, 200);
  SceneDesc averaged = s;
  averaged.sensor.integrate = true;
  averaged.method = Method::kFresnel;
  auto render = RenderScene(averaged);
  ASSERT_TRUE(render.ok()) << render.status();
  const std::vector<double> row(render->pixels.begin(), render->pixels.begin() + 200);
  EXPECT_LT(RelativeL2(wdf->wdf.IntegrateOverU(), row), 0.02);
  // Where the rays came from: W's mass by x = x' - f lambda u.
  double total = 0, slits = 0;
  for (int i = 0; i < wdf->wdf.x.n; ++i) {
    for (int k = 0; k < wdf->wdf.u.n; ++k) {
      const double x = wdf->wdf.x.at(i) - lambda * f * wdf->wdf.u.at(k);
      total += wdf->wdf.at(i, k);
      if (std::abs(std::abs(x) - d / 2) <= w) slits += wdf->wdf.at(i, k);
    }
  }
  EXPECT_GT(slits / total, 0.85);  // 0.905 measured (the sensor cuts the slits' side lobes)
  // Under a point source as well (the check of the directions had read the
  // 1D grating's unbounded height: NaN, refused).
  SceneDesc point = s;
  point.source = PointSource{0, 0, 0.1};
  EXPECT_TRUE(ComputeSceneWdf(point, 0, {}, true).ok());
  // Pixels too coarse for the directions that reach them: refused, by name.
  s.sensor.pixels_x = 20;
  const Status coarse = ComputeSceneWdf(s, 0, {}, true).status();
  EXPECT_EQ(coarse.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(coarse.message().find("sensor.pixelsX"), std::string::npos) << coarse;
}

}  // namespace
}  // namespace fringe
