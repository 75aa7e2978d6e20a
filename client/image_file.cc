#include "image_file.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fringe/scene/colour.h"

namespace fringe {
namespace {

// Float files are zip-compressed as before, but from 2^20 samples (4 MiB)
// uncompressed: zip saved 1-4 % of a 2D render's EXR (its mantissas are
// noise to deflate) and cost 0.19 s of the 0.25 s a 2048 x 2048 one took to
// encode (issue 21's round trip). Small files, where zip pays (a line
// scene's repeated rows: 13x), keep it.
const char* FloatCompression(const Image& image) {
  return image.pixels.size() >= (std::size_t{1} << 20) ? "none" : "zip";
}

// An encoder's output straight into the string EncodeImage returns (OIIO's
// IOVecOutput writes a vector, which had cost a copy of the whole file).
class StringOutput : public OIIO::Filesystem::IOProxy {
 public:
  explicit StringOutput(std::string& out) : IOProxy("", Write), out_(out) {}
  const char* proxytype() const override { return "stringoutput"; }
  size_t write(const void* buf, size_t size) override {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += static_cast<int64_t>(n);
    return n;
  }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    if (size == 0) return 0;
    const auto at = static_cast<std::size_t>(offset);
    if (at == out_.size()) {  // the usual case: appended, not zeroed first
      out_.append(static_cast<const char*>(buf), size);
      return size;
    }
    if (at + size > out_.size()) out_.resize(at + size);
    std::memcpy(out_.data() + at, buf, size);
    return size;
  }
  size_t size() const override { return out_.size(); }

 private:
  std::string& out_;
};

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
  if (png && static_cast<long long>(image.width) * image.height >= (1LL << 20)) {
    // Deflate's fastest level: a 2048 x 2048 PNG in 0.07 s instead of
    // 0.25 s, for a file 1.6x the size.
    spec.attribute("png:compressionLevel", 1);
  }
  if (!png) {
    spec.attribute("compression", FloatCompression(image));
    spec.attribute("oiio:ColorSpace", "linear");
    for (const auto& [key, value] : image.attributes)
      spec.attribute(key, OIIO::TypeDesc::DOUBLE, &value);
    for (const auto& [key, value] : image.text_attributes) spec.attribute(key, value);
  }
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
  const std::string ext = OutputExtension(path);
  FRINGE_RETURN_IF_ERROR(CheckFormat(image, ext, path));
  // Through a temporary file of the same format in the same folder, renamed
  // over `path` only once whole: a failed write leaves what was there.
  const std::filesystem::path target(path);
  const std::filesystem::path part = target.parent_path() / (".fringe-" + std::to_string(getpid()) +
                                                             "-" + target.stem().string() + ext);
  Status written = Write(image, ext, part.string(), nullptr, options);
  std::error_code ec;
  if (written.ok()) {
    std::filesystem::rename(part, target, ec);
    if (ec) written = InternalError("cannot write " + path + ": " + ec.message());
  } else {
    written = InternalError("cannot write " + path + " (through " + part.filename().string() +
                            "): " + written.message());
  }
  if (!written.ok()) std::filesystem::remove(part, ec);
  return written;
}

StatusOr<std::string> EncodeImageStack(const std::vector<Image>& images) {
  if (images.empty()) return InvalidArgumentError("a stack needs at least one image");
  for (const Image& image : images) FRINGE_RETURN_IF_ERROR(CheckFormat(image, ".exr", "a stack"));
  std::vector<OIIO::ImageSpec> specs;
  for (const Image& image : images) {
    OIIO::ImageSpec spec(image.width, image.height, image.channel_count(), OIIO::TypeDesc::FLOAT);
    spec.channelnames = image.channels;
    spec.attribute("compression", FloatCompression(image));
    spec.attribute("oiio:ColorSpace", "linear");
    spec.attribute("oiio:subimagename", "plane" + std::to_string(specs.size()));
    for (const auto& [key, value] : image.attributes)
      spec.attribute(key, OIIO::TypeDesc::DOUBLE, &value);
    for (const auto& [key, value] : image.text_attributes) spec.attribute(key, value);
    specs.push_back(spec);
  }
  // OpenEXR's multi-part writer ignores I/O proxies: through a temporary
  // file of our own, read back and removed.
  std::string name = (std::filesystem::temp_directory_path() / "fringe-stack-XXXXXX.exr").string();
  const int fd = mkstemps(name.data(), 4);
  if (fd < 0) return InternalError("cannot make a temporary file: " + std::string(std::strerror(errno)));
  close(fd);
  struct Remove {
    const std::string& path;
    ~Remove() { std::remove(path.c_str()); }
  } remove_after{name};
  auto out = OIIO::ImageOutput::create(name);
  if (!out || !out->supports("multiimage")) {
    return InternalError("cannot write a multi-part EXR: " + OIIO::geterror());
  }
  if (!out->open(name, static_cast<int>(specs.size()), specs.data())) {
    return InternalError("cannot open a multi-part EXR: " + out->geterror());
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (i > 0 && !out->open(name, specs[i], OIIO::ImageOutput::AppendSubimage)) {
      return InternalError("cannot add plane " + std::to_string(i) + ": " + out->geterror());
    }
    if (!out->write_image(OIIO::TypeDesc::FLOAT, images[i].pixels.data())) {
      return InternalError("cannot write plane " + std::to_string(i) + ": " + out->geterror());
    }
  }
  if (!out->close()) return InternalError("cannot close a multi-part EXR: " + out->geterror());
  std::ifstream in(name, std::ios::binary | std::ios::ate);
  std::string bytes(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) {
    return InternalError("cannot read back the multi-part EXR " + name);
  }
  return bytes;
}

StatusOr<std::string> EncodeImage(const Image& image, const std::string& extension,
                                  const WriteImageOptions& options) {
  std::string ext = extension;
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  FRINGE_RETURN_IF_ERROR(CheckFormat(image, ext, "memory (" + ext + ")"));
  std::string bytes;
  // Room for the uncompressed file at once: grown write by write, a
  // 2048 x 2048 EXR took 0.12 s instead of 0.02.
  bytes.reserve(image.pixels.size() * (ext == ".png" ? 2 : 4) + (64 << 10));
  StringOutput proxy(bytes);
  FRINGE_RETURN_IF_ERROR(Write(image, ext, "memory" + ext, &proxy, options));
  return bytes;
}

StatusOr<Image> ReadImageFile(const std::string& path) { return Read(path, nullptr); }

StatusOr<Image> DecodeImage(const std::string& bytes, const std::string& what) {
  if (bytes.empty()) return InvalidArgumentError(what + " is empty: expected PNG bytes");
  // The header first: the signature, then IHDR's size, checked before any
  // decoding so that a small file declaring a huge image costs nothing.
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33 || std::memcmp(bytes.data(), kSignature, 8) != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return InvalidArgumentError(what + " must be PNG bytes (base64 in JSON), got " +
                                std::to_string(bytes.size()) + " bytes without a PNG header");
  }
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
    return static_cast<long long>(v);
  };
  const long long width = be32(16), height = be32(20);
  if (width < 1 || height < 1 || width > kMaxDecodedSide || height > kMaxDecodedSide ||
      width * height > kMaxDecodedPixels) {
    return InvalidArgumentError(what + ": the PNG declares " + std::to_string(width) + "x" +
                                std::to_string(height) + " pixels; at most " +
                                std::to_string(kMaxDecodedSide) + " per side and " +
                                std::to_string(kMaxDecodedPixels) + " in all");
  }
  // The chunks must tile the bytes up to IEND: a truncated file is refused
  // here, in our words, before libpng meets it (libpng's error path
  // longjmps through OpenImageIO, which then loses its message string).
  std::size_t at = 8;
  bool end = false, data = false;
  while (!end) {
    if (at + 12 > bytes.size()) {
      return InvalidArgumentError(what + ": the PNG is truncated after " + std::to_string(at) +
                                  " of its bytes (no IEND chunk)");
    }
    const long long length = be32(at);
    const std::string type = bytes.substr(at + 4, 4);
    if (length > static_cast<long long>(bytes.size() - at - 12)) {
      return InvalidArgumentError(what + ": the PNG is truncated: its " + type + " chunk needs " +
                                  std::to_string(length) + " bytes, " +
                                  std::to_string(bytes.size() - at - 12) + " remain");
    }
    data = data || type == "IDAT";
    end = type == "IEND";
    at += 12 + static_cast<std::size_t>(length);
  }
  if (!data) return InvalidArgumentError(what + ": the PNG has no image data (IDAT chunk)");
  // Deflate packs at most 1032:1, so data too short for the declared size
  // is a truncated (or hostile) file: refused before the pixels are allocated.
  const int bits = static_cast<unsigned char>(bytes[24]), colour = bytes[25];
  const int samples = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
  const long long raw = height * (1 + (width * samples * bits + 7) / 8);
  if (raw > 1032LL * static_cast<long long>(bytes.size()) + 4096) {
    return InvalidArgumentError(what + ": " + std::to_string(bytes.size()) +
                                " bytes cannot hold the " + std::to_string(width) + "x" +
                                std::to_string(height) + " pixels the PNG declares: truncated");
  }
  // ImageInput::open(name, config, proxy) looks for a file of that name in
  // OpenImageIO 2.4; a reader made by format and given the proxy does not.
  OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
  auto in = OIIO::ImageInput::create("png");
  if (!in || !in->set_ioproxy(&proxy)) {
    return InternalError(what + ": the PNG reader cannot read from memory");
  }
  OIIO::ImageSpec spec, config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // colour as stored, not times alpha
  if (!in->open("memory.png", spec, config)) {
    return InvalidArgumentError(what + ": cannot read the PNG: " + in->geterror());
  }
  if (spec.width != width || spec.height != height || spec.nchannels < 1 || spec.nchannels > 4) {
    return InvalidArgumentError(what + ": the PNG's header and its image disagree");
  }
  Image image(spec.width, spec.height, spec.channelnames, ImageEncoding::kLinear);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    return InvalidArgumentError(what + ": cannot decode the PNG: " + in->geterror());
  }
  in->close();
  return image;
}

}  // namespace fringe
