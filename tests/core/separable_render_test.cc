// 2D scenes through 1D (cross-)WDF projections, against 2D FRESNEL.
#include "fringe/render/separable_render.h"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <numbers>
#include <string>
#include <tuple>

#include "fringe/wave/fresnel.h"
#include "solver_test_util.h"

namespace fringe {
namespace {

using testing::RelativeL2;

std::vector<double> FresnelImage(const Transmittance& t, const Grid2D& grid, double lambda,
                                 double z, const Grid2D& sensor) {
  auto r = PropagateFresnel(t.Sample(grid, lambda), z, lambda, sensor);
  EXPECT_TRUE(r.ok()) << r.status();
  std::vector<double> out;
  for (const Complex& v : r->field.values) out.push_back(std::norm(v));
  return out;
}

TEST(SeparableRender, RectangleIsOneTermAndMatchesFresnel) {
  const double lambda = 550e-9, w = 100e-6, h = 60e-6, z = w * w / (4 * lambda * 2);
  auto rect = MakeTransmittance(RectAperture{w, h});
  ASSERT_TRUE(rect.ok());
  const Grid2D sensor{Grid1D::Symmetric(96, 2e-6), Grid1D::Symmetric(64, 2e-6)};
  auto r = RenderSeparable(**rect, PlaneWave{}, lambda, z, sensor);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->rank, 1);
  EXPECT_EQ(r->terms, 1);
  EXPECT_GT(r->most_negative, -1e-6);
  EXPECT_LT(RelativeL2(r->intensity, FresnelImage(**rect, r->grating_grid, lambda, z, sensor)),
            1e-2);
}

TEST(SeparableRender, CircularApertureThroughLowRankTermsMatchesFresnel) {
  // Not separable: the SVD of its samples gives r terms, r (r + 1) / 2
  // cross-WDF pairs, and never a 4D array.
  const double lambda = 550e-9, d = 60e-6, z = d * d / (4 * lambda * 1.5);
  auto disk = MakeTransmittance(CircularAperture{d});
  ASSERT_TRUE(disk.ok());
  const Grid2D sensor{Grid1D::Symmetric(48, 2.5e-6), Grid1D::Symmetric(48, 2.5e-6)};
  auto r = RenderSeparable(**disk, PlaneWave{}, lambda, z, sensor, {.tolerance = 1e-3});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->rank, 3);
  EXPECT_EQ(r->terms, r->rank * (r->rank + 1) / 2);
  EXPECT_LE(r->truncation_error, 1e-3);
  EXPECT_LT(RelativeL2(r->intensity, FresnelImage(**disk, r->grating_grid, lambda, z, sensor)),
            2e-2);
}

// Each axis's pairs go by their slices (all at once) or sheared one by
// one: both agree with FRESNEL, tilted (the slices near the grating too).
TEST(SeparableRender, LowRankTermsBySlicesOrShearedMatchFresnel) {
  const double lambda = 550e-9, d = 60e-6;
  auto disk = MakeTransmittance(CircularAperture{d});
  ASSERT_TRUE(disk.ok());
  const PlaneWave tilted{0.01, -0.005};
  for (const auto& [z, width, slices] :
       {std::tuple{20e-3, 1e-3, true}, std::tuple{20e-3, 1e-3, false},
        std::tuple{0.2e-3, 80e-6, true}}) {
    SCOPED_TRACE(std::to_string(z) + (slices ? " by slices" : " sheared"));
    const Grid2D sensor{Grid1D::Symmetric(32, width / 32), Grid1D::Symmetric(24, width / 24)};
    auto r =
        RenderSeparable(**disk, tilted, lambda, z, sensor, {.tolerance = 1e-2, .slices = slices});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_GT(r->rank, 3);
    EXPECT_EQ(r->by_slices, slices);
    Field2D field = (*disk)->Sample(r->grating_grid, lambda);
    for (int iy = 0; iy < field.grid.y.n; ++iy)
      for (int ix = 0; ix < field.grid.x.n; ++ix)
        field.at(ix, iy) *= std::polar(1.0, 2 * std::numbers::pi *
                                                (field.grid.x.at(ix) * std::sin(tilted.angle_x) +
                                                 field.grid.y.at(iy) * std::sin(tilted.angle_y)) /
                                                lambda);
    auto fresnel = PropagateFresnel(field, z, lambda, sensor);
    ASSERT_TRUE(fresnel.ok()) << fresnel.status();
    std::vector<double> want;
    for (const Complex& v : fresnel->field.values) want.push_back(std::norm(v));
    EXPECT_LT(RelativeL2(r->intensity, want), 3e-2);
  }
}

// A store that keeps only bytes, as the server's disk and redis tiers do:
// every object it gives back was encoded and decoded by its codec (one
// without a codec is computed each time, as such a tier would).
class BytesOnlyStore final : public PreparedWdfStore {
 public:
  Found GetOrCompute(const std::string& key,
                     const std::function<ShearableWdf()>& compute) override {
    (void)key;
    return {std::make_shared<const ShearableWdf>(compute()), StoreTier::kComputed};
  }
  StatusOr<FoundObject> GetOrComputeObject(const std::string& key,
                                           const std::function<StatusOr<Computed>()>& compute,
                                           const ObjectCodec* codec) override {
    if (codec == nullptr) {
      FRINGE_ASSIGN_OR_RETURN(Computed c, compute());
      return FoundObject{std::move(c.object), StoreTier::kComputed};
    }
    if (auto it = bytes_.find(key); it != bytes_.end()) {
      FRINGE_ASSIGN_OR_RETURN(Computed c, codec->decode(it->second));
      return FoundObject{std::move(c.object), StoreTier::kDisk};
    }
    FRINGE_ASSIGN_OR_RETURN(Computed c, compute());
    bytes_[key] = codec->encode(c.object.get());
    return FoundObject{std::move(c.object), StoreTier::kComputed};
  }
  std::map<std::string, std::string> bytes_;
};

// Issue 17: a LOW_RANK part (its factoring and both axes' pairs, by
// their slices or sheared) goes to bytes and back, so that the disk and
// redis tiers keep it: a render from the bytes is the cold render's to the
// digit; bytes cut short are DATA_LOSS, never a wrong image.
TEST(SeparableRender, APreparedPartGoesToBytesAndBackToTheSameImage) {
  const double lambda = 550e-9, z = 20e-3;
  auto disk = MakeTransmittance(CircularAperture{60e-6});
  ASSERT_TRUE(disk.ok());
  const Grid2D sensor{Grid1D::Symmetric(32, 1e-3 / 32), Grid1D::Symmetric(24, 1e-3 / 24)};
  for (const bool slices : {true, false}) {
    SCOPED_TRACE(slices ? "by slices" : "sheared");
    BytesOnlyStore store;
    const SeparableRenderOptions options{
        .tolerance = 1e-2, .slices = slices, .store = &store, .store_key = "disk"};
    auto cold = RenderSeparable(**disk, PlaneWave{0.01, -0.005}, lambda, z, sensor, options);
    ASSERT_TRUE(cold.ok()) << cold.status();
    EXPECT_EQ(cold->by_slices, slices);
    ASSERT_EQ(store.bytes_.size(), 1u);
    auto again = RenderSeparable(**disk, PlaneWave{0.01, -0.005}, lambda, z, sensor, options);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(again->store_uses, std::vector<StoreTier>{StoreTier::kDisk});
    EXPECT_EQ(again->intensity, cold->intensity);
    EXPECT_EQ(again->rank, cold->rank);
    EXPECT_EQ(again->truncation_error, cold->truncation_error);
    EXPECT_EQ(again->bytes, cold->bytes);
    std::string& bytes = store.bytes_.begin()->second;
    bytes.resize(bytes.size() - 8);
    EXPECT_EQ(RenderSeparable(**disk, PlaneWave{0.01, -0.005}, lambda, z, sensor, options)
                  .status()
                  .code(),
              StatusCode::kDataLoss);
  }
}

TEST(SeparableRender, RefusesUnboundedGratings) {
  auto slit = MakeTransmittance(Slit{10e-6});  // unbounded along y
  ASSERT_TRUE(slit.ok());
  const Grid2D sensor{Grid1D::Symmetric(8, 1e-6), Grid1D::Symmetric(8, 1e-6)};
  EXPECT_EQ(RenderSeparable(**slit, PlaneWave{}, 500e-9, 1e-3, sensor).status().code(),
            StatusCode::kInvalidArgument);
}

// An extended source's points, shared (a distant disk: one factoring, the
// pairs summed in the frequency domain): bounded by max_bytes (a sum that
// does not fit falls back to the lighter per-walk one; nothing fits: refused
// by name), reporting what it held within the limit; and cancelled before
// the sum, or between the parts of a near source each factored on its own.
TEST(SeparableRender, AnExtendedSourceKeepsItsMemoryLimitAndStopsWhenCancelled) {
  auto disk = MakeTransmittance(CircularAperture{200e-6});
  ASSERT_TRUE(disk.ok());
  const Grid2D sensor{Grid1D::Symmetric(48, 20e-6), Grid1D::Symmetric(48, 20e-6)};
  const ExtendedSource far{1e-3, 0.5};
  auto r = RenderSeparable(**disk, far, 550e-9, 0.02, sensor, {.tolerance = 1e-3});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->source_parts, 1);
  ASSERT_GT(r->bytes, 0);
  for (const double share : {0.5, 0.01}) {
    const double limit = share * r->bytes;
    auto tight =
        RenderSeparable(**disk, far, 550e-9, 0.02, sensor, {.tolerance = 1e-3, .max_bytes = limit});
    if (tight.ok()) {
      EXPECT_LE(tight->bytes, limit) << share;
      EXPECT_LT(RelativeL2(tight->intensity, r->intensity), 1e-9) << share;
    } else {
      EXPECT_EQ(tight.status().code(), StatusCode::kResourceExhausted) << share;
      EXPECT_NE(tight.status().message().find("max-wdf-bytes"), std::string::npos) << share;
    }
    if (share == 0.01) {
      EXPECT_FALSE(tight.ok());  // not even the field fits
    }
  }
  std::atomic<bool> cancel{true};
  for (const ExtendedSource& source : {far, ExtendedSource{1e-3, 0.02}}) {
    auto stopped = RenderSeparable(**disk, source, 550e-9, 0.02, sensor,
                                   {.tolerance = 1e-3, .cancel = &cancel});
    EXPECT_EQ(stopped.status().code(), StatusCode::kCancelled) << source.distance;
  }
}

}  // namespace
}  // namespace fringe
