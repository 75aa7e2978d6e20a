#include "fringe/phase_space/phase_space_picture.h"

#include <gtest/gtest.h>

namespace fringe {
namespace {

TEST(PhaseSpacePicture, PositiveRedNegativeBlueZeroWhite) {
  const DisplayRGB pos = DivergingColour(1), neg = DivergingColour(-1), zero = DivergingColour(0);
  EXPECT_GT(pos.r, 2 * pos.b);
  EXPECT_GT(neg.b, 2 * neg.r);
  EXPECT_GT(zero.r, 0.95f);
  EXPECT_GT(zero.g, 0.95f);
  EXPECT_GT(zero.b, 0.95f);
  EXPECT_EQ(DivergingColour(5).r, pos.r);  // clamped
}

TEST(PhaseSpacePicture, LayoutPutsXRightAndUUp) {
  PhaseSpace2D w(Grid1D::Centered(3, 1e-6), Grid1D::Centered(2, 1e5));
  w.at(2, 1) = 1.0;   // largest x, largest u: top right
  w.at(0, 0) = -1.0;  // bottom left
  const Image img = PhaseSpacePicture(w, {.zoom = 2});
  ASSERT_EQ(img.width, 6);
  ASSERT_EQ(img.height, 4);
  EXPECT_GT(img.at(5, 0, 0), 2 * img.at(5, 0, 2));  // red, top right
  EXPECT_GT(img.at(4, 1, 0), 2 * img.at(4, 1, 2));  // the whole zoomed block
  EXPECT_GT(img.at(0, 3, 2), 2 * img.at(0, 3, 0));  // blue, bottom left
}

TEST(PhaseSpacePicture, TilesNormalisePerTileLikeThePaper) {
  PhaseSpace4D w(Grid2D{Grid1D::Centered(2, 1e-6), Grid1D::Centered(1, 1e-6)},
                 Grid2D{Grid1D::Centered(2, 1e5), Grid1D::Centered(2, 1e5)});
  w.at(0, 0, 0, 0) = 1.0;
  w.at(1, 0, 0, 0) = 0.01;  // a faint tile
  const Image per_tile = PhaseSpaceTiles(w, {.per_tile = true});
  const Image shared = PhaseSpaceTiles(w, {.per_tile = false});
  ASSERT_EQ(per_tile.width, 2 * 3 + 1);
  ASSERT_EQ(per_tile.height, 1 * 3 + 1);
  // Tile (1, 0), sample (u0, v0) sits at pixel (4, 2).
  EXPECT_EQ(per_tile.at(4, 2, 0), per_tile.at(1, 2, 0));  // both at full red
  EXPECT_GT(shared.at(4, 2, 1), 0.9f);                    // near white when shared
}

}  // namespace
}  // namespace fringe
