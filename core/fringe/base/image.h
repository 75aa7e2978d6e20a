// A plain float image: the core's hand-off to image writers (which live
// outside the core, behind client/image_file.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace fringe {

enum class ImageEncoding {
  kLinear,   // scene-referred values (intensity, linear sRGB): written as is to
             // float formats, tone-mapped for PNG
  kDisplay,  // already display-encoded in [0, 1] (pictures): quantised for PNG
};

// Row 0 is the top of the picture; pixels interleaved by channel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::string> channels;  // e.g. {"Y"} or {"R", "G", "B"}
  std::vector<float> pixels;          // width * height * channels.size()
  ImageEncoding encoding = ImageEncoding::kLinear;
  // Named numbers a float file carries as attributes ("fringe:xOrigin", ...):
  // the axes of what the pixels sample. PNG leaves them out.
  std::vector<std::pair<std::string, double>> attributes;
  std::vector<std::pair<std::string, std::string>> text_attributes;  // e.g. "fringe:sweepField"

  Image() = default;
  Image(int w, int h, std::vector<std::string> names, ImageEncoding enc)
      : width(w),
        height(h),
        channels(std::move(names)),
        pixels(static_cast<std::size_t>(w) * h * channels.size(), 0.0f),
        encoding(enc) {}
  int channel_count() const { return static_cast<int>(channels.size()); }
  float& at(int x, int y, int c) {
    return pixels[(static_cast<std::size_t>(y) * width + x) * channels.size() + c];
  }
  float at(int x, int y, int c) const {
    return pixels[(static_cast<std::size_t>(y) * width + x) * channels.size() + c];
  }
};

}  // namespace fringe
