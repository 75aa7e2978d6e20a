// Issue 17: a scene's 4D WDF W(x, y, u, v) just after the grating, the
// paper's Figure 7. Tested by its marginals (over (u, v) it is the field's
// intensity at each sample, |t u|^2; under an extended source, its points'
// intensities weighed), by the product of the axes' 1D WDFs for a separable
// field, and by its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fringe/base/bytes.h"
#include "fringe/phase_space/scene_wdf.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/render/render.h"
#include "fringe/scene/illumination.h"
#include "fringe/scene/transmittance.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

SceneDesc Scene(GratingDesc g, SourceDesc source) {
  SceneDesc s;
  s.grating = std::move(g);
  s.source = std::move(source);
  s.distance = 0.05;
  s.sensor = {.width = 1e-3, .height = 1e-3, .pixels_x = 16, .pixels_y = 16};
  s.spectrum = WavelengthList{{550e-9}, {}};
  return s;
}

// sum over (u, v) of W du dv at each (x, y), against |field|^2 there.
double WorstMarginalError(const PhaseSpace4D& w, const Field2D& field) {
  double worst = 0, peak = 0;
  for (const Complex& v : field.values) peak = std::max(peak, std::norm(v));
  for (int iy = 0; iy < w.xy.y.n; ++iy) {
    for (int ix = 0; ix < w.xy.x.n; ++ix) {
      double sum = 0;
      for (int kv = 0; kv < w.uv.y.n; ++kv)
        for (int ku = 0; ku < w.uv.x.n; ++ku) sum += w.at(ix, iy, ku, kv);
      sum *= w.uv.x.pitch * w.uv.y.pitch;
      worst = std::max(worst, std::abs(sum - std::norm(field.at(ix, iy))) / peak);
    }
  }
  return worst;
}

TEST(SceneWdf4D, OverDirectionsItIsTheFieldsIntensityUnderEachSource) {
  const GratingDesc disk = CircularAperture{120e-6};
  auto t = MakeTransmittance(disk);
  ASSERT_TRUE(t.ok());
  for (const SourceDesc& source : std::vector<SourceDesc>{
           PlaneWave{0.002, -0.001}, PointSource{20e-6, 0, 0.02}, RotatingBeam{40e-6, 0}}) {
    auto w = ComputeSceneWdf4D(Scene(disk, source), 24, 20);
    ASSERT_TRUE(w.ok()) << w.status();
    EXPECT_EQ(w->wdf.xy.x.n, 24);
    EXPECT_EQ(w->wdf.xy.y.n, 20);
    EXPECT_NEAR(w->wdf.xy.x.extent(), 120e-6, 1e-12);  // over the grating's bounds
    Field2D field = (*t)->Sample(w->wdf.xy, 550e-9);
    const Field2D u = IncidentField(source, 550e-9, w->wdf.xy);
    for (std::size_t i = 0; i < field.values.size(); ++i) field.values[i] *= u.values[i];
    // (Single precision: a sum of 24 x 20 floats.)
    EXPECT_LT(WorstMarginalError(w->wdf, field), 1e-6) << source.index();
  }
}

TEST(SceneWdf4D, AnExtendedSourceWeighsItsPointsWdfs) {
  // A disk 2 mm wide at 0.2 m: its points' waves differ in tilt, not in
  // intensity on a 0.1 mm square, so over directions the sum is |t|^2.
  auto w = ComputeSceneWdf4D(Scene(RectAperture{100e-6, 60e-6}, ExtendedSource{2e-3, 0.2}), 16, 16);
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_GT(w->source_parts, 1);
  auto t = MakeTransmittance(RectAperture{100e-6, 60e-6});
  ASSERT_TRUE(t.ok());
  const Field2D field = (*t)->Sample(w->wdf.xy, 550e-9);
  EXPECT_LT(WorstMarginalError(w->wdf, field), 1e-6);
  // Partial coherence spreads the directions: the on-axis (u, v) = 0 value
  // at the centre is below the coherent one's.
  auto coherent = ComputeSceneWdf4D(Scene(RectAperture{100e-6, 60e-6}, PlaneWave{}), 16, 16);
  ASSERT_TRUE(coherent.ok());
  const int cu = w->wdf.uv.x.n / 2, cv = w->wdf.uv.y.n / 2;
  EXPECT_LT(w->wdf.at(8, 8, cu, cv), coherent->wdf.at(8, 8, cu, cv));
}

TEST(SceneWdf4D, ASeparableFieldIsTheProductOfItsAxesWdfs) {
  auto w = ComputeSceneWdf4D(Scene(RectAperture{80e-6, 50e-6}, PlaneWave{0.003, 0}), 20, 12);
  ASSERT_TRUE(w.ok()) << w.status();
  auto t = MakeTransmittance(RectAperture{80e-6, 50e-6});
  ASSERT_TRUE(t.ok());
  const Field2D field = (*t)->Sample(w->wdf.xy, 550e-9);
  const Field2D u = IncidentField(PlaneWave{0.003, 0}, 550e-9, w->wdf.xy);
  Field1D fx(w->wdf.xy.x), fy(w->wdf.xy.y);
  // The field is a(x) b(y): a = its row through the middle, b = its column over a's value there.
  const int mx = w->wdf.xy.x.n / 2, my = w->wdf.xy.y.n / 2;
  for (int ix = 0; ix < fx.grid.n; ++ix) fx[ix] = field.at(ix, my) * u.at(ix, my);
  for (int iy = 0; iy < fy.grid.n; ++iy)
    fy[iy] = field.at(mx, iy) * u.at(mx, iy) / (field.at(mx, my) * u.at(mx, my));
  const PhaseSpace2D wx = Wdf(fx), wy = Wdf(fy);
  ASSERT_EQ(wx.u.n, w->wdf.uv.x.n);
  ASSERT_EQ(wy.u.n, w->wdf.uv.y.n);
  double worst = 0, peak = 0;
  for (int iy = 0; iy < fy.grid.n; ++iy)
    for (int ix = 0; ix < fx.grid.n; ++ix)
      for (int kv = 0; kv < wy.u.n; ++kv)
        for (int ku = 0; ku < wx.u.n; ++ku) {
          const double product = wx.at(ix, ku) * wy.at(iy, kv);
          worst = std::max(worst, std::abs(w->wdf.at(ix, iy, ku, kv) - product));
          peak = std::max(peak, std::abs(product));
        }
  EXPECT_LT(worst, 1.2e-7 * peak);  // single precision
}

// At the sensor (the paper's Figure 3b in 4D): over (u, v) it is the
// intensity ANGULAR_SPECTRUM gives there, cell by cell (within what a
// cell's mean field loses against its mean intensity; the grating plane's
// is 100 % off). Cells too coarse for the directions that reach them are
// refused (they would fold), naming the samples needed.
TEST(SceneWdf4D, AtTheSensorItIsPhaseSpaceAfterFreeSpace) {
  SceneDesc s = Scene(CircularAperture{120e-6}, PlaneWave{0.0003, 0});
  s.distance = 0.5;
  s.sensor.width = s.sensor.height = 1.2e-3;
  auto w = ComputeSceneWdf4D(s, 16, 16, {}, true);
  ASSERT_TRUE(w.ok()) << w.status();
  const PhaseSpace4D& wdf = w->wdf;
  EXPECT_NEAR(wdf.xy.x.extent(), s.sensor.width, 1e-12);  // over the sensor
  // The marginal against the sensor's pixel averages (16 x 16, each the
  // mean intensity where the WDF's cell holds the mean field).
  SceneDesc averaged = s;
  averaged.method = Method::kAngularSpectrum;
  averaged.sensor.integrate = true;
  auto render = RenderScene(averaged);
  ASSERT_TRUE(render.ok()) << render.status();
  std::vector<double> marginal, reference;
  for (int iy = 0; iy < wdf.xy.y.n; ++iy) {
    for (int ix = 0; ix < wdf.xy.x.n; ++ix) {
      double sum = 0;
      for (int kv = 0; kv < wdf.uv.y.n; ++kv) {
        for (int ku = 0; ku < wdf.uv.x.n; ++ku) sum += wdf.at(ix, iy, ku, kv);
      }
      marginal.push_back(sum * wdf.uv.x.pitch * wdf.uv.y.pitch);
      // The render's rows run from the top (+y) down.
      reference.push_back(
          render->pixels[static_cast<std::size_t>(wdf.xy.y.n - 1 - iy) * wdf.xy.x.n + ix]);
    }
  }
  EXPECT_LT(testing::RelativeL2(marginal, reference), 0.08);
  auto grating = ComputeSceneWdf4D(s, 16, 16);
  ASSERT_TRUE(grating.ok());
  EXPECT_GT(std::abs(grating->wdf.xy.x.extent() - wdf.xy.x.extent()), 1e-3);
  SceneDesc near = s;
  near.distance = 0.05;
  auto coarse = ComputeSceneWdf4D(near, 16, 16, {}, true);
  EXPECT_EQ(coarse.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(coarse.status().message().find("use at least"), std::string::npos) << coarse.status();
}

// The mean of (lambda u)^2 + (lambda v)^2 over W, and sum W du dv per cell
// (rows from the top, as a render's).
struct Moments {
  double spread = 0;
  std::vector<double> marginal;
};
Moments MomentsOf(const PhaseSpace4D& w, double lambda) {
  Moments m;
  double total = 0, second = 0;
  m.marginal.assign(static_cast<std::size_t>(w.xy.size()), 0.0);
  for (int iy = 0; iy < w.xy.y.n; ++iy) {
    for (int ix = 0; ix < w.xy.x.n; ++ix) {
      double sum = 0;
      for (int kv = 0; kv < w.uv.y.n; ++kv) {
        for (int ku = 0; ku < w.uv.x.n; ++ku) {
          const double v = w.at(ix, iy, ku, kv), su = lambda * w.uv.x.at(ku),
                       sv = lambda * w.uv.y.at(kv);
          sum += v;
          second += v * (su * su + sv * sv);
        }
      }
      total += sum;
      m.marginal[static_cast<std::size_t>(w.xy.y.n - 1 - iy) * w.xy.x.n + ix] =
          sum * w.uv.x.pitch * w.uv.y.pitch;
    }
  }
  m.spread = second / total;
  return m;
}

// Behind a lens (the paper's Figure 3c): at its focus a 1 mm disk's light
// is the Airy pattern over x (the marginal against FRESNEL's pixel averages)
// and comes from every point of the aperture (over u, a disk of radius R / f:
// mean sine^2 R^2 / (2 f^2) over both axes: 0.93 of it measured), where
// without the lens only the rim's edge wave comes at such angles (0.35).
TEST(SceneWdf4D, BehindALensItIsPhaseSpaceTurned) {
  const double f = 0.1, radius = 0.5e-3;
  SceneDesc s = Scene(CircularAperture{2 * radius}, PlaneWave{});
  s.elements = {LensElement{f}};
  s.distance = f;
  s.sensor.width = s.sensor.height = 300e-6;
  auto w = ComputeSceneWdf4D(s, 16, 16, {}, true);
  ASSERT_TRUE(w.ok()) << w.status();
  const Moments lens = MomentsOf(w->wdf, w->wavelength);
  SceneDesc averaged = s;
  averaged.sensor.integrate = true;
  averaged.method = Method::kFresnel;
  auto render = RenderScene(averaged);
  ASSERT_TRUE(render.ok()) << render.status();
  EXPECT_LT(testing::RelativeL2(lens.marginal,
                                std::vector<double>(render->pixels.begin(), render->pixels.end())),
            0.08);
  const double want = radius * radius / (2 * f * f);
  EXPECT_NEAR(lens.spread, want, 0.25 * want);
  SceneDesc free = s;
  free.elements.clear();
  auto straight = ComputeSceneWdf4D(free, 16, 16, {}, true);
  ASSERT_TRUE(straight.ok()) << straight.status();
  EXPECT_LT(MomentsOf(straight->wdf, w->wavelength).spread, 0.5 * want);
}

// What the cache keeps (issue 17: the 4D WDF in the memory, disk and redis
// tiers): its bytes give back the same array and axes; bytes cut short,
// with one more, or of another kind are DATA_LOSS, never a wrong WDF.
// Through a store a scene asked before is found, and another distance at
// the sensor is another entry.
TEST(SceneWdf4D, ItsBytesGiveItBackAndAStoreKeepsIt) {
  const SceneDesc s = Scene(CircularAperture{.diameter = 100e-6}, PointSource{.distance = 0.1});
  auto w = ComputeSceneWdf4D(s, 10, 8);
  ASSERT_TRUE(w.ok()) << w.status().message();
  const std::string bytes = w->Serialize();
  auto back = SceneWdf4D::Deserialize(bytes);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->wdf.xy, w->wdf.xy);
  EXPECT_EQ(back->wdf.uv, w->wdf.uv);
  EXPECT_EQ(back->wdf.values, w->wdf.values);
  EXPECT_EQ(back->wavelength, w->wavelength);
  EXPECT_EQ(back->source_parts, w->source_parts);
  // (Axes of 65536 samples: their product wraps to 0 in 64 bits, and an
  // empty array had been taken for one.)
  ByteWriter huge("FRWDF4D1");
  huge.Put(550e-9);
  huge.Put(std::int32_t{1});
  for (int axis = 0; axis < 4; ++axis) huge.PutGrid(Grid1D::Centered(65536, 1e-6));
  huge.PutVector(std::vector<float>());
  for (const std::string& bad : {bytes.substr(0, bytes.size() - 4), bytes + "x",
                                 "FRSWDF01" + bytes.substr(8), std::string("FRWD"), huge.Take()}) {
    EXPECT_EQ(SceneWdf4D::Deserialize(bad).status().code(), StatusCode::kDataLoss);
  }

  MemoryWdfStore store;
  SceneDesc far = Scene(CircularAperture{120e-6}, PlaneWave{});
  far.distance = 0.5;
  far.sensor.width = far.sensor.height = 1.2e-3;
  auto a = FindOrComputeSceneWdf4D(far, 16, 16, {}, true, &store);
  ASSERT_TRUE(a.ok()) << a.status();
  auto b = FindOrComputeSceneWdf4D(far, 16, 16, {}, true, &store);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(a->tier, StoreTier::kComputed);
  EXPECT_EQ(b->tier, StoreTier::kMemory);
  EXPECT_EQ(a->wdf.get(), b->wdf.get());
  SceneDesc farther = far;
  farther.distance = 0.6;
  auto c = FindOrComputeSceneWdf4D(farther, 16, 16, {}, true, &store);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->tier, StoreTier::kComputed);
  EXPECT_NE(c->wdf->wdf.values, a->wdf->wdf.values);
  // At the grating the distance does not matter: one entry.
  auto d = FindOrComputeSceneWdf4D(far, 10, 8, {}, false, &store);
  auto e = FindOrComputeSceneWdf4D(farther, 10, 8, {}, false, &store);
  ASSERT_TRUE(d.ok() && e.ok());
  EXPECT_EQ(e->tier, StoreTier::kMemory);
  EXPECT_EQ(store.size(), 3u);
  // The default counts (0) are the same entry as 24 x 24.
  ASSERT_TRUE(FindOrComputeSceneWdf4D(far, 0, 0, {}, false, &store).ok());
  auto defaults = FindOrComputeSceneWdf4D(far, 24, 24, {}, false, &store);
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->tier, StoreTier::kMemory);
  EXPECT_EQ(store.size(), 4u);
  // An invalid scene is refused before anything is kept.
  SceneDesc bad = s;
  bad.spectrum = Band{.min = 400e-9, .max = 700e-9, .count = 0};
  EXPECT_EQ(FindOrComputeSceneWdf4D(bad, 10, 8, {}, false, &store).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(store.size(), 4u);
}

TEST(SceneWdf4D, RefusesWhatItCannotHoldNamingTheField) {
  const SceneDesc disk = Scene(CircularAperture{100e-6}, PlaneWave{});
  auto many = ComputeSceneWdf4D(disk, 129, 0);
  EXPECT_EQ(many.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(many.status().message().find("samples must be 0..128"), std::string::npos);
  auto negative = ComputeSceneWdf4D(disk, 8, -1);
  EXPECT_NE(negative.status().message().find("samplesY"), std::string::npos);
  auto big = ComputeSceneWdf4D(disk, 64, 64, {.max_wdf_bytes = 1 << 20});
  EXPECT_EQ(big.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(big.status().message().find("max-wdf-bytes"), std::string::npos);
  auto slit = ComputeSceneWdf4D(Scene(Slit{50e-6}, PlaneWave{}), 8, 8);
  EXPECT_EQ(slit.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(slit.status().message().find("height"), std::string::npos);
}

}  // namespace
}  // namespace fringe
