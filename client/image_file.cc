#include "image_file.h"

#include <OpenImageIO/filesystem.h>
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

namespace {

Status CheckFormat(const Image& image, const std::string& ext, const std::string& what) {
  if (image.width <= 0 || image.height <= 0 || image.channels.empty()) {
    return InvalidArgumentError("cannot write an empty image to " + what);
  }
  if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff") {
    return InvalidArgumentError("output " + what + ": extension must be .exr, .tif, .tiff or .png");
  }
  return OkStatus();
}

// Writes through `out` (opened on `name`, optionally through an I/O proxy).
Status Write(const Image& image, const std::string& ext, const std::string& name,
             OIIO::Filesystem::IOProxy* proxy, const WriteImageOptions& options) {
  const bool png = ext == ".png";
  auto out = OIIO::ImageOutput::create(name);
  if (!out) return InternalError("cannot create " + name + ": " + OIIO::geterror());
  if (proxy != nullptr && !out->set_ioproxy(proxy)) {
    return InternalError("the " + ext + " writer cannot write to memory");
  }
  OIIO::ImageSpec spec(image.width, image.height, image.channel_count(),
                       png ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT);
  spec.channelnames = image.channels;
  if (!png) spec.attribute("oiio:ColorSpace", "linear");
  if (!out->open(name, spec)) return InternalError("cannot open " + name + ": " + out->geterror());
  bool ok;
  if (png) {
    const std::vector<std::uint16_t> samples = ToneMap(image, options);
    ok = out->write_image(OIIO::TypeDesc::UINT16, samples.data());
  } else {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  }
  if (!ok) return InternalError("cannot write " + name + ": " + out->geterror());
  if (!out->close()) return InternalError("cannot close " + name + ": " + out->geterror());
  return OkStatus();
}

StatusOr<Image> Read(const std::string& name, OIIO::Filesystem::IOProxy* proxy) {
  OIIO::ImageSpec config;
  auto in = OIIO::ImageInput::open(name, proxy != nullptr ? &config : nullptr, proxy);
  if (!in) return InvalidArgumentError("cannot read image " + name + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      static_cast<long long>(spec.width) * spec.height > (64LL << 20)) {
    return InvalidArgumentError("image " + name + " must be 1..64 Mpixel, got " +
                                std::to_string(spec.width) + "x" + std::to_string(spec.height));
  }
  Image image(spec.width, spec.height, spec.channelnames, ImageEncoding::kLinear);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    return InvalidArgumentError("cannot decode image " + name + ": " + in->geterror());
  }
  in->close();
  return image;
}

}  // namespace

Status WriteImageFile(const Image& image, const std::string& path,
                      const WriteImageOptions& options) {
  const std::string ext = Extension(path);
  FRINGE_RETURN_IF_ERROR(CheckFormat(image, ext, path));
  return Write(image, ext, path, nullptr, options);
}

StatusOr<std::string> EncodeImage(const Image& image, const std::string& extension,
                                  const WriteImageOptions& options) {
  std::string ext = extension;
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  FRINGE_RETURN_IF_ERROR(CheckFormat(image, ext, "memory (" + ext + ")"));
  std::vector<unsigned char> buffer;
  OIIO::Filesystem::IOVecOutput proxy(buffer);
  FRINGE_RETURN_IF_ERROR(Write(image, ext, "memory" + ext, &proxy, options));
  return std::string(buffer.begin(), buffer.end());
}

StatusOr<Image> ReadImageFile(const std::string& path) { return Read(path, nullptr); }

StatusOr<Image> DecodeImage(const std::string& bytes, const std::string& what) {
  if (bytes.empty()) return InvalidArgumentError(what + " is empty: expected PNG bytes");
  OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
  StatusOr<Image> image = Read("memory.png", &proxy);
  if (!image.ok()) return InvalidArgumentError(what + ": " + image.status().message());
  return image;
}

}  // namespace fringe
