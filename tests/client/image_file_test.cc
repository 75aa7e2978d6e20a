#include "image_file.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "png_writer.h"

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

TEST(DecodeImage, ReadsEightAndSixteenBitGreyAndColourAsStored) {
  // Distinct values per pixel and channel; alpha below 1 must not scale the colour.
  const auto value = [](int x, int y, int c) { return (x + 3 * y + 7 * c) % 11 / 10.0; };
  for (const int bits : {8, 16}) {
    for (const int channels : {1, 2, 3, 4}) {
      const std::string png = testing::EncodePng(5, 3, channels, bits, value);
      const StatusOr<Image> img = DecodeImage(png, "mask");
      ASSERT_TRUE(img.ok()) << bits << " bits, " << channels << " channels: " << img.status();
      ASSERT_EQ(img->width, 5);
      ASSERT_EQ(img->height, 3);
      ASSERT_EQ(img->channel_count(), channels);
      const double step = 1.0 / ((1 << bits) - 1);
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
          for (int c = 0; c < channels; ++c)
            EXPECT_NEAR(img->at(x, y, c), value(x, y, c), 0.51 * step)
                << bits << " bits, " << channels << " channels at " << x << "," << y << "," << c;
    }
  }
}

TEST(DecodeImage, RefusesWhatIsNotAPngAndHugeOrTruncatedHeaders) {
  const auto message = [](const std::string& bytes) {
    const StatusOr<Image> img = DecodeImage(bytes, "grating.image.phase");
    EXPECT_FALSE(img.ok());
    EXPECT_EQ(img.status().code(), StatusCode::kInvalidArgument);
    return img.status().message();
  };
  EXPECT_EQ(message(""), "grating.image.phase is empty: expected PNG bytes");
  EXPECT_NE(message(std::string(100, 'x')).find("must be PNG bytes"), std::string::npos);
  const std::string png = testing::EncodePng(4, 4, 1, 8, [](int, int, int) { return 0.5; });
  const auto declaring = [&](std::uint32_t w, std::uint32_t h) {
    std::string b = png;
    for (int i = 0; i < 4; ++i) {
      b[16 + i] = static_cast<char>(w >> (24 - 8 * i));
      b[20 + i] = static_cast<char>(h >> (24 - 8 * i));
    }
    return b;
  };
  EXPECT_NE(message(declaring(16385, 1)).find("declares 16385x1 pixels; at most 16384 per side"),
            std::string::npos);
  EXPECT_NE(message(declaring(8192, 8192)).find("16777216 in all"), std::string::npos);
  EXPECT_NE(message(declaring(0, 4)).find("declares 0x4"), std::string::npos);
  // Within the limits, but far more than the bytes can hold: refused before
  // 4096 x 4096 floats are allocated.
  EXPECT_NE(message(declaring(4096, 4096)).find("cannot hold the 4096x4096 pixels"),
            std::string::npos);
  EXPECT_NE(
      message(png.substr(0, png.size() - 20)).find("grating.image.phase: the PNG is truncated"),
      std::string::npos);
  EXPECT_NE(message(png.substr(0, 33) + png.substr(png.size() - 12)).find("no image data"),
            std::string::npos);
}

}  // namespace
}  // namespace fringe
