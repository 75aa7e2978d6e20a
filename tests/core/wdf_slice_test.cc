// The paraxial projection of a WDF by the projection-slice theorem
// (wdf_slice.h): one table of the field's ambiguity function serves every
// wavelength, each a line through it. Paraxially the projection is the
// Fresnel intensity |U|^2 of the same band-limited field, so FRESNEL is the
// reference, to the table's interpolation (1e-4 here).
#include "fringe/phase_space/wdf_slice.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fringe/base/bytes.h"
#include "fringe/base/relative_l2.h"
#include "fringe/phase_space/wdf.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/render/line_render.h"
#include "fringe/wave/fresnel.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

// Two unequal slits off the centre: a mirrored or shifted pattern fails.
Field1D TwoUnequalSlits(int n, double width) {
  Field1D f(Grid1D::Symmetric(n, width / n));
  for (int k = 0; k < n; ++k) {
    const double x = f.grid.at(k);
    f[k] = (x > -0.35 * width && x < -0.2 * width) || (x > 0.05 * width && x < 0.35 * width) ? 1.0
                                                                                             : 0.0;
  }
  return BandLimitForWdf(f);
}

void ExpectFresnelsIntensity(const Field1D& f, double z, const Grid1D& sensor,
                             const std::vector<double>& tilts) {
  auto slices = AmbiguitySlices::Prepare(f, 400e-9 * z, 700e-9 * z, z * tilts.front(),
                                         z * tilts.back(), sensor, 1e9);
  ASSERT_TRUE(slices.ok()) << slices.status();
  for (const double lambda : {400e-9, 530e-9, 700e-9}) {
    for (const double tilt : tilts) {
      Field1D g = f;
      for (int k = 0; k < g.grid.n; ++k)
        g[k] *= std::polar(1.0, 2 * std::numbers::pi * g.grid.at(k) * tilt / lambda);
      auto fresnel = PropagateFresnel(g, z, lambda, sensor);
      ASSERT_TRUE(fresnel.ok());
      std::vector<double> want;
      for (const Complex& v : fresnel->field.values) want.push_back(std::norm(v));
      const std::vector<double> got = slices->Project(lambda * z, z * tilt);
      EXPECT_LT(RelativeL2(got, want), 1e-4) << lambda << " " << tilt;
      EXPECT_GT(MostNegative(got), -1e-6);
    }
  }
}

TEST(WdfSlice, EveryWavelengthAndTiltIsFresnelsIntensity) {
  const Field1D f = TwoUnequalSlits(160, 100e-6);
  // A sensor 20x wider than where the light lands: no copy of the pattern
  // (the table's period) reaches it.
  for (const double width : {3.2e-3, 60e-3}) {
    SCOPED_TRACE(width);
    ExpectFresnelsIntensity(f, 20e-3, Grid1D::Symmetric(800, width / 800), {-0.01, 0.0, 0.01});
  }
  // The near field (0.2 mm, Fresnel number 12-22): the rows stop at W's x
  // band 1 / (2 dx), before the lags leave the grating.
  SCOPED_TRACE("near field");
  ExpectFresnelsIntensity(f, 0.2e-3, Grid1D::Symmetric(300, 0.3e-3 / 300), {-0.01, 0.0});
}

// Every pair's cross-WDF projection at one lambda z is U_r(x) U_s*(x), the
// product of the factors' Fresnel fields (what a low-rank transmittance's
// terms sum to), in the far and the near field, tilted.
TEST(WdfSlice, EveryPairsProjectionIsTheProductOfItsFresnelFields) {
  const int n = 160;
  const double width = 100e-6, lambda = 550e-9, tilt = 0.01;
  std::vector<Field1D> factors;
  for (int r = 0; r < 3; ++r) {  // a slit, a ramped tilted one, a chirped one
    Field1D f(Grid1D::Symmetric(n, width / n));
    for (int k = 0; k < n; ++k) {
      const double x = f.grid.at(k) / width;
      f[k] = std::abs(x) < 0.4
                 ? std::polar(1.0 + 0.5 * r * x, 3.0 * r * x + (r == 2 ? 40 * x * x : 0))
                 : Complex(0);
    }
    factors.push_back(BandLimitForWdf(f));
  }
  for (const double z : {20e-3, 2e-3}) {
    SCOPED_TRACE(z);
    const Grid1D sensor = Grid1D::Symmetric(256, (z > 5e-3 ? 3e-3 : 0.4e-3) / 256);
    auto pairs = ProjectPairsBySlices(factors, lambda * z, z * tilt, sensor, 1e9);
    ASSERT_TRUE(pairs.ok()) << pairs.status();
    ASSERT_EQ(pairs->size(), 6u);
    std::vector<Field1D> fields;
    for (Field1D f : factors) {
      for (int k = 0; k < f.grid.n; ++k)
        f[k] *= std::polar(1.0, 2 * std::numbers::pi * f.grid.at(k) * tilt / lambda);
      auto u = PropagateFresnel(f, z, lambda, sensor);
      ASSERT_TRUE(u.ok());
      fields.push_back(u->field);
    }
    std::size_t c = 0;
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t s = r; s < 3; ++s, ++c) {
        double error = 0, norm = 0;
        for (int q = 0; q < sensor.n; ++q) {
          const Complex want = fields[r][q] * std::conj(fields[s][q]);
          error += std::norm((*pairs)[c][q] - want);
          norm += std::norm(want);
        }
        EXPECT_LT(std::sqrt(error / norm), 1e-4) << r << " " << s;
      }
    }
  }
  EXPECT_EQ(ProjectPairsBySlices({}, 1e-8, 0, Grid1D::Symmetric(8, 1e-6), 1e9).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ProjectPairsBySlices(factors, 1e-8, 0, Grid1D::Symmetric(8, 1e-6), 100).status().code(),
            StatusCode::kResourceExhausted);
}

// What the cache tiers keep of a part's slices: its bytes give back the
// same projections at every walk (the chirp-z made again); bytes cut short,
// or claiming sizes their data does not hold (no pairs and a huge top, a
// sensor of 2^20 pixels), are DATA_LOSS before anything is allocated.
TEST(WdfSlice, ItsBytesGiveBackTheSameProjections) {
  const int n = 120;
  std::vector<Field1D> factors;
  for (int r = 0; r < 2; ++r) {
    Field1D f(Grid1D::Symmetric(n, 100e-6 / n));
    for (int k = 0; k < n; ++k)
      f[k] = std::abs(f.grid.at(k)) < 35e-6 ? std::polar(1.0, 2.0 * r * k / n) : Complex(0);
    factors.push_back(BandLimitForWdf(f));
  }
  const Grid1D sensor = Grid1D::Symmetric(64, 1e-3 / 64);
  auto slices = PairSlices::Prepare(factors, 550e-9 * 0.01, -2e-5, 2e-5, sensor, 1e9);
  ASSERT_TRUE(slices.ok()) << slices.status();
  const std::string bytes = slices->Serialize();
  auto back = PairSlices::Deserialize(bytes);
  ASSERT_TRUE(back.ok()) << back.status();
  for (const double walk : {-2e-5, 0.0, 1.3e-5}) {
    const std::vector<Field1D> a = slices->Project(walk), b = back->Project(walk);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t c = 0; c < a.size(); ++c) EXPECT_EQ(a[c].values, b[c].values) << c;
  }
  EXPECT_EQ(PairSlices::Deserialize(bytes.substr(0, bytes.size() - 1)).status().code(),
            StatusCode::kDataLoss);
  auto crafted = [](int sensor_n, std::int32_t top, std::int32_t pairs) {
    ByteWriter w("FRPSLC01");
    w.PutGrid(Grid1D::Symmetric(sensor_n, 1e-6));
    w.Put(1.0);
    w.Put(top);
    w.Put(pairs);
    w.PutVector(std::vector<Complex>(static_cast<std::size_t>(2 * std::max(0, top) + 1) *
                                     static_cast<std::size_t>(std::max(0, pairs))));
    return w.Take();
  };
  EXPECT_TRUE(PairSlices::Deserialize(crafted(8, 2, 1)).ok());
  EXPECT_EQ(PairSlices::Deserialize(crafted(8, 100000000, 0)).status().code(),
            StatusCode::kDataLoss);
  EXPECT_EQ(PairSlices::Deserialize(crafted(1 << 20, 2, 1)).status().code(), StatusCode::kDataLoss);
}

TEST(WdfSlice, RefusesWhatItCannotServe) {
  const Field1D f = TwoUnequalSlits(64, 100e-6);
  const Grid1D sensor = Grid1D::Symmetric(100, 1e-5);
  EXPECT_EQ(AmbiguitySlices::Prepare(f, 0, 1e-8, 0, 0, sensor, 1e9).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(AmbiguitySlices::Prepare(Field1D(Grid1D{1, 1e-6, 0}), 1e-8, 1e-8, 0, 0, sensor, 1e9)
                .status()
                .code(),
            StatusCode::kInvalidArgument);
  const Status over = AmbiguitySlices::Prepare(f, 1e-8, 1e-8, 0, 0, sensor, 1e4).status();
  EXPECT_EQ(over.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(over.message().find("max-wdf-bytes"), std::string::npos) << over;
}

// A WDF render of white light on a grating takes the slices (one table for
// 30 wavelengths) and its sum meets the tolerance against ANGULAR_SPECTRUM.
// Where each wavelength's plane is output, the planes' paraxial landing
// error (0.8-2.4 % here) sends it back to the exact shear; a single
// wavelength keeps the shear too (its prepared WDF is what the cache holds).
TEST(WdfSlice, AWhiteLightWdfRenderTakesTheSlicesAndMeetsTheTolerance) {
  LineScene scene{.grating = AmplitudeGrating{.period = 10e-6, .width = 100e-6},
                  .distance = 20e-3,
                  .sensor = Grid1D::Symmetric(400, 3.2e-3 / 400),
                  .method = Method::kWdf};
  scene.spectrum = *MakeSpectrum(Band{400e-9, 700e-9, 30});
  scene.sum_is_output = true;
  MemoryWdfStore store;
  auto wdf = RenderLine(scene, {.store = &store});
  ASSERT_TRUE(wdf.ok()) << wdf.status();
  EXPECT_NE(wdf->choice.reason.find("projection-slice"), std::string::npos) << wdf->choice.reason;
  // Made per render, not cached: nothing is held.
  EXPECT_EQ(store.size(), 0u);
  // Where the shear's band (about 24 MB) is over max-wdf-bytes, the slices'
  // table (0.2 MB) still serves: not made in blocks of rows, not refused.
  auto small = RenderLine(scene, {.max_wdf_bytes = 2 << 20});
  ASSERT_TRUE(small.ok()) << small.status();
  EXPECT_NE(small->choice.reason.find("projection-slice"), std::string::npos)
      << small->choice.reason;
  EXPECT_EQ(small->wdf_rows_per_block, 0);
  EXPECT_EQ(small->intensity, wdf->intensity);
  EXPECT_LE(wdf->choice.estimated_error, scene.tolerance);
  scene.method = Method::kAngularSpectrum;
  auto exact = RenderLine(scene);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_LT(RelativeL2(wdf->intensity, exact->intensity), scene.tolerance);
  EXPECT_GT(wdf->most_negative, -1e-6);

  scene.method = Method::kWdf;
  scene.sum_is_output = false;
  auto planes = RenderLine(scene);
  ASSERT_TRUE(planes.ok()) << planes.status();
  EXPECT_EQ(planes->choice.reason.find("projection-slice"), std::string::npos)
      << planes->choice.reason;
  for (std::size_t i = 0; i < planes->spectral.size(); i += 7) {
    EXPECT_LT(RelativeL2(planes->spectral[i], exact->spectral[i]), scene.tolerance) << i;
  }

  scene.spectrum = *MakeSpectrum(WavelengthList{{550e-9}, {}});
  auto one = RenderLine(scene);
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_EQ(one->choice.reason.find("projection-slice"), std::string::npos) << one->choice.reason;
}

}  // namespace
}  // namespace fringe
