// Writing images to files: EXR and TIFF keep the float channels as they are
// (zip-compressed; from 2^20 samples uncompressed: deflate gained 1-4 % there
// and cost most of the encode); PNG is 16-bit, tone-mapped for viewing (linear images: scaled so the
// brightest pixel, or `white`, maps to 1, then sRGB-encoded; display images:
// quantised as they are). The format follows the file's extension.
#pragma once

#include <string>
#include <vector>

#include "fringe/base/image.h"
#include "fringe/base/status.h"
#include "output_path.h"

namespace fringe {

struct WriteImageOptions {
  double white = 0.0;  // PNG of a linear image: value shown as white (0: the maximum)
};

// Written through a temporary file renamed over `path` when whole.
// Errors: INVALID_ARGUMENT for an unknown extension or an empty image;
// INTERNAL (with the library's message) when the file cannot be written.
Status WriteImageFile(const Image& image, const std::string& path,
                      const WriteImageOptions& options = {});

// Images of one shape as the subimages of one EXR's bytes (a 2D sweep's
// planes, "plane0", "plane1", ...).
StatusOr<std::string> EncodeImageStack(const std::vector<Image>& images);

// The same file's bytes in memory, by extension (".png", ".exr", ".tif").
StatusOr<std::string> EncodeImage(const Image& image, const std::string& extension,
                                  const WriteImageOptions& options = {});

// Reads an image file's channels as floats (PNG 0..255 -> 0..1).
StatusOr<Image> ReadImageFile(const std::string& path);
// Decodes PNG bytes (grey, grey+alpha, RGB or RGBA; 8 or 16 bits) to
// floats 0..1, colour as stored (not multiplied by alpha). The header's size
// is checked before anything is decoded: at most kMaxDecodedSide pixels per
// side and kMaxDecodedPixels in all. `what` names the field in errors, e.g.
// "grating.image.amplitude"; every error is INVALID_ARGUMENT.
inline constexpr long long kMaxDecodedSide = 16384;
inline constexpr long long kMaxDecodedPixels = 16LL << 20;
StatusOr<Image> DecodeImage(const std::string& bytes, const std::string& what);

}  // namespace fringe
