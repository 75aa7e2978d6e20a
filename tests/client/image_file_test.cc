#include "image_file.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace fringe {
namespace {

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("fringe-image-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

Image Ramp() {
  Image img(5, 3, {"R", "G", "B"}, ImageEncoding::kLinear);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = 0.01f * i - 0.1f;  // negative too
  return img;
}

TEST_F(ImageFileTest, FloatFormatsKeepValuesExactly) {
  const Image img = Ramp();
  for (const char* name : {"a.exr", "a.tif"}) {
    ASSERT_TRUE(WriteImageFile(img, Path(name)).ok()) << name;
    auto back = ReadImageFile(Path(name));
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->width, 5);
    EXPECT_EQ(back->height, 3);
    EXPECT_EQ(back->pixels, img.pixels) << name;
  }
}

TEST_F(ImageFileTest, PngIsToneMappedTo16Bit) {
  Image img(2, 1, {"Y"}, ImageEncoding::kLinear);
  img.pixels = {0.5f, 2.0f};  // brightest maps to white
  ASSERT_TRUE(WriteImageFile(img, Path("y.png")).ok());
  auto back = ReadImageFile(Path("y.png"));
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR(back->pixels[1], 1.0, 1e-6);
  EXPECT_NEAR(back->pixels[0], 0.5371, 1e-3);  // sRGB-encoded 0.25
}

TEST_F(ImageFileTest, DisplayImagesAreNotToneMapped) {
  Image img(1, 1, {"R", "G", "B"}, ImageEncoding::kDisplay);
  img.pixels = {0.25f, 0.5f, 0.75f};
  ASSERT_TRUE(WriteImageFile(img, Path("d.png")).ok());
  auto back = ReadImageFile(Path("d.png"));
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR(back->pixels[0], 0.25, 2e-5);
  EXPECT_NEAR(back->pixels[2], 0.75, 2e-5);
}

TEST_F(ImageFileTest, ErrorsAreClear) {
  EXPECT_EQ(WriteImageFile(Ramp(), Path("a.bmp")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteImageFile(Image(), Path("a.exr")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteImageFile(Ramp(), Path("missing/dir/a.exr")).code(), StatusCode::kInternal);
  EXPECT_EQ(ReadImageFile(Path("nope.png")).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fringe
