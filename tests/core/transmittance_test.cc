// Every grating and aperture kind: alias-safe samples, the separable view
// where the kind has one, and validation errors that name the field.
#include "fringe/scene/transmittance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fringe/scene/profile.h"
#include "test_util.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLambda = 550e-9;

std::unique_ptr<Transmittance> Make(const GratingDesc& d) {
  auto t = MakeTransmittance(d);
  EXPECT_TRUE(t.ok()) << t.status();
  return t.ok() ? std::move(t).value() : nullptr;
}

Status Error(const GratingDesc& d) { return MakeTransmittance(d).status(); }

double Area(const Field2D& t) {
  double s = 0;
  for (const Complex& v : t.values) s += v.real();
  return s * t.grid.x.pitch * t.grid.y.pitch;
}

Grid2D Square(int n, double pitch) {
  return {Grid1D::Centered(n, pitch), Grid1D::Centered(n, pitch)};
}

TEST(Transmittance, RectApertureIsSeparableWithExactArea) {
  auto t = Make(RectAperture{10.3e-6, 6.7e-6});
  EXPECT_TRUE(t->IsSeparable());
  EXPECT_FALSE(t->IsOneDimensional());
  EXPECT_EQ(t->KindName(), "rectAperture");
  EXPECT_DOUBLE_EQ(t->HalfWidthX(), 5.15e-6);
  const Field2D s = t->Sample(Square(32, 1e-6), kLambda);
  // Band-limited samples (profile.h) keep the area; what the grid crops of
  // their ringing costs 1e-4 at most.
  EXPECT_NEAR(Area(s), 10.3e-6 * 6.7e-6, 1e-4 * 10.3e-6 * 6.7e-6);
  const LowRankField2D lr = t->SampleLowRank(Square(32, 1e-6), kLambda, 0, 1);
  EXPECT_EQ(lr.rank(), 1);
  const Field2D back = lr.ToField();
  for (std::size_t i = 0; i < s.values.size(); ++i)
    EXPECT_NEAR(std::abs(back.values[i] - s.values[i]), 0, 1e-14);
}

TEST(Transmittance, SlitsAreOneDimensional) {
  auto slit = Make(Slit{5e-6});
  auto pair = Make(DoubleSlit{5e-6, 20e-6});
  EXPECT_TRUE(slit->IsOneDimensional());
  EXPECT_TRUE(pair->IsOneDimensional());
  EXPECT_EQ(slit->HalfWidthY(), kUnbounded);
  const Grid1D g = Grid1D::Centered(64, 0.7e-6);
  const Field1D f = SampleX(*pair, g, kLambda);
  double area = 0, first_moment = 0;
  for (int i = 0; i < g.n; ++i) {
    area += f[i].real() * g.pitch;
    if (g.at(i) > 0) first_moment += std::abs(g.at(i)) * f[i].real() * g.pitch;
  }
  EXPECT_NEAR(area, 10e-6, 1e-4 * 10e-6);
  EXPECT_DOUBLE_EQ(pair->SmallestFeature(), 5e-6);
}

TEST(Transmittance, AreaWeightedEdgesKeepTheSpectrumRight) {
  // A slit whose edges fall between samples: its sampled spectrum must follow
  // the true w sinc(w u) times the cell's own sinc(p u) at low frequencies.
  // Point sampling snaps the edges to the grid and gets the width wrong.
  const double w = 10.37e-6, p = 1e-6;
  auto slit = Make(Slit{w});
  const Grid1D g = Grid1D::Centered(512, p);
  const Field1D averaged = SampleX(*slit, g, kLambda);
  Field1D pointwise(g);
  for (int i = 0; i < g.n; ++i) pointwise[i] = std::abs(g.at(i)) <= w / 2 ? 1.0 : 0.0;
  auto sinc = [](double x) { return x == 0 ? 1.0 : std::sin(kPi * x) / (kPi * x); };
  auto worst = [&](const Field1D& f) {
    const AngularSpectrum1D s = SpectrumOf(f);
    double e = 0;
    for (int k = 0; k < s.grid.n; ++k) {
      const double u = s.grid.at(k);
      if (std::abs(u) > 0.1 / p) continue;
      e = std::max(e, std::abs(std::abs(s[k]) - w * std::abs(sinc(w * u) * sinc(p * u))) / w);
    }
    return e;
  };
  const double e_avg = worst(averaged), e_point = worst(pointwise);
  EXPECT_LT(e_avg, 5e-3);
  EXPECT_GT(e_point, 4 * e_avg);
}

TEST(Transmittance, CircularApertureHasExactAreaAndLowRankView) {
  auto t = Make(CircularAperture{20e-6});
  EXPECT_FALSE(t->IsSeparable());
  const Grid2D grid = Square(48, 0.55e-6);
  const Field2D s = t->Sample(grid, kLambda);
  EXPECT_NEAR(Area(s), kPi * 1e-10, 1e-4 * kPi * 1e-10);
  EXPECT_NEAR(s.at(24, 24).real(), 1.0, 0.02);  // the edge's Gibbs ringing
  // Mirror symmetry of the sampled disk about the centre sample.
  for (int i = 1; i < 24; ++i) EXPECT_NEAR(s.at(24 + i, 24).real(), s.at(24 - i, 24).real(), 1e-14);
  const LowRankField2D lr = t->SampleLowRank(grid, kLambda, 1e-3, 48);
  EXPECT_LE(lr.truncation_error, 1e-3);
  EXPECT_GT(lr.rank(), 1);
  EXPECT_LT(lr.rank(), 48);
}

TEST(Transmittance, PinholesSumTheirDisks) {
  auto t = Make(Pinholes{4e-6, {{-10e-6, 0}, {10e-6, 0}}});
  const Field2D s = t->Sample(Square(64, 0.5e-6), kLambda);
  EXPECT_NEAR(Area(s), 2 * kPi * 4e-12, 1e-4 * 2 * kPi * 4e-12);
  EXPECT_DOUBLE_EQ(t->HalfWidthX(), 12e-6);
  EXPECT_DOUBLE_EQ(t->HalfWidthY(), 2e-6);
}

TEST(Transmittance, GratingOrientations) {
  const AmplitudeGrating base{.period = 4e-6, .duty_cycle = 0.25, .width = 0, .height = 0};
  AmplitudeGrating along_y = base;
  along_y.orientation = Orientation::kY;
  AmplitudeGrating crossed = base;
  crossed.orientation = Orientation::kXY;
  const Grid2D grid = Square(32, 0.5e-6);  // 4 periods each way
  const Field2D x = Make(base)->Sample(grid, kLambda);
  const Field2D y = Make(along_y)->Sample(grid, kLambda);
  const Field2D xy = Make(crossed)->Sample(grid, kLambda);
  EXPECT_TRUE(Make(base)->IsOneDimensional());
  EXPECT_FALSE(Make(along_y)->IsOneDimensional());
  EXPECT_DOUBLE_EQ(Make(base)->PeriodX(), 4e-6);
  EXPECT_DOUBLE_EQ(Make(along_y)->PeriodX(), 0.0);
  for (int iy = 0; iy < 32; ++iy) {
    for (int ix = 0; ix < 32; ++ix) {
      EXPECT_EQ(x.at(ix, iy), y.at(iy, ix));  // transposes of each other
      EXPECT_NEAR(std::abs(xy.at(ix, iy) - x.at(ix, iy) * y.at(ix, iy)), 0, 1e-14);
    }
  }
  EXPECT_NEAR(Area(x) / (16e-6 * 16e-6), 0.25, 1e-12);  // the duty cycle
}

TEST(Transmittance, PhaseGratingHasUnitModulusAwayFromEdges) {
  auto t =
      Make(PhaseGrating{.period = 5e-6, .profile = PhaseProfile::kSinusoidal, .phase_depth = 2.0});
  EXPECT_TRUE(t->DependsOnWavelength());
  const Field1D f = SampleX(*t, Grid1D::Centered(50, 0.1e-6), kLambda);
  for (const Complex& v : f.values)
    EXPECT_NEAR(std::abs(v), 1.0, 2e-3);  // cell averaging shrinks |t| slightly
}

TEST(Transmittance, MuraHasItsKnownOpenCountAndRankThree) {
  // p = 5: the first column closed, the first row open (4 cells), and the
  // (p-1)^2 / 2 cells where C_i C_j = 1: 4 + 8 = 12 open cells.
  const double c = 2e-6;
  auto t = Make(CodedAperture{.pattern = CodedPattern::kMura, .cell_size = c, .cells = 5});
  const Grid2D grid = Square(40, 0.5e-6);
  const Field2D s = t->Sample(grid, kLambda);
  EXPECT_NEAR(Area(s), 12 * c * c, 1e-4 * 12 * c * c);
  // A = (1 + C_i C_j) / 2 off the first row and column: rank <= 3 in all.
  const LowRankField2D lr = t->SampleLowRank(grid, kLambda, 1e-12, 25);
  EXPECT_LE(lr.rank(), 3);
  const Field2D back = lr.ToField();
  for (std::size_t i = 0; i < s.values.size(); ++i)
    EXPECT_NEAR(std::abs(back.values[i] - s.values[i]), 0, 1e-12);
}

TEST(Transmittance, RandomCodedApertureIsSeededAndFilled) {
  const CodedAperture d{.pattern = CodedPattern::kRandom,
                        .cell_size = 1e-6,
                        .cells = 64,
                        .fill_factor = 0.3,
                        .seed = 42};
  const Grid2D grid = Square(64, 1e-6);
  const Field2D a = Make(d)->Sample(grid, kLambda), b = Make(d)->Sample(grid, kLambda);
  EXPECT_EQ(a.values, b.values);
  CodedAperture other = d;
  other.seed = 43;
  EXPECT_NE(Make(other)->Sample(grid, kLambda).values, a.values);
  EXPECT_NEAR(Area(a) / (64e-6 * 64e-6), 0.3, 0.03);
}

TEST(Transmittance, ImageMaskPutsRowZeroAtTheTop) {
  ImageMask m{.width = 2, .height = 2, .amplitude = {1, 0, 0, 0}, .phase = {}, .pixel_pitch = 1e-6};
  auto t = Make(m);
  const Grid2D grid{Grid1D::Symmetric(2, 1e-6),
                    Grid1D::Symmetric(2, 1e-6)};  // one sample per pixel
  const Field2D s = t->Sample(grid, kLambda);
  EXPECT_NEAR(s.at(0, 1).real(), 1.0, 1e-15);  // top-left: x < 0, y > 0
  EXPECT_NEAR(std::abs(s.at(1, 1)) + std::abs(s.at(0, 0)) + std::abs(s.at(1, 0)), 0.0, 1e-15);
  ImageMask phase{.width = 1, .height = 1, .amplitude = {}, .phase = {0.25f}, .pixel_pitch = 1e-6};
  const Field2D p =
      Make(phase)->Sample({Grid1D::Symmetric(1, 1e-6), Grid1D::Symmetric(1, 1e-6)}, kLambda);
  EXPECT_NEAR(std::abs(p.at(0, 0) - Complex(0, 1)), 0.0, 1e-7);  // a quarter turn
}

TEST(Transmittance, ValidationNamesTheField) {
  Status s = Error(Slit{0});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "grating.slit.width must be > 0 and <= 10 m, got 0");
  EXPECT_STATUS_CODE(Error(RectAperture{1e-3, std::nan("")}), StatusCode::kInvalidArgument);
  EXPECT_NE(Error(RectAperture{1e-3, -1}).message().find("grating.rectAperture.height"),
            std::string::npos);
  EXPECT_NE(Error(DoubleSlit{5e-6, 4e-6}).message().find("grating.doubleSlit.separation"),
            std::string::npos);
  EXPECT_NE(Error(Pinholes{4e-6, {{0, 0}, {3e-6, 0}}}).message().find("overlap"),
            std::string::npos);
  EXPECT_NE(Error(Pinholes{4e-6, {}}).message().find("grating.pinholes.centers"),
            std::string::npos);
  EXPECT_NE(Error(AmplitudeGrating{.period = 1e-6, .duty_cycle = 1.5}).message().find("dutyCycle"),
            std::string::npos);
  EXPECT_NE(Error(PhaseGrating{.period = 1e-6}).message().find("phaseDepth"), std::string::npos);
  EXPECT_NE(Error(CodedAperture{.cell_size = 1e-6, .cells = 7}).message().find("4k+1"),
            std::string::npos);
  EXPECT_NE(Error(ImageMask{.width = 2, .height = 2, .amplitude = {1}, .pixel_pitch = 1e-6})
                .message()
                .find("width*height"),
            std::string::npos);
  EXPECT_NE(Error(ImageMask{.width = 1, .height = 1, .amplitude = {2}, .pixel_pitch = 1e-6})
                .message()
                .find("[0, 1]"),
            std::string::npos);
}

}  // namespace
}  // namespace fringe
