#include "fringe/scene/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace fringe {
namespace {

LinearRGB WhiteOf(const Spectrum& s) {
  auto w = ColourWeights(s);
  EXPECT_TRUE(w.ok()) << w.status();
  XYZ c;
  for (const XYZ& v : *w) {  // unit intensity at every wavelength
    c.x += v.x;
    c.y += v.y;
    c.z += v.z;
  }
  EXPECT_NEAR(c.y, 1.0, 1e-12);
  return LinearSrgbFromXyz(c);
}

TEST(Spectrum, DefaultIsOneWavelengthAt550nm) {
  const Spectrum s = DefaultSpectrum();
  ASSERT_EQ(s.size(), 1);
  EXPECT_DOUBLE_EQ(s.wavelengths[0], 550e-9);
  EXPECT_DOUBLE_EQ(s.weights[0], 1.0);
}

TEST(Spectrum, BandIsFlatAtBinMidpoints) {
  auto s = MakeSpectrum(Band{400e-9, 700e-9, 3});
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->wavelengths[0], 450e-9, 1e-18);
  EXPECT_NEAR(s->wavelengths[2], 650e-9, 1e-18);
  for (double w : s->weights) EXPECT_NEAR(w, 1.0 / 3, 1e-15);
}

TEST(Spectrum, ListSortsAndNormalisesWeights) {
  auto s = MakeSpectrum(WavelengthList{{650e-9, 450e-9}, {3, 1}});
  ASSERT_TRUE(s.ok());
  EXPECT_DOUBLE_EQ(s->wavelengths[0], 450e-9);
  EXPECT_DOUBLE_EQ(s->weights[0], 0.25);
  EXPECT_DOUBLE_EQ(s->weights[1], 0.75);
}

TEST(Spectrum, ThirtyD65WavelengthsRenderNearlyWhite) {
  // The paper's 30 wavelengths over the visible band: the unobstructed D65
  // illuminant comes out white to about 1 % (the 1 nm integral: 1e-3).
  auto s = MakeSpectrum(Illuminant{IlluminantName::kD65, 380e-9, 780e-9, 30});
  ASSERT_TRUE(s.ok());
  const LinearRGB rgb = WhiteOf(*s);
  EXPECT_NEAR(rgb.r, 1.0, 1e-2);
  EXPECT_NEAR(rgb.g, 1.0, 1e-2);
  EXPECT_NEAR(rgb.b, 1.0, 1e-2);
}

TEST(Spectrum, BlackbodyWeightsFollowPlanck) {
  auto s = MakeSpectrum(Blackbody{3000, 400e-9, 700e-9, 10});
  ASSERT_TRUE(s.ok());
  // A 3000 K radiator rises through the visible band.
  for (int i = 1; i < s->size(); ++i) EXPECT_GT(s->weights[i], s->weights[i - 1]);
  EXPECT_NEAR(std::accumulate(s->weights.begin(), s->weights.end(), 0.0), 1.0, 1e-12);
}

TEST(Spectrum, ErrorsNameTheField) {
  Status st = MakeSpectrum(Band{400e-9, 700e-9, 0}).status();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "spectrum.band.count must be 1..1024, got 0");
  st = MakeSpectrum(WavelengthList{{}, {}}).status();
  EXPECT_EQ(st.message(), "spectrum.wavelengths must hold 1..1024 values, got 0");
  st = MakeSpectrum(WavelengthList{{550e-9, std::nan("")}, {}}).status();
  EXPECT_NE(st.message().find("spectrum.wavelengths[1]"), std::string::npos) << st;
  st = MakeSpectrum(WavelengthList{{550e-9}, {1, 2}}).status();
  EXPECT_NE(st.message().find("spectrum.weights"), std::string::npos) << st;
  st = MakeSpectrum(WavelengthList{{550e-9}, {0}}).status();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  st = MakeSpectrum(Blackbody{-5, 400e-9, 700e-9, 10}).status();
  EXPECT_NE(st.message().find("spectrum.blackbody.temperature"), std::string::npos);
  st = MakeSpectrum(Band{700e-9, 400e-9, 3}).status();
  EXPECT_NE(st.message().find("spectrum.band.max"), std::string::npos);
}

TEST(Spectrum, RgbNeedsAVisibleWavelength) {
  auto w = ColourWeights(Spectrum{{1550e-9}, {1.0}});
  EXPECT_EQ(w.status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace fringe
