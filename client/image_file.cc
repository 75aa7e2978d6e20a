#include "image_file.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include "fringe/colour.h"

namespace fringe {
namespace {

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// The PNG's 16-bit samples.
std::vector<std::uint16_t> ToneMap(const Image& image, const WriteImageOptions& options) {
  double white = options.white;
  if (image.encoding == ImageEncoding::kLinear && white <= 0) {
    for (float v : image.pixels) {
      if (std::isfinite(v)) white = std::max(white, static_cast<double>(v));
    }
  }
  if (white <= 0) white = 1;
  std::vector<std::uint16_t> out(image.pixels.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    double v = image.pixels[i];
    if (!std::isfinite(v)) v = 0;
    if (image.encoding == ImageEncoding::kLinear) v = SrgbEncode(std::clamp(v / white, 0.0, 1.0));
    out[i] = static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0, 1.0) * 65535.0));
  }
  return out;
}

}  // namespace

Status WriteImageFile(const Image& image, const std::string& path,
                      const WriteImageOptions& options) {
  if (image.width <= 0 || image.height <= 0 || image.channels.empty()) {
    return InvalidArgumentError("cannot write an empty image to " + path);
  }
  const std::string ext = Extension(path);
  const bool png = ext == ".png";
  if (!png && ext != ".exr" && ext != ".tif" && ext != ".tiff") {
    return InvalidArgumentError("output " + path + ": extension must be .exr, .tif, .tiff or .png");
  }
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return InternalError("cannot create " + path + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(image.width, image.height, image.channel_count(),
                       png ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT);
  spec.channelnames = image.channels;
  if (!png) spec.attribute("oiio:ColorSpace", "linear");
  if (!out->open(path, spec)) return InternalError("cannot open " + path + ": " + out->geterror());
  bool ok;
  if (png) {
    const std::vector<std::uint16_t> samples = ToneMap(image, options);
    ok = out->write_image(OIIO::TypeDesc::UINT16, samples.data());
  } else {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  }
  if (!ok) return InternalError("cannot write " + path + ": " + out->geterror());
  if (!out->close()) return InternalError("cannot close " + path + ": " + out->geterror());
  return OkStatus();
}

StatusOr<Image> ReadImageFile(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return InvalidArgumentError("cannot read image " + path + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image image(spec.width, spec.height, spec.channelnames, ImageEncoding::kLinear);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    return InvalidArgumentError("cannot decode image " + path + ": " + in->geterror());
  }
  in->close();
  return image;
}

}  // namespace fringe
