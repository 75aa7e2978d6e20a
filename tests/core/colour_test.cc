// Colorimetry against the CIE's published values.
#include "fringe/scene/colour.h"

#include <gtest/gtest.h>

namespace fringe {
namespace {

XYZ Of(IlluminantName name) {
  return XyzOfPower([name](double l) { return IlluminantPower(name, l); });
}

TEST(Colour, CmfTableValues) {
  // CIE 15:2004 Table T.4 spot values.
  EXPECT_DOUBLE_EQ(CmfAt(555e-9).y, 1.0);
  EXPECT_NEAR(CmfAt(600e-9).x, 1.0622, 1e-12);
  EXPECT_NEAR(CmfAt(450e-9).z, 1.77211, 1e-12);
  EXPECT_NEAR(CmfAt(555.5e-9).y, 0.5 * (1.0 + 0.9998567), 1e-12);  // interpolated
  EXPECT_EQ(CmfAt(900e-9).y, 0.0);
  EXPECT_EQ(CmfAt(300e-9).x, 0.0);
}

TEST(Colour, D65IsTheSrgbWhite) {
  const XYZ d65 = Of(IlluminantName::kD65);
  const Chromaticity c = ChromaticityOf(d65);
  EXPECT_NEAR(c.x, 0.3127, 1e-4);
  EXPECT_NEAR(c.y, 0.3290, 1e-4);
  const LinearRGB rgb = LinearSrgbFromXyz(d65);
  EXPECT_NEAR(rgb.r, 1.0, 1e-3);
  EXPECT_NEAR(rgb.g, 1.0, 1e-3);
  EXPECT_NEAR(rgb.b, 1.0, 1e-3);
}

TEST(Colour, IlluminantAAndEChromaticities) {
  const Chromaticity a = ChromaticityOf(Of(IlluminantName::kA));
  EXPECT_NEAR(a.x, 0.44757, 2e-4);  // CIE 15:2004 Table T.3
  EXPECT_NEAR(a.y, 0.40745, 2e-4);
  const Chromaticity e = ChromaticityOf(Of(IlluminantName::kE));
  EXPECT_NEAR(e.x, 1.0 / 3, 2e-4);
  EXPECT_NEAR(e.y, 1.0 / 3, 2e-4);
  EXPECT_NEAR(IlluminantPower(IlluminantName::kA, 560e-9), 100.0, 1e-9);
}

TEST(Colour, BlackbodyAt2856KIsIlluminantA) {
  // A is a Planckian radiator at 2856 K (on the 1968 scale: 2848 K with c2 = 1.435e-2).
  const Chromaticity b =
      ChromaticityOf(XyzOfPower([](double l) { return BlackbodyPower(2856, l); }));
  EXPECT_NEAR(b.x, 0.44757, 5e-4);
  EXPECT_NEAR(b.y, 0.40745, 5e-4);
  EXPECT_NEAR(BlackbodyPower(6500, 560e-9), 100.0, 1e-9);
}

TEST(Colour, SrgbTransferCurve) {
  EXPECT_DOUBLE_EQ(SrgbEncode(0.0), 0.0);
  EXPECT_NEAR(SrgbEncode(1.0), 1.0, 1e-12);
  EXPECT_NEAR(SrgbEncode(0.5), 0.735357, 1e-6);
  EXPECT_NEAR(SrgbEncode(0.002), 0.02584, 1e-12);  // the linear toe
  for (double v : {0.0, 0.001, 0.01, 0.2, 0.7, 1.0})
    EXPECT_NEAR(SrgbDecode(SrgbEncode(v)), v, 1e-12);
}

TEST(Colour, SrgbMatricesAreInverses) {
  const XYZ c{0.3, 0.5, 0.2};
  const XYZ back = XyzFromLinearSrgb(LinearSrgbFromXyz(c));
  EXPECT_NEAR(back.x, c.x, 2e-4);  // the standard's four-digit matrices
  EXPECT_NEAR(back.y, c.y, 2e-4);
  EXPECT_NEAR(back.z, c.z, 2e-4);
}

}  // namespace
}  // namespace fringe
